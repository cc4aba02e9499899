// Smooth interpolation kernels shared by the model's tables and noises.
#pragma once

#include <algorithm>

namespace xylo {

/// Cubic smoothstep s(u) = 3u² − 2u³ on [0, 1]: C¹, no overshoot, s'(0) = s'(1) = 0.
inline constexpr double smoothstep(double u) { return u * u * (3.0 - 2.0 * u); }
inline constexpr double smoothstepDerivative(double u) { return 6.0 * u * (1.0 - u); }
/// ∫₀ᵘ s(v) dv = u³ − u⁴/2.
inline constexpr double smoothstepIntegral(double u) { return u * u * u * (1.0 - 0.5 * u); }

/// Smoothstep of x clamped to [0, 1].
inline double smoothstepClamped(double x) { return smoothstep(std::clamp(x, 0.0, 1.0)); }

/// A cubic on [0, 1] and its derivative with respect to u.
struct Hermite {
    double value, derivative;
};

/// The cubic Hermite interpolant between values p0, p1 with slopes m0, m1 (per unit u), in
/// power form c0 + c1·u + c2·u² + c3·u³: set up once per interval, then each evaluation is a
/// Horner chain (value and derivative in 10 operations instead of the basis functions' 30).
struct HermiteCubic {
    double c0 = 0, c1 = 0, c2 = 0, c3 = 0;
    double d2 = 0, d3 = 0;  ///< 2·c2 and 3·c3, the derivative's coefficients

    static constexpr HermiteCubic of(double p0, double m0, double p1, double m1) {
        const double c2 = 3 * (p1 - p0) - 2 * m0 - m1, c3 = 2 * (p0 - p1) + m0 + m1;
        return {p0, m0, c2, c3, 2 * c2, 3 * c3};
    }
    constexpr Hermite at(double u) const { return {c0 + u * (c1 + u * (c2 + u * c3)), c1 + u * (d2 + u * d3)}; }
};

}  // namespace xylo
