#include "xylo/image/filter.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace xylo {

std::vector<double> gaussianKernel(double sigma, int radius) {
    std::vector<double> k(2 * radius + 1);
    double sum = 0;
    for (int m = -radius; m <= radius; ++m) sum += k[m + radius] = sigma > 0 ? std::exp(-0.5 * m * m / (sigma * sigma)) : 1;
    for (double& w : k) w /= sum;
    return k;
}

std::vector<double> gaussianDerivativeKernel(double sigma, int radius) {
    std::vector<double> k = gaussianKernel(sigma, radius);
    for (int m = -radius; m <= radius; ++m) k[m + radius] *= m / (sigma * sigma);
    return k;
}

void filterRows(const std::vector<float>& in, std::vector<float>& out, int w, int h, const std::vector<double>& k) {
    const int r = static_cast<int>(k.size() / 2);
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int row = rows.begin(); row != rows.end(); ++row) {
            const float* src = in.data() + static_cast<size_t>(row) * w;
            float* dst = out.data() + static_cast<size_t>(row) * w;
            // Clamped indices near the ends only; the same sum, in the same order, inside.
            auto at = [&](int c) {
                double s = 0;
                for (int m = -r; m <= r; ++m) s += k[m + r] * src[std::clamp(c + m, 0, w - 1)];
                return static_cast<float>(s);
            };
            const int lo = std::min(r, w), hi = std::max(lo, w - r);
            for (int c = 0; c < lo; ++c) dst[c] = at(c);
            for (int c = lo; c < hi; ++c) {
                const float* x = src + c - r;
                double s = 0;
                for (int m = 0; m <= 2 * r; ++m) s += k[m] * x[m];
                dst[c] = static_cast<float>(s);
            }
            for (int c = hi; c < w; ++c) dst[c] = at(c);
        }
    });
}

void filterCols(const std::vector<float>& in, std::vector<float>& out, int w, int h, const std::vector<double>& k) {
    const int r = static_cast<int>(k.size() / 2);
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        std::vector<double> acc(w);
        for (int row = rows.begin(); row != rows.end(); ++row) {
            std::fill(acc.begin(), acc.end(), 0.0);
            for (int m = -r; m <= r; ++m) {
                const float* src = in.data() + static_cast<size_t>(std::clamp(row + m, 0, h - 1)) * w;
                const double km = k[m + r];
                for (int c = 0; c < w; ++c) acc[c] += km * src[c];
            }
            float* dst = out.data() + static_cast<size_t>(row) * w;
            for (int c = 0; c < w; ++c) dst[c] = static_cast<float>(acc[c]);
        }
    });
}

std::vector<double> gaussianSecondDerivativeKernel(double sigma, int radius) {
    std::vector<double> k = gaussianKernel(sigma, radius);
    const double s2 = sigma * sigma;
    double mean = 0;
    for (int m = -radius; m <= radius; ++m) mean += k[m + radius] *= (double(m) * m - s2) / (s2 * s2);
    // The truncated kernel made to sum to zero (a constant has no curvature).
    for (double& w : k) w -= mean / k.size();
    return k;
}

std::vector<float> gaussianBlur(const std::vector<float>& in, int w, int h, double sigma) {
    if (!(sigma > 0)) return in;
    const int r = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
    const std::vector<double> k = gaussianKernel(sigma, r);
    std::vector<float> tmp(in.size()), out(in.size());
    filterRows(in, tmp, w, h, k);
    filterCols(tmp, out, w, h, k);
    return out;
}

}  // namespace xylo
