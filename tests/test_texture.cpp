// Surface textures: the atlas of a box (six exact charts), a face's texture against `xylo slice` of
// the same plane, continuity over a seam, the fibre's tangent-space direction, the size cap,
// determinism, and the baking rate.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "cut_test_util.h"
#include "test_util.h"
#include "xylo/core/error.h"
#include "xylo/cut/placement.h"
#include "xylo/mesh/shapes.h"
#include "xylo/texture/surface_texture.h"
#include "xylo/field/wood_field.h"
#include "xylo/slice/slice.h"
#include "xylo/slice/source.h"

namespace xylo {
namespace {

using ::testing::HasSubstr;

const std::string& kLog = test::kTexturedLog;

constexpr double kTexelsPerMm = 4;  // 0.25 mm texels: every sample coordinate below is exact in binary
constexpr int kPadding = 2;

MeshPart partOf(TriangleMesh mesh) { return test::partOf("box", std::move(mesh)); }

/// A 20 × 80 × 12 mm box about the origin of its frame.
TriangleMesh boxMesh() { return shapes::box({-10, -40, -6}, {10, 40, 6}); }

PlacedPart placeBox(const WoodField& field, const std::array<double, 6>& place) {
    PlacementRequest q;
    q.place = place;
    return placeParts(field, {partOf(boxMesh())}, {q}, PackOptions{}).at(0);
}

int findChart(const UvAtlas& atlas, int axis, int sign) {
    for (size_t i = 0; i < atlas.charts.size(); ++i)
        if (atlas.charts[i].axis == axis && atlas.charts[i].sign == sign) return static_cast<int>(i);
    return -1;
}

float at(const SurfaceTextures& t, const char* plane, int x, int y) {
    return t.image.find(plane)[static_cast<size_t>(y) * t.image.width() + x];
}

TEST(Atlas, ABoxGivesSixExactChartsPackedApart) {
    const TriangleMesh mesh = boxMesh();
    const UvAtlas atlas = makeAtlas(mesh, kTexelsPerMm, 4096, kPadding);
    ASSERT_EQ(atlas.charts.size(), 6u);
    const double extent[3] = {20, 80, 12};
    size_t sumTexels = 0;
    for (int axis = 0; axis < 3; ++axis)
        for (int sign : {1, -1}) {
            const int ci = findChart(atlas, axis, sign);
            ASSERT_GE(ci, 0) << axis << " " << sign;
            const UvChart& c = atlas.charts[ci];
            EXPECT_EQ(c.triangles.size(), 2u);
            EXPECT_EQ(c.maxScale, 1.0);
            // Its rectangle: the face's two extents at exactly kTexelsPerMm.
            const double w = std::fabs(dot(c.uPart, {extent[0], extent[1], extent[2]}));
            const double h = std::fabs(dot(c.vPart, {extent[0], extent[1], extent[2]}));
            EXPECT_EQ(c.widthPx, w * kTexelsPerMm);
            EXPECT_EQ(c.heightPx, h * kTexelsPerMm);
            sumTexels += static_cast<size_t>(c.widthPx) * c.heightPx;
            // No distortion: every edge is kTexelsPerMm texels per mm long in the atlas.
            for (uint32_t t : c.triangles)
                for (int k = 0; k < 3; ++k) {
                    const Vec3d& p = mesh.points[mesh.triangles[t][k]];
                    const Vec3d& q = mesh.points[mesh.triangles[t][(k + 1) % 3]];
                    const Vec2d a = atlas.texelOf(ci, p), b = atlas.texelOf(ci, q);
                    EXPECT_NEAR(std::hypot(a.x - b.x, a.y - b.y), kTexelsPerMm * length(p - q), 1e-9);
                    // The corner UV is the texel position over the atlas size.
                    EXPECT_DOUBLE_EQ(atlas.cornerUv[t][k].x, a.x / atlas.widthPx);
                    EXPECT_DOUBLE_EQ(atlas.cornerUv[t][k].y, a.y / atlas.heightPx);
                }
            // Padding: the padded rectangle lies in the atlas.
            EXPECT_GE(c.x0Px, kPadding);
            EXPECT_GE(c.y0Px, kPadding);
            EXPECT_LE(c.x0Px + c.widthPx + kPadding, atlas.widthPx);
            EXPECT_LE(c.y0Px + c.heightPx + kPadding, atlas.heightPx);
        }
    for (const auto& corners : atlas.cornerUv)
        for (const Vec2d& uv : corners) {
            EXPECT_GE(uv.x, 0.0);
            EXPECT_LE(uv.x, 1.0);
            EXPECT_GE(uv.y, 0.0);
            EXPECT_LE(uv.y, 1.0);
        }
    // Padded rectangles never meet (charts ≥ 2·padding apart), so no texel has two owners.
    for (size_t i = 0; i < atlas.charts.size(); ++i)
        for (size_t j = i + 1; j < atlas.charts.size(); ++j) {
            const UvChart &a = atlas.charts[i], &b = atlas.charts[j];
            const bool apart = a.x0Px + a.widthPx + kPadding <= b.x0Px - kPadding ||
                               b.x0Px + b.widthPx + kPadding <= a.x0Px - kPadding ||
                               a.y0Px + a.heightPx + kPadding <= b.y0Px - kPadding ||
                               b.y0Px + b.heightPx + kPadding <= a.y0Px - kPadding;
            EXPECT_TRUE(apart) << i << " " << j;
        }
    // Every texel of a chart's rectangle is covered by one of its triangles; none outside.
    size_t covered = 0;
    for (int y = 0; y < atlas.heightPx; ++y)
        for (int x = 0; x < atlas.widthPx; ++x) {
            const size_t i = static_cast<size_t>(y) * atlas.widthPx + x;
            const int ci = atlas.texelChart[i];
            if (ci < 0) {
                EXPECT_EQ(atlas.texelTriangle[i], -1);
                continue;
            }
            ++covered;
            const UvChart& c = atlas.charts[ci];
            EXPECT_TRUE(x >= c.x0Px && x < c.x0Px + c.widthPx && y >= c.y0Px && y < c.y0Px + c.heightPx);
            EXPECT_EQ(atlas.triangleChart[atlas.texelTriangle[i]], ci);
        }
    EXPECT_EQ(covered, sumTexels);
}

TEST(Atlas, CurvedPartsGiveBoundedCharts) {
    // A 16-gon cylinder: its side in four charts (±x, ±z) and two caps; a torus: no folds.
    const TriangleMesh cyl = shapes::cylinder({0, 0, 0}, 10, 50, 16);
    const UvAtlas a = makeAtlas(cyl, 4, 4096, 2);
    EXPECT_EQ(a.charts.size(), 6u);
    for (const UvChart& c : a.charts) EXPECT_LE(c.maxScale, std::sqrt(3.0) + 1e-12);
    EXPECT_EQ(a.charts[findChart(a, 1, 1)].triangles.size(), a.charts[findChart(a, 1, -1)].triangles.size());
    const TriangleMesh tor = shapes::torus({0, 0, 0}, 30, 8, 24, 12);
    const UvAtlas b = makeAtlas(tor, 4, 4096, 2);
    for (const UvChart& c : b.charts) EXPECT_LE(c.maxScale, std::sqrt(3.0) + 1e-12);
    for (const auto& corners : b.cornerUv)
        for (const Vec2d& uv : corners) EXPECT_TRUE(uv.x >= 0 && uv.x <= 1 && uv.y >= 0 && uv.y <= 1);
}

// A ramp that winds twice around an axis, every triangle facing up: one chart by its dominant
// axis, folding over itself in its projection (as surfaces xylo rebuilds can). The folded chart
// is split into its triangles and the atlas laid out again: every texel a triangle holds is its
// own, and each triangle's centre maps to a texel of that triangle.
TEST(Atlas, AChartThatFoldsInItsProjectionIsSplitNotRefused) {
    TriangleMesh ramp;
    const int steps = 64;  // per turn; two turns
    for (int i = 0; i <= 2 * steps; ++i) {
        const double a = 2 * M_PI * i / steps, z = 10.0 * i / steps;
        ramp.points.push_back({20 * std::cos(a), 20 * std::sin(a), z});
        ramp.points.push_back({40 * std::cos(a), 40 * std::sin(a), z});
    }
    for (uint32_t i = 0; i < 2 * steps; ++i) {
        const uint32_t in0 = 2 * i, out0 = in0 + 1, in1 = in0 + 2, out1 = in0 + 3;
        ramp.triangles.push_back({in0, out0, out1});  // counter-clockwise from above: facing +z
        ramp.triangles.push_back({in0, out1, in1});
    }
    const UvAtlas atlas = makeAtlas(ramp, 2, 4096, 2);
    EXPECT_EQ(atlas.foldedCharts, 1u);
    EXPECT_EQ(atlas.charts.size(), ramp.triangles.size()) << "the one chart split into its triangles";
    for (size_t t = 0; t < ramp.triangles.size(); ++t) {
        Vec2d c{0, 0};
        for (const Vec2d& uv : atlas.cornerUv[t]) c.x += uv.x * atlas.widthPx / 3, c.y += uv.y * atlas.heightPx / 3;
        const size_t texel = static_cast<size_t>(c.y) * atlas.widthPx + static_cast<size_t>(c.x);
        EXPECT_EQ(atlas.texelTriangle[texel], static_cast<int32_t>(t)) << "triangle " << t;
    }
    // A mesh that does not fold keeps its charts whole.
    EXPECT_EQ(makeAtlas(shapes::cylinder({0, 0, 0}, 10, 50, 16), 4, 4096, 2).foldedCharts, 0u);
}

TEST(Texture, AFlatFaceEqualsTheSliceOfItsPlane) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const PlacedPart placed = placeBox(field, {50, 300, 30, 0, 0, 0});
    const Placement& pl = placed.placement;
    const TriangleMesh mesh = boxMesh();
    const UvAtlas atlas = makeAtlas(mesh, kTexelsPerMm, 4096, kPadding);
    TextureOptions o;
    o.spp = 4;
    const SurfaceTextures tex = bakeTextures(field, mesh, pl, atlas, o);
    // The slice of each face's plane in the log frame: right = u, up = −v, normal = the face's,
    // 0.25 mm pixels, the same spp. The sample points and footprints are then the same numbers
    // (all exact in binary), so the texture must equal the slice bit for bit — the dive angle
    // too: one accumulator (field/sample_mean.h) gives a channel one meaning in both.
    for (size_t ci = 0; ci < atlas.charts.size(); ++ci) {
        const UvChart& c = atlas.charts[ci];
        const double w = dot(mesh.points[mesh.triangles[c.triangles[0]][0]], c.normalPart);
        const Vec3d centrePart = c.uPart * (c.uMinMm + 0.5 * c.widthPx / kTexelsPerMm) +
                                 c.vPart * (c.vMinMm + 0.5 * c.heightPx / kTexelsPerMm) + c.normalPart * w;
        SliceOptions so;
        so.plane.origin = pl.toLog(centrePart);
        so.plane.normal = pl.dirToLog(c.normalPart);
        so.plane.up = pl.dirToLog(-c.vPart);
        so.plane.right = pl.dirToLog(c.uPart);
        ASSERT_EQ(so.plane.right, cross(so.plane.up, so.plane.normal));
        so.plane.widthPx = c.widthPx;
        so.plane.heightPx = c.heightPx;
        so.plane.pixelMm = 1 / kTexelsPerMm;
        so.spp = o.spp;
        so.channels = {SliceChannel::of(attribute("color")), SliceChannel::of(attribute("fiber")),
                       SliceChannel::of(attribute("vessel")), SliceChannel::dive()};
        const auto source = configSource(config, "test", planeBounds(so.plane), so.plane.pixelMm);
        const SliceResult s = slice(*source, so);
        int differ = 0, vesselTexels = 0, divingTexels = 0;
        for (int row = 0; row < c.heightPx; ++row)
            for (int col = 0; col < c.widthPx; ++col) {
                const size_t pix = static_cast<size_t>(row) * c.widthPx + col;
                const int x = c.x0Px + col, y = c.y0Px + row;
                for (const char* plane : {"color.R", "color.G", "color.B", "fiber.X", "fiber.Y", "fiber.Z", "vessel.V",
                                          "dive.V"})
                    if (s.image.find(plane)[pix] != at(tex, plane, x, y)) ++differ;
                if (at(tex, "vessel.V", x, y) > 0) ++vesselTexels;
                if (std::fabs(at(tex, "dive.V", x, y)) > 1e-3f) ++divingTexels;
                EXPECT_EQ(at(tex, "inside.V", x, y), 1.0f);
            }
        EXPECT_EQ(differ, 0) << "chart " << ci;
        EXPECT_GT(vesselTexels, 0) << "chart " << ci;  // the comparison saw vessels too
        EXPECT_GT(divingTexels, 0) << "chart " << ci;  // and fibres out of the face by over 1 mrad
    }
}

/// The texel's value recomputed from single-point queries: the k × k sub-grid over the texel's
/// footprint on the surface, the mean of the samples inside the log.
Vec3d directColor(const WoodField& field, const Placement& pl, const UvAtlas& atlas, int ci, int x, int y, int k) {
    const UvChart& c = atlas.charts[ci];
    const double stepMm = 1 / (atlas.texelsPerMm * k);
    Footprint fp;
    fp.halfAxis[0] = pl.dirToLog(c.uPart) * (0.5 * stepMm);
    fp.halfAxis[1] = pl.dirToLog(-c.vPart) * (0.5 * stepMm);
    Vec3d sum{0, 0, 0};
    int m = 0;
    for (int sy = 0; sy < k; ++sy)
        for (int sx = 0; sx < k; ++sx) {
            // The point on the box face (planar: w is the face's coordinate).
            const double a = c.uMinMm + (x - c.x0Px + (sx + 0.5) / k) / atlas.texelsPerMm;
            const double b = c.vMinMm + (y - c.y0Px + (sy + 0.5) / k) / atlas.texelsPerMm;
            const double w = c.sign * (c.axis == 0 ? 10 : c.axis == 1 ? 40 : 6);
            const WoodSample s = field.sample(pl.toLog(c.uPart * a + c.vPart * b + c.normalPart * w), fp);
            if (!s.inside) continue;
            ++m;
            sum += Vec3d{s.color[0], s.color[1], s.color[2]};
        }
    return m ? sum / m : Vec3d{};
}

TEST(Texture, TheGrainRunsOnOverAChartSeam) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const PlacedPart placed = placeBox(field, {40, 300, -30, 20, 35, -10});  // a general rotation
    const TriangleMesh mesh = boxMesh();
    const UvAtlas atlas = makeAtlas(mesh, kTexelsPerMm, 4096, kPadding);
    const SurfaceTextures tex = bakeTextures(field, mesh, placed.placement, atlas, TextureOptions{});
    // The edge x = 10, z = 6 along y: column 0 of the +x chart (u = −z) meets the last column of
    // the +z chart (u = x), row for row (v = −y on both).
    const int px = findChart(atlas, 0, 1), pz = findChart(atlas, 2, 1);
    const UvChart &cx = atlas.charts[px], &cz = atlas.charts[pz];
    ASSERT_EQ(cx.heightPx, cz.heightPx);
    double seam = 0, within = 0, worstDirect = 0;
    for (int row = 0; row < cx.heightPx; ++row) {
        const int ax = cx.x0Px, ay = cx.y0Px + row;                    // +x side of the edge
        const int bx = cz.x0Px + cz.widthPx - 1, by = cz.y0Px + row;   // +z side
        // Each side is the field at its own surface points (single-point queries).
        for (auto [ci, x, y] : {std::tuple{px, ax, ay}, std::tuple{pz, bx, by}}) {
            const Vec3d d = directColor(field, placed.placement, atlas, ci, x, y, 2);
            worstDirect = std::max({worstDirect, std::fabs(d.x - at(tex, "color.R", x, y)),
                                    std::fabs(d.y - at(tex, "color.G", x, y)), std::fabs(d.z - at(tex, "color.B", x, y))});
        }
        seam += std::fabs(at(tex, "color.R", ax, ay) - at(tex, "color.R", bx, by));
        within += std::fabs(at(tex, "color.R", ax, ay) - at(tex, "color.R", ax + 1, ay));
    }
    // float rounding of the stored colour only (the points agree to ~1e-13 mm).
    EXPECT_LT(worstDirect, 1e-6);
    // Across the seam (texel centres 0.18 mm apart in 3D) the colour changes no more than
    // between neighbours on one face (0.25 mm apart): the texture is the 3D field, continuous.
    EXPECT_LE(seam, 1.5 * within + 1e-4) << "seam " << seam << " within " << within;
}

TEST(Texture, TheFibreTangentDirectionIsItsProjection) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const PlacedPart placed = placeBox(field, {40, 300, -30, 20, 35, -10});
    const TriangleMesh mesh = boxMesh();
    const UvAtlas atlas = makeAtlas(mesh, kTexelsPerMm, 4096, kPadding);
    const SurfaceTextures tex = bakeTextures(field, mesh, placed.placement, atlas, TextureOptions{});
    int checked = 0;
    double worst = 0;
    for (int y = 0; y < atlas.heightPx; ++y)
        for (int x = 0; x < atlas.widthPx; ++x) {
            const int ci = atlas.texelChart[static_cast<size_t>(y) * atlas.widthPx + x];
            if (ci < 0) continue;
            const UvChart& c = atlas.charts[ci];
            const Vec3d f{at(tex, "fiber.X", x, y), at(tex, "fiber.Y", x, y), at(tex, "fiber.Z", x, y)};
            const double s = at(tex, "anisotropy.strength", x, y);
            const double u = at(tex, "anisotropy.U", x, y), v = at(tex, "anisotropy.V", x, y);
            // The box's faces: n, T = u, B = v exactly.
            const Vec3d inPlane = f - c.normalPart * dot(f, c.normalPart);
            const double eu = dot(inPlane, c.uPart), ev = dot(inPlane, c.vPart), el = std::hypot(eu, ev);
            worst = std::max(worst, std::fabs(s - length(inPlane)));
            if (s > 1e-3) {
                ++checked;
                worst = std::max({worst, std::fabs(std::hypot(u, v) - 1), std::fabs(u - eu / el), std::fabs(v - ev / el)});
            }
            // The fibre in the part frame is the log's rotated back.
            EXPECT_NEAR(length(f), 1.0, 1e-6);
        }
    EXPECT_GT(checked, 1000);
    EXPECT_LT(worst, 1e-5);
}

TEST(Texture, DilationFillsThePadding) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const PlacedPart placed = placeBox(field, {50, 300, 30, 0, 0, 0});
    const TriangleMesh mesh = boxMesh();
    const UvAtlas atlas = makeAtlas(mesh, kTexelsPerMm, 4096, kPadding);
    const SurfaceTextures tex = bakeTextures(field, mesh, placed.placement, atlas, TextureOptions{});
    for (const UvChart& c : atlas.charts)
        for (int row = 0; row < c.heightPx; ++row)
            for (int ring = 1; ring <= kPadding; ++ring) {
                const int y = c.y0Px + row;
                // Left and right gutters: the nearest covered texel's value.
                EXPECT_EQ(at(tex, "color.R", c.x0Px - ring, y), at(tex, "color.R", c.x0Px, y));
                EXPECT_EQ(at(tex, "color.G", c.x0Px + c.widthPx - 1 + ring, y),
                          at(tex, "color.G", c.x0Px + c.widthPx - 1, y));
            }
}

TEST(Atlas, TooLargeIsRefusedWithAResolutionThatFits) {
    const TriangleMesh mesh = boxMesh();
    try {
        makeAtlas(mesh, kTexelsPerMm, 128, kPadding);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_THAT(m, HasSubstr("surface texture: the atlas needs "));
        EXPECT_THAT(m,
                    HasSubstr(" texels at UvAtlas::texelsPerMm 4, over the cap of 128 texels; UvAtlas::texelsPerMm "));
        EXPECT_THAT(m, HasSubstr(" would fit (or raise the cap: makeAtlas maxSizePx)"));
        const double fit = std::stod(m.substr(m.rfind("UvAtlas::texelsPerMm ") + 21));
        EXPECT_GT(fit, 1.0);
        EXPECT_LT(fit, 4.0);
        const UvAtlas a = makeAtlas(mesh, fit, 128, kPadding);
        EXPECT_LE(std::max(a.widthPx, a.heightPx), 128);
    }
    EXPECT_THROW(makeAtlas(mesh, 0, 128, kPadding), InputError);
}

TEST(Texture, ResultsDoNotDependOnThreads) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const PlacedPart placed = placeBox(field, {40, 300, -30, 20, 35, -10});
    const TriangleMesh mesh = boxMesh();
    const UvAtlas atlas = makeAtlas(mesh, kTexelsPerMm, 4096, kPadding);
    TextureOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const SurfaceTextures a = bakeTextures(field, mesh, placed.placement, atlas, one);
    const SurfaceTextures b = bakeTextures(field, mesh, placed.placement, atlas, two);
    ASSERT_EQ(a.image.planes().size(), b.image.planes().size());
    for (size_t p = 0; p < a.image.planes().size(); ++p) {
        const auto& pa = a.image.planes()[p].second;
        const auto& pb = b.image.planes()[p].second;
        EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(float)), 0) << a.image.planes()[p].first;
    }
    EXPECT_EQ(a.samples, b.samples);
}

TEST(Texture, EveryTexelOfABoxFaceIsCovered) {
    // A 40 × 300 × 40 mm leg at 4 texels per mm: its six faces are 160 × 160 and 160 × 1200 texels,
    // every one covered (no chart loses a row to its padding). Its speed against xylo slice's is
    // bench/texture_speed's.
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const TriangleMesh mesh = shapes::box({-20, -150, -20}, {20, 150, 20});
    PlacementRequest q;
    q.place = std::array<double, 6>{60, 300, 0, 0, 0, 0};
    const MeshPart part = partOf(mesh);
    const PlacedPart placed = placeParts(field, {part}, {q}, PackOptions{}).at(0);
    const UvAtlas atlas = makeAtlas(mesh, 4, 8192, 4);
    TextureOptions o;
    o.threads = 1;
    const SurfaceTextures t = bakeTextures(field, mesh, placed.placement, atlas, o);
    const test::TempPath png("texture.png");
    writeTexturePng(png.path(), t);
    EXPECT_EQ(t.coveredTexels, static_cast<uint64_t>(2 * 160 * 160 + 4 * 160 * 1200));
}

}  // namespace
}  // namespace xylo
