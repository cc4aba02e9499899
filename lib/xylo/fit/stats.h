// Robust statistics and small linear algebra beneath the fit: medians and robust scales, weighted
// linear least squares, small matrix inverses, and the correlation time of a residual series.
#pragma once

#include <cstddef>
#include <vector>

namespace xylo::fit {

/// The median (the upper one of an even count); 0 for no values.
double median(std::vector<double> values);

/// 1.4826 · median |r|: σ of normal residuals, unmoved by a few gross outliers.
double robustSigma(const std::vector<double>& residuals);

/// Weighted linear least squares Σ w_i (z_i − Σ_a x_a cols[a][i])²: the coefficients x, by the
/// normal equations and Gaussian elimination with partial pivoting (for a few columns); zeros
/// when they are singular.
std::vector<double> linearFit(const std::vector<std::vector<double>>& cols, const std::vector<double>& z,
                              const std::vector<double>& w);

/// Inverts a small symmetric positive definite matrix (p × p, row-major) in place by
/// Gauss–Jordan with partial pivoting; false (m unchanged in meaning) if it is singular to
/// 1e-14 of its largest entry.
bool invertSmall(std::vector<double>& m, size_t p);

/// How many neighbouring values of a series move together: the integrated autocorrelation time
/// τ = 1 + 2 Σ ρ_k, summed while ρ_k stays above 0.05 (and k below a tenth of the values); 1 for
/// independent values, and for fewer than 20. A profile measured in an image (bands overlapping
/// through the smoothing, streaks crossing many bands, grain the model does not describe) gives
/// tens. Least squares assumes 1, so its standard errors are too small by √τ.
double correlationTime(std::vector<double> series);

}  // namespace xylo::fit
