// Part meshes as xylo keeps them once read: triangles over shared points, millimetres, and what
// was done to them on the way in. Plain types (no CGAL): the rest of xylo_cut and the command
// line use these; only mesh_intake.cpp, mesh_coarsen.cpp and obb.cpp see CGAL.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xylo/core/vec.h"

namespace xylo {

/// A triangle mesh in millimetres of the part's own frame (the file's coordinates times the
/// units' scale). Once it has passed intake: closed, manifold, free of self-intersections,
/// every triangle's vertices counter-clockwise seen from outside (outward normals).
struct TriangleMesh {
    std::vector<Vec3d> points;
    std::vector<std::array<uint32_t, 3>> triangles;
};

/// Triangle t's normal by its corners' order, its length twice the triangle's area.
inline Vec3d triangleNormal(const TriangleMesh& m, uint32_t t) {
    const auto& tri = m.triangles[t];
    const Vec3d& p0 = m.points[tri[0]];
    return cross(m.points[tri[1]] - p0, m.points[tri[2]] - p0);
}

/// The mesh's axis-aligned bounding box (empty for no points).
BoxMm bounds(const TriangleMesh& mesh);
/// The enclosed volume, mm³ (divergence theorem; positive for outward triangles of a closed mesh).
double signedVolume(const TriangleMesh& mesh);
/// The total area of the triangles, mm².
double surfaceArea(const TriangleMesh& mesh);

/// `mesh` (closed, outward, manifold) remeshed isotropically towards edges of `edgeMm`, the edges
/// where faces meet at more than `sharpDeg` kept as creases (remeshed along, not across); the
/// shape moves by no more than the fine detail an edge of that length smooths over. For a mesh
/// far finer than a use needs (an FE mesh's surface: TetGen keeps every triangle given). nullopt
/// when the result would not be closed and free of crossings (the caller keeps the mesh as is).
std::optional<TriangleMesh> coarsenedSurface(const TriangleMesh& mesh, double edgeMm, double sharpDeg = 60);

/// One part: a connected component of a file (or the whole file) after intake.
struct MeshPart {
    std::string name;       ///< the file's stem, with "-2", "-3", ... for its further components
    std::string source;     ///< the file it came from
    TriangleMesh mesh;      ///< mm, the part's frame
    double volumeMm3 = 0;   ///< after intake (and repair)
    /// What --repair changed, as a person reads it ("filled 2 holes (38 triangles)", ...);
    /// empty when nothing needed repair.
    std::vector<std::string> repairs;
    double volumeBeforeRepairMm3 = 0;  ///< the volume as read (holes closed flat) when repaired
    double maxDisplacementMm = 0;      ///< the repair's largest move of the surface (Hausdorff)
    /// The file's own texture coordinates, per triangle corner of `mesh` (glTF's convention: (0, 0)
    /// the image's top-left corner), when the file had them for every triangle that intake kept;
    /// empty otherwise (xylo then makes an atlas of its own).
    std::vector<std::array<Vec2d, 3>> cornerUv;
    double mmPerUnit = 1;  ///< the file's unit, mm (outputs "as modelled" are in it)
    /// Its size out of proportion for furniture and the units that would make it furniture-sized
    /// ("it is 1.3 mm long; with --mesh-units m it would be 1300 mm"), "" when in proportion:
    /// what a refusal of the part for its size adds.
    std::string sizeNote;
};

}  // namespace xylo
