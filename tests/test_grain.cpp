// Grain: fibre directions and slopes against analytic answers (docs/model.md "Grain", "Fibre direction").
#include <gtest/gtest.h>

#include "test_util.h"
#include "xylo/field/wood_field.h"
#include "xylo/model/grain.h"

namespace xylo {
namespace {

// Circular rings, no taper: the frame in which docs/model.md's closed forms (eq. 23) hold.
const char* kRound = "xylo = 1\n[log]\nlength_mm = 400\n[rings]\nyears = 40\nwidth_mm = 2.5\n";

TEST(Grain, PureSpiralFibreIsYPlusG1ThetaHat) {
    const LogConfig c = test::config(std::string(kRound) + "[grain]\nspiral = 0.12\n");
    const WoodField field(c);
    test::PointSampler ps(21);
    for (int i = 0; i < 3000; ++i) {
        const Vec3d p = ps.inCylinder(0.5, 99, 0, 400);
        const WoodSample s = field.sample(p);
        const Vec3d expected = normalize(Vec3d{0, 1, 0} + test::thetaHat(p) * 0.12);
        // The direction is the exact tangent of the tabulated map: agreement to rounding (1e-10).
        EXPECT_NEAR(s.fiber.x, expected.x, 1e-10);
        EXPECT_NEAR(s.fiber.y, expected.y, 1e-10);
        EXPECT_NEAR(s.fiber.z, expected.z, 1e-10);
    }
}

TEST(Grain, PureWavyTangentialSlopeIsASine) {
    const double A = 0.2, L = 40, phase = 0.7;
    const LogConfig c = test::config(std::string(kRound) + "[grain.wavy]\namplitude = 0.2\nwavelength_mm = 40\nphase = 0.7\n");
    const WoodField field(c);
    test::PointSampler ps(22);
    for (int i = 0; i < 3000; ++i) {
        const Vec3d p = ps.inCylinder(0.5, 99, 0, 400);
        const WoodSample s = field.sample(p);
        const double slope = dot(s.fiber, test::thetaHat(p)) / s.fiber.y;
        EXPECT_NEAR(slope, A * std::sin(kTwoPi * p.y / L + phase), 1e-10) << "y " << p.y;
        EXPECT_NEAR(dot(s.fiber, test::rHat(p)), 0.0, 1e-10) << "no radial component without taper";
    }
}

TEST(Grain, InterlockedSlopeReversesWithGrowthTime) {
    const LogConfig c =
        test::config(std::string(kRound) + "[grain.interlocked]\namplitude = 0.15\nperiod_years = 8\nphase = 0.3\n");
    const WoodField field(c);
    test::PointSampler ps(23);
    for (int i = 0; i < 1000; ++i) {
        const Vec3d p = ps.inCylinder(1, 99, 0, 400);
        const WoodSample s = field.sample(p);
        const double t = std::hypot(p.x, p.z) / 2.5;
        const double g = 0.15 * std::sin(kTwoPi * t / 8 + 0.3);
        EXPECT_NEAR(s.grainSlope, g, 1e-12);
        // The fibre leans tangentially by G; ∂Φ/∂t only adds to ∇θ0 along ∇t, which the cross
        // product drops, so there is no radial part.
        EXPECT_NEAR(dot(s.fiber, test::thetaHat(p)) / s.fiber.y, g, 1e-10);
    }
}

TEST(Grain, NoiseIsBoundedAndPhaseDerivativesAreExact) {
    GrainParams g;
    g.noise.max = 0.02;
    g.noise.scaleMm = 15;
    g.noise.octaves = 4;
    g.wavy.amplitude = 0.1;
    g.wavy.wavelengthMm = 25;
    g.spiral = 0.05;
    g.spiralPerYear = 0.001;
    const Grain grain(g, 2.5, 42, 500, 99);
    test::PointSampler ps(24);
    double largest = 0;
    for (int i = 0; i < 20000; ++i) {
        const double t = ps.uniform(0, 40), y = ps.uniform(0, 500);
        const double n = grain.noise(t, y);
        largest = std::max(largest, std::fabs(n));
        ASSERT_LE(std::fabs(n), 0.02 + 1e-15);
        if (i % 20) continue;
        // ∂Φ/∂y = G and ∂Φ/∂t by central differences (h = 1e-5; Φ is C¹ and piecewise
        // polynomial in each cell, so the difference error is O(h²): tolerance 1e-6).
        const double h = 1e-5;
        const Grain::Phase ph = grain.phase(t, y);
        EXPECT_NEAR(ph.dPhiDy, (grain.phase(t, y + h).phiMm - grain.phase(t, y - h).phiMm) / (2 * h), 1e-6);
        EXPECT_NEAR(ph.dPhiDt, (grain.phase(t + h, y).phiMm - grain.phase(t - h, y).phiMm) / (2 * h), 1e-6);
    }
    EXPECT_GT(largest, 0.005) << "the noise is not trivially zero";
}

TEST(Grain, FibreIsOrthogonalToTheGradientsOfTAndTheta0) {
    // The fibre keeps t and θ0 constant: d·∇t = d·∇θ0 = 0, with the gradients measured by finite
    // differences of the point look-up (every effect on). h = 1e-4 mm; tolerance 1e-6 relative.
    const LogConfig c = test::config(R"(xylo = 1
[log]
length_mm = 600
[rings]
years = 40
width_mm = 2.5
width_jitter = 0.3
fluctuation = 0.2
fluctuation_years = 4
eccentricity = 0.1
taper_mm_per_m = 12
[grain]
spiral = 0.05
spiral_per_year = 0.002
[grain.wavy]
amplitude = 0.15
wavelength_mm = 30
[grain.interlocked]
amplitude = 0.05
period_years = 7
[grain.noise]
max = 0.02
scale_mm = 20
)");
    const WoodField field(c);
    test::PointSampler ps(25);
    const double h = 1e-4;
    int checked = 0;
    for (int i = 0; i < 400; ++i) {
        const Vec3d p = ps.inCylinder(5, 80, 1, 590);
        const WoodSample s = field.sample(p);
        if (!s.inside) continue;
        double dT = 0, dTheta = 0, gradT2 = 0, gradTh2 = 0;
        for (int k = 0; k < 3; ++k) {
            Vec3d e;
            e[k] = h;
            const WoodSample a = field.sample(p + e), b = field.sample(p - e);
            const double gt = (a.ageYears - b.ageYears) / (2 * h);
            const double gth = wrapPi(a.theta0Rad - b.theta0Rad) / (2 * h);
            dT += s.fiber[k] * gt;
            dTheta += s.fiber[k] * gth;
            gradT2 += gt * gt;
            gradTh2 += gth * gth;
            EXPECT_NEAR(s.gradAge[k], gt, 1e-5 * std::sqrt(gradT2) + 1e-9);
        }
        EXPECT_NEAR(dT, 0.0, 1e-6 * std::sqrt(gradT2));
        EXPECT_NEAR(dTheta, 0.0, 1e-6 * std::sqrt(gradTh2));
        EXPECT_NEAR(length(s.fiber), 1.0, 1e-12);
        EXPECT_GT(s.fiber.y, 0.0);
        ++checked;
    }
    EXPECT_GT(checked, 350);
}

TEST(Grain, PithHasAnUpwardFibreAndNoNaN) {
    const LogConfig c = test::config(std::string(kRound) + "[grain]\nspiral = 0.3\n[grain.wavy]\namplitude = 0.2\nwavelength_mm = 10\n");
    const WoodField field(c);
    for (double y : {0.0, 13.0, 399.0}) {
        const WoodSample s = field.sample({0, y, 0}, Footprint::voxel(0.5));
        EXPECT_TRUE(s.inside);
        EXPECT_EQ(s.fiber, (Vec3d{0, 1, 0}));
        EXPECT_EQ(s.theta0Rad, 0.0);
        EXPECT_FALSE(std::isnan(s.reflectance));
    }
}

}  // namespace
}  // namespace xylo
