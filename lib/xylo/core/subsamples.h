// The fixed subsample pattern of a footprint: sample s sits at Σ_k a[k][s]·halfAxis[k].
#pragma once

#include "xylo/core/simd.h"

namespace xylo {

inline constexpr int kMaxSubsamples = 256;

/// Coefficients in [−1, 1] of each subsample along the footprint's three half-axes, stored
/// axis by axis (so loops over samples vectorise) and padded with zeros to an even count.
struct SubsamplePattern {
    int n = 0;  ///< samples (0: a point sample)
    alignas(16) double a[3][kMaxSubsamples];
};

/// Offsets of the n samples along one linear function whose values on the three half-axes
/// are v[0..2]: out[s] = Σ_k a[k][s]·v[k]; writes an even number of entries.
inline void projectSubsamples(const SubsamplePattern& p, const double v[3], double* out) {
    // Two samples at a time, each lane the scalar (a0·v0 + a1·v1) + a2·v2.
    const simd::D2 v0 = simd::splat(v[0]), v1 = simd::splat(v[1]), v2 = simd::splat(v[2]);
    for (int s = 0; s < p.n; s += 2)
        simd::store(out + s, simd::add(simd::add(simd::mul(simd::load(&p.a[0][s]), v0), simd::mul(simd::load(&p.a[1][s]), v1)),
                                       simd::mul(simd::load(&p.a[2][s]), v2)));
}

}  // namespace xylo
