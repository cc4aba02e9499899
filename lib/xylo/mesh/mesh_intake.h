// Part meshes as people have them (downloads, CAD exports, scans), read, cleaned, checked and,
// on request, repaired (CGAL, behind this interface: nothing else includes its headers).
//
// Intake, in order:
//  1. read: OBJ, PLY, OFF, STL (ASCII and binary) as a polygon soup, glTF 2.0 (.gltf, .glb) by
//     tinygltf; coordinates times `mmPerUnit` (glTF is in metres by its spec: --mesh-units m). An empty file, a truncated binary STL, a NaN or
//     infinite coordinate, a face naming a missing vertex: InputError naming the file and where.
//  2. clean, always, because none of it changes the shape: merge duplicate points, drop
//     degenerate faces, duplicate faces (a double-sided face's reversed twin among them) and
//     unused points, triangulate polygons, orient each connected component consistently and
//     outward. `MeshIntake::cleaning` says what was done, in counts.
//  3. split: each connected component is a part (the file's stem, then stem-2, stem-3, ... by
//     decreasing volume).
//  4. check each part: closed (no border edge), manifold (no vertex or edge shared by sheets
//     that touch only there), free of self-intersections, bounding a volume (not flat, not an
//     open sheet, not inside out or nested). What fails throws InputError naming the problem, a
//     face or vertex index of the file and its position in mm, and the fix (the repair option).
//     An open sheet is a piece whose holes, closed flat, would be more than half its surface: a
//     fin, a lone triangle, an internal face; a solid with a missing face or open end is not.
//  5. with `repair`: drop the pieces that enclose no volume (flat or open sheets: no shape
//     changes without them; counted, with where the largest were, in `cleaning`); fix what the
//     checks found in the others and say how much it changed the shape: holes filled
//     (triangulated, refined and faired), self-intersections resolved, and, for what is beyond
//     those, the surface rebuilt through a narrow-band level set at `rebuildVoxelMm`. A part
//     that repair cannot close is still refused (InputError), or with `skipUnrepairable` left
//     out with its reasons (`skipped`); a file of nothing but sheets is refused.
//  6. sizes out of proportion for furniture (over 5 m, or under 1 mm thick) are warned of,
//     naming the units that would make the part furniture-sized (also in MeshPart::sizeNote, for
//     a refusal later: a part too thin for the voxel).
#pragma once

#include <string>
#include <vector>

#include "xylo/mesh/mesh.h"

namespace xylo {

/// The units a mesh file's coordinates are in: mm, cm, m, in (25.4 mm). InputError for others.
double mmPerMeshUnit(const std::string& units);

struct MeshIntakeOptions {
    double mmPerUnit = 1.0;      ///< the file's unit (--mesh-units, or --scale)
    /// Fix what the checks find instead of refusing; drop the pieces that enclose no volume (open
    /// or flat sheets: fins, lone triangles, internal faces), which change no shape.
    bool repair = false;
    /// Leave out a part that is refused (after repair, with `repair`) with its reasons in
    /// MeshIntake::skipped, instead of refusing the file: the chair without its broken caster.
    bool skipUnrepairable = false;
    double rebuildVoxelMm = 0;   ///< the level-set rebuild's voxel; 0: from the next
    /// Voxels across the part's smallest extent in the level-set rebuild, when rebuildVoxelMm is 0.
    double rebuildVoxelsAcrossThinnest = 64;
    /// Without rebuildVoxelMm, the rebuild's voxels are no smaller than this many of them cover
    /// its surface: a long thin part (or a sliver of a broken file) is rebuilt in seconds, with
    /// some 500 000 triangles at most, not in minutes and gigabytes (fuzz_mesh: a 3-face sliver
    /// gave 17.7 million, a cap of a million voxels still 1.9 million triangles in 30 s).
    double rebuildMaxSurfaceVoxels = 2.5e5;
};

/// A part refused and left out (MeshIntakeOptions::skipUnrepairable): its name and why, one
/// line per problem as a refusal would say them.
struct SkippedPart {
    std::string name;
    std::vector<std::string> reasons;
};

struct MeshIntake {
    std::vector<MeshPart> parts;          ///< every component kept, by decreasing volume
    std::vector<SkippedPart> skipped;     ///< with skipUnrepairable: the parts refused
    /// What cleaning did, in counts, one line each ("merged 12 duplicate points", "dropped 20
    /// duplicate faces (reversed twins of double-sided faces among them)", "turned 1 component
    /// outward", ...), and with repair the pieces dropped for enclosing no volume; nothing when the
    /// file was clean.
    std::vector<std::string> cleaning;
    std::vector<std::string> warnings;    ///< sizes out of proportion, and the like
    size_t pointsRead = 0, facesRead = 0;
};

/// Reads, cleans, checks and (with options.repair) repairs the parts of one mesh file.
/// Throws InputError for anything refused (the message starts with the file's path).
MeshIntake readMeshParts(const std::string& path, const MeshIntakeOptions& options);

/// Intake of a mesh already in memory (the tests' and generators' own): steps 2–6 of the above;
/// `name` stands for the file in messages and part names; `soup`'s coordinates are scaled by
/// options.mmPerUnit like a file's (mm by default).
MeshIntake intakeMesh(const TriangleMesh& soup, const std::string& name, const MeshIntakeOptions& options);

/// Writes a part's mesh as binary STL (tests and the repaired mesh's record); RuntimeError on I/O.
void writeStl(const std::string& path, const TriangleMesh& mesh);

}  // namespace xylo
