// Ring lines found in a photo: scale-normalised Hessian ridges of the lightness, thinned and
// linked, short pieces dropped.
#include "xylo/block/ring_detect.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "xylo/block/block_score.h"
#include "xylo/image/filter.h"

namespace xylo {

namespace {

/// The scales searched (σ in pixels): a dark band of width W answers most at σ ≈ W/2, so these
/// reach bands of 2 to 45 pixels (a face cut nearly along the rings stretches its latewood
/// bands); a ring narrower than four pixels cannot be told from noise.
constexpr std::array<double, 10> kScalesPx = {1.0, 1.4, 2.0, 2.8, 4.0, 5.6, 8.0, 11.3, 16.0, 22.6};

/// The faintest band taken for a ring: 1 % of the lightness range darker than its
/// surroundings (a ring-porous wood's end grain shows its pore rows about that faintly). A band
/// of contrast C answers 0.48·C at its matched scale (σ²·G''σ of a bar of width 2σ); noise's
/// pieces are held off by the coherence weight, not by this floor.
constexpr float kMinContrast = 0.01f;

/// The window (σ, pixels) over which the lines' directions must agree: a ring's line turns
/// slowly, noise's pieces point anywhere.
constexpr double kCoherencePx = 4.0;

/// The photo's lightness: the mean of its stored (sRGB-encoded) channels, in [0, 1]. The
/// encoded values rather than linear light: a dark latewood band's contrast is then about as
/// large as a light one's.
std::vector<float> lightness(const BlockFace& f) {
    std::vector<float> g(static_cast<size_t>(f.width) * f.height);
    for (size_t i = 0; i < g.size(); ++i)
        g[i] = static_cast<float>((f.rgb[3 * i] + f.rgb[3 * i + 1] + f.rgb[3 * i + 2]) / (3.0 * 255.0));
    return g;
}

/// Per pixel, the strongest dark-line answer over the scales (σ²-normalised, Lindeberg's
/// γ = 1: a band beats the two edges that bound it) and the direction across the line there.
struct Ridge {
    std::vector<float> strength, nx, ny, scale;
};

Ridge ridges(const std::vector<float>& g, int w, int h) {
    const size_t n = g.size();
    Ridge out{std::vector<float>(n, 0.f), std::vector<float>(n, 0.f), std::vector<float>(n, 0.f), std::vector<float>(n, 0.f)};
    std::vector<float> tmp(n), hxx(n), hyy(n), hxy(n);
    for (const double sigma : kScalesPx) {
        const int r = static_cast<int>(std::ceil(3.5 * sigma));
        const std::vector<double> k0 = gaussianKernel(sigma, r), k1 = gaussianDerivativeKernel(sigma, r),
                                  k2 = gaussianSecondDerivativeKernel(sigma, r);
        filterRows(g, tmp, w, h, k2);
        filterCols(tmp, hxx, w, h, k0);
        filterRows(g, tmp, w, h, k0);
        filterCols(tmp, hyy, w, h, k2);
        filterRows(g, tmp, w, h, k1);
        filterCols(tmp, hxy, w, h, k1);
        const double norm = sigma * sigma;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& range) {
            for (size_t i = range.begin(); i != range.end(); ++i) {
                const double a = hxx[i], b = hyy[i], c = hxy[i];
                const double mean = 0.5 * (a + b), disc = std::sqrt(0.25 * (a - b) * (a - b) + c * c);
                const double l1 = mean + disc, l2 = mean - disc;  // l1 ≥ l2: across a dark line l1 > 0
                // A line, not a blob (a pore): the curvature along it must be small beside the one across.
                const double s = norm * (l1 - std::fabs(l2));
                if (!(s > out.strength[i])) continue;
                double ex = c, ey = l1 - a;  // eigenvector of l1
                if (std::hypot(ex, ey) < 1e-12) ex = l1 - b, ey = c;
                const double len = std::hypot(ex, ey);
                if (!(len > 1e-12)) continue;
                out.strength[i] = static_cast<float>(s);
                out.nx[i] = static_cast<float>(ex / len);
                out.ny[i] = static_cast<float>(ey / len);
                out.scale[i] = static_cast<float>(sigma);
            }
        });
    }
    // Weighted by how much the directions around agree (the coherence² of the strength-weighted
    // orientation tensor of the lines' normals).
    std::vector<float> jxx(n), jxy(n), jyy(n);
    for (size_t i = 0; i < n; ++i) {
        const float s = out.strength[i];
        jxx[i] = s * out.nx[i] * out.nx[i], jxy[i] = s * out.nx[i] * out.ny[i], jyy[i] = s * out.ny[i] * out.ny[i];
    }
    jxx = gaussianBlur(jxx, w, h, kCoherencePx);
    jxy = gaussianBlur(jxy, w, h, kCoherencePx);
    jyy = gaussianBlur(jyy, w, h, kCoherencePx);
    for (size_t i = 0; i < n; ++i) {
        const double tr = jxx[i] + jyy[i];
        const double c = tr > 0 ? std::sqrt((jxx[i] - jyy[i]) * (jxx[i] - jyy[i]) + 4.0 * jxy[i] * jxy[i]) / tr : 0;
        out.strength[i] = static_cast<float>(out.strength[i] * c * c);
    }
    return out;
}

float bilinear(const std::vector<float>& m, int w, int h, double c, double r) {
    c = std::clamp(c, 0.0, w - 1.0), r = std::clamp(r, 0.0, h - 1.0);
    const int c0 = std::min(static_cast<int>(c), w - 2), r0 = std::min(static_cast<int>(r), h - 2);
    const double u = c - c0, v = r - r0;
    const auto p = [&](int cc, int rr) { return static_cast<double>(m[static_cast<size_t>(rr) * w + cc]); };
    return static_cast<float>((1 - v) * ((1 - u) * p(c0, r0) + u * p(c0 + 1, r0)) +
                              v * ((1 - u) * p(c0, r0 + 1) + u * p(c0 + 1, r0 + 1)));
}

}  // namespace

RingLines findRingLines(const BlockFace& face) {
    const int w = face.width, h = face.height;
    RingLines out;
    out.map.assign(static_cast<size_t>(w) * h, 0.f);
    if (w < 8 || h < 8) return out;
    const Ridge rd = ridges(lightness(face), w, h);

    // Centre pixels: the strongest across the line (non-maximum suppression), away from the
    // image's edges (the filters clamp there) and off any knot.
    const size_t n = rd.strength.size();
    std::vector<uint8_t> centre(n, 0);
    std::vector<float> values;
    for (int r = 3; r + 3 < h; ++r)
        for (int c = 3; c + 3 < w; ++c) {
            const size_t i = static_cast<size_t>(r) * w + c;
            const float s = rd.strength[i];
            if (!(s > 0)) continue;
            if (!face.knot.empty() && face.knot[i] > 0.5f) continue;
            const double dx = rd.nx[i], dy = rd.ny[i];
            if (!(s >= bilinear(rd.strength, w, h, c + dx, r + dy) && s > bilinear(rd.strength, w, h, c - dx, r - dy))) continue;
            centre[i] = 1;
            values.push_back(s);
        }
    // A line's own scale is its territory: a weaker centre within σ of a stronger line, across
    // it, is that line's edge answering at a smaller scale (a wide band's two flanks), not a
    // line of its own.
    {
        std::vector<size_t> order;
        for (size_t i = 0; i < n; ++i)
            if (centre[i]) order.push_back(i);
        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
            return rd.strength[a] != rd.strength[b] ? rd.strength[a] > rd.strength[b] : a < b;
        });
        for (const size_t i : order) {
            if (!centre[i]) continue;
            const int r = static_cast<int>(i / w), c = static_cast<int>(i % w);
            const double reach = rd.scale[i];
            for (double d = 1.5; d <= reach; d += 0.5)
                for (const int side : {-1, 1}) {
                    const int cc = static_cast<int>(std::lround(c + side * d * rd.nx[i]));
                    const int rr = static_cast<int>(std::lround(r + side * d * rd.ny[i]));
                    if (cc < 0 || rr < 0 || cc >= w || rr >= h) continue;
                    const size_t j = static_cast<size_t>(rr) * w + cc;
                    if (centre[j] && rd.strength[j] < rd.strength[i]) centre[j] = 0;
                }
        }
        values.clear();
        for (size_t i = 0; i < n; ++i)
            if (centre[i]) values.push_back(rd.strength[i]);
    }
    if (values.size() < 8) return out;
    // Hysteresis on the answer's own scale (a photo's contrast is its own): lines are seeded by
    // pixels over 30 % of the 95th percentile and grow through pixels over 10 %; never below the
    // faintest band taken for a ring.
    std::nth_element(values.begin(), values.begin() + values.size() * 95 / 100, values.end());
    const float top = values[values.size() * 95 / 100];
    const float high = std::max(0.3f * top, kMinContrast * 0.48f), low = std::max(0.1f * top, 0.5f * kMinContrast * 0.48f);
    const int minLength = std::max(8, std::max(w, h) / 10);

    std::vector<int> label(n, -1);
    std::vector<size_t> stack, members;
    std::vector<uint8_t> line(n, 0);
    double scaleSum = 0;
    for (size_t seed = 0; seed < n; ++seed) {
        if (!centre[seed] || label[seed] >= 0 || rd.strength[seed] < low) continue;
        members.clear();
        stack.assign(1, seed);
        label[seed] = static_cast<int>(seed);
        bool strong = false;
        while (!stack.empty()) {
            const size_t i = stack.back();
            stack.pop_back();
            members.push_back(i);
            strong = strong || rd.strength[i] >= high;
            const int r = static_cast<int>(i / w), c = static_cast<int>(i % w);
            for (int dr = -1; dr <= 1; ++dr)
                for (int dc = -1; dc <= 1; ++dc) {
                    const int rr = r + dr, cc = c + dc;
                    if (rr < 0 || cc < 0 || rr >= h || cc >= w) continue;
                    const size_t j = static_cast<size_t>(rr) * w + cc;
                    if (centre[j] && label[j] < 0 && rd.strength[j] >= low) {
                        label[j] = static_cast<int>(seed);
                        stack.push_back(j);
                    }
                }
        }
        if (!strong || static_cast<int>(members.size()) < minLength) continue;
        for (const size_t i : members) line[i] = 1, scaleSum += rd.scale[i];
        out.pixels += static_cast<int>(members.size());
        ++out.lines;
    }
    if (out.pixels > 0) out.scalePx = scaleSum / out.pixels;
    const std::vector<double> d2 = distanceSquared(line, w, h);
    for (size_t i = 0; i < n; ++i) out.map[i] = static_cast<float>(std::exp(-d2[i] / (2 * 1.5 * 1.5)));
    return out;
}

std::vector<BlockFace> withRingLines(const std::vector<BlockFace>& faces, BlockRings mode) {
    std::vector<BlockFace> out = faces;
    tbb::parallel_for(size_t(0), out.size(), [&](size_t i) {
        BlockFace& f = out[i];
        if (mode == BlockRings::Maps || (mode == BlockRings::Auto && f.hasRings())) return;
        f.rings = findRingLines(f).map;
        f.ringsFound = true;
    });
    return out;
}

}  // namespace xylo
