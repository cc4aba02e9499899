// The growth layers' deformation fitted to a block's ring boundaries about the fitted pith, with
// the rings' radii, in the terms the config's field draws (rings.deformation_*).
#include <algorithm>
#include <cmath>
#include <map>

#include <ceres/ceres.h>

#include "xylo/block/block_geometry.h"
#include "xylo/model/layer_shift.h"

namespace xylo::block {

namespace {

/// The prior's weights, in units of w (below): smoothness across θ and along h, the ridge.
/// Measured on a synthetic block whose layers are deformed in θ and change linearly up its
/// height (tests/test_block_fit.cpp): along h 1× bulges the middle (the inside 0.13 ring off
/// where no face sees it), 10× and 100× hold it (0.037); across θ 0.3 to 1 (0.033–0.037).
constexpr double kSmoothTheta = 0.3, kSmoothH = 100, kRidge = 0.01;
/// The largest control, in mean ring widths.
constexpr double kMaxShiftRings = 1.5;

/// A point's B-spline weights over the controls.
struct Design {
    int index[16];
    double weight[16];
};

/// θ about the pith (0 toward the block's centre) and h along it from the block's centre.
struct PithFrame {
    Vec3d p0, d, x, z;
    double hCentre = 0;
    bool ok = false;
    explicit PithFrame(const Pith& p) {
        p0 = {p.v[0], 0, p.v[1]};
        d = normalize(Vec3d{p.v[2], 1, p.v[3]});
        hCentre = dot(Vec3d{} - p0, d);
        const Vec3d e = Vec3d{} - p0 - d * hCentre;
        if (!(length(e) > 1e-9)) return;
        x = normalize(e);
        z = cross(x, d);
        ok = true;
    }
    void polar(const Vec3d& q, double& theta, double& h) const {
        const Vec3d v = q - p0;
        const double along = dot(v, d);
        const Vec3d u = v - d * along;
        theta = std::atan2(dot(u, z), dot(u, x));
        h = along - hCentre;
    }
};

/// A boundary point's in-face distance to its ring of the deformed layers: (r − D − ρ_k) over
/// the radius's in-face gradient (D's own, a few per cent of it, left out).
struct LayerCost {
    double r, gradient;
    Design design;
    template <typename T>
    bool operator()(T const* const* blocks, T* residual) const {
        const T* rho = blocks[0];
        const T* c = blocks[1];
        T shift(0);
        for (int k = 0; k < 16; ++k) shift += T(design.weight[k]) * c[design.index[k]];
        residual[0] = (T(r) - shift - rho[0]) / T(gradient);
        return true;
    }
};

/// Smoothness (second differences along θ, and far stiffer along h: the layers' pattern is
/// carried up the stem, as a tree's are, so between the end faces it goes from one to the other
/// rather than bulging where no face sees it) and a ridge (controls no point sees stay near zero;
/// it also settles the one thing D and the radii share, a constant).
struct LayerPrior {
    int columns, rows;
    double smoothTheta, smoothH, ridge;
    int count() const { return rows * (columns - 2) + columns * std::max(0, rows - 2) + rows * columns; }
    template <typename T>
    bool operator()(T const* const* blocks, T* residual) const {
        const T* c = blocks[0];
        int k = 0;
        for (int r = 0; r < rows; ++r)
            for (int i = 1; i + 1 < columns; ++i)
                residual[k++] = T(smoothTheta) * (c[r * columns + i - 1] - T(2) * c[r * columns + i] + c[r * columns + i + 1]);
        for (int i = 0; i < columns; ++i)
            for (int r = 1; r + 1 < rows; ++r)
                residual[k++] = T(smoothH) * (c[(r - 1) * columns + i] - T(2) * c[r * columns + i] + c[(r + 1) * columns + i]);
        for (int i = 0; i < rows * columns; ++i) residual[k++] = T(ridge) * c[i];
        return true;
    }
};

}  // namespace

LayerFit fitLayers(const std::vector<RingPixel>& points, const Pith& pith, const std::vector<double>& rhoIn,
                   const Vec3d& size, int columns, int rows) {
    LayerFit out;
    const PithFrame f0(pith);
    if (!f0.ok || rhoIn.size() < 3 || points.size() < 50 || columns < 3 || rows < 2) return out;
    double t0 = 1e9, t1 = -1e9, h0 = 1e9, h1 = -1e9;
    for (int k = 0; k < 8; ++k) {
        const Vec3d corner{(k & 1 ? 0.5 : -0.5) * size.x, (k & 2 ? 0.5 : -0.5) * size.y, (k & 4 ? 0.5 : -0.5) * size.z};
        double th, h;
        f0.polar(corner, th, h);
        t0 = std::min(t0, th), t1 = std::max(t1, th), h0 = std::min(h0, h), h1 = std::max(h1, h);
    }
    if (!(t1 - t0 > 1e-9) || !(t1 - t0 < 0.9 * kPi)) return out;  // the pith by or in the block
    const double pt = 0.1 * (t1 - t0), ph = 0.1 * (h1 - h0);
    t0 -= pt, t1 += pt, h0 -= ph, h1 += ph;
    const int controls = columns * rows;
    const size_t n = points.size();
    std::vector<double> c(controls, 0.0), rho = rhoIn, r(n), gradient(n);
    std::vector<Design> design(n);
    for (size_t i = 0; i < n; ++i) {
        double th, h;
        f0.polar(points[i].pBlock, th, h);
        double wu[4], dwu[4], wv[4], dwv[4];
        int iu, iv;
        LayerShift::weights((th - t0) * (columns - 1) / (t1 - t0), columns, iu, wu, dwu);
        LayerShift::weights((h - h0) * (rows - 1) / (h1 - h0), rows, iv, wv, dwv);
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b) {
                design[i].index[4 * a + b] = std::clamp(iv + a, 0, rows - 1) * columns + std::clamp(iu + b, 0, columns - 1);
                design[i].weight[4 * a + b] = wv[a] * wu[b];
            }
        r[i] = radiusOf(pith, points[i].pBlock);
        gradient[i] = inFaceGradient<double>(pith.v, points[i].pBlock, points[i].normalBlock);
    }
    const auto ringRadius = [&](size_t i) {
        double v = 0;
        for (int k = 0; k < 16; ++k) v += design[i].weight[k] * c[design[i].index[k]];
        return r[i] - v;
    };
    const auto rms = [&] {
        double ss = 0;
        for (size_t i = 0; i < n; ++i) {
            const double rr = ringRadius(i), d = rr - rho[nearestRing(rho, rr)];
            ss += d * d;
        }
        return std::sqrt(ss / n);
    };
    out.plainRmsMm = rms();
    const double width = (rho.back() - rho.front()) / (rho.size() - 1), delta = 0.15 * width;
    const double nd = static_cast<double>(n);
    std::vector<int> assign(n, -1);
    // A line drawn without a break is one ring's boundary: its points go to one ring, the median
    // of their nearest (a wavy line strays by a ring and more from the concentric start).
    std::map<int, std::vector<size_t>> lines;
    for (size_t i = 0; i < n; ++i)
        if (points[i].line >= 0) lines[points[i].line].push_back(i);
    out.lines = static_cast<int>(lines.size());
    std::vector<int> nearest;
    for (int round = 0; round < 15; ++round) {
        std::vector<int> next(n);
        for (size_t i = 0; i < n; ++i) next[i] = nearestRing(rho, ringRadius(i));
        for (const auto& [id, members] : lines) {
            nearest.clear();
            for (const size_t i : members) nearest.push_back(next[i]);
            std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
            const int k = nearest[nearest.size() / 2];
            for (const size_t i : members) next[i] = k;
        }
        if (next == assign) break;
        assign = next;
        ceres::Problem problem;
        for (size_t i = 0; i < n; ++i) {
            auto* cost = new ceres::DynamicAutoDiffCostFunction<LayerCost, 8>(new LayerCost{r[i], gradient[i], design[i]});
            cost->AddParameterBlock(1);
            cost->AddParameterBlock(controls);
            cost->SetNumResiduals(1);
            problem.AddResidualBlock(cost, new ceres::HuberLoss(delta), &rho[assign[i]], c.data());
        }
        // The priors' weights against the points': a small share of the data per control (w:
        // 0.05 of a point's weight times sqrt(points per control)) across θ, a hundred times
        // that along h, the ridge a hundredth.
        const double w = 0.05 * std::sqrt(nd / controls);
        const LayerPrior prior{columns, rows, kSmoothTheta * w, kSmoothH * w, kRidge * w};
        auto* pc = new ceres::DynamicAutoDiffCostFunction<LayerPrior, 8>(new LayerPrior(prior));
        pc->AddParameterBlock(controls);
        pc->SetNumResiduals(prior.count());
        problem.AddResidualBlock(pc, nullptr, c.data());
        // A layer moved by more than a ring and a half is a ring misnamed, not a deformation:
        // the controls are held within that (CN03 fitted without C reached 16 mm, seven rings,
        // where no face saw it).
        for (int k = 0; k < controls; ++k) {
            problem.SetParameterLowerBound(c.data(), k, -kMaxShiftRings * width);
            problem.SetParameterUpperBound(c.data(), k, kMaxShiftRings * width);
        }
        ceres::Solver::Options so;
        so.linear_solver_type = ceres::DENSE_QR;
        so.max_num_iterations = 30;
        so.num_threads = 1;
        so.logging_type = ceres::SILENT;
        ceres::Solver::Summary summary;
        ceres::Solve(so, &problem, &summary);
        std::sort(rho.begin(), rho.end());
    }
    out.controlsMm = c;
    out.columns = columns;
    out.theta0Deg = t0 * 180 / kPi, out.theta1Deg = t1 * 180 / kPi;
    out.h0Mm = h0, out.h1Mm = h1;
    out.rho = rho;
    out.rmsMm = rms();
    out.ok = true;
    return out;
}

}  // namespace xylo::block
