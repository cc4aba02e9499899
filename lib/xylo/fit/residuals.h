// The fit's residuals as templated functors, so Ceres differentiates them automatically.
//
// Slope:  G(y, t) = g1 + g1'·t + A sin(2πy/L + φ) + B sin(2πt/P + ψ)
// Offset: o(y)    = c + g1·y + (A·L/2π)(cos φ − cos(2πy/L + φ))      (∫G dy + c)
// Unused terms are held constant at zero amplitude by the caller.
#pragma once

#include <cmath>

#include <ceres/ceres.h>

namespace xylo::fit {

constexpr double kTwoPiD = 6.283185307179586476925286766559;

/// One slope observation z at (y, t) with √weight sw. Blocks: spiral {g1, g1'}, wavy {A, L, φ},
/// interlocked {B, P, ψ}.
struct SlopeResidual {
    double y, t, z, sw;
    template <typename T>
    bool operator()(const T* spiral, const T* wavy, const T* inter, T* r) const {
        using std::sin;
        const T g = spiral[0] + spiral[1] * t + wavy[0] * sin(kTwoPiD * y / wavy[1] + wavy[2]) +
                    inter[0] * sin(kTwoPiD * t / inter[1] + inter[2]);
        r[0] = sw * (T(z) - g);
        return true;
    }
    static ceres::CostFunction* create(double y, double t, double z, double sw) {
        return new ceres::AutoDiffCostFunction<SlopeResidual, 1, 2, 3, 3>(new SlopeResidual{y, t, z, sw});
    }
};

/// One offset observation o at y with √weight sw. Blocks: linear {c, g1}, wavy {A, L, φ}.
struct OffsetResidual {
    double y, o, sw;
    template <typename T>
    bool operator()(const T* linear, const T* wavy, T* r) const {
        using std::cos;
        const T wave = wavy[0] * wavy[1] / kTwoPiD * (cos(wavy[2]) - cos(kTwoPiD * y / wavy[1] + wavy[2]));
        r[0] = sw * (T(o) - (linear[0] + linear[1] * y + wave));
        return true;
    }
    static ceres::CostFunction* create(double y, double o, double sw) {
        return new ceres::AutoDiffCostFunction<OffsetResidual, 1, 2, 3>(new OffsetResidual{y, o, sw});
    }
};

}  // namespace xylo::fit
