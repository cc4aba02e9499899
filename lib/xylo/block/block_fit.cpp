// The fit of a log to a block's faces (docs/model.md "Blocks"): ring-boundary points, a search over pith positions for the start, the
// Ceres solve alternating with the points' assignment to rings, the config, the colours.
#include "xylo/block/block_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <memory>

#include <ceres/ceres.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "xylo/block/block_colour.h"
#include "xylo/block/block_geometry.h"
#include "xylo/block/block_score.h"
#include "xylo/block/ring_detect.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/field/wood_field.h"

namespace xylo {

using namespace block;

namespace {

/// The layers' deformation's controls: across the block's θ and along its height.
constexpr int kLayerColumns = 8, kLayerRows = 4;

constexpr double kDegree = kPi / 180.0;
constexpr int kMaxInnerRings = 2000;  ///< rings the config puts between the pith and the first boundary seen
constexpr int kMaxPointsPerFace = 4000;  ///< boundary points a face gives the fit (evenly thinned)



/// A boundary point's distance, in its face, to the ring it is assigned to.
struct RingPointCost {
    Vec3d p, n;
    template <typename T>
    bool operator()(const T* pith, const T* rho, T* residual) const {
        residual[0] = (radiusOf<T>(pith, p) - rho[0]) / inFaceGradient<T>(pith, p, n);
        return true;
    }
};

/// The rings' widths vary smoothly: a weak second difference (rings without points follow
/// their neighbours instead of collapsing).
struct SmoothWidthCost {
    double weight;
    template <typename T>
    bool operator()(const T* a, const T* b, const T* c, T* residual) const {
        residual[0] = T(weight) * (c[0] - T(2) * b[0] + a[0]);
        return true;
    }
};

/// The null model's point: its radial distance to ring k of even rings ρ_0 + k·w.
struct EvenRingCost {
    Vec3d p, n;
    double k;
    template <typename T>
    bool operator()(const T* pith, const T* fw, T* residual) const {
        residual[0] = (radiusOf<T>(pith, p) - (fw[0] + T(k) * fw[1])) / inFaceGradient<T>(pith, p, n);
        return true;
    }
};

/// The block was cut along the grain: its pith's tilt is held near zero by a prior.
struct TiltPrior {
    double weight;
    template <typename T>
    bool operator()(const T* pith, T* residual) const {
        residual[0] = T(weight) * pith[2];
        residual[1] = T(weight) * pith[3];
        return true;
    }
};

/// Evenly thinned boundary points of every face that has them.
std::vector<RingPixel> boundaryPoints(const std::vector<BlockFace>& faces, const Vec3d& size, int& facesUsed) {
    std::vector<RingPixel> points;
    facesUsed = 0;
    for (const BlockFace& f : faces) {
        if (!f.hasRings()) continue;
        const std::vector<RingPixel> ridge = ringRidges(f, f.rings, size);
        if (ridge.size() < 20) continue;
        ++facesUsed;
        const size_t step = std::max<size_t>(1, (ridge.size() + kMaxPointsPerFace - 1) / kMaxPointsPerFace);
        for (size_t i = 0; i < ridge.size(); i += step) points.push_back(ridge[i]);
    }
    return points;
}

/// How periodic the points' radii are about a pith: the largest |mean of exp(2πi r / λ)| over
/// ring widths λ, with that λ and its phase (boundaries at r ≡ phase·λ/2π mod λ).
struct Periodicity {
    double score = 0, lambda = 0, phase = 0;
};

Periodicity periodicity(const std::vector<double>& r, const std::vector<double>& weight, double lambdaLo,
                        double lambdaHi) {
    Periodicity best;
    if (r.empty()) return best;
    const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
    const double bin = lambdaLo / 8;
    const int bins = std::min(20000, static_cast<int>((*hi - *lo) / bin) + 1);
    std::vector<double> h(bins, 0.0);
    double total = 0;
    for (double x : weight) total += x;
    for (size_t i = 0; i < r.size(); ++i) h[std::min(bins - 1, static_cast<int>((r[i] - *lo) / bin))] += weight[i];
    const int steps = 48;
    std::vector<Periodicity> all(steps);
    double top = 0;
    lambdaHi = std::max(lambdaLo, std::min(lambdaHi, (*hi - *lo) / 3));  // three rings at least
    for (int s = 0; s < steps; ++s) {
        const double lambda = lambdaLo * std::pow(lambdaHi / lambdaLo, s / (steps - 1.0));
        double re = 0, im = 0;
        const double k = kTwoPi * bin / lambda;
        for (int j = 0; j < bins; ++j) {
            if (h[j] == 0) continue;
            const double a = k * (j + 0.5);
            re += h[j] * std::cos(a);
            im += h[j] * std::sin(a);
        }
        // Less what radii spread evenly over the range would score (|sinc|: a λ near the range
        // scores high for any data).
        const double x = kPi * (*hi - *lo) / lambda;
        const double even = x > 1e-9 ? std::fabs(std::sin(x) / x) : 1.0;
        all[s] = {(std::hypot(re, im) - even * total) / r.size(), lambda, std::atan2(im, re) + kTwoPi * *lo / lambda};
        top = std::max(top, all[s].score);
    }
    // Thin boundary lines are a comb: λ/2, λ/3 … score as high as the ring width λ itself (2λ
    // cancels). The widest λ within 70 % of the best score is the rings' width.
    for (int s = steps - 1; s >= 0; --s)
        if (all[s].score >= 0.7 * top) {
            best = all[s];
            // Its score as the candidate's: the best one's (the comb's harmonics are as good).
            best.score = top;
            break;
        }
    return best;
}

struct Candidate {
    Pith pith;
    Periodicity per;
};

/// The start: pith lines parallel to the block's y axis on a polar grid about the block (from
/// its centre out to 40 block sides), each scored by the periodicity of the boundary radii.
std::vector<Candidate> searchStarts(const std::vector<RingPixel>& points, const Vec3d& size, double pixelMm, int count) {
    const double side = std::max(size.x, size.z);
    std::vector<Pith> grid;
    grid.push_back(Pith{});
    const int rings = 44, angles = 144;
    for (int i = 0; i < rings; ++i) {
        const double d = 0.04 * side * std::pow(1000.0, i / (rings - 1.0));
        for (int a = 0; a < angles; ++a) {
            const double th = kTwoPi * a / angles;
            Pith p;
            p.v[0] = d * std::cos(th);
            p.v[1] = d * std::sin(th);
            grid.push_back(p);
        }
    }
    // The end faces' boundaries point to the pith across them: their lines' least-squares
    // meeting point (both end faces pooled, and each alone: two give the pith's tilt), and
    // points along the mean direction from there (a far pith is poorly placed along it), are
    // starts too.
    struct Meeting {
        bool ok = false;
        double x = 0, z = 0, y = 0, mx = 0, mz = 0;
    };
    const auto meeting = [&](int which) {  // 0: both end faces, +1: the +y face, −1: the −y face
        double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0, mx = 0, mz = 0, sy = 0;
        int n = 0;
        for (const RingPixel& q : points) {
            if (std::fabs(q.normalBlock.y) < 0.9) continue;
            if (which != 0 && (q.normalBlock.y > 0) != (which > 0)) continue;
            const double tx = -q.acrossBlock.z, tz = q.acrossBlock.x;  // along the line, in x-z
            a11 += tx * tx, a12 += tx * tz, a22 += tz * tz;
            const double d = tx * q.pBlock.x + tz * q.pBlock.z;
            b1 += tx * d, b2 += tz * d;
            const double sgn = (mx * q.acrossBlock.x + mz * q.acrossBlock.z) < 0 ? -1 : 1;
            mx += sgn * q.acrossBlock.x, mz += sgn * q.acrossBlock.z;
            sy += q.pBlock.y;
            ++n;
        }
        Meeting m;
        const double det = a11 * a22 - a12 * a12;
        if (n > 50 && std::fabs(det) > 1e-12 * (a11 + a22) * (a11 + a22)) {
            m.ok = true;
            m.x = (a22 * b1 - a12 * b2) / det, m.z = (a11 * b2 - a12 * b1) / det, m.y = sy / n;
            const double ml = std::hypot(mx, mz);
            m.mx = ml > 0 ? mx / ml : 0, m.mz = ml > 0 ? mz / ml : 0;
        }
        return m;
    };
    const Meeting both = meeting(0), top = meeting(1), bottom = meeting(-1);
    if (both.ok) {
        double tx = 0, tz = 0;
        const bool tilted = top.ok && bottom.ok && std::fabs(top.y - bottom.y) > 1e-9;
        if (tilted) {
            tx = (top.x - bottom.x) / (top.y - bottom.y), tz = (top.z - bottom.z) / (top.y - bottom.y);
            if (!(std::hypot(tx, tz) < 0.5)) tx = tz = 0;  // a far pith's meeting points are too uncertain
        }
        for (int tiltOn = 0; tiltOn <= (tx != 0 || tz != 0 ? 1 : 0); ++tiltOn)
            for (int k = -12; k <= 12; ++k) {
                const double s = k == 0 ? 0 : (k > 0 ? 1 : -1) * 0.05 * side * std::pow(2.0, std::abs(k) - 1);
                Pith p;
                p.v[0] = both.x + s * both.mx - (tiltOn ? tx * both.y : 0);
                p.v[1] = both.z + s * both.mz - (tiltOn ? tz * both.y : 0);
                p.v[2] = tiltOn ? tx : 0;
                p.v[3] = tiltOn ? tz : 0;
                if (std::hypot(p.v[0], p.v[1]) < 1e3 * side) grid.push_back(p);
            }
    }
    // At most 3000 points for the search (every k-th).
    std::vector<RingPixel> pts;
    const size_t step = std::max<size_t>(1, points.size() / 3000);
    for (size_t i = 0; i < points.size(); i += step) pts.push_back(points[i]);
    const double lambdaLo = std::max(3 * pixelMm, side / 200), lambdaHi = side / 1.5;
    std::vector<Candidate> all(grid.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, grid.size()), [&](const tbb::blocked_range<size_t>& range) {
        std::vector<double> r(pts.size()), w(pts.size());
        for (size_t g = range.begin(); g != range.end(); ++g) {
            // Each point counts as far as its line runs across the candidate's radius (its
            // normal along the radial direction): a face parallel to the rings' layers, whose
            // points all lie at one radius, and a candidate the lines do not point to, count little.
            const Pith& c = grid[g];
            for (size_t i = 0; i < pts.size(); ++i) {
                r[i] = radiusOf(c, pts[i].pBlock);
                const Vec3d d = normalize(Vec3d{c.v[2], 1, c.v[3]});
                const Vec3d v = pts[i].pBlock - Vec3d{c.v[0], 0, c.v[1]};
                const Vec3d u = v - d * dot(v, d);
                const double a = dot(pts[i].acrossBlock, u) / std::max(1e-12, length(u));
                w[i] = a * a;
            }
            all[g] = {grid[g], periodicity(r, w, lambdaLo, lambdaHi)};
        }
    });
    // The best, each at least a tenth of its distance from the pith of a better one.
    std::vector<size_t> order(all.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return all[a].per.score > all[b].per.score; });
    std::vector<Candidate> out;
    for (size_t i : order) {
        const Candidate& c = all[i];
        bool near = false;
        for (const Candidate& o : out) {
            const double d = std::hypot(c.pith.v[0] - o.pith.v[0], c.pith.v[1] - o.pith.v[1]);
            if (d < 0.1 * std::max(std::hypot(o.pith.v[0], o.pith.v[1]), side)) near = true;
        }
        if (!near) out.push_back(c);
        if (static_cast<int>(out.size()) == count) break;
    }
    return out;
}


/// The ring boundaries the radii show: the peaks of their histogram (bins of λ/12, smoothed
/// by a Gaussian of λ/10), at least 0.4 λ apart, each at least a fifth as tall as the typical
/// peak; refined to the mean radius within 0.25 λ. Empty when fewer than two are found.
std::vector<double> histogramPeaks(const std::vector<double>& r, double lambda) {
    if (r.size() < 10 || !(lambda > 0)) return {};
    const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
    const double bin = lambda / 12, r0 = *lo - lambda;
    const int bins = static_cast<int>((*hi - r0 + lambda) / bin) + 1;
    if (bins > 200000) return {};
    std::vector<double> h(bins, 0.0), g(bins, 0.0);
    for (double x : r) h[static_cast<int>((x - r0) / bin)] += 1;
    const double sigma = 1.2;  // bins: λ/10
    const int reach = 4;
    for (int j = 0; j < bins; ++j)
        for (int k = -reach; k <= reach; ++k)
            if (j + k >= 0 && j + k < bins) g[j] += h[j + k] * std::exp(-0.5 * k * k / (sigma * sigma));
    std::vector<int> peaks;
    for (int j = 1; j + 1 < bins; ++j)
        if (g[j] > 0 && g[j] >= g[j - 1] && g[j] > g[j + 1]) peaks.push_back(j);
    if (peaks.size() < 2) return {};
    std::vector<double> heights;
    for (int j : peaks) heights.push_back(g[j]);
    std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
    const double typical = heights[heights.size() / 2];
    // Tallest first, each kept if no kept peak lies within 0.4 λ.
    std::vector<int> order = peaks;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return g[a] > g[b] || (g[a] == g[b] && a < b); });
    std::vector<double> kept;
    for (int j : order) {
        if (g[j] < 0.2 * typical) break;
        const double at = r0 + (j + 0.5) * bin;
        bool near = false;
        for (double k : kept) near = near || std::fabs(k - at) < 0.4 * lambda;
        if (!near) kept.push_back(at);
    }
    std::sort(kept.begin(), kept.end());
    for (double& k : kept) {
        double sum = 0;
        int n = 0;
        for (double x : r)
            if (std::fabs(x - k) < 0.25 * lambda) sum += x, ++n;
        if (n) k = sum / n;
    }
    return kept.size() >= 2 ? kept : std::vector<double>{};
}


/// ICP: assign each point to its nearest ring, solve pith and radii with Ceres (Huber loss),
/// repeat until no assignment changes. `fixTilt` keeps the pith parallel to y; `evenRings`
/// ties every radius to one width (the null model: ρ_k = ρ_0 + k·w).
Solution refine(const std::vector<RingPixel>& points, const Candidate& start, bool fixTilt, bool evenRings) {
    Solution s;
    s.pith = start.pith;
    const double lambda = start.per.lambda;
    std::vector<double> r(points.size());
    for (size_t i = 0; i < points.size(); ++i) r[i] = radiusOf(s.pith, points[i].pBlock);
    const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
    const double r0 = start.per.phase * lambda / kTwoPi;
    const double kLo = std::floor((*lo - r0) / lambda) - 1, kHi = std::ceil((*hi - r0) / lambda) + 1;
    for (double k = kLo; k <= kHi; ++k) s.rho.push_back(r0 + k * lambda);
    // Uneven rings drift from an even comb by a ring over a dozen: the histogram's peaks are
    // the rings (the even comb stays the null model's start).
    if (!evenRings)
        if (std::vector<double> peaks = histogramPeaks(r, lambda); !peaks.empty()) s.rho = peaks;
    double first = s.rho.front(), width = lambda;  // the null model's two parameters

    std::vector<int> assign(points.size(), -1);
    for (int iter = 0; iter < 30; ++iter) {
        if (evenRings)
            for (size_t k = 0; k < s.rho.size(); ++k) s.rho[k] = first + k * width;
        for (size_t i = 0; i < points.size(); ++i) r[i] = radiusOf(s.pith, points[i].pBlock);
        // The first rounds move the pith most: the rings are found again about the new pith.
        if (!evenRings && iter > 0 && iter <= 3) {
            const double w = s.rho.size() > 1 ? (s.rho.back() - s.rho.front()) / (s.rho.size() - 1) : lambda;
            if (std::vector<double> peaks = histogramPeaks(r, w); !peaks.empty()) s.rho = peaks;
        }
        // Assign; drop end rings without points (interior ones stay, held by their neighbours).
        std::vector<int> next(points.size());
        std::vector<int> counts(s.rho.size(), 0);
        for (size_t i = 0; i < points.size(); ++i) ++counts[next[i] = nearestRing(s.rho, r[i])];
        int a = 0, b = static_cast<int>(s.rho.size()) - 1;
        while (a < b && counts[a] < 3) ++a;
        while (b > a && counts[b] < 3) --b;
        if (a > 0 || b + 1 < static_cast<int>(s.rho.size())) {
            s.rho = std::vector<double>(s.rho.begin() + a, s.rho.begin() + b + 1);
            first = s.rho.front();
            for (size_t i = 0; i < points.size(); ++i) next[i] = nearestRing(s.rho, r[i]);
        }
        if (next == assign) {
            s.converged = true;
            break;
        }
        assign = next;
        s.iterations = iter + 1;

        ceres::Problem::Options po;
        po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
        ceres::Problem problem(po);
        const double delta = 0.15 * (s.rho.size() > 1 ? (s.rho.back() - s.rho.front()) / (s.rho.size() - 1) : lambda);
        double even[2] = {first, width};
        for (size_t i = 0; i < points.size(); ++i) {
            if (evenRings) {
                problem.AddResidualBlock(new ceres::AutoDiffCostFunction<EvenRingCost, 1, 4, 2>(new EvenRingCost{points[i].pBlock, points[i].normalBlock, double(assign[i])}),
                                         new ceres::HuberLoss(delta), s.pith.v, even);
            } else {
                problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RingPointCost, 1, 4, 1>(new RingPointCost{points[i].pBlock, points[i].normalBlock}),
                                         new ceres::HuberLoss(delta), s.pith.v, &s.rho[assign[i]]);
            }
        }
        if (!evenRings)
            for (size_t k = 1; k + 1 < s.rho.size(); ++k)
                problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SmoothWidthCost, 1, 1, 1, 1>(new SmoothWidthCost{1.0}),
                                         nullptr, &s.rho[k - 1], &s.rho[k], &s.rho[k + 1]);
        if (fixTilt) problem.SetManifold(s.pith.v, new ceres::SubsetManifold(4, {2, 3}));
        else {
            // The block was cut along the grain: a tilt of 0.5 (27°) costs as much as every point
            // a Huber scale off its ring (a prior, not a bound: the data can pay for a real tilt).
            problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TiltPrior, 2, 4>(
                                         new TiltPrior{std::sqrt(double(points.size())) * delta / 0.5}),
                                     nullptr, s.pith.v);
        }
        ceres::Solver::Options so;
        so.linear_solver_type = ceres::DENSE_QR;
        so.max_num_iterations = 50;
        so.num_threads = 1;
        so.logging_type = ceres::SILENT;
        ceres::Solver::Summary summary;
        ceres::Solve(so, &problem, &summary);
        if (evenRings) {
            first = even[0];
            width = even[1];
        }
        std::sort(s.rho.begin(), s.rho.end());
    }
    if (evenRings)
        for (size_t k = 0; k < s.rho.size(); ++k) s.rho[k] = first + k * width;
    // The residuals, within half a ring of their ring (the others are another ring's or noise).
    double ss = 0;
    int n = 0;
    const double w = s.rho.size() > 1 ? (s.rho.back() - s.rho.front()) / (s.rho.size() - 1) : lambda;
    for (size_t i = 0; i < points.size(); ++i) {
        const double rr = radiusOf(s.pith, points[i].pBlock);
        const double d = rr - s.rho[nearestRing(s.rho, rr)];
        ss += d * d;
        ++n;
    }
    s.rmsMm = std::sqrt(ss / std::max(1, n));
    s.rmsRings = s.rmsMm / w;
    return s;
}


/// The standard errors of the pith's four parameters (Ceres' covariance, scaled by the
/// residuals' variance).
void pithErrors(const std::vector<RingPixel>& points, Solution s, double se[4]) {
    for (int i = 0; i < 4; ++i) se[i] = 0;
    ceres::Problem problem;
    for (const RingPixel& q : points) {
        const double rr = radiusOf(s.pith, q.pBlock);
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RingPointCost, 1, 4, 1>(new RingPointCost{q.pBlock, q.normalBlock}), nullptr,
                                 s.pith.v, &s.rho[nearestRing(s.rho, rr)]);
    }
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks{{s.pith.v, s.pith.v}};
    if (!cov.Compute(blocks, &problem)) return;
    double c[16];
    cov.GetCovarianceBlock(s.pith.v, s.pith.v, c);
    const double var = s.rmsMm * s.rmsMm;
    for (int i = 0; i < 4; ++i) se[i] = std::sqrt(std::max(0.0, c[5 * i] * var));
}

/// The rotation and translation from the block's frame to the log's: the pith the log's y
/// axis, the block's centre at azimuth 0 (+x), half way up a log long enough for the block.
Placement placementOf(const BlockRingModel& m, const Vec3d& size, double& logLengthMm) {
    const Vec3d d = normalize(m.pithDir);
    const Vec3d toCentre = Vec3d{0, 0, 0} - m.pithPoint;
    const double h0 = dot(toCentre, d);
    Vec3d e = toCentre - d * h0;
    Vec3d xHat = length(e) > 1e-9 ? normalize(e) : normalize(cross(d, std::fabs(d.z) < 0.9 ? Vec3d{0, 0, 1} : Vec3d{1, 0, 0}));
    xHat = normalize(xHat - d * dot(xHat, d));
    const Vec3d zHat = cross(xHat, d);
    // The block's corners' heights along the pith, about its centre.
    double reach = 0;
    for (int c = 0; c < 8; ++c) {
        const Vec3d corner{(c & 1 ? 0.5 : -0.5) * size.x, (c & 2 ? 0.5 : -0.5) * size.y, (c & 4 ? 0.5 : -0.5) * size.z};
        reach = std::max(reach, std::fabs(dot(corner, d)));
    }
    logLengthMm = std::ceil(2 * reach + 20);
    const double yCentre = 0.5 * logLengthMm;
    Placement p;
    const Vec3d rows[3] = {xHat, d, zHat};
    for (int i = 0; i < 3; ++i) {
        p.r[i][0] = rows[i].x;
        p.r[i][1] = rows[i].y;
        p.r[i][2] = rows[i].z;
    }
    // pLog = R·(pBlock − P0) + (0, yCentre − h0, 0).
    const Vec3d rp = p.dirToLog(m.pithPoint);
    p.tMm = Vec3d{0, yCentre - h0, 0} - rp;
    return p;
}

/// The config of the fitted rings: the base config's wood, the measured widths, the block.
LogConfig configOf(const BlockRingModel& m, const Vec3d& size, const BlockFitOptions& o, std::vector<std::string>& notes) {
    ConfigSources src;
    src.species = o.species;
    LogConfig c = loadConfig(src).config;
    c.seed = o.seed;
    const std::vector<double>& rho = m.boundaryMm;
    const double w = m.meanWidthMm();
    // Inner rings: the pith to the first boundary in rings of the mean width.
    // A far pith (the rings nearly planes across the block) would need a ring count no tree has:
    // at most 2000 rings inside the first boundary, wider than those seen where need be.
    const int inner = std::clamp(static_cast<int>(std::lround(rho.front() / w)), 1, kMaxInnerRings);
    std::vector<double> widths(inner, rho.front() / inner);
    if (inner == kMaxInnerRings && rho.front() / inner > 1.5 * w)
        notes.push_back("the pith lies " + std::to_string(std::lround(rho.front())) + " mm inside the first ring seen: "
                        "the config's " + std::to_string(inner) + " rings there are " +
                        std::to_string(std::lround(rho.front() / inner)) + " mm wide (none is seen)");
    for (size_t k = 1; k < rho.size(); ++k) widths.push_back(rho[k] - rho[k - 1]);
    // Outer rings: past the block's farthest corner and the sapwood, in rings of the mean width.
    double rMax = 0;
    Pith p;
    p.v[0] = m.pithPoint.x;
    p.v[1] = m.pithPoint.z;
    p.v[2] = m.pithDir.x / m.pithDir.y;
    p.v[3] = m.pithDir.z / m.pithDir.y;
    for (int k = 0; k < 8; ++k) {
        const Vec3d corner{(k & 1 ? 0.5 : -0.5) * size.x, (k & 2 ? 0.5 : -0.5) * size.y, (k & 4 ? 0.5 : -0.5) * size.z};
        rMax = std::max(rMax, radiusOf(p, corner));
    }
    const int outer = static_cast<int>(std::ceil(std::max(0.0, rMax - rho.back()) / w)) + 2 + c.rings.sapwoodYears;
    for (int k = 0; k < outer; ++k) widths.push_back(w);
    c.rings.widthsMm = widths;
    c.rings.latewoodFractions.clear();
    c.rings.years = static_cast<int>(widths.size());
    double sum = 0;
    for (double x : widths) sum += x;
    c.rings.widthMm = sum / widths.size();
    c.rings.widthJitter = 0;
    c.rings.juvenile = 0;
    c.rings.juvenileYears = 0;
    c.rings.fluctuation = 0;
    c.rings.eccentricity = 0;
    c.rings.taperMmPerM = 0;
    c.rings.firstYear = 0;
    c.rings.seriesSource = "fitted to a block's faces";
    c.log.radiusMm.reset();
    c.knots = KnotParams{};  // no knot the photos do not show
    if (o.species.empty()) {
        // No species named: the photos' rings and colours only (the default config's pores and
        // rays are an oak's, which the photos need not show).
        c.vessels = VesselParams{};
        c.rays = RayParams{};
        c.fiber = FiberParams{};
    }
    c.color.heartwoodRgb = {1, 1, 1};
    double length = 0;
    const Placement place = placementOf(m, size, length);
    c.log.lengthMm = length;
    c.block.sizeMm = std::array<double, 3>{size.x, size.y, size.z};
    c.block.placement = place.matrix();
    return c;
}

/// The layers' deformation (fitLayers) on top of the fitted rings, kept in `c` (and the rings'
/// radii in `fit`) only if the config's own growth time is then nearer whole years at the
/// boundary points (by 5 % or more).
void deformLayers(LogConfig& c, BlockFit& fit, const std::vector<RingPixel>& points, const Pith& pith,
                  const BlockFitOptions& o) {
    const LayerFit lf = fitLayers(points, pith, fit.rings.boundaryMm, o.sizeMm, kLayerColumns, kLayerRows);
    if (!lf.ok) return;
    // Worth its controls? Akaike's criterion with the lines as the independent data (a line's
    // pixels move together: counting them would buy any deformation): the points' squared
    // error must fall by more than exp(−2k / lines).
    const double k = static_cast<double>(lf.controlsMm.size()), nEff = std::max(1, lf.lines);
    if (!(nEff * 2 * std::log(lf.rmsMm / lf.plainRmsMm) + 2 * k < 0)) {
        char line[200];
        std::snprintf(line, sizeof line, "the layers' deformation lowered the boundaries' RMS too little for its %d controls "
                                         "(%.2f → %.2f mm over %d lines): left out",
                      static_cast<int>(k), lf.plainRmsMm, lf.rmsMm, lf.lines);
        fit.notes.push_back(line);
        return;
    }
    BlockRingModel m = fit.rings;
    m.boundaryMm = lf.rho;
    std::vector<std::string> notes;
    LogConfig d = configOf(m, o.sizeMm, o, notes);
    // The config's y is the height along the pith from the block's centre, plus half the log.
    const double yCentre = 0.5 * d.log.lengthMm;
    d.rings.deformationMm = lf.controlsMm;
    d.rings.deformationColumns = lf.columns;
    d.rings.deformationThetaDeg = {lf.theta0Deg, lf.theta1Deg};
    d.rings.deformationYMm = {lf.h0Mm + yCentre, lf.h1Mm + yCentre};
    std::vector<Vec3d> at(points.size());
    for (size_t i = 0; i < points.size(); ++i) at[i] = points[i].pBlock;
    const double before = ringAgeRms(c, at), after = ringAgeRms(d, at);
    char line[200];
    if (!(after < 0.95 * before)) {
        std::snprintf(line, sizeof line, "the layers' deformation brought the boundaries no nearer (%.3f → %.3f ring RMS): "
                                         "left out", before, after);
        fit.notes.push_back(line);
        return;
    }
    double largest = 0;
    for (double v : lf.controlsMm) largest = std::max(largest, std::fabs(v));
    std::snprintf(line, sizeof line, "the layers deformed by up to %.2f mm (%d × %d controls): the boundaries %.3f → %.3f ring RMS",
                  largest, kLayerColumns, kLayerRows, before, after);
    fit.notes.push_back(line);
    fit.rings = m;
    c = d;
}

BlockFit fitBlockWith(const std::vector<BlockFace>& faces, const BlockFitOptions& o, bool nullModel) {
    const auto t0 = std::chrono::steady_clock::now();
    const Vec3d size = o.sizeMm;
    if (!(size.x > 0 && size.y > 0 && size.z > 0 && size.x < 1e5 && size.y < 1e5 && size.z < 1e5))
        throw InputError::forParameter("BlockFitOptions::sizeMm", "expected W,H,D in mm, each in (0, 1e5], got " +
                                                                     formatNumber(size.x) + "," + formatNumber(size.y) + "," + formatNumber(size.z));
    checkFaceShapes(faces, size);
    tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
    std::vector<BlockFace> used;
    for (const BlockFace& f : faces)
        if (o.fitFaces.find(f.name) != std::string::npos) used.push_back(f);
    used = withRingLines(used, o.rings);
    const bool found = std::any_of(used.begin(), used.end(), [](const BlockFace& f) { return f.ringsFound; });
    BlockFit fit;
    arena.execute([&] {
        Stage stage(o.reporter, nullModel ? "fitting the null model" : "fitting the block", 4);
        int facesUsed = 0;
        const std::vector<RingPixel> points = boundaryPoints(used, size, facesUsed);
        if (facesUsed < 2) {
            // One face's lines alone leave the pith's distance along that face's normal free.
            std::string maps, found;
            for (const BlockFace& f : used)
                if (f.hasRings()) (f.ringsFound ? found : maps) += f.name;
            throw InputError::forParameter(
                "BlockFitOptions::rings",
                "expected ring lines (20 pixels or more) on at least two faces, found them on " + std::to_string(facesUsed) +
                    " (faces with ring maps: " + (maps.empty() ? std::string("none") : maps) +
                    "; faces whose photos were searched: " + (found.empty() ? std::string("none") : found) + ")");
        }
        double pixelMm = 1e9;
        for (const BlockFace& f : faces) pixelMm = std::min(pixelMm, facePlane(f, size).pixelMm);
        const std::vector<Candidate> starts = searchStarts(points, size, pixelMm, 12);
        stage.add();
        if (o.reporter && o.reporter->interrupted()) throw Interrupted();
        std::vector<Solution> solutions(starts.size());
        tbb::parallel_for(size_t(0), starts.size(), [&](size_t i) {
            solutions[i] = refine(points, starts[i], nullModel, nullModel);
        });
        // The solution whose boundaries lie nearest the maps' within the faces, both ways.
        std::vector<double> chamfer(solutions.size());
        tbb::parallel_for(size_t(0), solutions.size(), [&](size_t i) { chamfer[i] = chamferOf(solutions[i], used, size); });
        size_t best = 0;
        for (size_t i = 1; i < solutions.size(); ++i)
            if (chamfer[i] < chamfer[best]) best = i;
        if (solutions.empty() || solutions[best].rho.size() < 2)
            throw InputError(faces.front().photoPath + ": the ring boundaries of the faces fit no pith position "
                                                       "(fewer than two rings found)");
        Solution s = solutions[best];
        stage.add();
        if (o.reporter && o.reporter->interrupted()) throw Interrupted();
        {
            // Nearly planar rings put the pith anywhere far off: past 100 block sides it is
            // brought in to 100 sides along its perpendicular (the rings' radii with it), which
            // bends them across the block by at most side²/800 (0.06 mm at 5 m for a 50 mm block).
            const double side = std::max({size.x, size.y, size.z}), limit = 100 * side;
            const Vec3d p0{s.pith.v[0], 0, s.pith.v[1]}, d = normalize(Vec3d{s.pith.v[2], 1, s.pith.v[3]});
            const Vec3d toCentre = Vec3d{} - p0, e = toCentre - d * dot(toCentre, d);
            const double far = length(e);
            if (far > limit) {
                const Vec3d moved = p0 + e * ((far - limit) / far);
                const Vec3d back = moved - d * (moved.y / d.y);  // on the y = 0 plane
                s.pith.v[0] = back.x, s.pith.v[1] = back.z;
                for (double& r : s.rho) r -= far - limit;
                fit.notes.push_back("the rings are nearly planes: the pith, " + std::to_string(std::lround(far)) +
                                    " mm off, was brought in to " + std::to_string(std::lround(limit)) + " mm");
            }
        }
        double se[4];
        pithErrors(points, s, se);
        fit.rings.pithPoint = {s.pith.v[0], 0, s.pith.v[1]};
        fit.rings.pithDir = normalize(Vec3d{s.pith.v[2], 1, s.pith.v[3]});
        fit.rings.boundaryMm = s.rho;
        fit.pithSeMm[0] = se[0];
        fit.pithSeMm[1] = se[1];
        fit.tiltSeDeg[0] = se[2] / kDegree;
        fit.tiltSeDeg[1] = se[3] / kDegree;
        fit.residualRmsMm = s.rmsMm;
        fit.boundaryPixels = static_cast<int>(points.size());
        fit.starts = static_cast<int>(starts.size());
        fit.iterations = s.iterations;
        if (!s.converged) fit.notes.push_back("the rings' assignment still changed after 30 rounds");
        LogConfig c = configOf(fit.rings, size, o, fit.notes);
        if (!nullModel && o.deformLayers) deformLayers(c, fit, points, s.pith, o);
        const double phase = fitColours(c, used, found, fit.notes);
        if (phase > 0) {
            // The lines found in the photos are dark bands inside the rings: the colours' phase
            // puts the boundaries where the latewood ends.
            fit.rings.boundaryMm = shiftBoundaries(fit.rings.boundaryMm, phase);
            std::vector<std::string> again;
            LogConfig shifted = configOf(fit.rings, size, o, again);
            shifted.color = c.color;
            shifted.rings.latewoodFraction = c.rings.latewoodFraction;
            shifted.rings.transition = c.rings.transition;
            c = shifted;
            char line[160];
            std::snprintf(line, sizeof line, "rings found in the photos: the lines found lie at %.2f of their ring "
                                             "(0 and 1 its boundaries; from the colours)", phase);
            fit.notes.push_back(line);
        }
        stage.add();
        fit.toml = toToml(c);
        fit.config = parseConfig(fit.toml, "the fitted block").config;  // what FIT.toml reads back as
        const double w = fit.rings.meanWidthMm();
        for (const BlockFace& f : withRingLines(faces, BlockRings::Auto)) {
            FaceScore sc = scoreFace(fit.config, f, w);
            sc.fitted = o.fitFaces.find(f.name) != std::string::npos;
            fit.scores.push_back(sc);
        }
        stage.add();
    });
    fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return fit;
}

}  // namespace

/// The symmetric RMS distance, in pixels, between the maps' boundary lines and the solution's
/// on every face with a map (the ring index is the number of boundaries below the radius).
double block::chamferOf(const Solution& s, const std::vector<BlockFace>& faces, const Vec3d& size) {
    if (s.rho.size() < 2) return 1e300;
    double ss = 0;
    size_t n = 0;
    for (const BlockFace& f : faces) {
        if (!f.hasRings()) continue;
        const SlicePlane plane = facePlane(f, size);
        const int w = f.width, h = f.height;
        std::vector<int> ring(static_cast<size_t>(w) * h);
        for (int r = 0; r < h; ++r)
            for (int c = 0; c < w; ++c) {
                const double rr = radiusOf(s.pith, plane.at(c + 0.5, r + 0.5));
                ring[static_cast<size_t>(r) * w + c] = static_cast<int>(std::upper_bound(s.rho.begin(), s.rho.end(), rr) - s.rho.begin());
            }
        std::vector<uint8_t> model(ring.size(), 0), data(ring.size(), 0);
        for (int r = 0; r < h; ++r)
            for (int c = 0; c < w; ++c) {
                const size_t i = static_cast<size_t>(r) * w + c;
                if ((c + 1 < w && ring[i + 1] != ring[i]) || (r + 1 < h && ring[i + w] != ring[i])) model[i] = 1;
            }
        for (const RingPixel& p : ringRidges(f, f.rings, size)) data[static_cast<size_t>(p.row) * w + p.col] = 1;
        const std::vector<double> toModel = distanceSquared(model, w, h), toData = distanceSquared(data, w, h);
        const double cap = double(w) * w + double(h) * h;
        for (size_t i = 0; i < data.size(); ++i) {
            if (data[i]) ss += std::min(cap, toModel[i]), ++n;
            if (model[i]) ss += std::min(cap, toData[i]), ++n;
        }
    }
    return n ? std::sqrt(ss / n) : 1e300;
}

BlockFit fitBlock(const std::vector<BlockFace>& faces, const BlockFitOptions& options) {
    return fitBlockWith(faces, options, false);
}

BlockFit fitBlockNull(const std::vector<BlockFace>& faces, const BlockFitOptions& options) {
    return fitBlockWith(faces, options, true);
}

}  // namespace xylo
