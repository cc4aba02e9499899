// Texture atlases: charts of triangles grouped by the dominant axis of their normal and by shared
// edges, projected orthographically and shelf-packed (a chart that folds in its projection split
// into its triangles); or the mesh's own UVs, checked.
#include "xylo/texture/surface_texture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"

namespace xylo {

namespace {

constexpr int kMaxPaddingPx = 64;  // the dilation counts rings in a byte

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

std::vector<size_t> layOutAtlas(const TriangleMesh& mesh, UvAtlas& atlas, double texelsPerMm, int maxSizePx,
                                int paddingPx);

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

    // Laid out and claimed; a chart whose projection folds over itself (a rebuilt or crumpled
    // surface can turn its triangles of one dominant axis over each other) is split into one chart
    // per triangle, which cannot fold, and the atlas laid out again: a mesh accepted is textured.
    std::vector<size_t> folded = layOutAtlas(mesh, atlas, texelsPerMm, maxSizePx, paddingPx);
    if (folded.empty()) return atlas;
    std::vector<UvChart> charts;
    std::vector<bool> split(atlas.charts.size(), false);
    for (size_t ci : folded) split[ci] = true;
    for (size_t ci = 0; ci < atlas.charts.size(); ++ci) {
        const UvChart& c = atlas.charts[ci];
        if (!split[ci]) {
            charts.push_back(c);
            continue;
        }
        for (uint32_t tri : c.triangles) {
            UvChart one;
            one.axis = c.axis;
            one.sign = c.sign;
            chartAxes(one);
            one.triangles = {tri};
            charts.push_back(one);
        }
    }
    for (UvChart& c : charts) c.maxScale = 1;  // measured again
    atlas.charts = std::move(charts);
    for (size_t ci = 0; ci < atlas.charts.size(); ++ci)
        for (uint32_t tri : atlas.charts[ci].triangles) atlas.triangleChart[tri] = static_cast<int32_t>(ci);
    atlas.foldedCharts = folded.size();
    folded = layOutAtlas(mesh, atlas, texelsPerMm, maxSizePx, paddingPx);
    if (!folded.empty())  // a triangle alone cannot fold: a fault of this code, not of the mesh
        throw RuntimeError("surface texture: chart " + std::to_string(folded.front()) + " of one triangle folds");
    return atlas;
}

namespace {

/// The charts' sizes, their packing (InputError over the cap), their texel origins, and each
/// triangle's corner UVs and texels; returns the charts that fold over themselves (two of their
/// triangles strictly hold one texel centre), which are then not fully claimed.
std::vector<size_t> layOutAtlas(const TriangleMesh& mesh, UvAtlas& atlas, double texelsPerMm, int maxSizePx,
                                int paddingPx) {
    const size_t nt = mesh.triangles.size();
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
        throw AtlasOverCap("surface texture: the atlas needs " + std::to_string(p.widthPx) + " × " +
                         std::to_string(p.heightPx) + " texels at " + option("UvAtlas::texelsPerMm") + " " +
                         formatNumber(texelsPerMm) + ", over the cap of " + std::to_string(maxSizePx) + " texels; " +
                         option("UvAtlas::texelsPerMm") + " " + formatNumber(fit) + " would fit (or raise the cap: " +
                         option("makeAtlas maxSizePx") + ")",
                           fit);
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
    std::vector<size_t> folded;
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
            if (fold >= 0) {
                folded.push_back(ci);
                break;
            }
        }
    }
    return folded;
}

}  // namespace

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
        throw AtlasOverCap("surface texture: the mesh's own UVs need " + std::to_string(size) + " × " +
                         std::to_string(size) + " texels at " + option("UvAtlas::texelsPerMm") + " " +
                         formatNumber(texelsPerMm) + ", over the cap of " + std::to_string(maxSizePx) + " texels; " +
                         option("UvAtlas::texelsPerMm") + " " + formatNumber(fit) + " would fit (or raise the cap: " +
                         option("makeAtlas maxSizePx") + ")",
                           fit);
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

}  // namespace xylo
