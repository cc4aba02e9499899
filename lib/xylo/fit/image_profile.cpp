// Face image → grain-slope profile: where the face lies (xylo's EXR header or the options),
// structure-tensor streak orientation per band (non-radial faces), the dive angle (radial faces).
#include "xylo/fit/image_profile.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/core/progress.h"
#include "xylo/core/vec.h"
#include "xylo/image/exr.h"
#include "xylo/image/filter.h"
#include "xylo/image/png.h"
#include "xylo/image/plane.h"

namespace xylo {

namespace {

constexpr double kDeg = kPi / 180.0;
/// Gradients are Gaussian derivatives of this σ (px): isotropic to ~e^(−2π²σ²) ≈ 3e-9, where
/// central differences or Sobel turn the measured orientation by up to k²/24 or k²/48 rad for
/// stripes of wavenumber k (0.03 or 0.015 rad at a period of 6 px).
constexpr double kGradientSigmaPx = 1.0;
/// Kernels reach this many σ (the Gaussian beyond 4σ weighs 3e-5 of the sum).
constexpr double kKernelSigmas = 4.0;
/// Dive method: pixels closer to the pith than this (in pixels) straddle or nearly straddle
/// it, where θ̂ turns over a pixel; they are skipped.
constexpr double kPithClearancePx = 3.0;
/// Dive method: the least |∂(−d·n)/∂β| for which a pixel's slope is trusted (1 on a face
/// through the pith with straight grain; small where θ̂ nearly lies in the face).
constexpr double kMinDiveSensitivity = 0.2;
/// Structure tensor on an EXR: pixels less covered by the log than this are outside (RGB is
/// premultiplied by A, so a partial pixel is an edge).
constexpr double kMinCoverage = 0.999;

/// A direction in image axes: u to the right, v up.
struct Vec2 {
    double u = 0, v = 0;
};
double cross2(const Vec2& a, const Vec2& b) { return a.u * b.v - a.v * b.u; }

/// Where the face lies.
struct FaceGeometry {
    bool fromHeader = false;
    SlicePlane plane;   ///< fromHeader: xylo's plane, pixel centres at plane.at(col + ½, row + ½)
    double pixelMm = 0;
    Vec2 axis;          ///< ŷ seen in the image: projected into the face (header) or unit (options)
    Vec2 axisUnit;      ///< axis / |axis|
    std::string face;
    bool radial = false;
};

std::string lowerExtension(const std::string& path) {
    const size_t dot = path.find_last_of('.'), slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot + 1);
    for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return e;
}

/// --axis: up, right or degrees counter-clockwise from image right; radians.
double parseAxisRad(const std::string& path, const std::string& text) {
    if (text == "up") return 0.5 * kPi;
    if (text == "right") return 0.0;
    char* end = nullptr;
    const double deg = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(deg) || std::fabs(deg) > 1e6)
        throw InputError(path + ": " + option("FaceImageOptions::axis") +
                         ": expected up, right or an angle in degrees counter-clockwise from image "
                         "right, got \"" +
                         text + "\"");
    return deg * kDeg;
}

const char* const kFaces[] = {"tangential", "radial", "rift", "custom", "end"};

/// The geometry from the header, or from the options for a PNG or header-less EXR.
FaceGeometry faceGeometry(const std::string& path, const FaceImageOptions& o, const std::optional<SlicePlane>& plane,
                          int width, int height) {
    FaceGeometry g;
    if (o.face && std::find(std::begin(kFaces), std::end(kFaces), *o.face) == std::end(kFaces))
        throw InputError(path + ": " + option("FaceImageOptions::face") +
                         ": expected tangential, radial, rift or custom, got \"" + *o.face + "\"");
    if (o.pixelMm && !(*o.pixelMm >= 1e-6 && *o.pixelMm <= 1e3))
        throw InputError(path + ": " + option("FaceImageOptions::pixelMm") +
                         ": expected a pixel size in mm between 1e-6 and 1000, got " + formatNumber(*o.pixelMm));
    const double axisRad = o.axis ? parseAxisRad(path, *o.axis) : 0.5 * kPi;
    if (plane) {
        g.fromHeader = true;
        g.plane = *plane;
        g.pixelMm = plane->pixelMm;
        g.face = plane->face;
        // ŷ in image axes, as the header's xylo:plane:tree_axis (right, up) holds it.
        g.axis = {plane->right.y, plane->up.y};
        if (o.pixelMm && std::fabs(*o.pixelMm - g.pixelMm) > 1e-6 * g.pixelMm)
            throw InputError(path + ": " + option("FaceImageOptions::pixelMm") + " " + formatNumber(*o.pixelMm) +
                             " contradicts the header's xylo:plane:pixel_mm " + formatNumber(g.pixelMm));
        if (o.face && *o.face != g.face)
            throw InputError(path + ": " + option("FaceImageOptions::face") + " " + *o.face +
                             " contradicts the header's xylo:plane:face " + g.face);
    } else {
        if (!o.pixelMm)
            throw InputError(path + ": the pixel size is unknown: give " + option("FaceImageOptions::pixelMm") +
                             " (only an EXR from `xylo slice` "
                             "records it)");
        g.pixelMm = *o.pixelMm;
        g.face = o.face.value_or("tangential");
        g.axis = {std::cos(axisRad), std::sin(axisRad)};
    }
    const double axisLength = std::hypot(g.axis.u, g.axis.v);
    if (g.face == "end" || axisLength < 1e-6)
        throw InputError(path + ": an end face (the tree axis perpendicular to the image) has no grain profile along "
                                "the tree axis");
    g.axisUnit = {g.axis.u / axisLength, g.axis.v / axisLength};
    if (plane && o.axis) {
        const double diff = wrapPi(axisRad - std::atan2(g.axis.v, g.axis.u));
        if (std::fabs(diff) > 0.5 * kDeg)
            throw InputError(path + ": " + option("FaceImageOptions::axis") + " " + *o.axis +
                             " contradicts the header, whose tree axis points " +
                             formatNumber(std::atan2(g.axis.v, g.axis.u) / kDeg) +
                             "° counter-clockwise from image right");
    }
    if (plane) {
        // A face through the pith line (ŷ in the plane, the plane within half a pixel of x = z = 0).
        const Vec3d& n = plane->normal;
        const bool throughPith = std::fabs(n.y) < 1e-6 &&
                                 std::fabs(n.x * plane->origin.x + n.z * plane->origin.z) < 0.5 * plane->pixelMm;
        g.radial = g.face == "radial" || throughPith;
    } else {
        g.radial = g.face == "radial";
    }
    (void)width;
    (void)height;
    return g;
}

/// Bands perpendicular to the tree axis, `bandPx` thick, counted from the lowest pixel centre.
struct Bands {
    Vec2 unit;
    int height = 0, bandPx = 1, count = 0;
    double aLowest = 0;  ///< the lowest pixel centre's coordinate along the axis, px
    double aEdge = 0;    ///< the image's lowest corner along the axis, px
    Bands(const Vec2& axisUnit, int width, int heightPx, int band) : unit(axisUnit), height(heightPx), bandPx(band) {
        auto along = [&](double u, double v) { return u * unit.u + v * unit.v; };
        const double lo = std::min({along(0.5, 0.5), along(width - 0.5, 0.5), along(0.5, height - 0.5),
                                    along(width - 0.5, height - 0.5)});
        const double hi = std::max({along(0.5, 0.5), along(width - 0.5, 0.5), along(0.5, height - 0.5),
                                    along(width - 0.5, height - 0.5)});
        aLowest = lo;
        aEdge = std::min({along(0, 0), along(width, 0), along(0, height), along(width, height)});
        count = static_cast<int>(std::floor((hi - lo + 0.5) / bandPx)) + 1;
    }
    /// Pixel centre's coordinate along the axis (px); v counts up from the bottom edge.
    double along(int col, int row) const { return (col + 0.5) * unit.u + (height - row - 0.5) * unit.v; }
    int of(int col, int row) const {
        // +0.5: band edges fall half-way between pixel centres when the axis is along a pixel axis.
        const int b = static_cast<int>(std::floor((along(col, row) - aLowest + 0.5) / bandPx));
        return std::clamp(b, 0, count - 1);
    }
};

/// Pixels inside whose whole (2·radius + 1)² window lies inside the image and the mask.
std::vector<uint8_t> erode(const std::vector<uint8_t>& inside, int w, int h, int radius) {
    std::vector<uint8_t> across(inside.size(), 0), out(inside.size(), 0);
    std::vector<int> prefix(std::max(w, h) + 1);
    for (int row = 0; row < h; ++row) {
        const uint8_t* m = inside.data() + static_cast<size_t>(row) * w;
        for (int c = 0; c < w; ++c) prefix[c + 1] = prefix[c] + (m[c] ? 0 : 1);
        for (int c = radius; c + radius < w; ++c)
            across[static_cast<size_t>(row) * w + c] = prefix[c + radius + 1] == prefix[c - radius];
    }
    for (int c = 0; c < w; ++c) {
        for (int row = 0; row < h; ++row) prefix[row + 1] = prefix[row] + (across[static_cast<size_t>(row) * w + c] ? 0 : 1);
        for (int row = radius; row + radius < h; ++row)
            out[static_cast<size_t>(row) * w + c] = prefix[row + radius + 1] == prefix[row - radius];
    }
    return out;
}

// --- The two methods ---------------------------------------------------------------------------

/// θ̂ (docs/model.md "Frame, units and signs") at a log-frame point; zero on the pith line.
Vec3d thetaHatAt(const Vec3d& p) {
    const double r = std::hypot(p.x, p.z);
    return r > 0 ? Vec3d{-p.z / r, 0, p.x / r} : Vec3d{};
}

/// y of a pixel centre, mm: the log frame's (header) or along the axis from the image's lowest
/// edge (options).
double pixelY(const FaceGeometry& g, const Bands& bands, int col, int row) {
    if (g.fromHeader) return g.plane.at(col + 0.5, row + 0.5).y;
    return (bands.along(col, row) - bands.aEdge) * g.pixelMm;
}

/// The weighted median of v (weights w > 0).
double weightedMedian(std::vector<std::pair<double, double>> vw) {
    std::sort(vw.begin(), vw.end());
    double total = 0;
    for (const auto& [v, w] : vw) total += w;
    double below = 0;
    for (size_t i = 0; i < vw.size(); ++i) {
        below += vw[i].second;
        // Exactly half below: the midpoint of the two middle values (as an unweighted median).
        if (below == 0.5 * total && i + 1 < vw.size()) return 0.5 * (vw[i].first + vw[i + 1].first);
        if (below > 0.5 * total) return vw[i].first;
    }
    return vw.back().first;
}

/// A band's slope from its pixels' slopes: Tukey's biweight location (c = 4.685 robust σ, the
/// σ from the weighted median absolute deviation), iterated from the weighted median, each
/// pixel also weighted by its coherence². Pixels of another orientation further than c·σ from
/// the bulk (ring lines at slope 0 beside wavy grain at 0.2) get no weight; near the bulk they
/// get little, so their pull is a small fraction of what a summed tensor would suffer.
double robustBandSlope(const std::vector<double>& slope, const std::vector<double>& weight) {
    std::vector<std::pair<double, double>> vw(slope.size());
    for (size_t i = 0; i < slope.size(); ++i) vw[i] = {slope[i], weight[i]};
    double m = weightedMedian(vw);
    for (size_t i = 0; i < slope.size(); ++i) vw[i] = {std::fabs(slope[i] - m), weight[i]};
    double sigma = 1.4826 * weightedMedian(vw);
    if (!(sigma > 1e-12)) {
        // Half the pixels or more share one value (a band of whole rows of a smooth field):
        // the mean absolute deviation (×1.2533, σ for normal values) as the scale instead.
        double sw = 0, swd = 0;
        for (const auto& [d, w] : vw) sw += w, swd += w * d;
        sigma = 1.2533 * swd / sw;
        if (!(sigma > 1e-12)) return m;  // all pixels agree
    }
    const double c = 4.685 * sigma;
    for (int iteration = 0; iteration < 50; ++iteration) {
        double sw = 0, swv = 0;
        for (size_t i = 0; i < slope.size(); ++i) {
            const double u = (slope[i] - m) / c;
            if (std::fabs(u) >= 1) continue;
            const double b = weight[i] * (1 - u * u) * (1 - u * u);
            sw += b;
            swv += b * slope[i];
        }
        if (!(sw > 0)) break;
        const double next = swv / sw;
        const bool done = std::fabs(next - m) <= 1e-12 * (1 + std::fabs(m));
        m = next;
        if (done) break;
    }
    return m;
}

std::vector<ProfilePoint> structureTensorProfile(const FaceGeometry& g, std::vector<float> grey,
                                                 const std::vector<uint8_t>& inside, int w, int h,
                                                 const FaceImageOptions& o, Stage& progress, double& steepFraction) {
    const size_t n = static_cast<size_t>(w) * h;
    const int rd = static_cast<int>(std::ceil(kKernelSigmas * kGradientSigmaPx));
    const int rs = static_cast<int>(std::ceil(kKernelSigmas * o.smoothingPx));
    const std::vector<double> gd = gaussianKernel(kGradientSigmaPx, rd), dd = gaussianDerivativeKernel(kGradientSigmaPx, rd);
    std::vector<float> tmp(n), gu(n), gv(n);
    filterCols(grey, tmp, w, h, gd);
    filterRows(tmp, gu, w, h, dd);  // ∂/∂col = ∂/∂u
    filterRows(grey, tmp, w, h, gd);
    filterCols(tmp, gv, w, h, dd);  // ∂/∂row = −∂/∂v
    // Gradients are exact where their window (rd) lies inside the image and the log; the tensor
    // is smoothed over those pixels only (normalised convolution), so the edges cost rd pixels,
    // not rd + rs, and no clamped or outside value reaches a tensor.
    progress.add();
    const std::vector<uint8_t> valid = erode(inside, w, h, rd);
    // The tensor [gu², gu·gv; gu·gv, gv²] in place of grey, gu, gv (gv holds −∂/∂v), zero where
    // the gradient is not valid; tmp holds the mask.
    std::vector<float>& juu = grey;
    std::vector<float>& juv = gu;
    std::vector<float>& jvv = gv;
    std::vector<float> mask(n);
    for (size_t i = 0; i < n; ++i) {
        const float m = valid[i] ? 1.0f : 0.0f, a = gu[i], b = -gv[i];
        juu[i] = m * a * a;
        juv[i] = m * a * b;
        jvv[i] = m * b * b;
        mask[i] = m;
    }
    if (rs > 0) {
        const std::vector<double> gs = gaussianKernel(o.smoothingPx, rs);
        for (std::vector<float>* j : {&juu, &juv, &jvv, &mask}) {
            filterRows(*j, tmp, w, h, gs);
            filterCols(tmp, *j, w, h, gs);
        }
        for (size_t i = 0; i < n; ++i) {
            const float inv = valid[i] && mask[i] > 0 ? 1.0f / mask[i] : 0.0f;
            juu[i] *= inv;
            juv[i] *= inv;
            jvv[i] *= inv;
        }
    }

    progress.add();
    const Bands bands(g.axisUnit, w, h, o.rowBandPx);
    // Each pixel's own slope from its smoothed tensor: the streak direction E ⟂ the dominant
    // gradient, and E ∥ Y + G·Θ with the pixel's Θ. A band's slope is a robust location of its
    // pixels' slopes (robustBandSlope), so structure that does not follow the fibres — the ring
    // lines a flat-sawn face shows, a knot, a scratch — is outvoted instead of averaged in.
    struct Band {
        std::vector<double> slope, weight;
        double coherence2 = 0, y = 0;
        long pixels = 0;
    };
    std::vector<Band> acc(bands.count);
    double coherentWeight = 0, steepWeight = 0;
    // Without a plane θ̂ is the axis turned 90° counter-clockwise (image left for --axis up).
    const Vec2 leftOfAxis{-g.axisUnit.v, g.axisUnit.u};
    for (int row = 0; row < h; ++row)  // serial, in a fixed order: the sums do not depend on threads
        for (int col = 0; col < w; ++col) {
            const size_t i = static_cast<size_t>(row) * w + col;
            if (!valid[i]) continue;
            Band& a = acc[bands.of(col, row)];
            a.y += pixelY(g, bands, col, row);
            ++a.pixels;
            const double xx = juu[i], xy = juv[i], yy = jvv[i];
            const double trace = xx + yy, aniso = std::sqrt((xx - yy) * (xx - yy) + 4 * xy * xy);  // λ1 + λ2, λ1 − λ2
            // A flat pixel (rms gradient below 1e-6 per pixel: far below one 8-bit step, 4e-3,
            // far above the filters' rounding, 1e-16) has no orientation.
            if (!(trace > 1e-12) || !(aniso > 0)) continue;
            const double coherence = aniso / trace;
            // The dominant gradient's angle; the streaks run perpendicular to it.
            const double omega = 0.5 * std::atan2(2 * xy, xx - yy);
            const Vec2 e{-std::sin(omega), std::cos(omega)};
            Vec2 theta = leftOfAxis;
            if (g.fromHeader) {
                const Vec3d t = thetaHatAt(g.plane.at(col + 0.5, row + 0.5));
                theta = {dot(t, g.plane.right), dot(t, g.plane.up)};
            }
            // E × (Y + G·Θ) = 0, invariant under E → −E; streaks across the axis give no slope.
            const double den = cross2(e, theta);
            const double c2 = coherence * coherence;
            coherentWeight += c2;
            if (std::fabs(den) < 1e-6) {
                steepWeight += c2;
                continue;
            }
            const double slope = -cross2(e, g.axis) / den;
            if (std::fabs(slope) > 1) steepWeight += c2;
            a.slope.push_back(slope);
            a.weight.push_back(coherence * coherence);
            a.coherence2 += coherence * coherence;
        }
    steepFraction = coherentWeight > 0 ? steepWeight / coherentWeight : 0.0;
    std::vector<ProfilePoint> points;
    for (Band& a : acc) {
        if (a.slope.empty() || !(a.coherence2 > 0)) continue;
        ProfilePoint p;
        p.yMm = a.y / a.pixels;
        p.value = robustBandSlope(a.slope, a.weight);
        p.weight = a.coherence2;
        points.push_back(p);
    }
    return points;
}

/// G from the dive angle at one pixel: solves −d·n = sin α (docs/model.md eq. 40) for
/// d = cos β ŷ + sin β θ̂, G = tan β; nullopt where the answer is ill-conditioned or ambiguous.
std::optional<double> slopeFromDive(double alphaRad, const Vec3d& thetaHat, const Vec3d& normal) {
    const double b = normal.y, c = dot(thetaHat, normal);
    // −s = b cos β + c sin β = ρ cos(β − ψ)
    const double s = std::sin(alphaRad), rho = std::hypot(b, c);
    if (!(rho > 1e-9)) return std::nullopt;
    const double q = -s / rho;
    if (!(std::fabs(q) <= 1)) return std::nullopt;
    const double psi = std::atan2(c, b), spread = std::acos(q);
    std::optional<double> found;
    for (double beta : {wrapPi(psi - spread), wrapPi(psi + spread)}) {
        if (!(std::fabs(beta) < 0.5 * kPi - 1e-9)) continue;  // the fibre rises: cos β > 0
        if (std::fabs(c * std::cos(beta) - b * std::sin(beta)) < kMinDiveSensitivity) continue;
        if (found && std::fabs(*found - std::tan(beta)) > 1e-12) return std::nullopt;  // two answers
        found = std::tan(beta);
    }
    return found;
}

std::vector<ProfilePoint> diveProfile(const FaceGeometry& g, const float* dive, const std::vector<uint8_t>& inside,
                                      int w, int h, const FaceImageOptions& o) {
    const Bands bands(g.axisUnit, w, h, o.rowBandPx);
    struct Acc {
        std::vector<double> slope;
        double y = 0;
        long pixels = 0;
    };
    std::vector<Acc> acc(bands.count);
    const double pithMm = kPithClearancePx * g.pixelMm;
    for (int row = 0; row < h; ++row)
        for (int col = 0; col < w; ++col) {
            const size_t i = static_cast<size_t>(row) * w + col;
            if (!inside[i]) continue;
            const Vec3d p = g.plane.at(col + 0.5, row + 0.5);
            if (std::hypot(p.x, p.z) < pithMm) continue;
            const std::optional<double> slope = slopeFromDive(dive[i], thetaHatAt(p), g.plane.normal);
            if (!slope) continue;
            Acc& a = acc[bands.of(col, row)];
            a.slope.push_back(*slope);
            a.y += p.y;
            ++a.pixels;
        }
    std::vector<ProfilePoint> points;
    for (const Acc& a : acc) {
        if (a.pixels == 0) continue;
        ProfilePoint p;
        p.yMm = a.y / a.pixels;
        // As the streak method: the biweight, so pixels near the sensitivity limit, whose
        // noise is amplified, do not drag the band.
        p.value = robustBandSlope(a.slope, std::vector<double>(a.slope.size(), 1.0));
        p.weight = static_cast<double>(a.pixels);
        points.push_back(p);
    }
    return points;
}

/// The grey image the structure tensor reads from an EXR, into `grey`; returns its name.
/// auto: vessel.V where the face has vessels (the pores' streaks follow the fibres; the ring
/// figure of a flat-sawn face does not, and where it is strong it outweighs them), else
/// reflectance.V, else the luminance of R, G, B.
std::string exrTexture(const std::string& path, const ImageF& exr, const std::vector<uint8_t>& inside,
                       const std::optional<std::string>& channel, std::vector<float>& grey) {
    const size_t n = exr.pixels();
    auto copy = [&](const float* c) { std::copy(c, c + n, grey.begin()); };
    auto luminance = [&]() {
        const float *r = exr.find("R"), *g = exr.find("G"), *b = exr.find("B");
        if (!r || !g || !b) return false;
        for (size_t i = 0; i < n; ++i) grey[i] = static_cast<float>(0.2126 * r[i] + 0.7152 * g[i] + 0.0722 * b[i]);
        return true;
    };
    if (channel && *channel != "auto") {
        if (*channel == "luminance") {
            if (!luminance())
                throw InputError(path + ": " + option("FaceImageOptions::channel") +
                                 " luminance: the image has no R, G, B channels");
            return "luminance";
        }
        const float* c = exr.find(*channel);
        if (!c)
            throw InputError(path + ": " + option("FaceImageOptions::channel") + " " + *channel +
                             ": no such channel in the image");
        copy(c);
        return *channel;
    }
    if (const float* v = exr.find("vessel.V")) {
        // Vessels on the face: enough pixels at least half inside a pore to draw streaks with.
        size_t porous = 0, in = 0;
        for (size_t i = 0; i < n; ++i)
            if (inside[i]) ++in, porous += v[i] >= 0.5f;
        if (porous >= 100 && porous * 1000 >= in) {
            copy(v);
            return "vessel.V";
        }
    }
    if (const float* refl = exr.find("reflectance.V")) {
        copy(refl);
        return "reflectance.V";
    }
    if (!luminance())
        throw InputError(path + ": no vessel.V, reflectance.V or R, G, B channels to measure the grain's streaks in");
    return "luminance";
}

}  // namespace

FaceProfile profileFromImage(const std::string& path, const FaceImageOptions& o) {
    const std::string ext = lowerExtension(path);
    if (ext != "png" && ext != "exr")
        throw InputError(path + ": expected a face image ending in .png or .exr");
    if (!(o.smoothingPx >= 0 && o.smoothingPx <= 1000))
        throw InputError(path + ": the structure tensor's smoothing: expected a σ in pixels in [0, 1000], got " +
                         formatNumber(o.smoothingPx));
    if (o.rowBandPx < 1)
        throw InputError(path + ": the row band: expected at least 1 pixel, got " + std::to_string(o.rowBandPx));

    // Stages: read, gradients, smoothing, bands.
    Stage progress(o.reporter, "measuring " + path, 4);
    int w = 0, h = 0;
    std::vector<float> grey;
    std::vector<uint8_t> inside, covered;  // covered: any of the pixel in the log (dive); inside: all of it
    ImageF exr;
    std::optional<SlicePlane> plane;
    if (ext == "png") {
        const std::vector<uint8_t> rgb = readPng(path, w, h);
        grey.resize(static_cast<size_t>(w) * h);
        for (size_t i = 0; i < grey.size(); ++i)
            grey[i] = static_cast<float>((0.2126 * rgb[3 * i] + 0.7152 * rgb[3 * i + 1] + 0.0722 * rgb[3 * i + 2]) / 255.0);
        inside.assign(grey.size(), 1);
        covered = inside;
    } else {
        ImageAttributes attrs;
        // Only what either method may read (an EXR from xylo slice holds some twenty channels).
        std::vector<std::string> needed = {"A", "fiber.Y", "dive.V", "vessel.V", "reflectance.V", "R", "G", "B"};
        if (o.channel) needed.push_back(*o.channel);
        exr = readExr(path, &attrs, &needed);
        w = exr.width();
        h = exr.height();
        plane = planeFromAttributes(attrs, w, h, path);
        const size_t n = exr.pixels();
        inside.assign(n, 1);
        covered.assign(n, 1);
        if (const float* a = exr.find("A")) {
            for (size_t i = 0; i < n; ++i) {
                inside[i] = a[i] >= kMinCoverage;
                covered[i] = a[i] > 0;
            }
        } else if (const float* fy = exr.find("fiber.Y")) {  // a fibre always rises inside the log
            for (size_t i = 0; i < n; ++i) inside[i] = covered[i] = fy[i] > 0;
        }
    }
    const FaceGeometry g = faceGeometry(path, o, plane, w, h);

    FaceProfile result;
    result.face = g.face;
    result.profile.kind = ProfileKind::Slope;
    result.profile.source = path;
    if (g.radial) {
        const float* dive = exr.find("dive.V");
        if (!g.fromHeader || !dive)
            throw InputError(path + ": a radial face shows the grain only as the dive angle: it needs xylo's dive.V "
                                    "channel and plane header (or a light sweep, not implemented yet)");
        result.method = "dive.V";
        result.profile.points = diveProfile(g, dive, covered, w, h, o);
    } else {
        std::string texture = "luminance";
        if (ext == "exr") {
            const size_t n = exr.pixels();
            grey.resize(n);
            texture = exrTexture(path, exr, inside, o.channel, grey);
            exr = ImageF();  // the channels are no longer needed
        } else if (o.channel && *o.channel != "luminance") {
            throw InputError(path + ": " + option("FaceImageOptions::channel") + " " + *o.channel +
                             ": a PNG has only its luminance");
        }
        result.texture = texture;
        result.method = "structure tensor of " + texture;
        progress.add();
        const std::vector<float> seen = grey;
        result.profile.points =
            structureTensorProfile(g, std::move(grey), inside, w, h, o, progress, result.steepFraction);
        result.survey = surveyFace(seen, inside, w, h, g.axisUnit.u, g.axisUnit.v, result.steepFraction);
        progress.finish();
    }
    if (result.profile.points.empty()) {
        const int margin = static_cast<int>(std::ceil(kKernelSigmas * kGradientSigmaPx));
        throw InputError(path + (g.radial ? ": no usable pixel: none inside the log with a dive angle away from the pith"
                                          : ": no usable band: no texture inside the log at least " +
                                                std::to_string(margin) + " pixels from its edges and the image's"));
    }
    // Streaks mostly across the tree axis: the axis is probably given wrong.
    if (result.steepFraction > 0.5)
        result.warnings.push_back(path + ": the streaks lean more than 45° from the tree axis in " +
                                  std::to_string(std::lround(100 * result.steepFraction)) +
                                  " % of the face: is the tree axis (" + option("FaceImageOptions::axis") + ") right?");
    return result;
}

}  // namespace xylo
