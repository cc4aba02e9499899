// The fit: periodogram start, linear a·sin + b·cos first, a robust Ceres solve with bounds,
// outlier rejection, a least-squares refit with covariance, and model choice by AICc. (The
// statistics beneath it are in stats.cpp, the reports of a fit in report.cpp.)
#include "xylo/fit/fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <sstream>

#include <ceres/ceres.h>

#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/core/vec.h"
#include "xylo/fit/periodogram.h"
#include "xylo/fit/residuals.h"
#include "xylo/fit/stats.h"

namespace xylo {

namespace {


enum Term : int { kSpiral = 1, kTrend = 2, kWavy = 4, kInter = 8 };

/// auto leaves out wavy models whose periodogram peak noise alone makes this often or more.
constexpr double kMaxFalseAlarm = 0.01;
constexpr double kCorrelated = kCorrelatedResiduals;

int parameterCount(int terms, ProfileKind kind) {
    int k = 0;
    if (kind == ProfileKind::Offset) k += 1;  // the offset's constant
    if (terms & kSpiral) k += 1;
    if (terms & kTrend) k += 1;
    if (terms & kWavy) k += 3;
    if (terms & kInter) k += 3;
    return k;
}

/// The parameters of one model in Ceres' blocks.
struct Blocks {
    double spiral[2] = {0, 0};        // g1, g1'
    double wavy[3] = {0, 1, 0};       // A, L, φ
    double inter[3] = {0, 1, 0};      // B, P, ψ
    double linear[2] = {0, 0};        // offsets: c, g1
};

struct Candidate {
    int terms = 0;
    Blocks b;
    std::vector<bool> inlier;
    double rss = 0;
    int used = 0;
    std::vector<double> stdErr;  // in FitParameter order
    bool tooShort = false;       ///< the wavy period is not determined by the record
    bool interTooShort = false;  ///< the interlocked period is not determined by the growth times
    double falseAlarm = 1;       ///< of the wavy term's periodogram peak
    double interFalseAlarm = 1;  ///< of the interlocked term's periodogram peak
    double correlation = 1;  ///< the residuals' correlation time τ (points)
    std::vector<double> widened;  ///< per reported parameter: variance factor for the correlation
    double aicc = 0;
    double fitTerm = 0, penalty = 0;  ///< aicc = fitTerm (n log(RSS/n)) + penalty (2k + correction)
};

struct Problem {
    const Profile& prof;
    std::vector<double> y, t, z, w;
    double yLo, yHi, record, nyquistPeriod;
    double tLo = 0, tHi = 0, tNyquistPeriod = 1;
    bool hasT = false;
    /// y is fitted about its mean (y − yShift): the phase at y = 0 of a profile far from the
    /// log's base is ill-conditioned; it is mapped back (φ = φ' − 2π·yShift/L) in the report.
    double yShift = 0;
};

double evaluate(const Problem& pr, const Blocks& b, int terms, size_t i) {
    if (pr.prof.kind == ProfileKind::Slope) {
        double g = b.spiral[0] + b.spiral[1] * pr.t[i];
        if (terms & kWavy) g += b.wavy[0] * std::sin(kTwoPi * pr.y[i] / b.wavy[1] + b.wavy[2]);
        if (terms & kInter) g += b.inter[0] * std::sin(kTwoPi * pr.t[i] / b.inter[1] + b.inter[2]);
        return g;
    }
    double o = b.linear[0] + b.linear[1] * pr.y[i];
    if (terms & kWavy)
        o += b.wavy[0] * b.wavy[1] / kTwoPi * (std::cos(b.wavy[2]) - std::cos(kTwoPi * pr.y[i] / b.wavy[1] + b.wavy[2]));
    return o;
}

std::vector<double> residuals(const Problem& pr, const Blocks& b, int terms) {
    std::vector<double> r(pr.z.size());
    for (size_t i = 0; i < r.size(); ++i) r[i] = pr.z[i] - evaluate(pr, b, terms, i);
    return r;
}

/// The inlier indices ordered by (t, y): neighbours along a profile are neighbours here.
std::vector<size_t> orderedInliers(const Problem& pr, const std::vector<bool>& inlier) {
    std::vector<size_t> order;
    for (size_t i = 0; i < inlier.size(); ++i)
        if (inlier[i]) order.push_back(i);
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return pr.t[a] != pr.t[b] ? pr.t[a] < pr.t[b] : (pr.y[a] != pr.y[b] ? pr.y[a] < pr.y[b] : a < b);
    });
    return order;
}

/// The residuals' correlation time (stats.h) along the profile: the weighted inlier residuals
/// ordered by (t, y).
double correlationTime(const Problem& pr, const std::vector<double>& r, const std::vector<bool>& inlier) {
    const std::vector<size_t> order = orderedInliers(pr, inlier);
    std::vector<double> e(order.size());
    for (size_t i = 0; i < order.size(); ++i) e[i] = r[order[i]] * std::sqrt(pr.w[order[i]]);
    return fit::correlationTime(e);
}

/// Starting values: linear terms by least squares, then the wavy (interlocked) frequency from
/// the periodogram of what is left, then its amplitude and phase by linear a·sin + b·cos.
void initialise(const Problem& pr, int terms, Blocks& b, bool& tooShort, double& falseAlarm,
                double& interFalseAlarm) {
    const size_t n = pr.z.size();
    const bool offset = pr.prof.kind == ProfileKind::Offset;
    // Linear part.
    std::vector<std::vector<double>> cols;
    if (offset) {
        cols = {std::vector<double>(n, 1.0)};
        if (terms & kSpiral) cols.push_back(pr.y);
    } else {
        if (terms & kSpiral) cols.push_back(std::vector<double>(n, 1.0));
        if (terms & kTrend) cols.push_back(pr.t);
    }
    std::vector<double> rest = pr.z;
    if (!cols.empty()) {
        const auto x = fit::linearFit(cols, pr.z, pr.w);
        for (size_t i = 0; i < n; ++i)
            for (size_t c = 0; c < cols.size(); ++c) rest[i] -= x[c] * cols[c][i];
        if (offset) {
            b.linear[0] = x[0];
            if (terms & kSpiral) b.linear[1] = x[1];
        } else {
            size_t c = 0;
            if (terms & kSpiral) b.spiral[0] = x[c++];
            if (terms & kTrend) b.spiral[1] = x[c++];
        }
    }
    if (terms & kWavy) {
        // Periods from half the sampling's Nyquist limit... to twice the record: a best period
        // beyond the record means the record is too short to tell.
        // The search reads the rest less its straight line in y: a trend over the record (a
        // face's grain turning slowly, perspective) would otherwise win as the longest period and
        // hide a wave of a few periods (CN03 E: 20 mm over 49 mm).
        std::vector<double> flat = rest;
        if (n >= 3) {
            const auto line = fit::linearFit({std::vector<double>(n, 1.0), pr.y}, rest, pr.w);
            for (size_t i = 0; i < n; ++i) flat[i] -= line[0] + line[1] * pr.y[i];
        }
        const PeriodogramPeak peak =
            lombScargle(pr.y, flat, pr.w, 0.5 / pr.record, 1.0 / pr.nyquistPeriod, 8);
        const double f = peak.frequency > 0 ? peak.frequency : 1.0 / pr.record;
        tooShort = tooShort || peak.atLowEdge || 1.0 / f > 0.9 * pr.record;
        falseAlarm = peak.falseAlarm;
        const double om = kTwoPi * f;
        std::vector<double> s(n), c(n);
        for (size_t i = 0; i < n; ++i) s[i] = std::sin(om * pr.y[i]), c[i] = std::cos(om * pr.y[i]);
        std::vector<std::vector<double>> all = cols;
        all.push_back(s);
        all.push_back(c);
        const auto x = fit::linearFit(all, pr.z, pr.w);
        const double as = x[x.size() - 2], bc = x[x.size() - 1];
        b.wavy[1] = 1.0 / f;
        if (!offset) {
            b.wavy[0] = std::hypot(as, bc);  // a sin + b cos = A sin(ωy + φ)
            b.wavy[2] = std::atan2(bc, as);
        } else {
            const double h = std::hypot(as, bc);  // (AL/2π)(cos φ − cos(ωy + φ))
            b.wavy[0] = kTwoPi * h / b.wavy[1];
            b.wavy[2] = std::atan2(as, -bc);
            b.linear[0] = x[0];
            if (terms & kSpiral) b.linear[1] = x[1];
        }
        size_t k = 0;
        if (!offset) {
            if (terms & kSpiral) b.spiral[0] = x[k++];
            if (terms & kTrend) b.spiral[1] = x[k++];
        }
    }
    if (terms & kInter) {
        // Average per growth time (a profile each), then the periodogram over t.
        std::vector<double> r = rest;
        if (terms & kWavy)
            for (size_t i = 0; i < n; ++i) r[i] -= b.wavy[0] * std::sin(kTwoPi * pr.y[i] / b.wavy[1] + b.wavy[2]);
        const double span = pr.tHi - pr.tLo;
        // Growth times come in a few values (a profile each): periods below twice their spacing
        // alias onto longer ones, so the search stops at that limit.
        const PeriodogramPeak peak = lombScargle(pr.t, r, pr.w, 0.5 / span, 1.0 / pr.tNyquistPeriod, 16);
        const double f = peak.frequency > 0 ? peak.frequency : 1.0 / span;
        interFalseAlarm = peak.falseAlarm;
        const double om = kTwoPi * f;
        std::vector<double> s(n), c(n);
        for (size_t i = 0; i < n; ++i) s[i] = std::sin(om * pr.t[i]), c[i] = std::cos(om * pr.t[i]);
        const auto x = fit::linearFit({std::vector<double>(n, 1.0), s, c}, r, pr.w);
        b.inter[0] = std::hypot(x[1], x[2]);
        b.inter[1] = 1.0 / f;
        b.inter[2] = std::atan2(x[2], x[1]);
        b.spiral[0] += x[0];
    }
}

/// One Ceres solve over the points with inlier[i]; `loss` null: plain least squares.
/// The residuals of the points with inlier[i] on `problem` (its loss functions owned by it;
/// FitLoss::None: plain least squares), with the parameters of terms the model does
/// not have held constant: the solve and the covariance see the same problem.
void buildProblem(ceres::Problem& problem, const Problem& pr, int terms, const std::vector<bool>& inlier,
                  FitLoss lossKind, double scale, Blocks& b) {
    const bool offset = pr.prof.kind == ProfileKind::Offset;
    for (size_t i = 0; i < pr.z.size(); ++i) {
        if (!inlier[i]) continue;
        ceres::LossFunction* loss = nullptr;
        if (lossKind == FitLoss::Huber) loss = new ceres::HuberLoss(1.345 * scale);
        else if (lossKind == FitLoss::Cauchy) loss = new ceres::CauchyLoss(2.385 * scale);
        const double sw = std::sqrt(pr.w[i]);
        if (offset)
            problem.AddResidualBlock(fit::OffsetResidual::create(pr.y[i], pr.z[i], sw), loss, b.linear, b.wavy);
        else
            problem.AddResidualBlock(fit::SlopeResidual::create(pr.y[i], pr.t[i], pr.z[i], sw), loss, b.spiral, b.wavy,
                                     b.inter);
    }
    if (offset) {
        if (!(terms & kSpiral)) problem.SetManifold(b.linear, new ceres::SubsetManifold(2, {1}));
    } else {
        if (!(terms & (kSpiral | kTrend))) problem.SetParameterBlockConstant(b.spiral);
        else if (!(terms & kTrend)) problem.SetManifold(b.spiral, new ceres::SubsetManifold(2, {1}));
        else if (!(terms & kSpiral)) problem.SetManifold(b.spiral, new ceres::SubsetManifold(2, {0}));
        if (!(terms & kInter)) problem.SetParameterBlockConstant(b.inter);
    }
    if (!(terms & kWavy)) problem.SetParameterBlockConstant(b.wavy);
}

void solve(const Problem& pr, int terms, const std::vector<bool>& inlier, FitLoss lossKind, double scale,
           Blocks& b) {
    const Blocks start = b;
    ceres::Problem::Options po;
    po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    buildProblem(problem, pr, terms, inlier, lossKind, scale, b);
    const bool offset = pr.prof.kind == ProfileKind::Offset;
    if (!offset && (terms & kInter)) {
        problem.SetParameterLowerBound(b.inter, 0, 0.0);
        problem.SetParameterLowerBound(b.inter, 1, pr.tNyquistPeriod);
        problem.SetParameterUpperBound(b.inter, 1, 2.0 * (pr.tHi - pr.tLo) + 1.0);
    }
    if (terms & kWavy) {
        problem.SetParameterLowerBound(b.wavy, 0, 0.0);
        problem.SetParameterLowerBound(b.wavy, 1, pr.nyquistPeriod);
        problem.SetParameterUpperBound(b.wavy, 1, 2.0 * pr.record);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 200;
    so.function_tolerance = 1e-12;
    so.parameter_tolerance = 1e-12;
    so.num_threads = 1;  // deterministic
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    bool finite = true;
    for (const double* block : {b.spiral, b.linear})
        for (int i = 0; i < 2; ++i) finite = finite && std::isfinite(block[i]);
    for (const double* block : {b.wavy, b.inter})
        for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(block[i]);
    if (!summary.IsSolutionUsable() || !finite) {
        b = start;
        throw RuntimeError(pr.prof.source + ": the fit failed (" + summary.message +
                           "); check the profile's units and values");
    }
}

/// How much the residuals' correlation widens each reported parameter's error: the ratio of
/// the Newey–West (HAC) sandwich variance (JᵀJ)⁻¹ S (JᵀJ)⁻¹, S = Σ_|k|≤K (1 − |k|/(K+1)) Σ_i
/// g_i g_{i+k}ᵀ with g_i = J_iᵀ e_i along (t, y), to least squares' σ²(JᵀJ)⁻¹, for every free
/// parameter (nuisance ones, the offset's constant, included in J), in FitParameter order. The
/// bandwidth K = 4τ points. A sinusoid's parameters feel the noise near its own frequency, not
/// τ's zero-frequency average, which is why the factor is per parameter and not τ itself.
std::vector<double> correlationFactors(const Problem& pr, int terms, const std::vector<bool>& inlier, Blocks b,
                                       double variance, double tau) {
    const bool offset = pr.prof.kind == ProfileKind::Offset;
    // Free columns of the residual's blocks: slope {g1, g1'} {A, L, φ} {B, P, ψ}; offset {c, g1} {A, L, φ}.
    std::vector<int> columns;  // index into the block columns, concatenated
    std::vector<bool> reported;
    if (offset) {
        columns.push_back(0), reported.push_back(false);
        if (terms & kSpiral) columns.push_back(1), reported.push_back(true);
        if (terms & kWavy)
            for (int i = 0; i < 3; ++i) columns.push_back(2 + i), reported.push_back(true);
    } else {
        if (terms & kSpiral) columns.push_back(0), reported.push_back(true);
        if (terms & kTrend) columns.push_back(1), reported.push_back(true);
        if (terms & kWavy)
            for (int i = 0; i < 3; ++i) columns.push_back(2 + i), reported.push_back(true);
        if (terms & kInter)
            for (int i = 0; i < 3; ++i) columns.push_back(5 + i), reported.push_back(true);
    }
    const size_t p = columns.size();
    size_t nReported = 0;
    for (bool r : reported) nReported += r;
    std::vector<double> ones(nReported, 1.0);
    const std::vector<size_t> order = orderedInliers(pr, inlier);
    const size_t n = order.size();
    if (n <= p || !(variance > 0)) return ones;
    // J (n × p) and the weighted residuals e, in (t, y) order.
    std::vector<double> jac(n * p), e(n);
    for (size_t k = 0; k < n; ++k) {
        const size_t i = order[k];
        const double sw = std::sqrt(pr.w[i]);
        double r = 0, all[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        if (offset) {
            std::unique_ptr<ceres::CostFunction> f(fit::OffsetResidual::create(pr.y[i], pr.z[i], sw));
            const double* params[2] = {b.linear, b.wavy};
            double* jacobians[2] = {all, all + 2};
            f->Evaluate(params, &r, jacobians);
        } else {
            std::unique_ptr<ceres::CostFunction> f(fit::SlopeResidual::create(pr.y[i], pr.t[i], pr.z[i], sw));
            const double* params[3] = {b.spiral, b.wavy, b.inter};
            double* jacobians[3] = {all, all + 2, all + 5};
            f->Evaluate(params, &r, jacobians);
        }
        e[k] = r;
        for (size_t c = 0; c < p; ++c) jac[k * p + c] = all[columns[c]];
    }
    std::vector<double> bread(p * p, 0.0), meat(p * p, 0.0), g(n * p);
    for (size_t k = 0; k < n; ++k)
        for (size_t a = 0; a < p; ++a) {
            g[k * p + a] = jac[k * p + a] * e[k];
            for (size_t c = 0; c < p; ++c) bread[a * p + c] += jac[k * p + a] * jac[k * p + c];
        }
    if (!fit::invertSmall(bread, p)) return ones;
    const size_t bandwidth = std::min(n / 5, static_cast<size_t>(std::ceil(4 * tau)));
    for (size_t lag = 0; lag <= bandwidth; ++lag) {
        const double wk = lag == 0 ? 1.0 : 2.0 * (1.0 - static_cast<double>(lag) / (bandwidth + 1));
        for (size_t k = 0; k + lag < n; ++k)
            for (size_t a = 0; a < p; ++a)
                for (size_t c = 0; c < p; ++c)
                    meat[a * p + c] += 0.5 * wk * (g[k * p + a] * g[(k + lag) * p + c] + g[(k + lag) * p + a] * g[k * p + c]);
    }
    const double dof = static_cast<double>(n) / static_cast<double>(n - p);
    // Each reported parameter as a combination of the columns: itself, except the phase at
    // y = 0, φ = φ' − 2π·yShift/L, whose row also has ∂φ/∂L = 2π·yShift/L² at L's column.
    const double kL = kTwoPi * pr.yShift / (b.wavy[1] * b.wavy[1]);
    std::vector<double> factors;
    for (size_t a = 0; a < p; ++a) {
        if (!reported[a]) continue;
        std::vector<double> row(p, 0.0);
        row[a] = 1;
        if (columns[a] == 4)  // the wavy phase
            for (size_t c = 0; c < p; ++c)
                if (columns[c] == 3) row[c] = kL;
        std::vector<double> br(p, 0.0);  // (JᵀJ)⁻¹ row
        for (size_t i = 0; i < p; ++i)
            for (size_t j = 0; j < p; ++j) br[i] += row[j] * bread[j * p + i];
        double v = 0, classical = 0;
        for (size_t i = 0; i < p; ++i) {
            classical += br[i] * row[i];
            for (size_t j = 0; j < p; ++j) v += br[i] * meat[i * p + j] * br[j];
        }
        classical *= variance;
        factors.push_back(classical > 0 && v > 0 && std::isfinite(v) ? std::max(1.0, dof * v / classical) : 1.0);
    }
    return factors;
}

/// Standard errors of the free parameters (Ceres' covariance, scaled by the residual variance,
/// which Ceres assumes to be 1). NaN where the covariance is not determined.
std::vector<double> standardErrors(const Problem& pr, int terms, const std::vector<bool>& inlier, Blocks b,
                                   double variance) {
    ceres::Problem problem;
    const bool offset = pr.prof.kind == ProfileKind::Offset;
    buildProblem(problem, pr, terms, inlier, FitLoss::None, 1.0, b);
    std::vector<const double*> blocks = {offset ? b.linear : b.spiral};
    if (terms & kWavy) blocks.push_back(b.wavy);
    if (!offset && (terms & kInter)) blocks.push_back(b.inter);
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = 0;  // a rank-deficient fit has undetermined errors, not zero ones
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (const double* bl : blocks)
        if (!problem.IsParameterBlockConstant(const_cast<double*>(bl))) pairs.emplace_back(bl, bl);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    // Only a finite problem reaches the SVD (Eigen's SVD of NaN does not return).
    bool finite = std::isfinite(variance);
    {
        double cost = 0;
        std::vector<double> res;
        ceres::CRSMatrix jac;
        if (!problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &res, nullptr, &jac)) finite = false;
        for (double v : res) finite = finite && std::isfinite(v);
        for (double v : jac.values) finite = finite && std::isfinite(v);
    }
    const bool computed = finite && cov.Compute(pairs, &problem);
    auto block = [&](const double* bl, int size) {
        std::vector<double> m(static_cast<size_t>(size * size), nan);
        if (computed && !cov.GetCovarianceBlock(bl, bl, m.data())) std::fill(m.begin(), m.end(), nan);
        return m;
    };
    auto se = [&](double v) { return v >= 0 ? std::sqrt(v * variance) : nan; };
    std::vector<double> out;
    if (offset) {
        const std::vector<double> m = block(b.linear, 2);
        if (terms & kSpiral) out.push_back(se(m[3]));  // g1
    } else {
        const std::vector<double> m = block(b.spiral, 2);
        if (terms & kSpiral) out.push_back(se(m[0]));
        if (terms & kTrend) out.push_back(se(m[3]));
    }
    if (terms & kWavy) {
        const std::vector<double> m = block(b.wavy, 3);
        out.push_back(se(m[0]));
        out.push_back(se(m[4]));
        // φ = φ' − 2π·yShift/L: ∂φ/∂L = 2π·yShift/L².
        const double k = kTwoPi * pr.yShift / (b.wavy[1] * b.wavy[1]);
        out.push_back(se(m[8] + k * k * m[4] + 2 * k * m[5]));
    }
    if (terms & kInter) {
        const std::vector<double> m = block(b.inter, 3);
        for (int i = 0; i < 3; ++i) out.push_back(se(m[static_cast<size_t>(4 * i)]));
    }
    return out;
}

Candidate fitTerms(const Problem& pr, int terms, const FitOptions& o, const std::vector<bool>* fixedInliers) {
    Candidate c;
    c.terms = terms;
    initialise(pr, terms, c.b, c.tooShort, c.falseAlarm, c.interFalseAlarm);
    const size_t n = pr.z.size();
    std::vector<double> r0 = residuals(pr, c.b, terms);
    for (size_t i = 0; i < n; ++i) r0[i] *= std::sqrt(pr.w[i]);  // the loss sees weighted residuals
    double scale = std::max(fit::robustSigma(r0), 1e-12);
    std::vector<bool> all(n, true);
    if (fixedInliers) all = *fixedInliers;
    // Robust first, from the linear start...
    solve(pr, terms, all, o.loss, scale, c.b);
    // ...then reject the gross outliers and refit by least squares (for the covariance).
    const std::vector<double> r = residuals(pr, c.b, terms);
    if (fixedInliers) {
        c.inlier = *fixedInliers;
    } else {
        std::vector<double> kept;
        for (size_t i = 0; i < n; ++i) kept.push_back(r[i] * std::sqrt(pr.w[i]));
        const double sigma = fit::robustSigma(kept);
        c.inlier.assign(n, true);
        if (sigma > 0)
            for (size_t i = 0; i < n; ++i) c.inlier[i] = std::fabs(r[i]) * std::sqrt(pr.w[i]) <= o.outlierSigma * sigma;
    }
    const int k = parameterCount(terms, pr.prof.kind);
    const long kept = std::count(c.inlier.begin(), c.inlier.end(), true);
    if (kept <= k)
        throw InputError(pr.prof.source + ": after rejecting " + std::to_string(n - kept) + " outliers only " +
                         std::to_string(kept) + " points remain for the model's " + std::to_string(k) +
                         " parameters (raise " + option("FitOptions::outlierSigma") + ", or measure more points)");
    solve(pr, terms, c.inlier, FitLoss::None, scale, c.b);
    const std::vector<double> rf = residuals(pr, c.b, terms);
    c.used = 0;
    c.rss = 0;
    double wsum = 0;
    for (size_t i = 0; i < n; ++i)
        if (c.inlier[i]) ++c.used, c.rss += pr.w[i] * rf[i] * rf[i], wsum += pr.w[i];
    const double variance = c.used > k ? c.rss / (c.used - k) : std::numeric_limits<double>::quiet_NaN();
    c.correlation = correlationTime(pr, rf, c.inlier);
    c.stdErr = standardErrors(pr, terms, c.inlier, c.b, variance);
    if (c.correlation >= kCorrelated) {
        const std::vector<double> f = correlationFactors(pr, terms, c.inlier, c.b, variance, c.correlation);
        for (size_t i = 0; i < c.stdErr.size() && i < f.size(); ++i) c.stdErr[i] *= std::sqrt(f[i]);
        c.widened = f;
    }
    // Normalise the weights' scale out of the RSS for the information criterion.
    const double rssNorm = c.rss / (wsum / c.used);
    c.fitTerm = c.used * std::log(std::max(rssNorm / c.used, 1e-300));
    c.penalty = 2.0 * k + (c.used - k - 1 > 0 ? 2.0 * k * (k + 1) / (c.used - k - 1) : 1e300);
    c.aicc = c.fitTerm + c.penalty;
    if (terms & kWavy) {
        if (c.b.wavy[1] > 0.9 * pr.record || c.b.wavy[1] >= 2.0 * pr.record * 0.999) c.tooShort = true;
        c.b.wavy[2] = wrapPi(c.b.wavy[2]);
    }
    if (terms & kInter) {
        const double span = pr.tHi - pr.tLo;
        if (c.b.inter[1] > 0.9 * span || c.b.inter[1] >= (2.0 * span + 1.0) * 0.999) c.interTooShort = true;
        c.b.inter[2] = wrapPi(c.b.inter[2]);
    }
    return c;
}

FitReport reportOf(const Problem& pr, const Candidate& c, FitModel model) {
    FitReport r;
    r.model = model;
    r.kind = pr.prof.kind;
    r.recordMm = pr.record;
    r.inlier = c.inlier;
    r.used = c.used;
    r.outliers = static_cast<int>(c.inlier.size()) - c.used;
    r.aicc = c.aicc;
    r.correlation = c.correlation;
    if (c.correlation >= kCorrelated && !c.widened.empty()) {
        const auto [lo, hi] = std::minmax_element(c.widened.begin(), c.widened.end());
        char buf[240];
        std::snprintf(buf, sizeof buf,
                      "the residuals are correlated along %s (about %.0f neighbouring points move together): the "
                      "standard errors are widened for it (Newey-West), by %.1f to %.1f times",
                      pr.hasT ? "each profile" : "y", c.correlation, std::sqrt(*lo), std::sqrt(*hi));
        r.notes.push_back(buf);
    }
    double wsum = 0;
    for (size_t i = 0; i < c.inlier.size(); ++i)
        if (c.inlier[i]) wsum += pr.w[i];
    r.rms = c.used > 0 ? std::sqrt(c.rss / wsum) : 0;
    const bool offset = pr.prof.kind == ProfileKind::Offset;
    r.g1 = offset ? c.b.linear[1] : c.b.spiral[0];
    r.c = c.b.linear[0];
    r.g1PerYear = c.b.spiral[1];
    r.a = c.b.wavy[0], r.l = c.b.wavy[1];
    // Back from y − yShift to the log's y.
    r.phi = wrapPi(c.b.wavy[2] - kTwoPi * pr.yShift / c.b.wavy[1]);
    r.c = c.b.linear[0] - r.g1 * pr.yShift +
          ((c.terms & kWavy) ? r.a * r.l / kTwoPi * (std::cos(c.b.wavy[2]) - std::cos(r.phi)) : 0.0);
    r.b = c.b.inter[0], r.p = c.b.inter[1], r.psi = c.b.inter[2];
    size_t e = 0;
    auto add = [&](const char* key, double v) { r.params.push_back({key, v, e < c.stdErr.size() ? c.stdErr[e++] : 0.0}); };
    if (c.terms & kSpiral) add("grain.spiral", r.g1);
    if (c.terms & kTrend) add("grain.spiral_per_year", r.g1PerYear);
    if (c.terms & kWavy) {
        add("grain.wavy.amplitude", r.a);
        add("grain.wavy.wavelength_mm", r.l);
        add("grain.wavy.phase", r.phi);
    }
    if (c.terms & kInter) {
        add("grain.interlocked.amplitude", r.b);
        add("grain.interlocked.period_years", r.p);
        add("grain.interlocked.phase", r.psi);
    }
    // A phase known to worse than ±π is not known at all (a wave of no amplitude, or far from y = 0).
    for (FitParameter& q : r.params)
        if (q.key.size() > 6 && q.key.compare(q.key.size() - 6, 6, ".phase") == 0 && q.stdError > 0.5 * kTwoPi)
            q.stdError = std::numeric_limits<double>::quiet_NaN();
    return r;
}

int termsOf(FitModel m, bool trend) {
    switch (m) {
        case FitModel::Spiral: return kSpiral | (trend ? kTrend : 0);
        case FitModel::Wavy: return kWavy;
        case FitModel::WavySpiral: return kSpiral | kWavy | (trend ? kTrend : 0);
        case FitModel::Interlocked: return kSpiral | kTrend | kInter;
        case FitModel::Auto: return 0;
    }
    return 0;
}

std::string tooShortMessage(const Problem& pr, double period) {
    return pr.prof.source + ": the record spans " + formatNumber(std::round(pr.record * 100) / 100) +
           " mm, less than about one period of the wavy grain (the best period found is " +
           formatNumber(std::round(period * 100) / 100) +
           " mm): its period cannot be determined from it; measure a longer profile, or fit " +
           option("FitOptions::model") + " spiral";
}

std::string interTooShortMessage(const Problem& pr, double period) {
    return pr.prof.source + ": the growth times span " + formatNumber(std::round((pr.tHi - pr.tLo) * 100) / 100) +
           " years, less than about one period of the interlocked grain (the best period found is " +
           formatNumber(std::round(period * 100) / 100) +
           " years): its period cannot be determined; measure profiles over more years, or fit " +
           option("FitOptions::model") + " spiral";
}

/// What an explicitly chosen model's fit should be doubted for: a wave noise could have made,
/// a period on a bound.
std::vector<std::string> doubts(const Problem& pr, const Candidate& c) {
    std::vector<std::string> out;
    auto fap = [](double p) { return formatSignificant(p, 2); };
    if ((c.terms & kWavy) && c.falseAlarm > kMaxFalseAlarm)
        out.push_back("warning: the wavy term could be noise: its periodogram peak's false-alarm probability is " +
                      fap(c.falseAlarm) + " (auto would leave it out)");
    if ((c.terms & kWavy) && c.b.wavy[1] <= 1.02 * pr.nyquistPeriod)
        out.push_back("warning: the wavy period sits at the sampling's Nyquist limit (" +
                      formatNumber(std::round(pr.nyquistPeriod * 1000) / 1000) +
                      " mm): it may be aliased from a shorter one, or noise");
    if ((c.terms & kInter) && c.interFalseAlarm > kMaxFalseAlarm)
        out.push_back("warning: the interlocked term could be noise: its periodogram peak's false-alarm probability "
                      "is " + fap(c.interFalseAlarm) + " (auto would leave it out)");
    if ((c.terms & kInter) && c.b.inter[1] <= 1.02 * pr.tNyquistPeriod)
        out.push_back("warning: the interlocked period sits at the growth times' Nyquist limit (" +
                      formatNumber(std::round(pr.tNyquistPeriod * 1000) / 1000) + " years): it may be aliased");
    return out;
}


/// The profile as a problem: its points checked (finite, weights within 12 orders of
/// magnitude), weights relative to their mean, y about its middle, the Nyquist periods of the
/// sampling along y and t.
Problem problemOf(const Profile& prof) {
    Problem pr{prof, {}, {}, {}, {}, 0, 0, 0, 0};
    if (prof.points.empty()) throw InputError(prof.source + ": no points to fit");
    // Magnitudes a log can have (and double arithmetic can fit): the weights only relative.
    double wLo = 1e308, wHi = 0, wSum = 0;
    for (const ProfilePoint& q : prof.points) {
        const bool tOk = !q.tYears || (std::isfinite(*q.tYears) && std::fabs(*q.tYears) <= 1e6);
        if (!std::isfinite(q.yMm) || std::fabs(q.yMm) > 1e9 || !std::isfinite(q.value) || std::fabs(q.value) > 1e9 ||
            !tOk || !(q.weight > 0) || !std::isfinite(q.weight))
            throw InputError(prof.source + (q.line ? ":" + std::to_string(q.line) : std::string()) +
                             ": expected finite values (|y|, |value| <= 1e9 mm, 0 <= t <= 1e6 years, weight > 0)");
        wLo = std::min(wLo, q.weight), wHi = std::max(wHi, q.weight), wSum += q.weight;
    }
    if (wHi > 1e12 * wLo)
        throw InputError(prof.source + ": the weights span " + formatNumber(wLo) + " to " + formatNumber(wHi) +
                         ", more than 12 orders of magnitude: a fit cannot use both ends");
    const double wMean = wSum / prof.points.size();
    for (const ProfilePoint& q : prof.points) {
        pr.y.push_back(q.yMm);
        pr.t.push_back(q.tYears.value_or(0.0));
        pr.z.push_back(q.value);
        pr.w.push_back(q.weight / wMean);  // only their ratios mean anything
        pr.hasT = pr.hasT || q.tYears.has_value();
    }
    const size_t n = pr.z.size();
    const auto [ylo, yhi] = std::minmax_element(pr.y.begin(), pr.y.end());
    pr.yLo = *ylo, pr.yHi = *yhi, pr.record = pr.yHi - pr.yLo;
    if (!(pr.record > 1e-6 * std::max(1.0, std::fabs(pr.yLo))))
        throw InputError(prof.source + ": all " + std::to_string(n) + " points are at one y (" + formatNumber(pr.yLo) +
                         " mm): nothing to fit along the tree axis");
    pr.yShift = 0.5 * (pr.yLo + pr.yHi);
    for (double& y : pr.y) y -= pr.yShift;
    pr.yLo -= pr.yShift, pr.yHi -= pr.yShift;
    if (pr.hasT) {
        const auto [tlo, thi] = std::minmax_element(pr.t.begin(), pr.t.end());
        pr.tLo = *tlo, pr.tHi = *thi;
        std::vector<double> ts = pr.t;
        std::sort(ts.begin(), ts.end());
        ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
        std::vector<double> tgaps;
        for (size_t i = 1; i < ts.size(); ++i) tgaps.push_back(ts[i] - ts[i - 1]);
        pr.tNyquistPeriod = 2.0 * std::max(fit::median(tgaps), 1e-6);
    }
    // The sampling's Nyquist limit: twice the median spacing of the sorted heights.
    std::vector<double> ys = pr.y;
    std::sort(ys.begin(), ys.end());
    std::vector<double> gaps;
    for (size_t i = 1; i < ys.size(); ++i)
        if (ys[i] > ys[i - 1]) gaps.push_back(ys[i] - ys[i - 1]);
    pr.nyquistPeriod = 2.0 * std::max(fit::median(gaps), pr.record * 1e-6);

    return pr;
}

/// InputError unless the problem has more points than model m has parameters.
void check(const Problem& pr, FitModel m, bool trend) {
    const size_t n = pr.z.size();
    const int k = parameterCount(termsOf(m, trend), pr.prof.kind);
    if (static_cast<int>(n) <= k)
        throw InputError(pr.prof.source + ": " + std::to_string(n) + " points for the " + fitModelName(m) +
                         " model's " + std::to_string(k) + " parameters: need more points than parameters");
}

/// Model auto: the candidates with enough points, compared by (Q)AICc on the inliers of the
/// richest one; periods noise could have made left out.
FitReport fitAuto(const Problem& pr, const FitOptions& o, bool trend, bool flat) {
    const Profile& prof = pr.prof;
    const size_t n = pr.z.size();
    // auto: the candidates, compared by AICc on the inliers of the richest one.
    std::vector<FitModel> models = {FitModel::Spiral, FitModel::WavySpiral, FitModel::Wavy};
    if (trend && prof.kind == ProfileKind::Slope) {
        std::vector<double> ts = pr.t;
        std::sort(ts.begin(), ts.end());
        if (std::unique(ts.begin(), ts.end()) - ts.begin() >= 6) models.push_back(FitModel::Interlocked);
    }
    // Enough points for the parameters and AICc's correction (n > k + 1); no waves in flat data.
    models.erase(std::remove_if(models.begin(), models.end(),
                                [&](FitModel m) {
                                    const int terms = termsOf(m, trend);
                                    return static_cast<int>(n) <= parameterCount(terms, prof.kind) + 1 ||
                                           (flat && (terms & (kWavy | kInter)));
                                }),
                 models.end());
    if (models.empty()) {
        check(pr, FitModel::Spiral, trend);
        throw InputError(prof.source + ": " + std::to_string(n) + " points are too few to compare models (auto needs " +
                         std::to_string(parameterCount(termsOf(FitModel::Spiral, trend), prof.kind) + 2) +
                         " or more even for spiral); measure more points, or choose " + option("FitOptions::model"));
    }
    FitModel richest = models.back() == FitModel::Interlocked ? FitModel::Interlocked : FitModel::WavySpiral;
    if (std::find(models.begin(), models.end(), richest) == models.end()) richest = FitModel::Spiral;
    const Candidate reference = fitTerms(pr, termsOf(richest, trend), o, nullptr);
    // Correlated residuals make every likelihood difference look τ times as strong as it is:
    // the quasi-likelihood criterion QAICc (Burnham & Anderson 2002, §2.5) divides the fit term
    // by the richest model's τ.
    const double tau = std::max(1.0, reference.correlation);
    const bool quasi = tau >= kCorrelated;
    const char* criterion = quasi ? "QAICc" : "AICc";
    std::vector<std::string> notes;
    FitModel best = FitModel::Spiral;
    double bestAicc = 1e300;
    std::vector<std::pair<FitModel, double>> scores;
    for (FitModel m : models) {
        const Candidate c = fitTerms(pr, termsOf(m, trend), o, &reference.inlier);
        if ((c.terms & kWavy) && c.tooShort) {
            notes.push_back(std::string("auto: left out ") + fitModelName(m) + ": " + tooShortMessage(pr, c.b.wavy[1]));
            continue;
        }
        if ((c.terms & kInter) && c.interTooShort) {
            notes.push_back(std::string("auto: left out ") + fitModelName(m) + ": " +
                            interTooShortMessage(pr, c.b.inter[1]));
            continue;
        }
        // AICc counts a period as one parameter, but it is the best of M trial frequencies:
        // noise alone gives a peak worth several AICc units. A peak noise could have made is
        // no evidence of interlocked or wavy grain.
        auto noise = [&](double period, const char* unit, double falseAlarm) {
            notes.push_back(std::string("auto: left out ") + fitModelName(m) + ": its best period (" +
                            formatNumber(std::round(period * 100) / 100) + " " + unit +
                            ") could be noise (the periodogram peak's false-alarm probability " +
                            formatSignificant(falseAlarm, 2) + " is above " + formatNumber(kMaxFalseAlarm) + ")");
        };
        if ((c.terms & kInter) && c.interFalseAlarm > kMaxFalseAlarm) {
            noise(c.b.inter[1], "years", c.interFalseAlarm);
            continue;
        }
        if ((c.terms & kWavy) && c.falseAlarm > kMaxFalseAlarm) {
            noise(c.b.wavy[1], "mm", c.falseAlarm);
            continue;
        }
        const double score = quasi ? c.fitTerm / tau + c.penalty : c.aicc;
        scores.emplace_back(m, score);
        if (score < bestAicc) bestAicc = score, best = m;
    }
    if (scores.empty()) throw InputError(prof.source + ": no model could be fitted");
    std::ostringstream why;
    why << "auto chose " << fitModelName(best) << ": the lowest " << criterion << " ("
        << formatNumber(std::round(bestAicc * 10) / 10) << ")";
    for (const auto& [m, a] : scores)
        if (m != best) why << "; " << fitModelName(m) << " +" << formatNumber(std::round((a - bestAicc) * 10) / 10);
    why << " (a difference above ~10 is decisive";
    if (quasi) why << "; the residuals' correlation τ = " << formatNumber(std::round(tau * 10) / 10) << " taken out";
    why << ")";
    notes.insert(notes.begin(), why.str());
    const Candidate chosen = fitTerms(pr, termsOf(best, trend), o, nullptr);
    FitReport r = reportOf(pr, chosen, best);
    r.notes.insert(r.notes.begin(), notes.begin(), notes.end());
    return r;
}

}  // namespace

FitReport fitProfile(const Profile& prof, const FitOptions& o) {
    const Problem pr = problemOf(prof);
    // A growth-time trend of the slope; an offset profile has none (its model is ∫G dy).
    const bool trend = pr.hasT && pr.tHi > pr.tLo && prof.kind == ProfileKind::Slope;
    const bool flat = std::all_of(pr.z.begin(), pr.z.end(), [&](double v) { return v == pr.z.front(); });
    if (o.model == FitModel::Interlocked) {
        if (!trend) throw InputError(prof.source + ": the interlocked model needs t_years (or r_mm) with several values");
        if (prof.kind == ProfileKind::Offset) throw InputError(prof.source + ": the interlocked model fits slopes (angle_deg), not offsets");
    }
    const std::string flatMessage = prof.source + ": every value is " + formatSignificant(pr.z.front(), 6) +
                                    ": there is no wave to fit (" + option("FitOptions::model") +
                                    " spiral fits a constant slope)";
    if (o.model != FitModel::Auto) {
        check(pr, o.model, trend);
        const int terms = termsOf(o.model, trend);
        if (flat && (terms & (kWavy | kInter))) throw InputError(flatMessage);
        const Candidate c = fitTerms(pr, terms, o, nullptr);
        if ((c.terms & kWavy) && c.tooShort) throw InputError(tooShortMessage(pr, c.b.wavy[1]));
        if ((c.terms & kInter) && c.interTooShort) throw InputError(interTooShortMessage(pr, c.b.inter[1]));
        FitReport r = reportOf(pr, c, o.model);
        for (const std::string& w : doubts(pr, c)) r.notes.push_back(w);
        return r;
    }

    return fitAuto(pr, o, trend, flat);
}

}  // namespace xylo
