// What a fit says: the TOML fragment of the config's own keys a bake merges (`xylo bake --patch
// FIT.toml`), a few lines of summary, and the picture of points, curve and residuals.
#pragma once

#include <string>
#include <vector>

#include "xylo/fit/fit.h"
#include "xylo/plot/chart.h"

namespace xylo {

/// The fit as a TOML fragment of the config's own keys, with the errors in comments; `method`
/// (e.g. "tangential face, structure tensor") goes into the first comment. Throws InputError
/// when a fitted value is one a config refuses (e.g. |spiral| > 5: the units or sign are wrong).
std::string fitToToml(const FitReport& report, const Profile& profile, const std::string& method = "");

/// A few lines describing the fit (model, parameters ± errors, RMS, points, auto's choice).
std::vector<std::string> fitSummary(const FitReport& report);

/// The fit's picture: inliers and outliers at their y (their growth time for the interlocked
/// model), the model drawn densely (2001 points across the data; along y at the points' mean
/// growth time), each inlier's residual, the summary as notes; titled with the model, the
/// profile's file and `method`.
FitPlot fitPlot(const FitReport& report, const Profile& profile, const std::string& method);

}  // namespace xylo
