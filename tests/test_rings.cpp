// Growth layers: R and its inverse T against analytic answers (docs/model.md "Growth layers").
#include <algorithm>

#include <gtest/gtest.h>

#include "test_util.h"
#include "xylo/field/wood_field.h"
#include "xylo/model/rings.h"

namespace xylo {
namespace {

TEST(Rings, ConstantWidthGivesAgeRadiusOverWidth) {
    // No fluctuation, no jitter, no trend, no taper: t = r / w exactly (the C¹ tables reproduce
    // a linear R̄ exactly, so the only error is rounding: 1e-9 years).
    const LogConfig c = test::config("xylo = 1\n[rings]\nyears = 30\nwidth_mm = 2.7\n[log]\nlength_mm = 50\n");
    const WoodField field(c);
    test::PointSampler ps(11);
    for (int i = 0; i < 2000; ++i) {
        const Vec3d p = ps.inCylinder(0.0, 30 * 2.7, 0, 50);
        const WoodSample s = field.sample(p);
        ASSERT_TRUE(s.inside);
        const double r = std::hypot(p.x, p.z);
        EXPECT_NEAR(s.ageYears, r / 2.7, 1e-9) << "at r = " << r;
    }
}

TEST(Rings, InverseAgreesWithRWithEveryGrowthEffect) {
    // R(T(r, θ, y), θ, y) = r with fluctuation, eccentricity, jitter, juvenile trend and taper.
    // "Well below a voxel" is asked; the search stops at a residual of 1e-10·ρ (ρ = r + τy: here
    // under 3e-8 mm), asserted with rounding headroom.
    const LogConfig c = test::config(R"(xylo = 1
[log]
length_mm = 2000
[rings]
years = 80
width_mm = 2
width_jitter = 0.5
juvenile = 1.5
juvenile_years = 6
fluctuation = 0.45
fluctuation_years = 3
fluctuation_harmonics = 12
eccentricity = 0.4
eccentricity_azimuth_deg = 200
taper_mm_per_m = 15
)");
    const Rings rings(c.rings, c.seed);
    test::PointSampler ps(12);
    const double tau = rings.taper();
    int checked = 0;
    for (int i = 0; i < 5000; ++i) {
        const double theta = ps.uniform(0, kTwoPi), y = ps.uniform(0, 2000);
        const Rings::Angle a = rings.angle(theta);
        const double bark = rings.radius(rings.years(), a) - tau * y;
        if (bark <= 0) continue;
        const double r = ps.uniform(0, bark);
        const double t = rings.growthTime(r + tau * y, a);
        EXPECT_NEAR(rings.radius(t, a) - tau * y, r, 1e-10 * std::max(1.0, r + tau * y) + 1e-12)
            << "θ " << theta << " y " << y << " r " << r;
        ++checked;
    }
    EXPECT_GT(checked, 4000);
}

TEST(Rings, LayersNeverCrossAndStayWithinTheBound) {
    const LogConfig c = test::config(R"(xylo = 1
[rings]
years = 60
width_mm = 3
width_jitter = 0.6
fluctuation = 0.5
fluctuation_years = 2
eccentricity = 0.45
)");
    const Rings rings(c.rings, c.seed);
    const double b = rings.angularBound();
    for (int it = 0; it < 360; ++it) {
        const Rings::Angle a = rings.angle(kTwoPi * it / 360.0);
        double previous = -1;
        for (double t = 0.01; t < 60; t += 0.01) {
            const Rings::Layer L = rings.layer(t, a);
            ASSERT_GT(L.radiusMm, previous) << "layers cross at t " << t;
            ASSERT_GT(L.dRdt, 0);
            const double mean = rings.meanRadius(t);
            ASSERT_LE(std::fabs(L.radiusMm / mean - 1), b + 1e-9) << "t " << t;
            previous = L.radiusMm;
        }
    }
}

TEST(Rings, FluctuationHasZeroMeanAroundTheCircle) {
    // ε is a sum of harmonics k >= 1 (and the eccentric cosine): the θ-mean of R is R̄ (docs/model.md eq. 9).
    // 256 equally spaced directions average any harmonic below 256 to zero exactly (rounding: 1e-9).
    const LogConfig c = test::config(R"(xylo = 1
[rings]
years = 40
fluctuation = 0.3
fluctuation_years = 4
eccentricity = 0.2
)");
    const Rings rings(c.rings, c.seed);
    for (double t : {0.7, 5.3, 17.0, 39.9}) {
        double sum = 0;
        for (int i = 0; i < 256; ++i) sum += rings.radius(t, rings.angle(kTwoPi * i / 256.0));
        EXPECT_NEAR(sum / 256, rings.meanRadius(t), 1e-9 * rings.meanRadius(t)) << "t " << t;
    }
}

TEST(Rings, WidthDerivativeIsConsistentWithTheTable) {
    // ∂R/∂t and ∂R/∂θ are the derivatives of the interpolated R: check by central differences
    // (step 1e-5, error O(h²·R''') well under 1e-5 relative).
    const LogConfig c = test::config(R"(xylo = 1
[rings]
years = 30
width_jitter = 0.3
fluctuation = 0.3
fluctuation_years = 3
eccentricity = 0.1
)");
    const Rings rings(c.rings, c.seed);
    test::PointSampler ps(13);
    for (int i = 0; i < 500; ++i) {
        const double t = ps.uniform(0.1, 29.9), th = ps.uniform(0, kTwoPi), h = 1e-5;
        const Rings::Layer L = rings.layer(t, rings.angle(th));
        const double dt = (rings.radius(t + h, rings.angle(th)) - rings.radius(t - h, rings.angle(th))) / (2 * h);
        const double dth = (rings.radius(t, rings.angle(th + h)) - rings.radius(t, rings.angle(th - h))) / (2 * h);
        EXPECT_NEAR(L.dRdt, dt, 1e-5 * std::max(1.0, std::fabs(dt)));
        EXPECT_NEAR(L.dRdTheta, dth, 1e-5 * std::max(1.0, std::fabs(dth)));
    }
}

TEST(Rings, TaperLiftsThePithsGrowthTime) {
    // At height y the pith is where R(t) = τy: t > 0 there, and the bark radius shrinks by τy.
    const LogConfig c = test::config("xylo = 1\n[log]\nlength_mm = 1000\n[rings]\nyears = 40\nwidth_mm = 2\ntaper_mm_per_m = 20\n");
    const WoodField field(c);
    const WoodSample s = field.sample({0, 500, 0});
    EXPECT_NEAR(s.ageYears, 0.02 * 500 / 2.0, 1e-9);  // R̄ = 2t: τy = 10 mm → t = 5
    EXPECT_NEAR(field.barkRadius(1.0, 500), 80 - 10, 1e-9);
    EXPECT_FALSE(field.sample({71, 500, 0}).inside);
    EXPECT_TRUE(field.sample({69, 500, 0}).inside);
}

/// Measured ring widths of the kinds real series have (mm, from the pith out): a ring 50× and one
/// 1000× narrower than its neighbours, missing rings (grown one file unit wide, three in a row)
/// and threefold swings from year to year.
std::vector<std::vector<double>> hardSeries() {
    std::vector<double> narrow50, narrow1000, missing, swings;
    for (int j = 0; j < 48; ++j) {
        narrow50.push_back(j % 7 == 3 ? 0.05 : 2.5);
        narrow1000.push_back(j % 9 == 4 ? 0.001 : 1.0);
        missing.push_back(j >= 20 && j < 23 ? 0.01 : (j == 30 || j == 31 ? 0.001 : 0.8 + 0.1 * (j % 3)));
        swings.push_back(j % 2 ? 3.0 : 1.0);
    }
    return {narrow50, narrow1000, missing, swings};
}

/// Along radii in 16 directions of each hard series' log, with the fluctuation and the
/// eccentricity off and on: T never decreases outward and every sample lies in its own ring,
/// floor(T(ρ)) = j where R(j, θ) < ρ < R(j + 1, θ). The samples: 2000 along the radius plus 81
/// within ±60 µm of every ring boundary (where a plain Newton polish strays: next to a narrow
/// ring the slope it divides by changes 50- to 1000-fold within a year). Samples within
/// 1e-9·ρ of a boundary are skipped: T is exact to |R(T) − ρ| <= 1e-10·ρ, so there the ring is
/// rounding's choice.
TEST(Rings, GrowthTimeIsMonotoneAndInItsOwnRingNextToNarrowAndMissingRings) {
    int series = 0;
    for (const std::vector<double>& widths : hardSeries()) {
        ++series;
        for (const double fluctuation : {0.0, 0.2})
            for (const double eccentricity : {0.0, 0.3}) {
                RingsParams p;
                p.widthsMm = widths;
                p.years = static_cast<int>(widths.size());
                double sum = 0;
                for (double w : widths) sum += w;
                p.widthMm = sum / widths.size();
                p.fluctuation = fluctuation;
                p.fluctuationYears = fluctuation > 0 ? 3 : 0;
                p.eccentricity = eccentricity;
                p.eccentricityAzimuthDeg = 40;
                const Rings rings(p, 7);
                int backwards = 0, strays = 0;
                std::string first;
                for (int k = 0; k < 16; ++k) {
                    const Rings::Angle a = rings.angle(kTwoPi * (k + 0.37) / 16);
                    std::vector<double> boundary(p.years + 1);
                    for (int j = 0; j <= p.years; ++j) boundary[j] = rings.radius(j, a);
                    std::vector<double> rho;
                    for (int i = 1; i <= 2000; ++i) rho.push_back(boundary[p.years] * i / 2000.0);
                    for (int j = 1; j <= p.years; ++j)
                        for (int i = -40; i <= 40; ++i) rho.push_back(boundary[j] + 0.0015 * i);
                    std::sort(rho.begin(), rho.end());
                    double previous = 0;
                    for (const double r : rho) {
                        if (r <= 0 || r >= boundary[p.years]) continue;
                        const double t = rings.growthTime(r, a);
                        const int ring = static_cast<int>(std::upper_bound(boundary.begin(), boundary.end(), r) -
                                                          boundary.begin()) - 1;
                        const double gap = std::min(r - boundary[ring], boundary[ring + 1] - r);
                        const bool back = t < previous;
                        const bool stray = gap > 1e-9 * r && static_cast<int>(std::floor(t)) != ring;
                        previous = t;
                        backwards += back;
                        strays += stray;
                        if ((back || stray) && first.empty())
                            first = "θ #" + std::to_string(k) + ": ρ " + std::to_string(r) + " mm (ring " +
                                    std::to_string(ring) + ", " + std::to_string(boundary[ring]) + " to " +
                                    std::to_string(boundary[ring + 1]) + " mm) has growth time " + std::to_string(t);
                    }
                }
                EXPECT_EQ(backwards + strays, 0)
                    << "series " << series << ", fluctuation " << fluctuation << ", eccentricity " << eccentricity
                    << ": " << backwards << " samples where T decreases, " << strays
                    << " outside their own ring; the first: " << first;
            }
    }
}

/// The same through the field, with taper (the bake's path: its `age` at points of the log), for
/// the series with 1000×-narrow rings: along radii at three heights, every 2 µm, age never
/// decreases and lies in the ring whose boundaries R(j, θ) − τy enclose the point (to the
/// search's 1e-9 relative).
TEST(Rings, AgeThroughTheFieldStaysInItsRingWithTaper) {
    const std::vector<double> narrow1000 = hardSeries()[1];
    std::string widths;
    for (double w : narrow1000) widths += (widths.empty() ? "" : ", ") + std::to_string(w);
    const LogConfig c = test::config("xylo = 1\n[log]\nlength_mm = 1000\n[rings]\nwidths_mm = [" + widths +
                                     "]\ntaper_mm_per_m = 10\n");
    const WoodField field(c);
    const Rings rings(c.rings, c.seed);
    for (const double y : {0.0, 300.0, 900.0})
        for (const double theta : {0.3, 2.0, 4.4}) {
            const Rings::Angle a = rings.angle(theta);
            const double drop = rings.taper() * y;
            double previous = -1;
            for (int i = 0; i < 20000; ++i) {
                const double rr = (rings.radius(rings.years(), a) - drop) * (i + 0.5) / 20000.0;
                const WoodSample s = field.sample({rr * std::cos(theta), y, rr * std::sin(theta)});
                ASSERT_TRUE(s.inside);
                ASSERT_GE(s.ageYears, previous) << "y " << y << " θ " << theta << " r " << rr;
                previous = s.ageYears;
                const int j = static_cast<int>(std::floor(s.ageYears));
                EXPECT_LE(rings.radius(j, a) - drop, rr + 1e-9 * (rr + drop)) << "y " << y << " r " << rr;
                EXPECT_GE(rings.radius(j + 1, a) - drop, rr - 1e-9 * (rr + drop)) << "y " << y << " r " << rr;
            }
        }
}

}  // namespace
}  // namespace xylo
