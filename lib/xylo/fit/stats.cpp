// Medians, robust scales, small least squares and inverses, correlation times.
#include "xylo/fit/stats.h"

#include <algorithm>
#include <cmath>

namespace xylo::fit {

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    const size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + m, v.end());
    return v[m];
}

double robustSigma(const std::vector<double>& r) {
    std::vector<double> a(r.size());
    for (size_t i = 0; i < r.size(); ++i) a[i] = std::fabs(r[i]);
    return 1.4826 * median(a);
}

std::vector<double> linearFit(const std::vector<std::vector<double>>& cols, const std::vector<double>& z,
                              const std::vector<double>& w) {
    const size_t k = cols.size(), n = z.size();
    std::vector<double> m(k * k, 0.0), rhs(k, 0.0);
    for (size_t i = 0; i < n; ++i)
        for (size_t a = 0; a < k; ++a) {
            rhs[a] += w[i] * cols[a][i] * z[i];
            for (size_t b = 0; b < k; ++b) m[a * k + b] += w[i] * cols[a][i] * cols[b][i];
        }
    // Gaussian elimination with partial pivoting (k <= 4).
    std::vector<double> x(k, 0.0);
    for (size_t c = 0; c < k; ++c) {
        size_t piv = c;
        for (size_t r = c + 1; r < k; ++r)
            if (std::fabs(m[r * k + c]) > std::fabs(m[piv * k + c])) piv = r;
        if (std::fabs(m[piv * k + c]) < 1e-300) return x;
        for (size_t j = 0; j < k; ++j) std::swap(m[c * k + j], m[piv * k + j]);
        std::swap(rhs[c], rhs[piv]);
        for (size_t r = c + 1; r < k; ++r) {
            const double f = m[r * k + c] / m[c * k + c];
            for (size_t j = c; j < k; ++j) m[r * k + j] -= f * m[c * k + j];
            rhs[r] -= f * rhs[c];
        }
    }
    for (size_t c = k; c-- > 0;) {
        double s = rhs[c];
        for (size_t j = c + 1; j < k; ++j) s -= m[c * k + j] * x[j];
        x[c] = s / m[c * k + c];
    }
    return x;
}

bool invertSmall(std::vector<double>& m, size_t p) {
    std::vector<double> inv(p * p, 0.0);
    for (size_t i = 0; i < p; ++i) inv[i * p + i] = 1;
    double scale = 0;
    for (double v : m) scale = std::max(scale, std::fabs(v));
    for (size_t c = 0; c < p; ++c) {
        size_t piv = c;
        for (size_t r = c + 1; r < p; ++r)
            if (std::fabs(m[r * p + c]) > std::fabs(m[piv * p + c])) piv = r;
        if (!(std::fabs(m[piv * p + c]) > 1e-14 * scale)) return false;
        for (size_t j = 0; j < p; ++j) std::swap(m[c * p + j], m[piv * p + j]), std::swap(inv[c * p + j], inv[piv * p + j]);
        const double d = m[c * p + c];
        for (size_t j = 0; j < p; ++j) m[c * p + j] /= d, inv[c * p + j] /= d;
        for (size_t r = 0; r < p; ++r) {
            if (r == c) continue;
            const double f = m[r * p + c];
            for (size_t j = 0; j < p; ++j) m[r * p + j] -= f * m[c * p + j], inv[r * p + j] -= f * inv[c * p + j];
        }
    }
    m = inv;
    return true;
}

double correlationTime(std::vector<double> e) {
    const size_t n = e.size();
    if (n < 20) return 1;
    double mean = 0;
    for (double v : e) mean += v;
    mean /= n;
    double c0 = 0;
    for (double& v : e) v -= mean, c0 += v * v;
    if (!(c0 > 0)) return 1;
    double tau = 1;
    for (size_t k = 1; k < n / 10; ++k) {
        double ck = 0;
        for (size_t i = 0; i + k < n; ++i) ck += e[i] * e[i + k];
        const double rho = ck / c0;
        if (rho < 0.05) break;
        tau += 2 * rho;
    }
    return tau;
}

}  // namespace xylo::fit
