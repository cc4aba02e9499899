// Fitting: parameters recovered from synthetic profiles (noise, gross outliers, uneven
// sampling) within their reported uncertainty, residual derivatives checked, bad input refused.
#include <gtest/gtest.h>

#include <ceres/gradient_checker.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "test_util.h"
#include "xylo/core/error.h"
#include "xylo/fit/fit.h"
#include "xylo/fit/report.h"
#include "xylo/fit/periodogram.h"
#include "xylo/fit/residuals.h"

namespace xylo {
namespace {

struct Truth {
    double g1 = 0.02, a = 0.15, l = 23.7, phi = 0.6;
    double slope(double y) const { return g1 + a * std::sin(kTwoPi * y / l + phi); }
    double offset(double y) const {
        return 1.5 + g1 * y + a * l / kTwoPi * (std::cos(phi) - std::cos(kTwoPi * y / l + phi));
    }
};

/// A slope profile: noise σ, a fraction of gross outliers (±0.3 to ±0.6), even or uneven y.
Profile slopeProfile(const Truth& truth, int n, double yMax, double sigma, double outlierFraction, bool uneven,
                     uint64_t seed, int* outliers = nullptr) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0, sigma);
    std::uniform_real_distribution<double> u(0, 1);
    Profile p;
    p.source = "synthetic";
    int gross = 0;
    for (int i = 0; i < n; ++i) {
        const double y = uneven ? yMax * u(rng) : yMax * i / (n - 1);
        double z = truth.slope(y) + noise(rng);
        if (u(rng) < outlierFraction) {
            z += (u(rng) < 0.5 ? -1 : 1) * (0.3 + 0.3 * u(rng));
            ++gross;
        }
        p.points.push_back({y, z});
    }
    if (outliers) *outliers = gross;
    return p;
}

/// An offset profile (a traced fibre): n even points over [0, yMax], noise σ.
Profile offsetProfile(const Truth& truth, int n, double yMax, double sigma, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0, sigma);
    Profile p;
    p.kind = ProfileKind::Offset;
    p.source = "offsets";
    for (int i = 0; i < n; ++i) {
        const double y = yMax * i / (n - 1);
        p.points.push_back({y, truth.offset(y) + noise(rng)});
    }
    return p;
}

void expectWithin(const FitReport& r, const std::string& key, double truth, double k, double relative) {
    for (const FitParameter& p : r.params) {
        if (p.key != key) continue;
        ASSERT_TRUE(std::isfinite(p.stdError)) << key;
        EXPECT_LE(std::fabs(p.value - truth), k * p.stdError) << key << " = " << p.value << " ± " << p.stdError
                                                               << ", truth " << truth;
        if (relative > 0) {
            EXPECT_LE(std::fabs(p.value - truth), relative * std::fabs(truth)) << key;
        }
        return;
    }
    ADD_FAILURE() << "no parameter " << key;
}

// Tolerances: a parameter lies within 3 standard errors of the truth (99.7 % for a correct
// error); A and L within 2 % at noise σ = 0.01 in slope (A = 0.15: a signal-to-noise of 15).

TEST(Fit, WavySpiralFromAnEvenProfileWithOutliers) {
    const Truth truth;
    int gross = 0;
    const Profile p = slopeProfile(truth, 800, 200, 0.01, 0.03, false, 1, &gross);
    FitOptions o;
    o.model = FitModel::WavySpiral;
    const FitReport r = fitProfile(p, o);
    expectWithin(r, "grain.wavy.amplitude", truth.a, 3, 0.02);
    expectWithin(r, "grain.wavy.wavelength_mm", truth.l, 3, 0.02);
    expectWithin(r, "grain.wavy.phase", truth.phi, 3, 0);
    expectWithin(r, "grain.spiral", truth.g1, 3, 0);
    EXPECT_GE(r.outliers, gross * 9 / 10) << "most gross outliers rejected";
    EXPECT_LE(r.outliers, gross + 8) << "few good points rejected";
    EXPECT_NEAR(r.rms, 0.01, 0.0015);
}

TEST(Fit, WavySpiralFromAnUnevenProfile) {
    const Truth truth;
    const Profile p = slopeProfile(truth, 800, 200, 0.01, 0.03, true, 2);
    FitOptions o;
    o.model = FitModel::WavySpiral;
    const FitReport r = fitProfile(p, o);
    expectWithin(r, "grain.wavy.amplitude", truth.a, 3, 0.02);
    expectWithin(r, "grain.wavy.wavelength_mm", truth.l, 3, 0.02);
    expectWithin(r, "grain.spiral", truth.g1, 3, 0);
}

TEST(Fit, StartedAnywhereTheFrequencyComesFromThePeriodogram) {
    // Periods from 3 to 60 mm over a 200 mm record: every one found (a fit started from a wrong
    // frequency falls into a local minimum; the periodogram's start does not).
    for (double l : {3.1, 8.0, 15.0, 33.0, 60.0}) {
        Truth truth;
        truth.l = l;
        const Profile p = slopeProfile(truth, 1200, 200, 0.01, 0.0, true, 7);
        FitOptions o;
        o.model = FitModel::WavySpiral;
        const FitReport r = fitProfile(p, o);
        EXPECT_NEAR(r.l, l, 0.02 * l) << "period " << l;
        EXPECT_NEAR(r.a, truth.a, 0.02 * truth.a) << "period " << l;
    }
}

TEST(Fit, ATrendDoesNotHideAWaveOfAFewPeriods) {
    // A wave of 20 mm over a 49 mm record on a slope that drifts by 0.3 over it (a real face's:
    // CN03 E): the periodogram reads the profile less its straight line, so the longest period
    // does not win (without that, 98 mm and the fit refused as longer than the record). The
    // trend is not in the model and its least-squares share lengthens the period: held to 15 %
    // (measured 10 %).
    Truth truth;
    truth.l = 20;
    truth.a = 0.12;
    const double kTrend = 0.3;
    Profile p = slopeProfile(truth, 250, 49, 0.02, 0.0, false, 11);
    for (ProfilePoint& q : p.points) q.value += kTrend * (q.yMm / 49 - 0.5);
    FitOptions o;
    o.model = FitModel::WavySpiral;
    const FitReport r = fitProfile(p, o);
    EXPECT_NEAR(r.l, 20, 3.0);
}

TEST(Fit, OffsetProfileOfATracedFibre) {
    const Truth truth;
    const Profile p = offsetProfile(truth, 600, 150, 0.01, 3);
    FitOptions o;
    o.model = FitModel::WavySpiral;
    const FitReport r = fitProfile(p, o);
    expectWithin(r, "grain.wavy.amplitude", truth.a, 3, 0.02);
    expectWithin(r, "grain.wavy.wavelength_mm", truth.l, 3, 0.02);
    expectWithin(r, "grain.spiral", truth.g1, 3, 0);
}

TEST(Fit, AutoChoosesAndSaysWhy) {
    FitOptions o;
    const FitReport wavy = fitProfile(slopeProfile(Truth{}, 600, 200, 0.01, 0.02, false, 4), o);
    EXPECT_EQ(wavy.model, FitModel::WavySpiral);
    ASSERT_FALSE(wavy.notes.empty());
    EXPECT_NE(wavy.notes.front().find("auto chose wavy+spiral"), std::string::npos) << wavy.notes.front();
    Truth flat;
    flat.a = 0;
    const FitReport spiral = fitProfile(slopeProfile(flat, 600, 200, 0.01, 0.02, false, 5), o);
    EXPECT_EQ(spiral.model, FitModel::Spiral) << spiral.notes.front();
    EXPECT_NEAR(spiral.value("grain.spiral"), 0.02, 0.002);
}

TEST(Fit, OffsetProfileOfPureWavyGrain) {
    // --model wavy on offsets: the constant and the wave, no linear term (and no grain.spiral).
    Truth truth;
    truth.g1 = 0;
    const Profile p = offsetProfile(truth, 400, 120, 0.01, 13);
    FitOptions o;
    o.model = FitModel::Wavy;
    const FitReport r = fitProfile(p, o);
    ASSERT_EQ(r.params.size(), 3u);
    expectWithin(r, "grain.wavy.amplitude", truth.a, 3, 0.02);
    expectWithin(r, "grain.wavy.wavelength_mm", truth.l, 3, 0.02);
    EXPECT_EQ(r.g1, 0.0);
    EXPECT_NEAR(r.c, 1.5, 0.01);  // σ/√400 = 5e-4 and the wave's correlation with it: 20σ
}

TEST(Fit, AutoDoesNotFitWavesToNoise) {
    // The periodogram's false-alarm probability is calibrated: over 200 series of pure noise
    // (300 even points), the fraction below 0.05 is 0.05 in expectation (10 of 200, binomial
    // σ 3.1); [2, 20] allows for the formula's approximations (independent frequencies).
    int below = 0, wavyChosen = 0;
    Truth flat;
    flat.a = 0;
    for (uint64_t seed = 0; seed < 200; ++seed) {
        const Profile p = slopeProfile(flat, 300, 300, 0.01, 0, seed % 2 == 1, 1000 + seed);
        std::vector<double> y, z;
        for (const ProfilePoint& q : p.points) y.push_back(q.yMm), z.push_back(q.value);
        const PeriodogramPeak peak = lombScargle(y, z, {}, 0.5 / 300, 0.5, 8);
        below += peak.falseAlarm < 0.05;
        if (seed < 40) wavyChosen += fitProfile(p, FitOptions{}).model != FitModel::Spiral;
    }
    EXPECT_GE(below, 2);
    EXPECT_LE(below, 20);
    // auto keeps a wavy model only when its peak's false-alarm probability is below 1 %: of 40
    // noise series, expected 0.4 (and AICc must agree too); 3 or more would be a 1-in-100 event.
    EXPECT_LE(wavyChosen, 2);
    // And a real wave just above the noise is still found: A = 0.004 against σ = 0.01, 600 points
    // (power fraction 0.074, false alarm ~1e-7).
    Truth weak;
    weak.a = 0.004;
    const FitReport r = fitProfile(slopeProfile(weak, 600, 200, 0.01, 0, false, 77), FitOptions{});
    EXPECT_NE(r.model, FitModel::Spiral) << r.notes.front();
}

TEST(Fit, CorrelatedResidualsWidenTheErrors) {
    // AR(1) noise, ρ = 0.9 (σ 0.01), as an image's overlapping bands give: least squares alone
    // would claim errors √τ ≈ √19 ≈ 4.4 times too small. Over 40 seeds the RMS of the z-scores
    // (value − truth) / reported error must be near 1: with 40 normal draws its relative spread
    // is 1/√80 ≈ 0.11, and τ's truncation at ρ_k < 0.05 underestimates τ by ~5 %: [0.7, 1.4].
    const Truth truth;
    double zA = 0, zL = 0, tauSum = 0;
    const int seeds = 40;
    for (int seed = 0; seed < seeds; ++seed) {
        std::mt19937_64 rng(500 + seed);
        std::normal_distribution<double> innovation(0, 0.01 * std::sqrt(1 - 0.81));
        Profile p;
        p.source = "ar1";
        double e = std::normal_distribution<double>(0, 0.01)(rng);
        for (int i = 0; i < 600; ++i) {
            const double y = 240.0 * i / 599;
            e = 0.9 * e + innovation(rng);
            p.points.push_back({y, truth.slope(y) + e});
        }
        FitOptions o;
        o.model = FitModel::WavySpiral;
        const FitReport r = fitProfile(p, o);
        for (const FitParameter& q : r.params) {
            if (q.key == "grain.wavy.amplitude") zA += std::pow((q.value - truth.a) / q.stdError, 2);
            if (q.key == "grain.wavy.wavelength_mm") zL += std::pow((q.value - truth.l) / q.stdError, 2);
        }
        tauSum += r.correlation;
    }
    EXPECT_NEAR(tauSum / seeds, 19, 4) << "τ of AR(1) with ρ = 0.9 is (1 + ρ)/(1 − ρ) = 19";
    EXPECT_GT(std::sqrt(zA / seeds), 0.7);
    EXPECT_LT(std::sqrt(zA / seeds), 1.4);
    EXPECT_GT(std::sqrt(zL / seeds), 0.7);
    EXPECT_LT(std::sqrt(zL / seeds), 1.4);
}

TEST(Fit, ARecordShorterThanAPeriodIsReportedNotGuessed) {
    const Truth truth;  // L = 23.7 mm
    const Profile p = slopeProfile(truth, 200, 15, 0.005, 0.0, false, 6);
    FitOptions o;
    o.model = FitModel::WavySpiral;
    try {
        fitProfile(p, o);
        FAIL() << "a 15 mm record of a 23.7 mm period must not give a confident period";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("period cannot be determined"), std::string::npos) << e.what();
    }
    // auto leaves the wavy models out and says so.
    const FitReport r = fitProfile(p, FitOptions{});
    EXPECT_EQ(r.model, FitModel::Spiral);
    bool said = false;
    for (const std::string& n : r.notes) said |= n.find("left out wavy") != std::string::npos;
    EXPECT_TRUE(said);
}

TEST(Fit, InterlockedFromProfilesAtSeveralRadii) {
    // Profiles at growth times 1..24 years: G = g1 + g1'·t + B sin(2πt/P + ψ).
    const double g1 = 0.01, g1t = 0.001, b = 0.08, period = 7.0, psi = 0.9;
    std::mt19937_64 rng(8);
    std::normal_distribution<double> noise(0, 0.01);
    Profile p;
    p.source = "radii";
    for (int t = 1; t <= 24; ++t)
        for (int i = 0; i < 40; ++i) {
            ProfilePoint q{200.0 * i / 39, g1 + g1t * t + b * std::sin(kTwoPi * t / period + psi) + noise(rng)};
            q.tYears = t;
            p.points.push_back(q);
        }
    FitOptions o;
    o.model = FitModel::Interlocked;
    const FitReport r = fitProfile(p, o);
    expectWithin(r, "grain.interlocked.amplitude", b, 3, 0.05);
    expectWithin(r, "grain.interlocked.period_years", period, 3, 0.05);
    expectWithin(r, "grain.spiral_per_year", g1t, 3, 0);
    EXPECT_EQ(fitProfile(p, FitOptions{}).model, FitModel::Interlocked) << "auto finds it too";
}

TEST(Fit, TooFewPointsAndOneHeightAreRefused) {
    Profile p;
    p.source = "tiny.csv";
    p.points = {{0, 0.1}, {1, 0.2}, {2, 0.1}};
    FitOptions o;
    o.model = FitModel::WavySpiral;
    EXPECT_THROW(fitProfile(p, o), InputError);
    p.points = {{5, 0.1}, {5, 0.2}, {5, 0.1}, {5, 0.3}, {5, 0.1}, {5, 0.2}};
    try {
        fitProfile(p, FitOptions{});
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("one y"), std::string::npos) << e.what();
    }
}

TEST(Fit, EveryResidualPassesCeresGradientChecker) {
    // Automatic derivatives against Ceres' numeric ones (Ridders' extrapolation) at random
    // parameters, to a relative 1e-7. Ridders starts from a step of 1e-4 of each parameter:
    // Ceres' default 1e-2 spans a sizeable part of a period where y/L is large, and its
    // extrapolation then settles on a wrong slope.
    test::PointSampler ps(9);
    ceres::NumericDiffOptions numeric;
    numeric.ridders_relative_initial_step_size = 1e-4;
    for (int i = 0; i < 50; ++i) {
        std::unique_ptr<ceres::CostFunction> slope(
            fit::SlopeResidual::create(ps.uniform(0, 300), ps.uniform(0, 40), ps.uniform(-0.3, 0.3), 1.3));
        double spiral[2] = {ps.uniform(-0.1, 0.1), ps.uniform(-0.01, 0.01)};
        double wavy[3] = {ps.uniform(0, 0.3), ps.uniform(5, 60), ps.uniform(-3, 3)};
        double inter[3] = {ps.uniform(0, 0.2), ps.uniform(2, 20), ps.uniform(-3, 3)};
        ceres::GradientChecker checkSlope(slope.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), numeric);
        ceres::GradientChecker::ProbeResults results;
        std::vector<double*> blocks = {spiral, wavy, inter};
        EXPECT_TRUE(checkSlope.Probe(blocks.data(), 1e-7, &results)) << results.error_log;
        std::unique_ptr<ceres::CostFunction> offset(
            fit::OffsetResidual::create(ps.uniform(0, 300), ps.uniform(-5, 5), 0.7));
        double linear[2] = {ps.uniform(-2, 2), ps.uniform(-0.1, 0.1)};
        ceres::GradientChecker checkOffset(offset.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), numeric);
        std::vector<double*> oblocks = {linear, wavy};
        EXPECT_TRUE(checkOffset.Probe(oblocks.data(), 1e-7, &results)) << results.error_log;
    }
}

std::string csvError(const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() / "xylo_test_profile.csv";
    std::ofstream(path) << text;
    try {
        readProfileCsv(path.string());
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Fit, BadProfilesNameTheLineAndColumn) {
    EXPECT_NE(csvError("y_mm\n1\n").find("exactly one of the columns angle_deg"), std::string::npos);
    EXPECT_NE(csvError("angle_deg\n1\n").find("missing column y_mm"), std::string::npos);
    EXPECT_NE(csvError("y_mm, angel_deg\n1, 2\n").find("did you mean angle_deg"), std::string::npos);
    const std::string nonNumeric = csvError("# a comment\ny_mm, angle_deg\n0, 1\n1, two\n");
    EXPECT_NE(nonNumeric.find(":4: column angle_deg: expected a number, got \"two\""), std::string::npos) << nonNumeric;
    EXPECT_NE(csvError("y_mm, angle_deg\n0, 1\nnan, 2\n").find(":3: column y_mm: expected a finite number"),
              std::string::npos);
    EXPECT_NE(csvError("y_mm, angle_deg\n0, 1, 3\n").find(":2: expected 2 values"), std::string::npos);
    EXPECT_NE(csvError("y_mm, angle_deg, r_mm\n0, 1, 3\n").find("readProfileCsv ringWidthMm"), std::string::npos);
    EXPECT_NE(csvError("y_mm, angle_deg, weight\n0, 1, -3\n").find("weight: expected a number > 0"), std::string::npos);
}

TEST(Fit, TheTomlFragmentPatchesAConfig) {
    const Truth truth;
    FitOptions o;
    o.model = FitModel::WavySpiral;
    Profile p = slopeProfile(truth, 600, 200, 0.01, 0.0, false, 10);
    p.source = "board.csv";
    const FitReport r = fitProfile(p, o);
    const auto dir = std::filesystem::temp_directory_path() / "xylo_test_fitpatch";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "log.toml") << "xylo = 1\n[grain.wavy]\namplitude = 0.9\nwavelength_mm = 5\n";
    std::ofstream(dir / "fit.toml") << fitToToml(r, p);
    ConfigSources src;
    src.path = (dir / "log.toml").string();
    src.patches = {(dir / "fit.toml").string()};
    const LogConfig c = loadConfig(src).config;
    EXPECT_NEAR(c.grain.wavy.amplitude, r.a, 1e-9);
    EXPECT_NEAR(c.grain.wavy.wavelengthMm, r.l, 1e-9);
    EXPECT_NEAR(c.grain.spiral, r.g1, 1e-9);
    std::filesystem::remove_all(dir);
}

TEST(Fit, TheFragmentHoldsTheOtherTermsAtZeroAndStaysInTheConfigsRange) {
    // A wavy fit patched over a log with spiral and interlocked grain: the bake gets the
    // measured grain only.
    Truth truth;
    truth.g1 = 0;
    Profile p = slopeProfile(truth, 400, 200, 0.01, 0.0, false, 12);
    p.source = "board.csv";
    FitOptions o;
    o.model = FitModel::Wavy;
    const auto dir = std::filesystem::temp_directory_path() / "xylo_test_fitzero";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "log.toml") << "xylo = 1\n[grain]\nspiral = 0.03\nspiral_per_year = 0.001\n"
                                       "[grain.interlocked]\namplitude = 0.1\nperiod_years = 6\n";
    std::ofstream(dir / "fit.toml") << fitToToml(fitProfile(p, o), p);
    ConfigSources src;
    src.path = (dir / "log.toml").string();
    src.patches = {(dir / "fit.toml").string()};
    const LogConfig c = loadConfig(src).config;
    EXPECT_EQ(c.grain.spiral, 0.0);
    EXPECT_EQ(c.grain.interlocked.amplitude, 0.0);
    EXPECT_NEAR(c.grain.wavy.amplitude, truth.a, 0.02 * truth.a);
    std::filesystem::remove_all(dir);
    // A slope of 6 is a measurement in the wrong units, not a grain a log config takes (|G| <= 5).
    Profile steep;
    steep.source = "steep.csv";
    for (int i = 0; i < 50; ++i) steep.points.push_back({double(i), 6.0 + 0.01 * (i % 3)});
    o.model = FitModel::Spiral;
    EXPECT_THROW(fitToToml(fitProfile(steep, o), steep), InputError);
}

TEST(Fit, OnlyTheWeightsRatiosAndTheDataNotTheirOriginMatter) {
    const Truth truth;
    const Profile p = slopeProfile(truth, 500, 200, 0.01, 0.02, true, 21);
    FitOptions o;
    o.model = FitModel::WavySpiral;
    const FitReport ref = fitProfile(p, o);
    // Every weight scaled by 1e-20 or 1e20: the same fit (rounding aside).
    for (double scale : {1e-20, 1e20}) {
        Profile q = p;
        for (ProfilePoint& point : q.points) point.weight *= scale;
        const FitReport r = fitProfile(q, o);
        for (size_t i = 0; i < ref.params.size(); ++i) {
            EXPECT_NEAR(r.params[i].value, ref.params[i].value, 1e-9 * (1 + std::fabs(ref.params[i].value)))
                << ref.params[i].key << " with weights × " << scale;
            EXPECT_NEAR(r.params[i].stdError, ref.params[i].stdError, 1e-6 * ref.params[i].stdError);
        }
    }
    // The same board measured 1 km up the tree (y + 1e6 mm): A, L alike; the phase at y = 0,
    // φ − 2π·1e6/L, whose error includes L's lever arm 2π·1e6/L² ≈ 1.1e4 · σL — tens of radians,
    // so it is reported as undetermined (an error above π).
    Profile far = p;
    for (ProfilePoint& point : far.points) point.yMm += 1e6;
    const FitReport r = fitProfile(far, o);
    EXPECT_NEAR(r.a, ref.a, 1e-6);
    EXPECT_NEAR(r.l, ref.l, 1e-6);
    const double shifted = ref.phi - kTwoPi * 1e6 / ref.l;
    EXPECT_NEAR(std::remainder(r.phi - shifted, kTwoPi), 0, 0.01);
    double sigmaL = 0, sigmaPhi = 0;
    for (const FitParameter& q : r.params) {
        if (q.key == "grain.wavy.wavelength_mm") sigmaL = q.stdError;
        if (q.key == "grain.wavy.phase") sigmaPhi = q.stdError;
    }
    ASSERT_GT(kTwoPi * 1e6 / (r.l * r.l) * sigmaL, kPi) << "the lever arm alone exceeds π";
    EXPECT_TRUE(std::isnan(sigmaPhi)) << sigmaPhi;
    // 100 mm up (y + 100): the lever arm is small, the phase's error finite and at least it.
    Profile near = p;
    for (ProfilePoint& point : near.points) point.yMm += 100;
    const FitReport rn = fitProfile(near, o);
    for (const FitParameter& q : rn.params) {
        if (q.key == "grain.wavy.wavelength_mm") sigmaL = q.stdError;
        if (q.key == "grain.wavy.phase") sigmaPhi = q.stdError;
    }
    ASSERT_TRUE(std::isfinite(sigmaPhi));
    EXPECT_GT(sigmaPhi, 0.9 * kTwoPi * 200 / (rn.l * rn.l) * sigmaL);
}

TEST(Fit, OffsetProfilesWithGrowthTimesHaveNoTrendTerm) {
    // t_years on an offset profile do not add a spiral trend (the offset model has none): the
    // errors stay on their own keys, as without t.
    const Profile p = offsetProfile(Truth{}, 400, 150, 0.01, 31);
    Profile withT = p;
    for (size_t i = 0; i < withT.points.size(); ++i) withT.points[i].tYears = static_cast<double>(i % 4);
    FitOptions o;
    o.model = FitModel::WavySpiral;
    const FitReport a = fitProfile(p, o), b = fitProfile(withT, o);
    ASSERT_EQ(a.params.size(), b.params.size());
    for (size_t i = 0; i < a.params.size(); ++i) {
        EXPECT_EQ(a.params[i].key, b.params[i].key);
        EXPECT_NEAR(b.params[i].stdError, a.params[i].stdError, 1e-9 + 1e-6 * a.params[i].stdError);
    }
}

TEST(Fit, DoubtfulPeriodsAreSaidOrRefused) {
    // An explicit wavy model on pure noise still fits, but says the wave could be noise.
    Truth flat;
    flat.a = 0;
    FitOptions o;
    o.model = FitModel::WavySpiral;
    const FitReport r = fitProfile(slopeProfile(flat, 400, 400, 0.01, 0, false, 41), o);
    bool warned = false;
    for (const std::string& n : r.notes) warned |= n.find("could be noise") != std::string::npos;
    EXPECT_TRUE(warned);
    // Interlocked grain of period 50 years measured over 9 years: refused, not answered.
    Profile p;
    p.source = "short_t";
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0, 0.005);
    for (int t = 1; t <= 10; ++t)
        for (int i = 0; i < 30; ++i) {
            ProfilePoint q{10.0 * i, 0.01 + 0.08 * std::sin(kTwoPi * t / 50.0) + noise(rng)};
            q.tYears = t;
            p.points.push_back(q);
        }
    o.model = FitModel::Interlocked;
    EXPECT_THROW(fitProfile(p, o), InputError);
    // Constant values have no wave.
    Profile c;
    c.source = "const";
    for (int i = 0; i < 30; ++i) c.points.push_back({double(i), 0.05});
    o.model = FitModel::Wavy;
    EXPECT_THROW(fitProfile(c, o), InputError);
    EXPECT_EQ(fitProfile(c, FitOptions{}).model, FitModel::Spiral);
}

}  // namespace
}  // namespace xylo
