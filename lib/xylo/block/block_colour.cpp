// The block fit's colours by ring phase.
#include "xylo/block/block_colour.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "xylo/block/block_score.h"
#include "xylo/model/profile.h"

namespace xylo::block {

namespace {

struct Sample {
    double age;
    Vec3d rgb;  ///< linear
};

}  // namespace

double fitColours(LogConfig& c, const std::vector<BlockFace>& faces, bool findPhase, std::vector<std::string>& notes) {
    // The growth time on every other pixel of every face (rendered once: the colours and the
    // latewood fraction change only the profile read at it).
    LogConfig probe = c;
    probe.vessels = VesselParams{};
    probe.rays = RayParams{};
    probe.fiber = FiberParams{};
    std::vector<Sample> samples;
    for (const BlockFace& face : faces) {
        const FaceRender r = renderFace(probe, face);
        for (int row = 0; row < face.height; row += 2)
            for (int col = 0; col < face.width; col += 2) {
                const size_t i = static_cast<size_t>(row) * face.width + col;
                if (!std::isfinite(r.age[i])) continue;
                if (!face.knot.empty() && face.knot[i] > 0.5f) continue;
                samples.push_back({r.age[i], linearRgb(face, i)});
            }
    }
    using Rgb = std::array<double, 3>;
    double bestSse = -1, bestPhase = 0;
    Rgb bestE{}, bestL{};
    double bestF = c.rings.latewoodFraction;
    const int phases = findPhase ? 40 : 1;
    for (int k = 0; k < phases; ++k) {
        const double phase = k / double(phases);
        for (double f = 0.1; f <= 0.701; f += 0.05) {
            RingsParams rings = c.rings;
            rings.latewoodFraction = f;
            rings.transition = std::min(rings.transition, 0.5 * std::min(f, 1 - f));
            const RingProfile profile(rings, c.color, c.density);
            // Sums for y = E + (L − E)·s per channel.
            double n = 0, ss = 0, s1 = 0;
            double sy[3] = {0, 0, 0}, sys[3] = {0, 0, 0}, syy[3] = {0, 0, 0};
            for (const Sample& p : samples) {
                const double s = profile.latewood(p.age + phase);
                n += 1, s1 += s, ss += s * s;
                for (int ch = 0; ch < 3; ++ch) sy[ch] += p.rgb[ch], sys[ch] += p.rgb[ch] * s, syy[ch] += p.rgb[ch] * p.rgb[ch];
            }
            const double det = n * ss - s1 * s1;
            if (!(n > 10) || !(det > 1e-9 * n * n)) continue;
            double sse = 0;
            Rgb e{}, l{};
            for (int ch = 0; ch < 3; ++ch) {
                const double slope = (n * sys[ch] - s1 * sy[ch]) / det, icpt = (sy[ch] - slope * s1) / n;
                e[ch] = icpt;
                l[ch] = icpt + slope;
                sse += syy[ch] - icpt * sy[ch] - slope * sys[ch];
            }
            if (bestSse < 0 || sse < bestSse) bestSse = sse, bestE = e, bestL = l, bestF = f, bestPhase = phase;
        }
    }
    if (bestSse < 0) {
        notes.push_back("colour: the photos' pixels do not vary with the ring phase; the base config's colours kept");
        return 0;
    }
    for (int ch = 0; ch < 3; ++ch) {
        c.color.earlywoodRgb[ch] = std::clamp(bestE[ch], 0.0, 1.0);
        c.color.latewoodRgb[ch] = std::clamp(bestL[ch], 0.0, 1.0);
    }
    c.rings.latewoodFraction = bestF;
    c.rings.transition = std::min(c.rings.transition, 0.5 * std::min(bestF, 1 - bestF));
    return bestPhase;
}

std::vector<double> shiftBoundaries(const std::vector<double>& rho, double phase) {
    if (rho.size() < 2 || !(phase > 0)) return rho;
    // True boundaries where a + φ is whole: a = j + (1 − φ) between rho[j] and rho[j + 1], and
    // a = −φ before the first.
    std::vector<double> out;
    out.reserve(rho.size());
    out.push_back(rho[0] - phase * (rho[1] - rho[0]));
    for (size_t j = 0; j + 1 < rho.size(); ++j) out.push_back(rho[j] + (1 - phase) * (rho[j + 1] - rho[j]));
    return out;
}

}  // namespace xylo::block
