// Internal to xylo_cut's mesh intake: the polygon soup the readers hand over, and the level-set rebuild.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "xylo/mesh/mesh.h"

namespace xylo::meshsoup {

/// A file's polygons over its points, in the file's own numbering and units (not yet scaled).
struct PolygonSoup {
    std::vector<Vec3d> points;
    std::vector<std::vector<size_t>> polygons;
    std::string format;        ///< "OBJ", "binary STL", ... for messages
    /// Binary STL has no shared points: point i is corner i % 3 of facet i / 3 (named so in messages).
    bool pointsAreFacetCorners = false;
    /// The file's texture coordinates, when it has them: one list per polygon, one UV per corner
    /// (glTF's convention, (0, 0) the image's top-left; OBJ's v is turned to it), or an empty list
    /// for a polygon without. Empty when the file has none.
    std::vector<std::vector<Vec2d>> polygonUvs;
    /// Why the file's UVs were not read although it has some ("" otherwise): intake says so.
    std::string uvsNotRead;
};

/// Reads OBJ, PLY, OFF, STL (ASCII, binary), glTF 2.0 (.gltf, .glb); the UVs of OBJ (vt, by
/// tinyobjloader) and glTF (TEXCOORD_0). InputError, starting with the
/// path, for a missing, empty, truncated or unparsable file and an unknown extension. The points
/// are not checked here for NaN or for faces naming missing points: intake does that for every soup.
PolygonSoup readPolygonSoup(const std::string& path);

/// The surface of `mesh` (mm) rebuilt as the zero level of a narrow-band signed distance field at
/// `voxelMm`: OpenVDB's meshToLevelSet when `closed` (its inside is found by flood fill from outside),
/// otherwise the half-voxel offset of the unsigned distance (a soup gains half a voxel all round).
/// Triangles (the quads split), not yet oriented; empty when the band holds no surface.
TriangleMesh rebuildThroughLevelSet(const TriangleMesh& mesh, double voxelMm, bool closed);

}  // namespace xylo::meshsoup
