// Texture atlases of axis-projected charts, shelf-packed, and texels baked from the wood field.
#include "xylo/texture/surface_texture.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>
#include <cstdint>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "xylo/config/attributes.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/field/sample_mean.h"
#include "xylo/field/wood_field.h"
#include "xylo/image/png.h"

namespace xylo {

namespace {

constexpr int kMaxPaddingPx = 64;  // the dilation counts rings in a byte
constexpr double kCreaseDeg = 30;  // renderMesh: normals further apart than this are a hard edge

Vec3d axisVector(int axis, double sign) {
    Vec3d v{0, 0, 0};
    v[axis] = sign;
    return v;
}

/// The chart's texture axes (surface_texture.h): up is +y on the sides, −z on +y, +z on −y;
/// v = −up, u = up × n.
void chartAxes(UvChart& c) {
    c.normalPart = axisVector(c.axis, c.sign);
    const Vec3d up = c.axis != 1 ? Vec3d{0, 1, 0} : Vec3d{0, 0, c.sign > 0 ? -1.0 : 1.0};
    c.vPart = -up;
    c.uPart = cross(up, c.normalPart);
}

Vec3d triangleNormal(const TriangleMesh& m, uint32_t t) {
    const auto& tri = m.triangles[t];
    const Vec3d& p0 = m.points[tri[0]];
    return cross(m.points[tri[1]] - p0, m.points[tri[2]] - p0);
}

/// Dominant axis group of a normal: 2·axis + (negative ? 1 : 0); ties go to the lower axis.
int groupOf(const Vec3d& n) {
    int axis = 0;
    for (int i = 1; i < 3; ++i)
        if (std::fabs(n[i]) > std::fabs(n[axis])) axis = i;
    return 2 * axis + (n[axis] < 0 ? 1 : 0);
}

int findRoot(std::vector<uint32_t>& parent, uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return static_cast<int>(i);
}

struct ChartSize {
    double uMm, vMm;  // projected extent
};

struct Packing {
    int64_t widthPx = 0, heightPx = 0;
    std::vector<int64_t> x0, y0, w, h;
};

int64_t texelsFor(double extentMm, double texelsPerMm) {
    const double t = extentMm * texelsPerMm;
    if (!(t < 1e15)) return int64_t(1) << 50;
    return std::max<int64_t>(1, static_cast<int64_t>(std::ceil(t - 1e-9 * std::max(1.0, t))));
}

/// Shelf packing, tallest first (then widest, then chart order), shelves max(widest, √area) wide.
Packing pack(const std::vector<ChartSize>& sizes, double texelsPerMm, int paddingPx) {
    Packing p;
    const size_t n = sizes.size();
    p.x0.resize(n), p.y0.resize(n), p.w.resize(n), p.h.resize(n);
    int64_t widest = 0;
    double area = 0;
    for (size_t i = 0; i < n; ++i) {
        p.w[i] = texelsFor(sizes[i].uMm, texelsPerMm);
        p.h[i] = texelsFor(sizes[i].vMm, texelsPerMm);
        const int64_t pw = p.w[i] + 2 * paddingPx, ph = p.h[i] + 2 * paddingPx;
        widest = std::max(widest, pw);
        area += static_cast<double>(pw) * static_cast<double>(ph);
    }
    std::vector<size_t> order(n);
    std::iota(order.begin(), order.end(), size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        if (p.h[a] != p.h[b]) return p.h[a] > p.h[b];
        return p.w[a] > p.w[b];
    });
    const int64_t shelf = std::max<int64_t>(widest, static_cast<int64_t>(std::ceil(std::sqrt(area))));
    int64_t x = 0, y = 0, shelfH = 0;
    for (size_t i : order) {
        const int64_t pw = p.w[i] + 2 * paddingPx, ph = p.h[i] + 2 * paddingPx;
        if (x > 0 && x + pw > shelf) {
            y += shelfH;
            x = 0;
            shelfH = 0;
        }
        p.x0[i] = x + paddingPx;
        p.y0[i] = y + paddingPx;
        x += pw;
        shelfH = std::max(shelfH, ph);
        p.widthPx = std::max(p.widthPx, x);
    }
    p.heightPx = y + shelfH;
    return p;
}

/// Twice the signed area of (a, b, c) in the plane.
double orient(const Vec2d& a, const Vec2d& b, const Vec2d& c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

void checkAtlasArguments(double texelsPerMm, int maxSizePx, int paddingPx) {
    if (!(texelsPerMm > 0) || !std::isfinite(texelsPerMm))
        throw InputError::forParameter("UvAtlas::texelsPerMm", "expected a number > 0, got " + formatNumber(texelsPerMm));
    if (paddingPx < 0 || paddingPx > kMaxPaddingPx)
        throw InputError("texture padding: expected 0 to " + std::to_string(kMaxPaddingPx) + " texels, got " +
                         std::to_string(paddingPx));
    if (maxSizePx < 1) throw InputError("texture size cap: expected texels >= 1, got " + std::to_string(maxSizePx));
}

/// Gives triangle t (of chart `chart`) the texels whose centres its corners q (texel coordinates)
/// hold, within the texels [x0, x1] × [y0, y1]: closed, so a centre on an edge shared with a
/// triangle given earlier stays that one's. Returns a texel whose centre lies strictly inside
/// both t and the triangle that has it (−1 for none) and counts those texels in `overlaps`.
int64_t claimTexels(UvAtlas& atlas, std::vector<uint8_t>& strict, const Vec2d q[3], int x0, int y0, int x1, int y1,
                    uint32_t t, int32_t chart, uint64_t& overlaps) {
    const double area = orient(q[0], q[1], q[2]);
    if (area == 0) return -1;
    const double s = area > 0 ? 1.0 : -1.0, eps = 1e-9 * std::fabs(area);
    const int xLo = std::max(x0, static_cast<int>(std::floor(std::min({q[0].x, q[1].x, q[2].x}) - 0.5)));
    const int xHi = std::min(x1, static_cast<int>(std::ceil(std::max({q[0].x, q[1].x, q[2].x}))));
    const int yLo = std::max(y0, static_cast<int>(std::floor(std::min({q[0].y, q[1].y, q[2].y}) - 0.5)));
    const int yHi = std::min(y1, static_cast<int>(std::ceil(std::max({q[0].y, q[1].y, q[2].y}))));
    int64_t both = -1;
    for (int y = yLo; y <= yHi; ++y)
        for (int x = xLo; x <= xHi; ++x) {
            const Vec2d m{x + 0.5, y + 0.5};
            const double e0 = s * orient(q[1], q[2], m), e1 = s * orient(q[2], q[0], m), e2 = s * orient(q[0], q[1], m);
            if (e0 < -eps || e1 < -eps || e2 < -eps) continue;
            const bool inside = e0 > eps && e1 > eps && e2 > eps;
            const size_t i = static_cast<size_t>(y) * atlas.widthPx + x;
            if (atlas.texelTriangle[i] >= 0) {
                if (inside && strict[i]) {
                    ++overlaps;
                    if (both < 0) both = static_cast<int64_t>(i);
                }
                continue;
            }
            atlas.texelTriangle[i] = static_cast<int32_t>(t);
            atlas.texelChart[i] = chart;
            strict[i] = inside;
        }
    return both;
}

}  // namespace

Vec2d UvAtlas::texelOf(int chart, const Vec3d& p) const {
    const UvChart& c = charts[chart];
    return {c.x0Px + (dot(p, c.uPart) - c.uMinMm) * texelsPerMm, c.y0Px + (dot(p, c.vPart) - c.vMinMm) * texelsPerMm};
}

UvAtlas makeAtlas(const TriangleMesh& mesh, double texelsPerMm, int maxSizePx, int paddingPx) {
    checkAtlasArguments(texelsPerMm, maxSizePx, paddingPx);
    const size_t nt = mesh.triangles.size();
    UvAtlas atlas;
    atlas.texelsPerMm = texelsPerMm;
    atlas.paddingPx = paddingPx;

    // Group by dominant axis, then join triangles of one group that share an edge.
    std::vector<int> group(nt);
    std::vector<uint32_t> parent(nt);
    for (size_t t = 0; t < nt; ++t) {
        group[t] = groupOf(triangleNormal(mesh, static_cast<uint32_t>(t)));
        parent[t] = static_cast<uint32_t>(t);
    }
    std::unordered_map<uint64_t, std::vector<uint32_t>> edges;
    edges.reserve(nt * 2);
    for (size_t t = 0; t < nt; ++t)
        for (int e = 0; e < 3; ++e) {
            uint64_t a = mesh.triangles[t][e], b = mesh.triangles[t][(e + 1) % 3];
            if (a > b) std::swap(a, b);
            std::vector<uint32_t>& list = edges[(a << 32) | b];
            for (uint32_t o : list)
                if (group[o] == group[t]) {
                    const int ra = findRoot(parent, o), rb = findRoot(parent, static_cast<uint32_t>(t));
                    if (ra != rb) parent[std::max(ra, rb)] = static_cast<uint32_t>(std::min(ra, rb));
                }
            list.push_back(static_cast<uint32_t>(t));
        }
    // Charts in group order, then by least triangle (the root is the least: unions keep the min).
    atlas.triangleChart.assign(nt, -1);
    std::vector<int> chartOfRoot(nt, -1);
    for (int g = 0; g < 6; ++g)
        for (size_t t = 0; t < nt; ++t) {
            if (group[t] != g) continue;
            const int r = findRoot(parent, static_cast<uint32_t>(t));
            if (chartOfRoot[r] < 0) {
                chartOfRoot[r] = static_cast<int>(atlas.charts.size());
                UvChart c;
                c.axis = g / 2;
                c.sign = g % 2 ? -1 : 1;
                chartAxes(c);
                atlas.charts.push_back(c);
            }
            atlas.triangleChart[t] = chartOfRoot[r];
            atlas.charts[chartOfRoot[r]].triangles.push_back(static_cast<uint32_t>(t));
        }

    std::vector<ChartSize> sizes;
    for (UvChart& c : atlas.charts) {
        double uLo = 1e300, uHi = -1e300, vLo = 1e300, vHi = -1e300;
        for (uint32_t t : c.triangles) {
            for (uint32_t i : mesh.triangles[t]) {
                const double u = dot(mesh.points[i], c.uPart), v = dot(mesh.points[i], c.vPart);
                uLo = std::min(uLo, u), uHi = std::max(uHi, u), vLo = std::min(vLo, v), vHi = std::max(vHi, v);
            }
            const Vec3d n = triangleNormal(mesh, t);
            const double along = std::fabs(dot(n, c.normalPart));
            if (along > 0) c.maxScale = std::max(c.maxScale, length(n) / along);
        }
        c.uMinMm = uLo;
        c.vMinMm = vLo;
        sizes.push_back({uHi - uLo, vHi - vLo});
    }

    Packing p = pack(sizes, texelsPerMm, paddingPx);
    if (p.widthPx > maxSizePx || p.heightPx > maxSizePx) {
        // The largest resolution that fits, found by packing (the shelves do not scale exactly).
        double fit = texelsPerMm * maxSizePx / static_cast<double>(std::max(p.widthPx, p.heightPx));
        for (int i = 0; i < 400; ++i) {
            const double shown = std::stod(formatSignificant(fit, 3));
            const Packing q = pack(sizes, shown, paddingPx);
            if (shown <= fit && q.widthPx <= maxSizePx && q.heightPx <= maxSizePx) {
                fit = shown;
                break;
            }
            fit *= 0.98;
        }
        throw InputError("surface texture: the atlas needs " + std::to_string(p.widthPx) + " × " +
                         std::to_string(p.heightPx) + " texels at " + option("UvAtlas::texelsPerMm") + " " +
                         formatNumber(texelsPerMm) + ", over the cap of " + std::to_string(maxSizePx) + " texels; " +
                         option("UvAtlas::texelsPerMm") + " " + formatNumber(fit) + " would fit (or raise the cap)");
    }
    atlas.widthPx = static_cast<int>(p.widthPx);
    atlas.heightPx = static_cast<int>(p.heightPx);
    for (size_t i = 0; i < atlas.charts.size(); ++i) {
        UvChart& c = atlas.charts[i];
        c.x0Px = static_cast<int>(p.x0[i]), c.y0Px = static_cast<int>(p.y0[i]);
        c.widthPx = static_cast<int>(p.w[i]), c.heightPx = static_cast<int>(p.h[i]);
    }

    atlas.tangentW.assign(nt, -1.0f);
    // Corner UVs, and the texels whose centres each triangle's projection holds (closed: a
    // centre on a shared edge goes to the chart's first triangle; strictly inside two is a fold).
    atlas.cornerUv.resize(nt);
    const size_t texels = static_cast<size_t>(atlas.widthPx) * atlas.heightPx;
    atlas.texelTriangle.assign(texels, -1);
    atlas.texelChart.assign(texels, -1);
    std::vector<uint8_t> strict(texels, 0);
    for (size_t ci = 0; ci < atlas.charts.size(); ++ci) {
        const UvChart& c = atlas.charts[ci];
        for (uint32_t t : c.triangles) {
            Vec2d q[3];
            for (int k = 0; k < 3; ++k) {
                q[k] = atlas.texelOf(static_cast<int>(ci), mesh.points[mesh.triangles[t][k]]);
                atlas.cornerUv[t][k] = {q[k].x / atlas.widthPx, q[k].y / atlas.heightPx};
            }
            uint64_t overlaps = 0;
            const int64_t fold = claimTexels(atlas, strict, q, c.x0Px, c.y0Px, c.x0Px + c.widthPx - 1,
                                             c.y0Px + c.heightPx - 1, t, static_cast<int32_t>(ci), overlaps);
            if (fold >= 0)
                throw RuntimeError("surface texture: chart " + std::to_string(ci) +
                                   " folds over itself in its projection (triangles " +
                                   std::to_string(atlas.texelTriangle[fold]) + " and " + std::to_string(t) +
                                   " cover one texel); meshes of that shape need their own UVs");
        }
    }
    return atlas;
}

std::string uvProblem(const TriangleMesh& mesh, const std::vector<std::array<Vec2d, 3>>& cornerUv) {
    if (cornerUv.size() != mesh.triangles.size())
        return "it has UVs for " + std::to_string(cornerUv.size()) + " of its " + std::to_string(mesh.triangles.size()) +
               " triangles";
    double area = 0;
    const double tol = 1e-6;
    for (size_t t = 0; t < cornerUv.size(); ++t) {
        for (const Vec2d& q : cornerUv[t])
            if (!(q.x >= -tol && q.x <= 1 + tol && q.y >= -tol && q.y <= 1 + tol))
                return "triangle " + std::to_string(t) + " has the UV (" + formatSignificant(q.x, 4) + ", " +
                       formatSignificant(q.y, 4) +
                       "), outside [0, 1]²: a repeating (tiling) texture cannot hold wood baked point by point";
        area += std::fabs(orient(cornerUv[t][0], cornerUv[t][1], cornerUv[t][2]));
    }
    if (!(area > 0)) return "its UVs enclose no area";
    return "";
}

UvAtlas makeAtlasFromUvs(const TriangleMesh& mesh, const std::vector<std::array<Vec2d, 3>>& cornerUv,
                         double texelsPerMm, int maxSizePx, int paddingPx) {
    checkAtlasArguments(texelsPerMm, maxSizePx, paddingPx);
    if (const std::string why = uvProblem(mesh, cornerUv); !why.empty())
        throw InputError("surface texture: the mesh's own UVs cannot be used: " + why);
    const size_t nt = mesh.triangles.size();
    double uvArea = 0;
    for (const auto& q : cornerUv) uvArea += 0.5 * std::fabs(orient(q[0], q[1], q[2]));
    const double side = std::sqrt(surfaceArea(mesh) / uvArea) * texelsPerMm;
    const int64_t size = texelsFor(side, 1.0);
    if (size > maxSizePx) {
        const double fit = std::stod(formatSignificant(texelsPerMm * maxSizePx / side * 0.995, 3));
        throw InputError("surface texture: the mesh's own UVs need " + std::to_string(size) + " × " +
                         std::to_string(size) + " texels at " + option("UvAtlas::texelsPerMm") + " " +
                         formatNumber(texelsPerMm) + ", over the cap of " + std::to_string(maxSizePx) + " texels; " +
                         option("UvAtlas::texelsPerMm") + " " + formatNumber(fit) + " would fit (or raise the cap)");
    }
    UvAtlas atlas;
    atlas.ownUvs = true;
    atlas.texelsPerMm = texelsPerMm;
    atlas.paddingPx = paddingPx;
    atlas.widthPx = atlas.heightPx = static_cast<int>(size);
    const int W = atlas.widthPx, H = atlas.heightPx;
    UvChart chart;
    chart.axis = -1;
    chart.sign = 1;
    chart.widthPx = W, chart.heightPx = H;
    chart.triangles.resize(nt);
    std::iota(chart.triangles.begin(), chart.triangles.end(), 0u);
    atlas.charts.push_back(std::move(chart));
    atlas.triangleChart.assign(nt, 0);
    atlas.cornerUv = cornerUv;
    atlas.texelFrame.assign(nt, {Vec3d{}, Vec3d{}, Vec3d{}});
    atlas.tangentW.assign(nt, 1.0f);
    const size_t texels = static_cast<size_t>(W) * H;
    atlas.texelTriangle.assign(texels, -1);
    atlas.texelChart.assign(texels, -1);
    std::vector<uint8_t> strict(texels, 0);
    for (size_t t = 0; t < nt; ++t) {
        Vec2d q[3];
        for (int k = 0; k < 3; ++k) q[k] = {cornerUv[t][k].x * W, cornerUv[t][k].y * H};
        const double area = orient(q[0], q[1], q[2]);
        if (area == 0) continue;
        // The affine map from texel position to the triangle: P = P0 + dX (x − x0) + dY (y − y0).
        const auto& tri = mesh.triangles[t];
        const Vec3d &p0 = mesh.points[tri[0]], d1 = mesh.points[tri[1]] - p0, d2 = mesh.points[tri[2]] - p0;
        const Vec2d e1{q[1].x - q[0].x, q[1].y - q[0].y}, e2{q[2].x - q[0].x, q[2].y - q[0].y};
        const Vec3d dX = (d1 * e2.y - d2 * e1.y) * (1.0 / area), dY = (d2 * e1.x - d1 * e2.x) * (1.0 / area);
        atlas.texelFrame[t] = {p0 - dX * q[0].x - dY * q[0].y, dX, dY};
        atlas.tangentW[t] = dot(cross(triangleNormal(mesh, static_cast<uint32_t>(t)), dX), dY) >= 0 ? 1.0f : -1.0f;
        claimTexels(atlas, strict, q, 0, 0, W - 1, H - 1, static_cast<uint32_t>(t), 0, atlas.overlappingTexels);
    }
    return atlas;
}

RenderMesh renderMesh(const TriangleMesh& mesh, const UvAtlas& atlas) {
    RenderMesh r;
    // Corners share a vertex when they have the point and the chart (own UVs: the UV and the
    // handedness) and their triangles' normals lie within kCreaseDeg of the first one's there.
    const double creaseCos = std::cos(kCreaseDeg * M_PI / 180);
    std::map<std::tuple<uint32_t, int32_t, double, double>, std::vector<uint32_t>> verticesOf;
    std::vector<Vec3d> tangentSum, firstNormal;
    r.indices.reserve(mesh.triangles.size() * 3);
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const int32_t chart = atlas.triangleChart[t];
        const auto& tri = mesh.triangles[t];
        const Vec3d n = triangleNormal(mesh, static_cast<uint32_t>(t));  // |n| is twice the area
        const Vec3d unit = length(n) > 0 ? normalize(n) : n;
        const Vec3d& dX = atlas.ownUvs ? atlas.texelFrame[t][1] : atlas.charts[chart].uPart;
        const Vec3d tangent = atlas.ownUvs ? (length(dX) > 0 ? normalize(dX) * length(n) : Vec3d{}) : dX;
        for (int k = 0; k < 3; ++k) {
            const Vec2d& uv = atlas.cornerUv[t][k];
            const auto key = atlas.ownUvs ? std::make_tuple(tri[k], static_cast<int32_t>(atlas.tangentW[t]), uv.x, uv.y)
                                          : std::make_tuple(tri[k], chart, 0.0, 0.0);
            std::vector<uint32_t>& candidates = verticesOf[key];
            uint32_t v = UINT32_MAX;
            for (uint32_t c : candidates)
                if (dot(firstNormal[c], unit) >= creaseCos) {
                    v = c;
                    break;
                }
            if (v == UINT32_MAX) {
                v = static_cast<uint32_t>(r.positions.size());
                candidates.push_back(v);
                r.positions.push_back(mesh.points[tri[k]]);
                r.normals.push_back(Vec3d{});
                firstNormal.push_back(unit);
                tangentSum.push_back(Vec3d{});
                r.uvs.push_back(uv);
                r.tangents.push_back({0, 0, 0, static_cast<double>(atlas.tangentW[t])});
            }
            r.normals[v] += n;
            if (atlas.ownUvs) tangentSum[v] += tangent;
            else tangentSum[v] = tangent;
            r.indices.push_back(v);
        }
    }
    for (size_t v = 0; v < r.positions.size(); ++v) {
        const Vec3d n = normalize(r.normals[v]);
        r.normals[v] = n;
        Vec3d tg = tangentSum[v] - n * dot(tangentSum[v], n);
        if (!(length(tg) > 1e-12 * std::max(1.0, length(tangentSum[v])))) {
            // No direction from the UVs (triangles of no UV area) or along the normal: any unit
            // vector in the surface, so that TANGENT stays valid.
            const Vec3d axis = std::fabs(n.x) < 0.9 ? Vec3d{1, 0, 0} : Vec3d{0, 1, 0};
            tg = axis - n * dot(axis, n);
        }
        tg = normalize(tg);
        r.tangents[v][0] = tg.x, r.tangents[v][1] = tg.y, r.tangents[v][2] = tg.z;
    }
    return r;
}

namespace {

// The planes of a texture, in this order (surface_texture.h says what each holds).
enum { kR, kG, kB, kFx, kFy, kFz, kAu, kAv, kStrength, kVessel, kRay, kDive, kInside, kPlanes };
const char* const kPlaneNames[kPlanes] = {"color.R",      "color.G",      "color.B",  "fiber.X",
                                          "fiber.Y",      "fiber.Z",      "anisotropy.U", "anisotropy.V",
                                          "anisotropy.strength", "vessel.V", "ray.V",    "dive.V",
                                          "inside.V"};

// Texel lines of a chart: its rows, or its columns where v runs closer to the tree axis than u
// (the field shares a column among consecutive points of equal x and z). A task takes a band of
// kBand lines and goes along them kChunk texels at a time: each chunk's samples go to the field
// together, line by line (runs along a line: shared columns), so that the field's blocks are
// compact tiles of the surface as a slice's are, not strips along one line; its texels are
// written to the image at once.
constexpr int kBand = 8, kChunk = 8;

struct TexelTask {
    int chart, first, span;
    bool alongV;
};

std::vector<TexelTask> texelTasks(const UvAtlas& atlas, const Placement& placement) {
    std::vector<TexelTask> tasks;
    for (size_t ci = 0; ci < atlas.charts.size(); ++ci) {
        const UvChart& c = atlas.charts[ci];
        const bool alongV = !atlas.ownUvs && std::fabs(placement.dirToLog(c.vPart).y) > std::fabs(placement.dirToLog(c.uPart).y);
        const int from = alongV ? c.x0Px : c.y0Px, to = from + (alongV ? c.widthPx : c.heightPx);
        for (int l = from; l < to; l += kBand) tasks.push_back({static_cast<int>(ci), l, std::min(kBand, to - l), alongV});
    }
    return tasks;
}

/// One thread's baking of tasks: the chunks of a task's lines, their sample points and
/// footprints, the field's values at them, and each texel's mean (SampleMean, as a slice's
/// pixel) with its tangent frame into the image's planes.
class TexelBaker {
public:
    TexelBaker(const WoodField& field, const TriangleMesh& mesh, const Placement& placement, const UvAtlas& atlas,
               int k, float* const* planes)
        : mField(field), mMesh(mesh), mPlacement(placement), mAtlas(atlas), mK(k), mPlanes(planes),
          mColor(attribute("color")), mFiber(attribute("fiber")), mVessel(attribute("vessel")), mRay(attribute("ray")),
          mHaveVessels(mVessel.availableIn(field.config())), mHaveRays(mRay.availableIn(field.config())),
          mMean(averaged()), mStepMm((1.0 / atlas.texelsPerMm) / k) {}

    /// Bakes the task's texels; returns how many were covered.
    uint64_t run(const TexelTask& task) {
        const UvChart& c = mAtlas.charts[task.chart];
        findTexels(task, c);
        uint64_t covered = 0;
        const int from = task.alongV ? c.y0Px : c.x0Px, to = from + (task.alongV ? c.heightPx : c.widthPx);
        size_t cursor[kBand] = {};
        for (int p0 = from; p0 < to; p0 += kChunk) {
            // The chunk's texels: line j's from first[j], count[j] of them.
            size_t n = 0;
            for (int j = 0; j < task.span; ++j) {
                mFirst[j] = cursor[j];
                while (cursor[j] < mXs[j].size() && mXs[j][cursor[j]] < p0 + kChunk) ++cursor[j];
                mCount[j] = cursor[j] - mFirst[j];
                mBase[j] = n;
                n += mCount[j] * mK * mK;
            }
            if (n == 0) continue;
            placeSamples(task, c, n);
            sampleField(n);
            covered += writeTexels(task, c);
        }
        return covered;
    }

private:
    // The attributes a texel averages, in this order: colour, fibre, then vessels and rays where
    // the config has them.
    std::vector<const Attribute*> averaged() const {
        std::vector<const Attribute*> a = {&mColor, &mFiber};
        if (mHaveVessels) a.push_back(&mVessel);
        if (mHaveRays) a.push_back(&mRay);
        return a;
    }

    /// The covered texels of each line of the task, in order along it.
    void findTexels(const TexelTask& task, const UvChart& c) {
        const int W = mAtlas.widthPx;
        for (int j = 0; j < task.span; ++j) mXs[j].clear();
        const int32_t* chartOf = mAtlas.texelChart.data();
        if (task.alongV) {
            for (int y = c.y0Px; y < c.y0Px + c.heightPx; ++y) {
                const int32_t* row = chartOf + static_cast<size_t>(y) * W + task.first;
                for (int j = 0; j < task.span; ++j)
                    if (row[j] == task.chart) mXs[j].push_back(y);
            }
        } else {
            for (int j = 0; j < task.span; ++j) {
                const int32_t* row = chartOf + static_cast<size_t>(task.first + j) * W;
                for (int x = c.x0Px; x < c.x0Px + c.widthPx; ++x)
                    if (row[x] == task.chart) mXs[j].push_back(x);
            }
        }
    }

    /// For texel ti of line j and sub-grid cell (sx, sy), its sample: line j's sub-lines in turn
    /// (across the line), each along the line.
    size_t sampleIndex(bool alongV, int j, size_t ti, int sx, int sy) const {
        return mBase[j] + (alongV ? (static_cast<size_t>(sx) * mCount[j] + ti) * mK + sy
                                  : (static_cast<size_t>(sy) * mCount[j] + ti) * mK + sx);
    }

    void texelOf(const TexelTask& task, int j, size_t ti, int& x, int& y) const {
        const int along = mXs[j][mFirst[j] + ti], line = task.first + j;
        x = task.alongV ? line : along;
        y = task.alongV ? along : line;
    }

    /// The chunk's sample points on the surface, in the log frame, with their footprints.
    void placeSamples(const TexelTask& task, const UvChart& c, size_t n) {
        const int k = mK;
        mPoints.resize(n);
        mFootprints.resize(n);
        for (int j = 0; j < task.span; ++j)
            for (size_t ti = 0; ti < mCount[j]; ++ti) {
                int x, y;
                texelOf(task, j, ti, x, y);
                const uint32_t t = static_cast<uint32_t>(mAtlas.texelTriangle[static_cast<size_t>(y) * mAtlas.widthPx + x]);
                if (mAtlas.ownUvs) {
                    // The triangle's affine map of texel positions; its sub-grid cell's sides.
                    const auto& f = mAtlas.texelFrame[t];
                    Footprint fp;
                    fp.halfAxis[0] = mPlacement.dirToLog(f[1]) * (0.5 / k);
                    fp.halfAxis[1] = mPlacement.dirToLog(-f[2]) * (0.5 / k);
                    for (int sy = 0; sy < k; ++sy)
                        for (int sx = 0; sx < k; ++sx) {
                            const Vec3d pPart = f[0] + f[1] * (x + (sx + 0.5) / k) + f[2] * (y + (sy + 0.5) / k);
                            const size_t si = sampleIndex(task.alongV, j, ti, sx, sy);
                            mPoints[si] = mPlacement.toLog(pPart);
                            mFootprints[si] = fp;
                        }
                    continue;
                }
                const auto& tri = mMesh.triangles[t];
                const Vec3d& p0t = mMesh.points[tri[0]];
                const Vec3d nT = triangleNormal(mMesh, t);
                const double na = dot(nT, c.uPart), nb = dot(nT, c.vPart), nw = dot(nT, c.normalPart);
                const double a0 = dot(p0t, c.uPart), b0 = dot(p0t, c.vPart), w0 = dot(p0t, c.normalPart);
                // The surface's derivatives along the chart's u and v (mm per mm): the axis
                // directions lifted onto the triangle's plane.
                const Vec3d dPda = c.uPart + c.normalPart * (-na / nw), dPdb = c.vPart + c.normalPart * (-nb / nw);
                Footprint fp;
                fp.halfAxis[0] = mPlacement.dirToLog(dPda) * (0.5 * mStepMm);
                fp.halfAxis[1] = mPlacement.dirToLog(-dPdb) * (0.5 * mStepMm);  // slice's "up" is −v
                for (int sy = 0; sy < k; ++sy)
                    for (int sx = 0; sx < k; ++sx) {
                        const double a = c.uMinMm + ((x - c.x0Px) + (sx + 0.5) / k) / mAtlas.texelsPerMm;
                        const double b = c.vMinMm + ((y - c.y0Px) + (sy + 0.5) / k) / mAtlas.texelsPerMm;
                        const double w = w0 - (na * (a - a0) + nb * (b - b0)) / nw;
                        const Vec3d pPart = c.uPart * a + c.vPart * b + c.normalPart * w;
                        const size_t si = sampleIndex(task.alongV, j, ti, sx, sy);
                        mPoints[si] = mPlacement.toLog(pPart);
                        mFootprints[si] = fp;
                    }
            }
    }

    /// The field's values at the chunk's n samples, bound to the mean.
    void sampleField(size_t n) {
        mColorV.resize(3 * n);
        mFiberV.resize(3 * n);
        mIn.resize(n);
        FieldOutputs out;
        out.inside = mIn.data();
        out.add(mColor, mColorV.data());
        out.add(mFiber, mFiberV.data());
        if (mHaveVessels) {
            mVesselV.resize(n);
            out.add(mVessel, mVesselV.data());
        }
        if (mHaveRays) {
            mRayV.resize(n);
            out.add(mRay, mRayV.data());
        }
        mField.sample(mPoints.data(), mFootprints.data(), n, out);
        mBound.assign({mColorV.data(), mFiberV.data()});
        if (mHaveVessels) mBound.push_back(mVesselV.data());
        if (mHaveRays) mBound.push_back(mRayV.data());
        mMean.bind(mBound, mFiberV.data());
    }

    /// Each texel's values, into the image; the tangent frame is the triangle's, kept while it
    /// lasts. Returns the texels written.
    uint64_t writeTexels(const TexelTask& task, const UvChart& c) {
        const int k = mK;
        float* const* planeOf = mPlanes;
        uint64_t covered = 0;
        int32_t frameOf = -1;
        Vec3d n3, T, B, nLog, tLog, bLog;
        for (int j = 0; j < task.span; ++j)
            for (size_t ti = 0; ti < mCount[j]; ++ti) {
                int x, y;
                texelOf(task, j, ti, x, y);
                ++covered;
                const size_t pix = static_cast<size_t>(y) * mAtlas.widthPx + x;
                // Tangent space of the texel's triangle: T along +u, B along +v, both in the surface.
                const int32_t t = mAtlas.texelTriangle[pix];
                if (t != frameOf) {
                    frameOf = t;
                    n3 = normalize(triangleNormal(mMesh, static_cast<uint32_t>(t)));
                    Vec3d dPda, dPdb;
                    if (mAtlas.ownUvs) {
                        dPda = mAtlas.texelFrame[t][1], dPdb = mAtlas.texelFrame[t][2];
                    } else {
                        const double na = dot(n3, c.uPart), nb = dot(n3, c.vPart), nw = dot(n3, c.normalPart);
                        dPda = c.uPart + c.normalPart * (-na / nw), dPdb = c.vPart + c.normalPart * (-nb / nw);
                    }
                    T = normalize(dPda - n3 * dot(dPda, n3));
                    B = dPdb - n3 * dot(dPdb, n3);
                    B = normalize(B - T * dot(B, T));
                    nLog = mPlacement.dirToLog(n3), tLog = mPlacement.dirToLog(T), bLog = mPlacement.dirToLog(B);
                }
                // As slice() averages a pixel: sub-rows, then along them; the samples inside the log.
                mMean.begin(nLog, tLog, bLog);
                for (int sy = 0; sy < k; ++sy)
                    for (int sx = 0; sx < k; ++sx) {
                        const size_t si = sampleIndex(task.alongV, j, ti, sx, sy);
                        if (mIn[si]) mMean.add(si);
                    }
                const int m = mMean.count();
                planeOf[kInside][pix] = static_cast<float>(static_cast<double>(m) / (k * k));
                if (m == 0) continue;
                for (int q = 0; q < 3; ++q) planeOf[kR + q][pix] = static_cast<float>(mMean.mean(0, q));
                if (mHaveVessels) planeOf[kVessel][pix] = static_cast<float>(mMean.mean(2, 0));
                if (mHaveRays) planeOf[kRay][pix] = static_cast<float>(mMean.mean(mHaveVessels ? 3 : 2, 0));
                planeOf[kDive][pix] = static_cast<float>(mMean.dive());
                const Vec3d fPart = mPlacement.dirToPart(mMean.direction(1));
                for (int q = 0; q < 3; ++q) planeOf[kFx + q][pix] = static_cast<float>(fPart[q]);
                const Vec3d inPlane = fPart - n3 * dot(fPart, n3);
                const double len = length(inPlane);
                planeOf[kStrength][pix] = static_cast<float>(len);
                const double u = dot(inPlane, T), v = dot(inPlane, B), l2 = std::sqrt(u * u + v * v);
                if (len > 0 && l2 > 0) {
                    planeOf[kAu][pix] = static_cast<float>(u / l2);
                    planeOf[kAv][pix] = static_cast<float>(v / l2);
                }
            }
        return covered;
    }

    const WoodField& mField;
    const TriangleMesh& mMesh;
    const Placement& mPlacement;
    const UvAtlas& mAtlas;
    const int mK;
    float* const* mPlanes;
    const Attribute &mColor, &mFiber, &mVessel, &mRay;
    const bool mHaveVessels, mHaveRays;
    SampleMean mMean;
    const double mStepMm;
    std::vector<int> mXs[kBand];  // per line of the task: its covered texels' positions along it
    size_t mFirst[kBand] = {}, mCount[kBand] = {}, mBase[kBand] = {};  // the chunk's texels of each line
    std::vector<Vec3d> mPoints;
    std::vector<Footprint> mFootprints;
    std::vector<float> mColorV, mFiberV, mVesselV, mRayV;
    std::vector<uint8_t> mIn;
    std::vector<const float*> mBound;
};

/// Dilation, chart by chart within its padded rectangle (rectangles never meet): ring r gives
/// each empty texel the value of its first neighbour filled before ring r (edge neighbours
/// first, then corners, in a fixed order) — the value of a nearest covered texel.
void dilate(const UvAtlas& atlas, ImageF& img) {
    const int W = atlas.widthPx, H = atlas.heightPx;
    // The ring a texel was filled in (0: covered), kNotYet until then.
    constexpr uint8_t kNotYet = 255;
    std::vector<uint8_t> filled(static_cast<size_t>(W) * H);
    for (size_t i = 0; i < filled.size(); ++i) filled[i] = atlas.texelChart[i] >= 0 ? 0 : kNotYet;
    static const int kNeighbours[8][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
    std::vector<float*> planes;
    for (const auto& named : img.planes()) planes.push_back(img.find(named.first));
    std::vector<size_t> empty;  // a chart's texels not yet filled, row by row
    for (const UvChart& c : atlas.charts) {
        const int xLo = std::max(0, c.x0Px - atlas.paddingPx), xHi = std::min(W, c.x0Px + c.widthPx + atlas.paddingPx);
        const int yLo = std::max(0, c.y0Px - atlas.paddingPx), yHi = std::min(H, c.y0Px + c.heightPx + atlas.paddingPx);
        empty.clear();
        for (int y = yLo; y < yHi && atlas.paddingPx > 0; ++y)
            for (int x = xLo; x < xHi; ++x)
                if (filled[static_cast<size_t>(y) * W + x] == kNotYet) empty.push_back(static_cast<size_t>(y) * W + x);
        for (int ring = 1; ring <= atlas.paddingPx && !empty.empty(); ++ring) {
            size_t kept = 0;
            for (const size_t i : empty) {
                const int x = static_cast<int>(i % W), y = static_cast<int>(i / W);
                for (const auto& d : kNeighbours) {
                    const int nx = x + d[0], ny = y + d[1];
                    if (nx < xLo || nx >= xHi || ny < yLo || ny >= yHi) continue;
                    const size_t j = static_cast<size_t>(ny) * W + nx;
                    if (filled[j] >= ring) continue;  // kNotYet too
                    for (float* plane : planes) plane[i] = plane[j];
                    filled[i] = static_cast<uint8_t>(ring);
                    break;
                }
                if (filled[i] == kNotYet) empty[kept++] = i;
            }
            empty.resize(kept);
        }
    }
}

}  // namespace

SurfaceTextures bakeTextures(const WoodField& field, const TriangleMesh& mesh, const Placement& placement,
                             const UvAtlas& atlas, const TextureOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    const int k = static_cast<int>(std::lround(std::sqrt(static_cast<double>(o.spp))));
    if (o.spp < 1 || k * k != o.spp || k > 16)
        throw InputError::forParameter("TextureOptions::spp",
                                      "expected a square number of samples per texel (1, 4, 9, 16, … 256), got " +
                                          std::to_string(o.spp));
    SurfaceTextures result;
    result.image = ImageF(atlas.widthPx, atlas.heightPx);
    float* planes[kPlanes];
    for (int q = 0; q < kPlanes; ++q) planes[q] = result.image.add(kPlaneNames[q]);
    const std::vector<TexelTask> tasks = texelTasks(atlas, placement);
    std::atomic<uint64_t> covered{0};
    tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, tasks.size()), [&](const tbb::blocked_range<size_t>& range) {
            TexelBaker baker(field, mesh, placement, atlas, k, planes);
            uint64_t here = 0;
            for (size_t r = range.begin(); r != range.end(); ++r) here += baker.run(tasks[r]);
            covered += here;
        });
    });
    result.coveredTexels = covered.load();
    result.samples = result.coveredTexels * static_cast<uint64_t>(o.spp);
    dilate(atlas, result.image);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

void writeTexturePng(const std::string& path, const SurfaceTextures& textures) {
    const ImageF& img = textures.image;
    writePng(path, img.width(), img.height(),
             toSrgb8(img.find("color.R"), img.find("color.G"), img.find("color.B"), img.width(), img.height()).data());
}

}  // namespace xylo
