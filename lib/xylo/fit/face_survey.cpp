// What a face image shows: scale split of the lightness's detail, the coarse lines' lean, and the
// Poincaré index of the coarse line field.
#include "xylo/fit/face_survey.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "xylo/image/filter.h"

namespace xylo {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Coarse lines (bands, 2–16 px) crossing the fine streaks at this mean angle or more are bands
/// of rings, not fibres (measured on the real faces of tests/data/mokume: fibre faces 4–5°,
/// faces showing ring figure or a knot's rings 13–43°; docs/model.md "What a face shows").
constexpr double kCrossDeg = 10;
/// End grain: coarse lines leaning over 45° from the axis and over this share of the fine
/// streaks too (on a long-grain face the fibres follow the axis whatever the bands do: 5–26 %;
/// end faces 41–84 %).
constexpr double kEndGrainSteep = 0.35;
/// A Poincaré index this near +1 round a circle: rings closing round a point.
constexpr double kKnotIndex = 0.75;

struct Tensor {
    std::vector<float> uu, uv, vv;
};

/// The structure tensor of `g` (gradient σ = gradPx, window σ = windowPx), in image axes u right, v up.
Tensor tensor(const std::vector<float>& g, int w, int h, double gradPx, double windowPx) {
    const int r = static_cast<int>(std::ceil(3 * gradPx));
    const std::vector<double> k0 = gaussianKernel(gradPx, r), k1 = gaussianDerivativeKernel(gradPx, r);
    std::vector<float> tmp(g.size()), gu(g.size()), gv(g.size());
    filterCols(g, tmp, w, h, k0);
    filterRows(tmp, gu, w, h, k1);
    filterRows(g, tmp, w, h, k0);
    filterCols(tmp, gv, w, h, k1);  // ∂/∂row = −∂/∂v: the sign cancels in the tensor's products but uv
    Tensor t{std::vector<float>(g.size()), std::vector<float>(g.size()), std::vector<float>(g.size())};
    for (size_t i = 0; i < g.size(); ++i) {
        const float a = gu[i], b = -gv[i];
        t.uu[i] = a * a, t.uv[i] = a * b, t.vv[i] = b * b;
    }
    t.uu = gaussianBlur(t.uu, w, h, windowPx);
    t.uv = gaussianBlur(t.uv, w, h, windowPx);
    t.vv = gaussianBlur(t.vv, w, h, windowPx);
    return t;
}

/// The line direction's doubled angle (of the streak, ⟂ the dominant gradient) and coherence².
void lineAt(const Tensor& t, size_t i, double& psi, double& coh2) {
    const double a = t.uu[i], b = t.uv[i], c = t.vv[i];
    const double tr = a + c, d = std::sqrt((a - c) * (a - c) + 4 * b * b);
    coh2 = tr > 0 ? (d / tr) * (d / tr) : 0;
    // The gradient's doubled angle is atan2(2b, a − c); the line's is that plus π.
    psi = std::atan2(2 * b, a - c) + kPi;
}

}  // namespace

std::string FaceSurvey::shows() const {
    std::string s;
    if (endGrain) s = "end grain (the lines across the tree axis are rings, not fibres)";
    else if (ringBands) s = "bands of rings crossing the fibres (a ring figure)";
    else s = "fibre streaks";
    if (knot) {
        char at[96];
        std::snprintf(at, sizeof at, " and a knot near (%d, %d) px (rings closing round it)", knotCol, knotRow);
        s += at;
    }
    return s;
}

FaceSurvey surveyFace(const std::vector<float>& grey, const std::vector<uint8_t>& inside, int w, int h, double axisU,
                      double axisV, double steepFraction) {
    FaceSurvey s;
    s.steepFraction = steepFraction;
    if (w < 16 || h < 16) return s;
    // Detail by scale: under ~2 px (grey − G2) and 2–16 px (G2 − G16).
    const std::vector<float> g2 = gaussianBlur(grey, w, h, 2), g16 = gaussianBlur(grey, w, h, 16);
    const int margin = 8;
    double fine = 0, coarse = 0;
    for (int r = margin; r + margin < h; ++r)
        for (int c = margin; c + margin < w; ++c) {
            const size_t i = static_cast<size_t>(r) * w + c;
            if (!inside[i]) continue;
            const double f = grey[i] - g2[i], k = g2[i] - g16[i];
            fine += f * f, coarse += k * k;
        }
    s.fineShare = fine + coarse > 0 ? fine / (fine + coarse) : 1;
    // The coarse lines: lean from the axis, and from the fine streaks where both are lines.
    const Tensor t = tensor(g2, w, h, 3, 12), f = tensor(grey, w, h, 1, 3);
    double lean = 0, weight = 0, count = 0, cross = 0, crossWeight = 0;
    for (int r = margin; r + margin < h; ++r)
        for (int c = margin; c + margin < w; ++c) {
            const size_t i = static_cast<size_t>(r) * w + c;
            if (!inside[i]) continue;
            double psi, coh2;
            lineAt(t, i, psi, coh2);
            const double eu = std::cos(0.5 * psi), ev = std::sin(0.5 * psi);
            const double cosLean = std::min(1.0, std::fabs(eu * axisU + ev * axisV));
            lean += coh2 * std::acos(cosLean), weight += coh2, count += 1;
            double psiF, cohF;
            lineAt(f, i, psiF, cohF);
            const double cosCross = std::min(1.0, std::fabs(std::cos(0.5 * (psi - psiF))));
            cross += coh2 * cohF * std::acos(cosCross), crossWeight += coh2 * cohF;
        }
    s.coarseLeanDeg = weight > 0 ? lean / weight * 180 / kPi : 0;
    s.coarseCoherence = count > 0 ? weight / count : 0;
    s.crossDeg = crossWeight > 0 ? cross / crossWeight * 180 / kPi : 0;
    // The Poincaré index of the coarse line field (smoothed further) round circles of radius side/8.
    const double side = std::min(w, h), radius = side / 8;
    const Tensor k = tensor(grey, w, h, 3, side / 24);
    const int steps = 64;
    for (double cy = radius + margin; cy + radius + margin < h; cy += side / 16)
        for (double cx = radius + margin; cx + radius + margin < w; cx += side / 16) {
            double total = 0, prev = 0;
            bool ok = true;
            for (int j = 0; j <= steps && ok; ++j) {
                const double a = 2 * kPi * (j % steps) / steps;
                const int c = static_cast<int>(std::lround(cx + radius * std::cos(a)));
                const int r = static_cast<int>(std::lround(cy - radius * std::sin(a)));
                const size_t i = static_cast<size_t>(r) * w + c;
                if (!inside[i]) ok = false;
                double psi, coh2;
                lineAt(k, i, psi, coh2);
                if (j > 0) {
                    double d = psi - prev;
                    while (d > kPi) d -= 2 * kPi;
                    while (d <= -kPi) d += 2 * kPi;
                    total += d;
                }
                prev = psi;
            }
            const double index = total / (4 * kPi);  // the doubled angle turns 4π round concentric rings: +1
            if (ok && index > s.knotIndex) s.knotIndex = index, s.knotCol = static_cast<int>(cx), s.knotRow = static_cast<int>(cy);
        }
    s.endGrain = steepFraction > kEndGrainSteep && s.coarseLeanDeg > 45;
    s.ringBands = !s.endGrain && s.crossDeg > kCrossDeg;
    s.knot = s.knotIndex > kKnotIndex;
    return s;
}

}  // namespace xylo
