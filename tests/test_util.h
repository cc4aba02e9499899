// Helpers shared by the tests: configs from TOML text, random points inside a log, temporary
// files.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "xylo/config/load.h"
#include "xylo/core/vec.h"

namespace xylo::test {

/// A config from TOML text (the test's own inline file).
inline LogConfig config(const std::string& text) { return parseConfig(text, "test.toml").config; }

/// Pure wavy grain, G = A sin(2πy/L + phase) with A 0.15, L 20 mm, phase 0.4, in a 200-mm log of
/// 30 rings 2.5 mm wide: the slice and face-image tests' log.
inline constexpr const char* kWavyLog = R"(xylo = 1
[log]
length_mm = 200
[rings]
years = 30
width_mm = 2.5
[grain.wavy]
amplitude = 0.15
wavelength_mm = 20
phase = 0.4
)";

/// Every effect of the model on, in one config: the rings' width jitter, juvenile trend,
/// fluctuation, eccentricity and taper; spiral grain and its change, wavy, interlocked and noise
/// grain; the fibre cells' brightness shift (infinite fibres); semi-ring vessels (ring rows and
/// diffuse pores, so every vessel stage). No rays and no knots: a test adds them. A 300-mm log of
/// 30 rings, seed 5. The tests that must see every stage of the field start from it.
inline constexpr const char* kEveryEffect = R"(xylo = 1
seed = 5
[log]
length_mm = 300
[rings]
years = 30
width_mm = 2.5
width_jitter = 0.3
juvenile = 0.5
juvenile_years = 5
fluctuation = 0.2
fluctuation_years = 4
eccentricity = 0.1
taper_mm_per_m = 10
[grain]
spiral = 0.06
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
[fiber]
shift = 0.3
cell_mm = 0.3
[vessels]
kind = "semi-ring"
per_mm = 2
density_per_mm2 = 20
radius_mm = 0.12
radius_sd_mm = 0.03
band = 0.15
latewood_radius_mm = 0.04
latewood_density_per_mm2 = 5
)";

/// kEveryEffect with `sets` applied as --set applies them ("log.length_mm=40"), validated.
inline LogConfig everyEffect(const std::vector<std::string>& sets = {}) {
    std::vector<Override> overrides;
    for (const std::string& s : sets) overrides.push_back(parseSetOption(s));
    return parseConfig(kEveryEffect, "every-effect.toml", overrides).config;
}

/// A fresh folder in the system's temporary folder, unique to this process and test (or `name`),
/// removed with everything in it when the test ends — kept, and where said, when the test failed
/// or XYLO_KEEP_TEST_FILES is set, for a person to look at.
class TempDir {
public:
    TempDir() : TempDir(currentTestName()) {}
    explicit TempDir(const std::string& name)
        : mPath(std::filesystem::temp_directory_path() / ("xylo_test_" + std::to_string(getpid()) + "_" + name)) {
        std::filesystem::remove_all(mPath);
        std::filesystem::create_directories(mPath);
    }
    ~TempDir() {
        if (::testing::Test::HasFailure() || std::getenv("XYLO_KEEP_TEST_FILES")) {
            std::printf("test files kept in %s\n", mPath.string().c_str());
            return;
        }
        std::error_code ec;
        std::filesystem::remove_all(mPath, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return mPath; }
    std::string file(const std::string& name) const { return (mPath / name).string(); }
    std::string operator/(const std::string& name) const { return file(name); }
    /// How many files and folders it holds.
    size_t entries() const {
        return static_cast<size_t>(std::distance(std::filesystem::directory_iterator(mPath), std::filesystem::directory_iterator()));
    }

private:
    static std::string currentTestName() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        return info ? std::string(info->test_suite_name()) + "_" + info->name() : "no_test";
    }
    std::filesystem::path mPath;
};

/// A file path in the system's temporary folder, unique to this process, removed when the
/// test ends (with everything in it, when a test made it a folder).
class TempPath {
public:
    explicit TempPath(const std::string& name)
        : mPath((std::filesystem::temp_directory_path() / ("xylo_test_" + std::to_string(getpid()) + "_" + name))
                    .string()) {}
    ~TempPath() {
        std::error_code ec;
        std::filesystem::remove_all(mPath, ec);
    }
    TempPath(const TempPath&) = delete;
    TempPath& operator=(const TempPath&) = delete;
    const std::string& path() const { return mPath; }

private:
    std::string mPath;
};

/// Uniform points in a cylinder of radius [rMin, rMax] and height [yMin, yMax], deterministic.
struct PointSampler {
    std::mt19937_64 rng;
    explicit PointSampler(uint64_t seed) : rng(seed) {}
    double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
    Vec3d inCylinder(double rMin, double rMax, double yMin, double yMax) {
        const double r = std::sqrt(uniform(rMin * rMin, rMax * rMax));
        const double th = uniform(0, kTwoPi);
        return {r * std::cos(th), uniform(yMin, yMax), r * std::sin(th)};
    }
};

/// θ̂ and r̂ at a point of the log frame (docs/model.md "Frame, units and signs": θ from +x toward +z).
inline Vec3d thetaHat(const Vec3d& p) {
    const double th = std::atan2(p.z, p.x);
    return {-std::sin(th), 0, std::cos(th)};
}
inline Vec3d rHat(const Vec3d& p) {
    const double th = std::atan2(p.z, p.x);
    return {std::cos(th), 0, std::sin(th)};
}

}  // namespace xylo::test
