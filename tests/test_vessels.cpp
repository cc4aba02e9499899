// Vessels: the diffuse-porous area fraction, semi-ring-porous grading, region independence.
#include <gtest/gtest.h>

#include <set>

#include "test_util.h"
#include "xylo/field/wood_field.h"
#include "xylo/model/rings.h"
#include "xylo/model/vessels.h"

namespace xylo {
namespace {

/// E[r^k] of Normal(mean, sd) truncated to [max(0, mean − 4sd), mean + 4sd], by Simpson's
/// rule (2000 intervals: error far below the statistical tolerance).
double truncatedMoment(double mean, double sd, int k) {
    const double lo = std::max(0.0, mean - 4 * sd), hi = mean + 4 * sd;
    const int n = 2000;
    double num = 0, den = 0;
    for (int i = 0; i <= n; ++i) {
        const double r = lo + (hi - lo) * i / n;
        const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        const double pdf = std::exp(-0.5 * std::pow((r - mean) / sd, 2));
        num += w * std::pow(r, k) * pdf;
        den += w * pdf;
    }
    return num / den;
}

TEST(Vessels, DiffuseAreaFractionMatchesTheBooleanModel) {
    // Circles of density ρ (Poisson) with radius r cover 1 − exp(−ρ π E[r²]) of the end face.
    const double rho = 30, mean = 0.06, sd = 0.02;
    LogConfig c = test::config(R"(xylo = 1
[log]
length_mm = 20
[rings]
years = 20
width_mm = 2.5
[vessels]
kind = "diffuse"
density_per_mm2 = 30
radius_mm = 0.06
radius_sd_mm = 0.02
)");
    const WoodField field(c);
    // A 20 × 20 mm window of the end face (away from the pith), sampled every 0.01 mm.
    const int n = 2000;
    const double step = 0.01;
    Lattice lat;
    lat.origin = {15, 5, -10};
    lat.step[0] = {step, 0, 0};
    lat.step[1] = {0, 0, step};
    lat.step[2] = {0, 1, 0};
    lat.count[0] = n;
    lat.count[1] = n;
    lat.count[2] = 1;
    lat.stride[0] = n;
    lat.stride[1] = 1;
    lat.stride[2] = 0;
    std::vector<float> vessel(static_cast<size_t>(n) * n);
    FieldOutputs out;
    out.add(attribute("vessel"), vessel.data());
    field.sample(lat, Footprint{}, out);
    double inside = 0;
    for (float v : vessel) inside += v;
    const double measured = inside / vessel.size();
    const double er2 = truncatedMoment(mean, sd, 2);
    const double expected = 1 - std::exp(-rho * kPi * er2);
    // Tolerance: the window holds ~12 000 vessels; the coverage's standard deviation is about
    // (1 − p)·sqrt(ρ E[(πr²)²] / A) ≈ 0.003 here; 4σ, plus 1e-3 for the sampling grid.
    const double er4 = truncatedMoment(mean, sd, 4);
    const double sigma = (1 - expected) * std::sqrt(rho * kPi * kPi * er4 / 400.0);
    EXPECT_NEAR(measured, expected, 4 * sigma + 1e-3) << "σ = " << sigma;
    EXPECT_GT(expected, 0.2);
}

TEST(Vessels, SemiRingPorousDiffuseVesselsThinAndShrinkAcrossTheYear) {
    const LogConfig c = test::config(R"(xylo = 1
[rings]
years = 30
width_mm = 3
[vessels]
kind = "semi-ring"
per_mm = 1
density_per_mm2 = 40
radius_mm = 0.1
latewood_radius_mm = 0.03
latewood_density_per_mm2 = 4
)");
    const Rings rings(c.rings, c.seed);
    const Vessels v(c.vessels, rings, {2.0, 28.0}, c.seed);
    // Diffuse vessels: count and mean radius in the first and last fifth of the year.
    double nEarly = 0, nLate = 0, rEarly = 0, rLate = 0;
    for (const auto& circle : v.vessels()) {
        const double t = circle.t;
        EXPECT_NEAR(circle.r, 3.0 * t, 1e-4) << "R(t) = 3t for constant rings";
        if (t < 3 || t > 27) continue;
        const double f = t - std::floor(t);
        if (f < 0.2) { ++nEarly; rEarly += circle.radius; }
        if (f > 0.8) { ++nLate; rLate += circle.radius; }
    }
    // Linear density 40 → 4 per mm²: the mean over f in [0, 0.2] is 36.4, over [0.8, 1] 7.6;
    // but the early fifth also holds the ring-porous row (band 0: at f = 0). Count ratio > 3.
    EXPECT_GT(nEarly / nLate, 3.0);
    EXPECT_GT(rEarly / nEarly, 2.0 * rLate / nLate);
}

TEST(Vessels, ASubRegionSeesTheSameVessels) {
    const LogConfig c = test::config(R"(xylo = 1
[rings]
years = 20
[vessels]
kind = "semi-ring"
per_mm = 2
density_per_mm2 = 10
radius_mm = 0.08
radius_sd_mm = 0.02
jitter = 0.3
band = 0.2
latewood_radius_mm = 0.03
latewood_density_per_mm2 = 3
)");
    const Rings rings(c.rings, c.seed);
    const Vessels all(c.vessels, rings, {0.0, 20.0}, c.seed);
    const Vessels part(c.vessels, rings, {7.3, 9.1}, c.seed, 0.4);  // other buckets, too
    std::set<std::tuple<double, double, float>> set;
    for (const auto& v : all.vessels()) set.insert({v.t, v.theta, v.radius});
    ASSERT_GT(part.count(), 100u);
    for (const auto& v : part.vessels()) EXPECT_TRUE(set.count({v.t, v.theta, v.radius})) << v.t << ", " << v.theta;
}

TEST(Vessels, LookUpInEndFaceCoordinatesFindsTrueCircles) {
    // Vessels are looked up by (t, θ) with R expanded to second order about each centre; that
    // must reproduce the circle on the real end face (sparse vessels: no overlaps). The third-
    // order terms bound the error: relative to r, about jitter·(r/w)² from the ring width's
    // curvature (0.3·(0.18/2)² = 0.24 %) plus Σk³c_k√2/6·(r/R)² from the harmonics (with
    // ε = 0.2, 8 harmonics, R >= 7 mm: 2.5·(0.18/7)² = 0.17 %): points at (1 ± 0.5 %) r from a
    // centre must be inside and outside (unless, truly, inside another vessel).
    const LogConfig c = test::config(R"(xylo = 1
[rings]
years = 30
width_mm = 2
width_jitter = 0.3
fluctuation = 0.2
fluctuation_years = 2
eccentricity = 0.1
[vessels]
kind = "diffuse"
density_per_mm2 = 0.5
radius_mm = 0.1
radius_sd_mm = 0.02
)");
    const Rings rings(c.rings, c.seed);
    const Vessels v(c.vessels, rings, {0.0, 30.0}, c.seed);
    test::PointSampler ps(41);
    const double zero[3] = {0, 0, 0};
    const SubsamplePattern point{};
    // Exact Cartesian centres (R from the rings in double precision).
    std::vector<Vec2d> centres;
    for (const auto& w : v.vessels()) {
        const double r = rings.radius(w.t, rings.angle(w.theta));
        centres.push_back({r * std::cos(w.theta), r * std::sin(w.theta)});
    }
    auto insideAnother = [&](size_t self, double x, double z) {
        for (size_t i = 0; i < centres.size(); ++i)
            if (i != self && std::hypot(x - centres[i].x, z - centres[i].y) < v.vessels()[i].radius) return true;
        return false;
    };
    int checked = 0;
    for (size_t i = 0; i < v.vessels().size(); ++i) {
        const auto& vessel = v.vessels()[i];
        if (vessel.t < 5 || vessel.t > 29) continue;
        for (double f : {0.995, 1.005}) {
            const double a = ps.uniform(0, kTwoPi);
            const double x = centres[i].x + f * vessel.radius * std::cos(a);
            const double z = centres[i].y + f * vessel.radius * std::sin(a);
            if (insideAnother(i, x, z)) continue;
            const double theta = wrapTwoPi(std::atan2(z, x));
            const double t = rings.growthTime(std::hypot(x, z), rings.angle(theta));
            ASSERT_EQ(v.occupancy(t, theta, zero, zero, point), f < 1 ? 1.0 : 0.0)
                << "vessel at t " << vessel.t << ", f " << f;
        }
        if (++checked == 2000) break;
    }
    EXPECT_EQ(checked, 2000);
}

TEST(Vessels, AWindowsNearVesselsGiveEveryOccupancyInIt) {
    // The column test that lets the field skip occupancy(): for footprints in a window, a false
    // answer must mean occupancy 0 for each of them; and the vessels near() lists for the
    // window must give each footprint the occupancy the full look-up gives. Ring-porous rows with latewood between
    // them, so that both answers occur; footprints of a 0.5 mm voxel and of a 2 mm one.
    const LogConfig c = test::config(R"(xylo = 1
[rings]
years = 20
width_mm = 2.5
fluctuation = 0.1
fluctuation_years = 3
[vessels]
kind = "ring"
per_mm = 2.5
radius_mm = 0.12
radius_sd_mm = 0.03
band = 0.15
jitter = 0.3
)");
    const Rings rings(c.rings, c.seed);
    const Vessels v(c.vessels, rings, {0.0, 20.0}, c.seed, 0.5);
    test::PointSampler ps(7);
    SubsamplePattern pattern;
    pattern.n = 8;
    for (int k = 0; k < 3; ++k)
        for (int s = 0; s < kMaxSubsamples; ++s) pattern.a[k][s] = s < pattern.n ? ps.uniform(-1, 1) : 0.0;
    int skipped = 0, occupied = 0;
    const int queries = 20000;
    std::vector<uint32_t> list;
    for (int q = 0; q < queries; ++q) {
        // A column of four footprints: nearby (t, θ0), each with its own reach.
        const double t0 = ps.uniform(2, 19), theta0 = ps.uniform(0, kTwoPi);
        const double size = q % 2 ? 0.5 : 2.0;  // mm
        double tLo = 1e300, tHi = -1e300, thetaHalf = 0;
        double occupancy[4], ts[4], thetas[4], axisT[4][3], axisTheta[4][3], reachTs[4], reachThetas[4];
        for (int i = 0; i < 4; ++i) {
            const double t = ts[i] = t0 + ps.uniform(-0.05, 0.05);
            const double theta = thetas[i] = wrapTwoPi(theta0 + ps.uniform(-0.01, 0.01));
            const double r = rings.radius(t, rings.angle(theta));
            double reachT = 0, reachTheta = 0;
            for (int k = 0; k < 3; ++k) {
                axisT[i][k] = ps.uniform(-0.5, 0.5) * size / c.rings.widthMm;
                axisTheta[i][k] = ps.uniform(-0.5, 0.5) * size / r;
                reachT += std::fabs(axisT[i][k]);
                reachTheta += std::fabs(axisTheta[i][k]);
            }
            occupancy[i] = v.occupancy(t, theta, axisT[i], axisTheta[i], pattern);
            reachTs[i] = reachT;
            reachThetas[i] = reachTheta;
            tLo = std::min(tLo, t - reachT);
            tHi = std::max(tHi, t + reachT);
            thetaHalf = std::max(thetaHalf, std::fabs(wrapPi(theta - theta0)) + reachTheta);
        }
        const bool reach = v.mayReach(tLo, tHi, theta0, thetaHalf);
        if (!reach) {
            ++skipped;
            for (double o : occupancy) ASSERT_EQ(o, 0.0) << "t " << t0 << ", θ " << theta0 << ", size " << size;
        }
        // The window's vessels alone give every query's occupancy, to the bit.
        v.near(tLo, tHi, theta0, thetaHalf, list);
        ASSERT_EQ(list.empty(), !reach);
        for (int i = 0; i < 4; ++i)
            ASSERT_EQ(v.occupancy(list.data(), static_cast<int>(list.size()), ts[i], thetas[i], axisT[i], axisTheta[i],
                                  reachTs[i], reachThetas[i], pattern),
                      occupancy[i])
                << "t " << ts[i] << ", θ " << thetas[i] << ", size " << size << ", " << list.size() << " near";
        occupied += occupancy[0] > 0;
    }
    // Both answers are common (so the test checks something either way).
    EXPECT_GT(skipped, queries / 10);
    EXPECT_GT(occupied, queries / 20);
}

}  // namespace
}  // namespace xylo
