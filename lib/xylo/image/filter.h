// Separable filters on single-channel float images (row-major, row 0 at the top): Gaussian
// kernels and their derivatives, applied along rows or columns with indices clamped to the
// image. Rows run in parallel; each output value is a fixed-order sum, so the result is the
// same whatever the thread count.
#pragma once

#include <vector>

namespace xylo {

/// The normalised Gaussian of standard deviation `sigma` (pixels) over [−radius, radius];
/// sigma ≤ 0 gives the box of that radius.
std::vector<double> gaussianKernel(double sigma, int radius);
/// Correlation kernel of the first derivative: Σ_m f(x + m)·k[m] = d/dx of the smoothed f.
std::vector<double> gaussianDerivativeKernel(double sigma, int radius);
/// Correlation kernel of the second derivative: Σ_m f(x + m)·k[m] = d²/dx² of the smoothed f.
std::vector<double> gaussianSecondDerivativeKernel(double sigma, int radius);

/// out(col) = Σ_m in(col + m)·k[m], indices clamped to the image. `out` must hold w·h values.
void filterRows(const std::vector<float>& in, std::vector<float>& out, int w, int h, const std::vector<double>& k);
/// out(row) = Σ_m in(row + m)·k[m], clamped.
void filterCols(const std::vector<float>& in, std::vector<float>& out, int w, int h, const std::vector<double>& k);

/// The image smoothed by a Gaussian of `sigma` pixels (radius 3σ, edges clamped).
std::vector<float> gaussianBlur(const std::vector<float>& in, int w, int h, double sigma);

}  // namespace xylo
