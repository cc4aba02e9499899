// Finite-element meshes of a cut part: TetGen's tetrahedra with the wood's material axes per
// element (L along the fibre, R normal to the growth layer, T = L × R), written as VTK .vtu and as a
// CalculiX/Abaqus .inp with an orthotropic material from the config's [elastic] section.
//
// Units of the .inp: N, mm, MPa (N/mm²), tonne/mm³ (1 g/cm³ = 1e-9 t/mm³), s; the mesh is in the
// part's own frame (its mesh's coordinates, mm). Material axes 1 = L, 2 = R, 3 = T.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/core/part_placement.h"
#include "xylo/fe/tet_mesh.h"

namespace xylo {

class WoodField;

/// Per element of a TetMesh, from the field at its centroid (all directions in the PART frame,
/// unit; L, R, T orthonormal and right-handed to rounding).
struct ElementFrames {
    std::vector<Vec3d> l;               ///< the fibre direction (its log-frame y component >= 0)
    std::vector<Vec3d> r;               ///< ∇t orthogonalised against L, pointing outward (growth)
    std::vector<Vec3d> t;               ///< L × R
    std::vector<double> ageYears;       ///< growth time t at the centroid
    std::vector<double> densityGcm3;    ///< the mean density of the element's quadrature points
    std::vector<uint8_t> radialFallback;  ///< 1 where R came from the fallback below
    size_t fallbackCount = 0;
};

/// The frames of every element of `mesh` (part frame) placed in the log by `placement`. Each
/// centroid is mapped with placement.toLog and point-sampled for L, R, T and t. The density is
/// the mean over the tetrahedron's 4-point quadrature rule (exact for quadratics), each point
/// sampled over a cube of a quarter of the element's volume but at most 1 mm on a side, so that
/// it follows the rings across the element and averages the vessels near each point, at the cost
/// of a voxel's look-up. R: ∇t minus its L component, normalised. [xylo] Fallback where
/// that is degenerate (|∇t⊥| < 1e-3·|∇t| or < 1e-12 years/mm: at the pith, or where the fibre
/// runs along ∇t): the radial direction from the pith (x, 0, z) orthogonalised against L; on the
/// pith itself the log's x axis, then its z axis. Elements in parallel over `threads` (0: all
/// cores); the same frames whatever the count. Throws InputError naming how many centroids lie
/// outside the log (and the first).
ElementFrames elementFrames(const WoodField& field, const TetMesh& mesh, const Placement& placement, int threads = 0);

/// The nodes and elements that are written: the tetrahedra as they are (C3D4, VTK_TETRA), or with
/// a node at each edge's midpoint (C3D10, VTK_QUADRATIC_TETRA). Corner nodes come first, in the
/// TetMesh's order; an element's nodes are its corners, then the midpoints of the edges (0,1),
/// (1,2), (2,0), (0,3), (1,3), (2,3) — the order of both CalculiX and VTK.
struct FeMesh {
    std::vector<Vec3d> points;
    int nodesPerElement = 4;
    std::vector<uint32_t> nodes;  ///< nodesPerElement per element, zero-based
    size_t elementCount() const { return nodes.size() / size_t(nodesPerElement); }
};
FeMesh feMesh(const TetMesh& mesh, bool quadratic);

struct FeOptions {
    TetOptions tet;
    /// C3D10 (quadratic) elements; false: C3D4. Linear tetrahedra are much too stiff in bending
    /// (a 20 mm beam needs ~10 of them across for 10 %); quadratic ones are good at 4.
    bool quadratic = true;
    /// Elements share an *ORIENTATION (and a section) when their frames lie within this rotation
    /// angle of the first element of the set (the set's written axes), degrees. 0: one per element.
    double orientationToleranceDeg = 2.0;
    /// With elastic.scale_with_density: the step of the density factor between materials.
    double densityStep = 0.01;
    int threads = 0;  ///< the material axes' evaluation: worker threads (0: all cores)
    /// An element budget (0: none): writeFeMesh coarsens tet.tetSizeMm until the mesh has at most
    /// this many elements (FeFiles::tetSizeMm and ::coarsened say so).
    size_t maxElements = 0;
};

/// About how many elements TetGen makes of `volumeMm3` at tet.tetSizeMm `sizeMm`: three times
/// the regular tetrahedra of that edge the volume would hold (edge³ / volume = 6√2: TetGen's
/// elements under the radius-edge bound are smaller than the size asked); tetSizeForElements is
/// its inverse, the size for a budget (writeFeMesh's first try; it coarsens on from there).
double tetElementsAbout(double volumeMm3, double sizeMm);
double tetSizeForElements(double volumeMm3, double elements);

/// What writeInp grouped the elements into.
struct InpLayout {
    size_t orientations = 0, materials = 0, sections = 0;
    std::vector<uint32_t> sectionOfElement;  ///< zero-based; set "S<n+1>"
};

/// The .inp (model data only, no *STEP: a job adds boundary conditions, loads and its step, e.g.
/// through *INCLUDE, INPUT=this file). Layout:
///   *HEADING; *NODE, NSET=NALL (1-based ids); *ELEMENT, TYPE=C3D4|C3D10, ELSET=EALL;
///   per material M<k>: *MATERIAL, *ELASTIC, TYPE=ENGINEERING CONSTANTS (E_L, E_R, E_T, ν_LR, ν_LT,
///   ν_RT, G_LR, G_LT / G_RT), *DENSITY (t/mm³);
///   per orientation O<j>: *ORIENTATION, SYSTEM=RECTANGULAR (a point on L, a point on R);
///   per section S<n> (one material, one orientation): *ELSET, then
///   *SOLID SECTION, ELSET=S<n>, MATERIAL=M<k>, ORIENTATION=O<j>.
/// Materials: one (M1, density the volume-weighted mean of the elements') unless
/// elastic.scale_with_density, then one per step of ρ/ρ̄ (clamped to >= 0.01, so that an element
/// in a vessel keeps a stiffness). Written atomically; RuntimeError naming the path on failure.
InpLayout writeInp(const std::string& path, const FeMesh& fe, const TetMesh& tets, const ElementFrames& frames,
                   const LogConfig& config, const FeOptions& options, const std::string& partName);

/// The .vtu (VTK XML UnstructuredGrid, its arrays appended raw, little-endian, UInt64 headers):
/// points (mm, part frame), tetra or quadratic-tetra
/// cells, cell data L, R, T (3 components), age (years), density (g/cm³), section (the .inp's
/// section number, 1-based; 0 if none given). Written atomically.
void writeVtu(const std::string& path, const FeMesh& fe, const ElementFrames& frames,
              const std::vector<uint32_t>& sectionOfElement = {});

/// ρ̄ = (1 − f)·ρ_earlywood + f·ρ_latewood, f the latewood fraction: the density at which the
/// [elastic] moduli hold when scaled with density, g/cm³.
double meanDensityGcm3(const LogConfig& config);

struct FeFiles {
    size_t corners = 0;        ///< TetGen's points
    size_t nodes = 0;          ///< written (with midpoints for C3D10)
    size_t elements = 0;
    InpLayout layout;
    size_t radialFallbacks = 0;
    double volumeMm3 = 0;       ///< Σ element volumes
    double tetSizeMm = 0;       ///< the element size meshed with (FeOptions::tet's, or coarser)
    bool coarsened = false;     ///< tetSizeMm was made coarser for FeOptions::maxElements
    /// The surface given to TetGen: the part's, or (surfaceRemeshed) the part's remeshed to the
    /// element size (coarsenedSurface) when it was far finer; its triangles.
    bool surfaceRemeshed = false;
    size_t surfaceTriangles = 0;
    double remeshSeconds = 0;
    double tetgenSeconds = 0, framesSeconds = 0, writeSeconds = 0;
};

/// The one entry `xylo cut` calls: tetrahedralises the part's mesh (part frame), samples its
/// frames in the log where `placement` puts it, and writes `vtuPath` and `inpPath` (either may be
/// empty: not written). `field` must cover the part's place (as bakePart's). With an element
/// budget, the size is first raised to what the part's volume needs at about three TetGen elements
/// per regular tetrahedron of the size (TetGen's quality refinement makes them smaller than the
/// bound), then by the cube root of the overshoot, until the mesh is within the budget.
FeFiles writeFeMesh(const WoodField& field, const MeshPart& part, const Placement& placement, const LogConfig& config,
                    const FeOptions& options, const std::string& vtuPath, const std::string& inpPath);

}  // namespace xylo
