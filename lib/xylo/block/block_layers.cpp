// The layers' deformation fitted to a block's ring boundaries: a cubic B-spline D(θ, h) over the
// block's span of θ (about the pith) and height, by which every layer lies farther out (the
// config's rings.deformation_*; docs/model.md "Deformed layers"), solved with the pith and the
// rings' radii by the same alternation of assignment and Ceres solve as the plain fit.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <ceres/ceres.h>

#include "xylo/block/block_geometry.h"
#include "xylo/model/layer_shift.h"

namespace xylo::block {

namespace {

constexpr int kCols = 6, kRows = 3, kControls = kCols * kRows;

/// The solution's frame: the pith's direction, the block's azimuth 0 (x̂, toward its centre)
/// and ẑ = x̂ × d, as the config's log frame has them (block_fit.cpp placementOf).
struct Frame {
    Vec3d p0, d, x, z;
    double hCentre = 0;
    bool ok = false;
};

Frame frameOf(const Pith& pith) {
    Frame f;
    f.p0 = {pith.v[0], 0, pith.v[1]};
    f.d = normalize(Vec3d{pith.v[2], 1, pith.v[3]});
    const Vec3d toCentre = Vec3d{} - f.p0;
    f.hCentre = dot(toCentre, f.d);
    const Vec3d e = toCentre - f.d * f.hCentre;
    if (!(length(e) > 1e-9)) return f;
    f.x = normalize(e);
    f.z = cross(f.x, f.d);
    f.ok = true;
    return f;
}

/// θ about the pith (0 toward the block's centre) and the height about the block's centre.
void polar(const Frame& f, const Vec3d& p, double& theta, double& h) {
    const Vec3d v = p - f.p0;
    const double along = dot(v, f.d);
    const Vec3d u = v - f.d * along;
    theta = std::atan2(dot(u, f.z), dot(u, f.x));
    h = along - f.hCentre;
}

/// The B-spline's 16 weights of a point and the controls they multiply.
struct Design {
    int index[16];
    double weight[16];
};

Design designAt(const Solution& s, double theta, double h) {
    Design d;
    double wu[4], dwu[4], wv[4], dwv[4];
    int iu, iv;
    const int cols = s.shiftColumns, rows = static_cast<int>(s.shift.size()) / std::max(1, s.shiftColumns);
    LayerShift::weights((theta - s.theta0) * (cols - 1) / (s.theta1 - s.theta0), cols, iu, wu, dwu);
    LayerShift::weights((h - s.h0) * (rows - 1) / (s.h1 - s.h0), rows, iv, wv, dwv);
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
            d.index[4 * a + b] = std::clamp(iv + a, 0, rows - 1) * cols + std::clamp(iu + b, 0, cols - 1);
            d.weight[4 * a + b] = wv[a] * wu[b];
        }
    return d;
}

double shiftAt(const Solution& s, const Design& d) {
    double v = 0;
    for (int k = 0; k < 16; ++k) v += d.weight[k] * s.shift[d.index[k]];
    return v;
}

/// A boundary point's in-face distance to its ring of the deformed layers.
struct DeformedRingCost {
    Vec3d p, n;
    Design design;
    template <typename T>
    bool operator()(const T* pith, const T* rho, const T* controls, T* residual) const {
        T shift(0);
        for (int k = 0; k < 16; ++k) shift += T(design.weight[k]) * controls[design.index[k]];
        residual[0] = (radiusOf<T>(pith, p) - shift - rho[0]) / inFaceGradient<T>(pith, p, n);
        return true;
    }
};

/// The controls' second differences along θ and height (smoothness), and no part the pith
/// already is: a constant (the rings' radii), a slope across θ (the pith's place sideways), one
/// along the height and its change across θ (the pith's tilt), a parabola across θ (the pith's
/// distance). Without these the deformation and the pith trade places from round to round.
struct ShiftPrior {
    double smooth, moment, ridge;
    template <typename T>
    bool operator()(const T* c, T* residual) const {
        int k = 0;
        for (int r = 0; r < kRows; ++r)
            for (int i = 1; i + 1 < kCols; ++i)
                residual[k++] = T(smooth) * (c[r * kCols + i - 1] - T(2) * c[r * kCols + i] + c[r * kCols + i + 1]);
        for (int i = 0; i < kCols; ++i)
            for (int r = 1; r + 1 < kRows; ++r)
                residual[k++] = T(smooth) * (c[(r - 1) * kCols + i] - T(2) * c[r * kCols + i] + c[(r + 1) * kCols + i]);
        T m[5] = {T(0), T(0), T(0), T(0), T(0)};
        const double uMid = 0.5 * (kCols - 1), vMid = 0.5 * (kRows - 1);
        double u2Mean = 0;
        for (int i = 0; i < kCols; ++i) u2Mean += (i - uMid) * (i - uMid) / kCols;
        for (int r = 0; r < kRows; ++r)
            for (int i = 0; i < kCols; ++i) {
                const double u = i - uMid, v = r - vMid;
                const T x = c[r * kCols + i];
                m[0] += x, m[1] += T(u) * x, m[2] += T(v) * x, m[3] += T(u * u - u2Mean) * x, m[4] += T(u * v) * x;
            }
        for (const T& x : m) residual[k++] = T(moment) * x / T(kControls);
        for (int i = 0; i < kControls; ++i) residual[k++] = T(ridge) * c[i];  // controls no point sees stay near 0
        return true;
    }
};
constexpr int kPriorResiduals = kRows * (kCols - 2) + kCols * (kRows - 2) + 5 + kControls;

struct TiltHold {
    double weight;
    template <typename T>
    bool operator()(const T* pith, T* residual) const {
        residual[0] = T(weight) * pith[2];
        residual[1] = T(weight) * pith[3];
        return true;
    }
};

}  // namespace

double ringRadius(const Solution& s, const Vec3d& p) {
    const double r = radiusOf(s.pith, p);
    if (s.shift.empty()) return r;
    double theta, h;
    polar(frameOf(s.pith), p, theta, h);
    return r - shiftAt(s, designAt(s, theta, h));
}

Solution deformLayers(const std::vector<RingPixel>& points, const Solution& start, const Vec3d& size) {
    Solution s = start;
    Frame f = frameOf(s.pith);
    const double diagonal = length(size);
    if (!f.ok || s.rho.size() < 3 || length(Vec3d{} - f.p0 - f.d * f.hCentre) < diagonal) return start;  // a pith in or by the block
    // The controls' span: the block's corners' θ and heights, 5 % wider.
    double t0 = 1e9, t1 = -1e9, h0 = 1e9, h1 = -1e9;
    for (int c = 0; c < 8; ++c) {
        const Vec3d corner{(c & 1 ? 0.5 : -0.5) * size.x, (c & 2 ? 0.5 : -0.5) * size.y, (c & 4 ? 0.5 : -0.5) * size.z};
        double th, h;
        polar(f, corner, th, h);
        t0 = std::min(t0, th), t1 = std::max(t1, th), h0 = std::min(h0, h), h1 = std::max(h1, h);
    }
    const double pt = 0.05 * (t1 - t0), ph = 0.05 * (h1 - h0);
    s.theta0 = t0 - pt, s.theta1 = t1 + pt, s.h0 = h0 - ph, s.h1 = h1 + ph;
    s.shift.assign(kControls, 0.0);
    s.shiftColumns = kCols;
    const double width = (s.rho.back() - s.rho.front()) / (s.rho.size() - 1);
    std::vector<int> assign(points.size(), -1);
    std::vector<Design> design(points.size());
    for (int iter = 0; iter < 20; ++iter) {
        f = frameOf(s.pith);
        std::vector<int> next(points.size());
        for (size_t i = 0; i < points.size(); ++i) {
            double th, h;
            polar(f, points[i].pBlock, th, h);
            design[i] = designAt(s, th, h);
            next[i] = nearestRing(s.rho, radiusOf(s.pith, points[i].pBlock) - shiftAt(s, design[i]));
        }
        if (next == assign) {
            s.converged = true;
            break;
        }
        assign = next;
        ceres::Problem::Options po;
        po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
        ceres::Problem problem(po);
        const double delta = 0.15 * width;
        for (size_t i = 0; i < points.size(); ++i)
            problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeformedRingCost, 1, 4, 1, kControls>(
                                         new DeformedRingCost{points[i].pBlock, points[i].normalBlock, design[i]}),
                                     new ceres::HuberLoss(delta), s.pith.v, &s.rho[assign[i]], s.shift.data());
        const double n = static_cast<double>(points.size());
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ShiftPrior, kPriorResiduals, kControls>(
                                     new ShiftPrior{0.05 * std::sqrt(n / kControls), std::sqrt(n) * 100, 0.05 * std::sqrt(n / kControls)}),
                                 nullptr, s.shift.data());
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TiltHold, 2, 4>(new TiltHold{std::sqrt(n) * delta / 0.5}),
                                 nullptr, s.pith.v);
        ceres::Solver::Options so;
        so.linear_solver_type = ceres::DENSE_QR;
        so.max_num_iterations = 50;
        so.num_threads = 1;
        so.logging_type = ceres::SILENT;
        ceres::Solver::Summary summary;
        ceres::Solve(so, &problem, &summary);
        std::sort(s.rho.begin(), s.rho.end());
        s.iterations = start.iterations + iter + 1;
        if (std::getenv("XYLO_DEBUG_BLOCK")) {
            std::fprintf(stderr, "iter %d: cost %g -> %g, pith %g %g %g %g, rings %zu, shift", iter, summary.initial_cost, summary.final_cost, s.pith.v[0], s.pith.v[1], s.pith.v[2], s.pith.v[3], s.rho.size());
            for (double c : s.shift) std::fprintf(stderr, " %.3g", c);
            std::fprintf(stderr, "\n");
        }
    }
    double ss = 0;
    for (const RingPixel& q : points) {
        const double rr = ringRadius(s, q.pBlock);
        const double d = rr - s.rho[nearestRing(s.rho, rr)];
        ss += d * d;
    }
    s.rmsMm = std::sqrt(ss / std::max<size_t>(1, points.size()));
    s.rmsRings = s.rmsMm / width;
    return s;
}

}  // namespace xylo::block
