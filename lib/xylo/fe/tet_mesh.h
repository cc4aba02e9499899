// Tetrahedral meshes of closed part surfaces, made by the TetGen program run as a child process.
//
// TetGen (1.5, AGPL-3-or-later) crashes the process on bad input (SIGSEGV on a self-intersecting
// surface, SIGABRT on a flat one: nothing a caller can catch), so xylo never links libtet: it
// writes the surface as a .smesh into a fresh temporary folder, runs the `tetgen` program on it
// (output captured to a log file, with a timeout), reads back the .node and .ele files and
// removes the folder. Every failure becomes an exception that says what happened.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "xylo/mesh/mesh.h"

namespace xylo {

struct TetOptions {
    /// The largest element edge wanted, mm: TetGen's volume bound `a` is that of a regular
    /// tetrahedron of this edge, size³ / (6√2). 0: no volume bound (the surface's own points and
    /// the quality bound decide).
    double tetSizeMm = 0;
    /// TetGen's radius-edge bound (`q`): the circumradius over the shortest edge, at most this
    /// (≥ 1.1 is safe; 2 is TetGen's own default, √2 ≈ 1.414 a good quality for FE). 0: no
    /// quality refinement.
    double radiusEdgeRatio = 1.414;
    /// `Y`: keep the surface as given (no Steiner points on it). Off by default: with it a box of
    /// 12 triangles gives slivers at its faces.
    bool keepSurface = false;
    /// The program: a path, or a name looked up on PATH.
    std::string program = "tetgen";
    /// The child is killed (and a RuntimeError thrown) past this many seconds.
    double timeoutSeconds = 300;
};

/// Linear tetrahedra over shared points, mm, in the frame of the surface given (a part's frame).
/// Every tetrahedron is positively oriented: (p1 − p0) × (p2 − p0) · (p3 − p0) > 0, the order of
/// both VTK's VTK_TETRA and Abaqus/CalculiX's C3D4.
struct TetMesh {
    std::vector<Vec3d> points;
    std::vector<std::array<uint32_t, 4>> tets;
    double tetgenSeconds = 0;  ///< the child process's wall time
};

/// The switches passed to tetgen for these options, e.g. "-pq1.414a0.0785z" (p: a piecewise
/// linear complex, q: quality, a: volume bound mm³, z: zero-based output, Y: keep the surface).
std::string tetgenSwitches(const TetOptions& options);

/// Tetrahedralises the solid bounded by `surface` (closed, outward, free of self-intersections:
/// a MeshPart after intake). Throws InputError for an empty surface, and when tetgen refuses the
/// surface (a non-zero exit, or a crash by a signal: the message names it and quotes the end of
/// tetgen's log); RuntimeError when the program cannot be run (not found, not executable), runs
/// past the timeout, or leaves missing or garbled output; a temporary folder in the system's
/// temporary directory is removed in every case.
TetMesh tetrahedralize(const TriangleMesh& surface, const TetOptions& options);

/// (p1 − p0) × (p2 − p0) · (p3 − p0) / 6, mm³ (positive for the orientation above).
double tetVolume(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2, const Vec3d& p3);
/// The sum of the elements' volumes, mm³.
double totalVolume(const TetMesh& mesh);

}  // namespace xylo
