// Surface textures of a cut part: a UV atlas of axis-projected charts for a mesh without UVs, and
// texels baked from the 3D wood field at their surface points (anti-aliased like `xylo slice`).
//
// Frames: the mesh and its charts are in the part's frame (mm); the field is queried in the log
// frame through the part's Placement. Texel (x, y) of the atlas covers [x, x+1) × [y, y+1) in
// texel units, row 0 at the top; its UV is ((x + 0.5) / width, (y + 0.5) / height) at its centre
// (glTF's convention: UV (0, 0) is the image's top-left corner).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "xylo/core/error.h"
#include "xylo/core/vec.h"
#include "xylo/mesh/mesh.h"
#include "xylo/core/part_placement.h"
#include "xylo/image/image.h"

namespace xylo {

class WoodField;

/// One chart: edge-connected triangles whose normals share a dominant axis (±x, ±y, ±z of the
/// part frame), projected orthographically onto that axis's plane.
///
/// [xylo] The texture axes: "up" (−v) is +y of the part frame on the four side directions, −z
/// on +y and +z on −y (as `xylo slice`'s end face); u = n × v for the axis normal n, so the
/// texture reads unmirrored seen from outside, exactly as a slice whose normal is n, up −v and
/// right u. Texture tangent space: T along +u, B along +v, B = tangentW · (n × T) with
/// tangentW = −1 for every chart (glTF's TANGENT.w).
struct UvChart {
    int axis = 0;        ///< the dominant axis of the normals: 0 x, 1 y, 2 z
    int sign = 1;        ///< its sign: the chart faces +axis or −axis
    Vec3d normalPart;    ///< sign · e_axis
    Vec3d uPart, vPart;  ///< the texture's u and v directions in the axis plane (unit, part frame)
    double uMinMm = 0, vMinMm = 0;  ///< the least dot(p, uPart), dot(p, vPart) over its points
    int x0Px = 0, y0Px = 0;         ///< its rectangle's top-left texel in the atlas
    int widthPx = 0, heightPx = 0;  ///< its rectangle, texels (padding not included)
    /// The largest projection scale over its triangles, 1 / cos(angle of normal to the axis):
    /// 1 for planar faces of the axis plane, at most √3 by construction.
    double maxScale = 1;
    std::vector<uint32_t> triangles;  ///< indices into the mesh's triangles, ascending
};

/// A texture atlas of a mesh: charts packed into one image, the UV of every triangle corner and
/// which triangle covers every texel.
struct UvAtlas {
    int widthPx = 0, heightPx = 0;  ///< the packed extent (not rounded to a power of two)
    double texelsPerMm = 0;
    int paddingPx = 0;
    std::vector<UvChart> charts;
    std::vector<int32_t> triangleChart;            ///< per triangle: its chart
    std::vector<std::array<Vec2d, 3>> cornerUv;    ///< per triangle corner, in [0, 1]²
    /// Per texel (row-major, row 0 at the top): the triangle whose projection holds its centre,
    /// or −1; and that triangle's chart, or −1.
    std::vector<int32_t> texelTriangle, texelChart;

    /// Atlas texel coordinates (continuous) of a part-frame point in chart `c` (projected).
    Vec2d texelOf(int chart, const Vec3d& pPart) const;

    /// The mesh's own UVs (makeAtlasFromUvs): one chart (axis −1) spanning the image, and each
    /// triangle's surface an affine function of the texel position: the part-frame point
    /// texelFrame[t][0] + texelFrame[t][1]·x + texelFrame[t][2]·y at texel position (x, y).
    bool ownUvs = false;
    std::vector<std::array<Vec3d, 3>> texelFrame;
    /// Per triangle, glTF's TANGENT.w: B = w · (N × T) with T along +u and B along +v (−1 for every
    /// triangle of xylo's own charts; ±1 with own UVs, +1 where they are mirrored).
    std::vector<float> tangentW;
    /// Own UVs: texels whose centre lies strictly inside more than one triangle (overlapping UVs:
    /// each such texel holds the wood of the first triangle only).
    uint64_t overlappingTexels = 0;
    /// makeAtlas: the charts that folded over themselves in their projection and were split into
    /// one chart per triangle (the texels are as right, the seams more).
    size_t foldedCharts = 0;
};

/// An atlas over its size cap (makeAtlas, makeAtlasFromUvs): the message names the size it
/// needs; fitTexelsPerMm() is the resolution that fits (three significant digits).
class AtlasOverCap : public InputError {
public:
    AtlasOverCap(const std::string& message, double fitTexelsPerMm) : InputError(message), mFit(fitTexelsPerMm) {}
    double fitTexelsPerMm() const { return mFit; }

private:
    double mFit;
};

/// Makes the atlas of a mesh without UVs (mm, part frame; outward triangles).
/// @param texelsPerMm texture resolution on the surface, texels per mm (> 0)
/// @param maxSizePx the largest width or height the atlas may have, texels
/// @param paddingPx gutter, 0 to 64 texels, around every chart (and at the atlas's border), so that
///        mipmaps and dilation of one chart never reach another: charts are ≥ 2·paddingPx apart.
/// Charts: triangles grouped by the dominant axis of their normal (ties go to the lower axis),
/// then by edge-connectivity within the group; ordered by group (+x, −x, +y, −y, +z, −z), then
/// by their least triangle. Packing: deterministic shelves, tallest first (then widest, then
/// chart order), on a shelf width of max(widest chart, √(total area)). Throws InputError for a
/// texelsPerMm not > 0 or a negative padding, AtlasOverCap for an atlas over maxSizePx (naming the
/// size it needs and the texels per mm that would fit); RuntimeError if a chart's projection folds over itself
/// (two of its triangles cover one texel centre), which no mesh of xylo's shapes does.
UvAtlas makeAtlas(const TriangleMesh& mesh, double texelsPerMm, int maxSizePx, int paddingPx);

/// Why a mesh's own UVs cannot hold a texture baked per point ("" when they can): not one UV per
/// corner of every triangle, a UV outside [0, 1]² (a tiling texture repeats the image, wood does not
/// repeat), or no area in UV space.
std::string uvProblem(const TriangleMesh& mesh, const std::vector<std::array<Vec2d, 3>>& cornerUv);

/// The atlas of a mesh's own UVs (uvProblem() == ""): a square image of the size that gives the
/// surface `texelsPerMm` on average (√(surface area / UV area) · texelsPerMm texels a side), each
/// texel given to the triangle whose UV triangle holds its centre (the first, where UVs overlap:
/// overlappingTexels says how many). InputError as makeAtlas for the size cap and bad arguments.
UvAtlas makeAtlasFromUvs(const TriangleMesh& mesh, const std::vector<std::array<Vec2d, 3>>& cornerUv,
                         double texelsPerMm, int maxSizePx, int paddingPx);

/// A textured mesh's vertices as renderers take them: a point split where charts (own UVs: UVs
/// or the tangent's handedness) differ and at hard edges (triangles' normals more than 30° from
/// the first one's at the point); positions in mm of the part frame; normals the area-weighted
/// normals of the vertex's triangles; tangents along +u (own UVs: the area-weighted mean of its
/// triangles' ∂P/∂u; any direction in the surface where their UVs have no area), orthogonalised
/// against the normal, with w.
struct RenderMesh {
    std::vector<Vec3d> positions, normals;
    std::vector<std::array<double, 4>> tangents;
    std::vector<Vec2d> uvs;
    std::vector<uint32_t> indices;  ///< three per triangle, the mesh's triangles in order
};
RenderMesh renderMesh(const TriangleMesh& mesh, const UvAtlas& atlas);

struct TextureOptions {
    int spp = 4;       ///< samples per texel: 1, 4, 9, … (a k × k sub-grid), as `xylo slice --spp`
    int threads = 0;   ///< 0: TBB's default; the result never depends on it
};

/// The baked channels, one ImageF of the atlas's size. Planes:
///  - color.R, .G, .B: linear RGB albedo ("color"), the mean of the samples inside the log;
///  - fiber.X, .Y, .Z: the fibre direction in the PART frame (the renormalised mean in the log
///    frame, rotated by dirToPart);
///  - anisotropy.U, .V: that fibre's component in the surface, in the chart's tangent space
///    (T = +u, B = +v on the surface), as a unit 2D vector; (0, 0) where the strength is 0;
///  - anisotropy.strength: the length of the fibre's in-surface component (1: in the surface,
///    0: along the normal) — KHR_materials_anisotropy's direction and strength;
///  - vessel.V: vessel occupancy (0 where the config has no vessels), a roughness hint;
///  - ray.V: ray occupancy (0 where the config has no rays);
///  - dive.V: the dive angle α = asin(−d · n) of docs/model.md (eq. 40), radians, positive where
///    the fibre goes into the part as it runs up the tree: the mean over the texel's samples, as
///    a slice's dive.V (both are field/sample_mean.h's); what the chatoyancy depends on;
///  - inside.V: the fraction of the texel's samples inside the log.
/// Texels not covered by a triangle hold the value of the nearest covered texel of their chart,
/// out to paddingPx rings (dilation); beyond, zero.
struct SurfaceTextures {
    ImageF image;
    uint64_t samples = 0;       ///< field samples taken (covered texels × spp)
    uint64_t coveredTexels = 0;
    double seconds = 0;
};

/// Bakes the textures: for every covered texel, spp samples on the k × k sub-grid of the texel,
/// each at its surface point (the covering triangle's plane at the sample's projected position:
/// barycentric interpolation), mapped to the log by `placement`, with the footprint of its
/// sub-grid cell on the surface; the samples averaged as slice() averages data channels (their
/// sums in the same order, so a face equal to a slice's plane gives its pixels bit for bit).
/// Points go to the field's point-list query a texel line at a time (a chart's rows, or its
/// columns where v runs closer to the tree axis), lines in parallel; results never depend on the
/// order or the thread count.
/// Throws InputError for a bad spp.
SurfaceTextures bakeTextures(const WoodField& field, const TriangleMesh& mesh, const Placement& placement,
                             const UvAtlas& atlas, const TextureOptions& options);

/// The base colour as an 8-bit sRGB PNG.
void writeTexturePng(const std::string& path, const SurfaceTextures& textures);

}  // namespace xylo
