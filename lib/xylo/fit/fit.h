// Fitting grain parameters to a measured profile with Ceres: spiral, wavy, wavy + spiral, and
// interlocked (with growth times), started from a periodogram, robust to outliers, with standard
// errors. Its reports (the TOML a bake can merge, a summary, a plot) are in report.h.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "xylo/fit/profile.h"

namespace xylo {

enum class FitModel { Spiral, Wavy, WavySpiral, Interlocked, Auto };
const char* fitModelName(FitModel m);
std::optional<FitModel> fitModelFromName(const std::string& name);

/// The robust loss of the fit's residuals: Huber's, Cauchy's, or none (plain least squares).
enum class FitLoss { Huber, Cauchy, None };
const char* fitLossName(FitLoss loss);  ///< "huber", "cauchy", "none"
std::optional<FitLoss> fitLossFromName(const std::string& name);

struct FitOptions {
    FitModel model = FitModel::Auto;
    FitLoss loss = FitLoss::Huber;
    double outlierSigma = 4.0;   ///< residuals beyond this many robust σ are rejected
};

struct FitParameter {
    std::string key;     ///< the config key, e.g. "grain.wavy.amplitude"
    double value = 0, stdError = 0;
};

struct FitReport {
    FitModel model = FitModel::Spiral;   ///< the model fitted (auto's choice)
    ProfileKind kind = ProfileKind::Slope;
    std::vector<FitParameter> params;
    double rms = 0;          ///< RMS residual of the inliers (slope, or mm for offsets)
    int used = 0, outliers = 0;
    double aicc = 0;         ///< corrected Akaike information criterion of the inliers
    /// The residuals' correlation time τ along (t, y), in points (1: independent). The standard
    /// errors are Ceres' covariance scaled by the residual variance and by τ, so correlated
    /// residuals (an image's bands, grain the model does not describe) do not look precise.
    double correlation = 1;
    double recordMm = 0;     ///< the y span of the data
    std::vector<bool> inlier;        ///< per profile point
    std::vector<std::string> notes;  ///< what auto compared, warnings
    // The model's values: spiral g1, g1'; wavy A, L, φ; interlocked B, P, ψ; offset constant c.
    double g1 = 0, g1PerYear = 0, a = 0, l = 1, phi = 0, b = 0, p = 1, psi = 0, c = 0;
    /// The model at (y, t): a slope, or an offset in mm.
    double predict(double yMm, double tYears = 0) const;
    double value(const std::string& key) const;
};

/// Residuals whose correlation time τ is at least this many points are treated as correlated:
/// the errors are widened (Newey–West) and auto's criterion becomes QAICc. Below it (white noise
/// gives τ ≈ 1 ± 0.2 at a few hundred points) least squares' errors stand.
inline constexpr double kCorrelatedResiduals = 1.5;

/// Fits the profile. Throws InputError for too few points, all points at one y (or, for the
/// interlocked model, one growth time), or a record shorter than about one period of the wavy
/// grain it asks for (the period cannot be determined: a confident wrong answer is refused).
FitReport fitProfile(const Profile& profile, const FitOptions& options);

}  // namespace xylo
