// Knots in the wood field (issue 19, docs/knots.md): far from every knot the field is the
// knot-free field bit for bit; the fibre is tangent to the knot's surface and stays in its growth
// layer round it; a tangential cut shows the ellipse of the cut's angle in the `knot` attribute;
// dead knots have their bark ring; the config's [knots] and [[knots.branch]] read, write and
// refuse as every other table does; whorls are whorls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "xylo/config/attributes.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/field/wood_field.h"

namespace xylo {
namespace {

/// A plain log (no fluctuation, taper or grain effects, so growth layers are cylinders) with
/// two listed branches: a straight one rising at 30° at azimuth 0, and one at azimuth 180° that
/// dies young (a dead knot from t = 6 to t = 20).
const char* kPlain = R"(xylo = 1
seed = 5
[log]
length_mm = 300
[rings]
years = 30
width_mm = 2.5
[fiber]
shift = 0.1
cell_mm = 0.4
[knots]
rise = 0
slope = 0.5773502691896258
radius_per_year_mm = 0.5
life_years = 20
occlusion_years = 5
bark_mm = 0.5
[[knots.branch]]
y_mm = 100
azimuth_deg = 0
[[knots.branch]]
y_mm = 200
azimuth_deg = 180
life_years = 6
occlusion_years = 14
)";

LogConfig parse(const std::string& text) { return parseConfig(text, "knots.toml").config; }

std::string errorOf(const std::string& text) {
    try {
        parseConfig(text, "knots.toml");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

bool sameBits(const WoodSample& a, const WoodSample& b) {
    auto eq = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
    bool same = a.inside == b.inside && eq(a.ageYears, b.ageYears) && eq(a.theta0Rad, b.theta0Rad) &&
                eq(a.reflectance, b.reflectance) && eq(a.densityGcm3, b.densityGcm3) && eq(a.vessel, b.vessel) &&
                eq(a.ray, b.ray) && eq(a.fiberShift, b.fiberShift) && eq(a.knot, b.knot);
    for (int i = 0; i < 3; ++i) same = same && eq(a.color[i], b.color[i]) && eq(a.fiber[i], b.fiber[i]);
    return same;
}

/// Whether p is beyond every branch's reach: farther from its axis than the flow's cut-off and
/// the growth-time blend at the branch's largest radius (docs/knots.md), or above its life.
bool farFromEveryKnot(const WoodField& f, const Vec3d& p) {
    const KnotParams& k = f.config().knots;
    for (const Branch& b : f.knots()->index().branches()) {
        const double reach = std::max(k.flowReach * b.maxRadius(), b.maxRadius() + k.blendYears * b.params().radiusRate);
        if (b.distance(p) <= reach * 1.001) return false;
    }
    return true;
}

// The default config (every effect on) with a whorl every 80 mm: a lattice of voxels over the
// log, sampled with and without knots. Every voxel beyond every knot's reach is the knot-free
// voxel bit for bit, every attribute; and the knots do change the voxels near them.
TEST(KnotField, FarFromEveryKnotTheFieldIsTheKnotFreeFieldBitForBit) {
    const LogConfig plain = parseConfig(std::string(defaultConfigText()), "default.toml").config;
    LogConfig knotty = plain;
    knotty.knots.placement = KnotPlacement::Whorls;
    knotty.knots.whorlSpacingMm = 80;
    const WoodField a(plain), b(knotty);
    ASSERT_NE(b.knots(), nullptr);
    ASSERT_GT(b.knots()->index().branches().size(), 4u);
    const Footprint fp = Footprint::voxel(0.5);
    int far = 0, near = 0, changed = 0;
    for (double y = 5; y < 200; y += 3.1)
        for (double x = -70; x <= 70; x += 4.3)
            for (double z = -70; z <= 70; z += 4.7) {
                const Vec3d p{x, y, z};
                const WoodSample sa = a.sample(p, fp), sb = b.sample(p, fp);
                if (!sa.inside) continue;
                if (farFromEveryKnot(b, p)) {
                    ++far;
                    ASSERT_TRUE(sameBits(sa, sb)) << "(" << x << ", " << y << ", " << z << ")";
                } else {
                    ++near;
                    changed += sameBits(sa, sb) ? 0 : 1;
                }
            }
    EXPECT_GT(far, 20000);
    EXPECT_GT(near, 200);
    EXPECT_GT(changed, near / 3) << "the knots change the wood near them";
    // A lattice query agrees with the point queries (the same stage one), knots and all.
    Lattice lat;
    lat.origin = {-20, 90, -20};
    lat.step[0] = {0.5, 0, 0};
    lat.step[1] = {0, 0.5, 0};
    lat.step[2] = {0, 0, 0.5};
    lat.count[0] = lat.count[1] = lat.count[2] = 40;
    lat.stride[0] = 1600, lat.stride[1] = 40, lat.stride[2] = 1;
    std::vector<float> knot(64000), color(3 * 64000);
    FieldOutputs out;
    out.add(attribute("knot"), knot.data()).add(attribute("color"), color.data());
    b.sample(lat, fp, out);
    int inKnot = 0;
    for (int i = 0; i < 40; i += 3)
        for (int j = 0; j < 40; j += 3)
            for (int k = 0; k < 40; k += 3) {
                const WoodSample s = b.sample(lat.point(i, j, k), fp);
                const int64_t o = i * lat.stride[0] + j * lat.stride[1] + k * lat.stride[2];
                EXPECT_EQ(knot[o], static_cast<float>(s.knot));
                EXPECT_EQ(color[3 * o], static_cast<float>(s.color[0]));
                inKnot += s.knot > 0;
            }
    EXPECT_GT(inKnot, 10);
}

/// The point on the ray from the branch's axis point a(r) along the arc (sign ±1) where the
/// scaled distance d / ρ(t) crosses 1 + eps (bisection on the membership the field uses).
/// `stem`: the same log without knots (the stem's own growth time).
Vec3d surfacePoint(const WoodField& stem, const Branch& b, double r, double dyMm, double side, double eps) {
    const double th0 = b.axisTheta(r), y = b.axisY(r) + dyMm;
    auto q = [&](double dth) {
        const Vec3d p{r * std::cos(th0 + side * dth), y, r * std::sin(th0 + side * dth)};
        return b.distance(p) / b.radiusAt(stem.sample(p).ageYears) - (1 + eps);
    };
    double lo = 0, hi = 0.5;
    for (int i = 0; i < 80; ++i) (q(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
    const double dth = hi;
    return {r * std::cos(th0 + side * dth), y, r * std::sin(th0 + side * dth)};
}

// Just outside a live knot (d / ρ = 1 + 1e-7) all round it, the fibre is tangent to the knot's
// surface: its cosine with the surface normal ∇d (central differences of 1e-5 mm; d is smooth
// there: error ~1e-9) below 1e-3 (the normal moves 1e-7 of a radius off the surface: 1e-7; the
// stem's fibre and the free stream (G r / R̄, 1) agree to rounding in cylindrical layers). And
// round the knot the fibre stays in the growth layer: |fibre · ∇t / |∇t|| below 1e-9.
TEST(KnotField, OnTheKnotSurfaceTheFibreIsTangentToIt) {
    const LogConfig c = parse(kPlain);
    LogConfig noKnots = c;
    noKnots.knots = KnotParams{};
    const WoodField f(c), stem(noKnots);
    const Branch& b = f.knots()->index().branches().at(0);
    int n = 0;
    for (const double r : {12.0, 25.0, 40.0})
        for (const double dy : {-3.0, -1.5, 0.0, 1.0, 2.5})
            for (const double side : {1.0, -1.0}) {
                const Vec3d p = surfacePoint(stem, b, r, dy, side, 1e-7);
                const WoodSample s = f.sample(p);
                if (b.distance(p) / b.radiusAt(stem.sample(p).ageYears) > 1.01) continue;  // (dy beyond the knot)
                ASSERT_EQ(s.knot, 0) << "just outside";
                const double h = 1e-5;
                const Vec3d grad{(b.distance(p + Vec3d{h, 0, 0}) - b.distance(p - Vec3d{h, 0, 0})) / (2 * h),
                                 (b.distance(p + Vec3d{0, h, 0}) - b.distance(p - Vec3d{0, h, 0})) / (2 * h),
                                 (b.distance(p + Vec3d{0, 0, h}) - b.distance(p - Vec3d{0, 0, h})) / (2 * h)};
                EXPECT_LT(std::fabs(dot(s.fiber, normalize(grad))), 1e-3)
                    << "r " << r << " dy " << dy << " side " << side;
                EXPECT_LT(std::fabs(dot(s.fiber, normalize(s.gradAge))), 1e-9);
                ++n;
            }
    EXPECT_GE(n, 18);
    // Farther out the fibre has turned less and less, and beyond the cut-off not at all.
    const double r = 25, rho = b.radiusAt(stem.sample(b.axisPoint(r)).ageYears);
    double last = 1e9;
    for (const double q : {1.05, 1.5, 2.5, 3.5}) {
        const Vec3d p{r * std::cos(q * rho / r), b.axisY(r) - 0.3 * rho, r * std::sin(q * rho / r)};
        const double turned = std::acos(std::min(1.0, f.sample(p).fiber.y));
        EXPECT_LT(turned, last) << q;
        EXPECT_LT(std::fabs(dot(f.sample(p).fiber, normalize(f.sample(p).gradAge))), 1e-9);
        last = turned;
    }
}

// A tangential cut (the plane x = 30 mm) through the straight branch rising at 30°: the live knot
// the `knot` attribute shows there is an ellipse, its vertical axis 1 / cos 30° its horizontal
// one. Measured on a 0.02 mm grid (0.4 % of the 7 mm radius); the plane is not the cylinder
// r = 30 (r grows by z²/60 ≤ 0.8 mm across the knot, moving the axis by E·0.8 = 0.46 mm of 8 and
// the radius by 0.16 of 7.5 mm), so the ratio is held to 4 %.
TEST(KnotField, ATangentialCutShowsTheEllipseOfTheCutsAngle) {
    const WoodField f(parse(kPlain));
    const Branch& b = f.knots()->index().branches().at(0);
    const double yc = b.axisY(30);
    double yLo = 1e9, yHi = -1e9, zLo = 1e9, zHi = -1e9;
    for (double dy = -12; dy <= 12; dy += 0.02)
        for (double z = -10; z <= 10; z += 0.02)
            if (f.sample({30, yc + dy, z}).knot == 1)
                yLo = std::min(yLo, dy), yHi = std::max(yHi, dy), zLo = std::min(zLo, z), zHi = std::max(zHi, z);
    ASSERT_LT(yLo, yHi);
    const double vertical = (yHi - yLo) / 2, horizontal = (zHi - zLo) / 2;
    EXPECT_NEAR(vertical / horizontal, 1 / std::cos(kPi / 6), 0.04 / std::cos(kPi / 6));
}

// The second branch died at t = 6 (radius 3 mm) and is overgrown at t = 20: across it at r = 30
// mm (t ≈ 12, a dead knot) the outer 0.5 mm is the bark ring's colour, the wood inside darker than
// the stem's by dead_rgb, and the knot attribute is 2; at r = 55 mm (t = 22) it has gone.
TEST(KnotField, DeadKnotsHaveTheirBarkRing) {
    const LogConfig c = parse(kPlain);
    const WoodField f(c);
    const Branch& b = f.knots()->index().branches().at(1);
    ASSERT_DOUBLE_EQ(b.maxRadius(), 3.0);
    const double r = 30, th = b.axisTheta(r), y = b.axisY(r);
    std::map<std::string, int> seen;
    for (double dy = -3.4; dy <= 3.4; dy += 0.05) {
        // Straight up and down through the axis: the perpendicular distance is |dy| cos φ.
        const Vec3d p{r * std::cos(th), y + dy, r * std::sin(th)};
        const WoodSample s = f.sample(p);
        const double d = b.distance(p);
        if (d > 3.0) {
            EXPECT_EQ(s.knot, 0) << dy;
            continue;
        }
        EXPECT_EQ(s.knot, 2) << dy;
        if (d >= 2.5 + 1e-9) {
            ++seen["bark"];
            for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(s.color[i], c.knots.barkRgb[i]) << dy;
        } else if (d < 2.5 - 1e-9) {
            ++seen["wood"];
            EXPECT_LT(s.color[0] + s.color[1] + s.color[2], 0.7 * (c.color.earlywoodRgb[0] + c.color.earlywoodRgb[1] +
                                                                  c.color.earlywoodRgb[2]));
            EXPECT_GT(s.color[0], c.knots.barkRgb[0]);
        }
    }
    EXPECT_GE(seen["bark"], 6);
    EXPECT_GE(seen["wood"], 40);
    const double r2 = 55;
    EXPECT_GT(f.sample({r2 * std::cos(b.axisTheta(r2)), b.axisY(r2), r2 * std::sin(b.axisTheta(r2))}).ageYears, 20);
    EXPECT_EQ(f.sample({r2 * std::cos(b.axisTheta(r2)), b.axisY(r2), r2 * std::sin(b.axisTheta(r2))}).knot, 0);
    // Inside a live knot the fibre runs along the branch, and the rings are the branch's own.
    const Branch& live = f.knots()->index().branches().at(0);
    const WoodSample in = f.sample(live.axisPoint(20) + Vec3d{0, 0.5, 0});
    EXPECT_EQ(in.knot, 1);
    EXPECT_NEAR(dot(in.fiber, live.axisDirection(20)), 1.0, 1e-12);
    EXPECT_LT(in.ageYears, 1.0 + 1e-9);  // t0 + d / rate with d = 0.5 cos 30° mm: 0.87 year
    // Its growth time's gradient (the FE's R axis) points away from the branch's axis, across it,
    // and is 1 / rate long: the central difference of d / rate (1e-5 mm; error ~1e-9) within 1e-6.
    EXPECT_NEAR(dot(normalize(in.gradAge), live.axisDirection(20)), 0.0, 1e-9);
    const Vec3d q = live.axisPoint(20) + Vec3d{0, 0.5, 0.3};
    const double h = 1e-5;
    const Vec3d numeric{(live.distance(q + Vec3d{h, 0, 0}) - live.distance(q - Vec3d{h, 0, 0})) / (2 * h * 0.5),
                        (live.distance(q + Vec3d{0, h, 0}) - live.distance(q - Vec3d{0, h, 0})) / (2 * h * 0.5),
                        (live.distance(q + Vec3d{0, 0, h}) - live.distance(q - Vec3d{0, 0, h})) / (2 * h * 0.5)};
    EXPECT_LT(length(f.sample(q).gradAge - numeric), 1e-6);
}

// A field made for a region (a shard's, a part's: its vessel tables cover only that region's
// growth times) gives the voxels of the whole log's field there, knots and all: with vessels and
// rays on (the default config) and a knot's smooth minimum lowering the growth time round it.
TEST(KnotField, ARegionsFieldIsTheWholeLogsFieldRoundAKnot) {
    LogConfig c = parseConfig(std::string(defaultConfigText()), "default.toml").config;
    c.knots.blendYears = 4;  // the most the config allows: the deepest dip in growth time
    c.knots.branches.push_back(KnotBranchParams{100, 30, 0.0, 0.3, 0.0, 0.5, 25.0, 5.0, std::nullopt});
    const WoodField whole(c);
    const Branch& b = whole.knots()->index().branches().at(0);
    const Vec3d centre = b.axisPoint(30);
    const BoxMm region{centre - Vec3d{12, 12, 12}, centre + Vec3d{12, 12, 12}};
    const WoodField part(c, region, 0.5);
    const Footprint fp = Footprint::voxel(0.5);
    int inKnot = 0, vessels = 0;
    for (double dx = -11.75; dx < 12; dx += 0.5)
        for (double dy = -11.75; dy < 12; dy += 1.5)
            for (double dz = -11.75; dz < 12; dz += 0.5) {
                const Vec3d p = centre + Vec3d{dx, dy, dz};
                const WoodSample a = whole.sample(p, fp), s = part.sample(p, fp);
                ASSERT_TRUE(sameBits(a, s)) << "(" << p.x << ", " << p.y << ", " << p.z << ")";
                inKnot += a.knot > 0;
                vessels += a.vessel > 0;
            }
    EXPECT_GT(inKnot, 100);
    EXPECT_GT(vessels, 10);  // (the tables were there to differ)
}

TEST(KnotField, ConfigReadsWritesAndRefuses) {
    const LoadedConfig a = parseConfig(kPlain, "knots.toml");
    EXPECT_TRUE(a.warnings.empty());
    ASSERT_EQ(a.config.knots.branches.size(), 2u);
    EXPECT_EQ(a.config.knots.branches[1].lifeYears, 6);
    EXPECT_FALSE(a.config.knots.branches[0].lifeYears.has_value());
    const std::string text = toToml(a.config);
    EXPECT_NE(text.find("[[knots.branch]]"), std::string::npos);
    const LoadedConfig b = parseConfig(text, "resolved.toml");
    EXPECT_EQ(toToml(b.config), text);
    EXPECT_TRUE(b.config.knots.branches == a.config.knots.branches);
    // A knot-free config writes no [knots]: its resolved text is what it was before knots.
    EXPECT_EQ(toToml(parse("xylo = 1\n")).find("knots"), std::string::npos);
    // The knot grid is in a knotty config's default grids, and needs knots.
    EXPECT_EQ(defaultAttributes(a.config).back()->name, std::string("knot"));
    EXPECT_NE(errorOf("xylo = 1\n[bake]\ngrids = [\"knot\"]\n").find("needs knots"), std::string::npos);

    auto err = [&](const std::string& tail) { return errorOf(std::string("xylo = 1\n") + tail); };
    EXPECT_NE(err("[knots]\nplacement = \"whorls\"\n").find("knots.whorl_spacing_mm: required"), std::string::npos);
    EXPECT_NE(err("[knots]\nplacement = \"scattered\"\n").find("knots.per_m: required"), std::string::npos);
    EXPECT_NE(err("[knots]\nplacement = \"spiral\"\n").find("knots.placement"), std::string::npos);
    EXPECT_NE(err("[[knots.branch]]\ny_mm = 3\n").find("azimuth_deg required"), std::string::npos);
    EXPECT_NE(err("[knots.branch]\ny_mm = 3\nazimuth_deg = 1\n").find("[[knots.branch]]"), std::string::npos);
    const std::string typo = err("[[knots.branch]]\ny_mm = 3\nazimuth_deg = 1\n[[knots.branch]]\ny_mm = 4\nazimuth_deg = 1\nrise_mm = 2\n");
    EXPECT_NE(typo.find("knots.toml:8: knots.branch.1.rise_mm: unknown key (did you mean knots.branch.1.rise?)"),
              std::string::npos)
        << typo;
    EXPECT_NE(err("[[knots.branch]]\ny_mm = 3\nazimuth_deg = 1\nradius_per_year_mm = 0\n").find("radius_per_year_mm"),
              std::string::npos);
    EXPECT_NE(err("[log]\nlength_mm = 100000\n[knots]\nplacement = \"whorls\"\nwhorl_spacing_mm = 1\nper_whorl = 4\n")
                  .find("at most 100000"),
              std::string::npos);
}

// Whorls: per_whorl branches at each whorl, whorls whorl_spacing_mm apart, azimuths spread round
// the stem (consecutive ones 360° / n apart within twice the jitter); all born at the pith.
TEST(KnotField, WhorlsAreWhorls) {
    KnotParams k;
    k.placement = KnotPlacement::Whorls;
    k.whorlSpacingMm = 150;
    k.perWhorl = 5;
    k.azimuthJitterDeg = 10;
    const auto branches = placeBranches(k, 3, 1000, 80, [](double) { return 0.0; });
    ASSERT_EQ(branches.size() % 5, 0u);
    for (size_t w = 0; w + 5 <= branches.size(); w += 5) {
        for (size_t i = 1; i < 5; ++i) {
            EXPECT_DOUBLE_EQ(branches[w + i].y0, branches[w].y0);
            const double gap = wrapTwoPi(branches[w + i].theta0 - branches[w + i - 1].theta0);
            EXPECT_NEAR(gap, kTwoPi / 5, 2 * 10 * kPi / 180 + 1e-12);
        }
        if (w > 0) {
            EXPECT_NEAR(branches[w].y0 - branches[w - 5].y0, 150, 1e-9);
        }
        EXPECT_EQ(branches[w].t0, 0);
    }
    EXPECT_GE(branches.size(), 5u * 1000 / 150);
    k.placement = KnotPlacement::Scattered;
    k.perM = 6;
    const auto scattered = placeBranches(k, 3, 10000, 80, [](double) { return 0.0; });
    int inLog = 0;
    for (const BranchParams& b : scattered) inLog += b.y0 >= 0 && b.y0 <= 10000;
    EXPECT_NEAR(inLog, 60, 4 * std::sqrt(60.0));  // Poisson: 4 σ
}

}  // namespace
}  // namespace xylo
