// Lomb–Scargle with a floating mean, on binned data for long records.
#include "xylo/fit/periodogram.h"

#include <algorithm>
#include <cmath>

#include "xylo/core/vec.h"

namespace xylo {

PeriodogramPeak lombScargle(const std::vector<double>& xIn, const std::vector<double>& vIn,
                            const std::vector<double>& wIn, double fMin, double fMax, int oversample) {
    PeriodogramPeak best;
    if (xIn.size() < 3 || !(fMax > fMin) || !(fMin > 0)) return best;
    std::vector<double> x = xIn, v = vIn, w = wIn.empty() ? std::vector<double>(xIn.size(), 1.0) : wIn;
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    const double x0 = *lo, span = *hi - *lo;
    constexpr size_t kBins = 1024;
    if (x.size() > kBins) {
        // Weighted means per bin of x.
        std::vector<double> sx(kBins), sv(kBins), sw(kBins);
        for (size_t i = 0; i < x.size(); ++i) {
            const size_t b = std::min(kBins - 1, static_cast<size_t>((x[i] - x0) / span * kBins));
            sx[b] += w[i] * x[i];
            sv[b] += w[i] * v[i];
            sw[b] += w[i];
        }
        x.clear(), v.clear(), w.clear();
        for (size_t b = 0; b < kBins; ++b)
            if (sw[b] > 0) x.push_back(sx[b] / sw[b]), v.push_back(sv[b] / sw[b]), w.push_back(sw[b]);
        fMax = std::min(fMax, 0.5 * kBins / span);
    }
    if (!(fMax > fMin)) return best;
    const size_t n = x.size();
    double sw = 0, mean = 0;
    for (size_t i = 0; i < n; ++i) sw += w[i], mean += w[i] * v[i];
    mean /= sw;
    double variance = 0;
    std::vector<double> d(n), dev(n);
    for (size_t i = 0; i < n; ++i) {
        d[i] = x[i] - x0;
        dev[i] = v[i] - mean;
        variance += w[i] * dev[i] * dev[i];
    }
    if (!(variance > 0)) return best;
    const double df = 1.0 / (oversample * span);
    const size_t steps = std::min<size_t>(1u << 16, static_cast<size_t>(std::ceil((fMax - fMin) / df)) + 1);
    const double dOmega = steps > 1 ? kTwoPi * (fMax - fMin) / (steps - 1) : 0.0;
    // cos/sin of ω·d_i and 2ω·d_i for every point, advanced by rotation from one frequency to
    // the next and recomputed exactly every 128 steps (the rotation's rounding drifts slowly).
    std::vector<double> c1(n), s1(n), c2(n), s2(n), rc(n), rs(n), rc2(n), rs2(n);
    for (size_t i = 0; i < n; ++i) {
        rc[i] = std::cos(dOmega * d[i]), rs[i] = std::sin(dOmega * d[i]);
        rc2[i] = rc[i] * rc[i] - rs[i] * rs[i], rs2[i] = 2 * rs[i] * rc[i];
    }
    for (size_t k = 0; k < steps; ++k) {
        const double omega = kTwoPi * fMin + dOmega * static_cast<double>(k);
        if (k % 128 == 0) {
            for (size_t i = 0; i < n; ++i) {
                c1[i] = std::cos(omega * d[i]), s1[i] = std::sin(omega * d[i]);
                c2[i] = std::cos(2 * omega * d[i]), s2[i] = std::sin(2 * omega * d[i]);
            }
        }
        // τ makes the sine and cosine terms orthogonal (Lomb 1976, Scargle 1982).
        double ss2 = 0, sc2 = 0;
        for (size_t i = 0; i < n; ++i) ss2 += w[i] * s2[i], sc2 += w[i] * c2[i];
        const double phase = 0.5 * std::atan2(ss2, sc2);  // ω·τ
        const double cp = std::cos(phase), sp = std::sin(phase);
        double yc = 0, ys = 0, cc = 0, ss = 0;
        for (size_t i = 0; i < n; ++i) {
            const double c = c1[i] * cp + s1[i] * sp, s = s1[i] * cp - c1[i] * sp;  // of ω(d − τ)
            yc += w[i] * dev[i] * c;
            ys += w[i] * dev[i] * s;
            cc += w[i] * c * c;
            ss += w[i] * s * s;
        }
        const double power = ((cc > 0 ? yc * yc / cc : 0) + (ss > 0 ? ys * ys / ss : 0)) / variance;
        if (power > best.power) {
            best.power = power;
            best.frequency = omega / kTwoPi;
            best.atLowEdge = k == 0;
        }
        for (size_t i = 0; i < n; ++i) {
            const double a = c1[i] * rc[i] - s1[i] * rs[i], b = s1[i] * rc[i] + c1[i] * rs[i];
            c1[i] = a, s1[i] = b;
            const double a2 = c2[i] * rc2[i] - s2[i] * rs2[i], b2 = s2[i] * rc2[i] + c2[i] * rs2[i];
            c2[i] = a2, s2[i] = b2;
        }
    }
    if (n > 3) {
        const double m = std::max(1.0, 2.5 * span * (fMax - fMin));
        const double single = std::exp(0.5 * (static_cast<double>(n) - 3) * std::log1p(-std::min(best.power, 1.0)));
        best.falseAlarm = single >= 1 ? 1.0 : -std::expm1(m * std::log1p(-single));
    }
    return best;
}

}  // namespace xylo
