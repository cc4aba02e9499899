// A config's block against its photographed faces: the field on each face's pixels, the ring
// boundaries' distance each way (exact Euclidean distance transforms), ΔE; the picture; JSON.
#include "xylo/block/block_score.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <tbb/parallel_for.h>

#include "xylo/config/attributes.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/field/wood_field.h"
#include "xylo/image/png.h"

namespace xylo {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

/// Felzenszwalb & Huttenlocher's lower envelope of parabolas, one pass per axis.
std::vector<double> distanceSquared(const std::vector<uint8_t>& set, int w, int h) {
    std::vector<double> d(set.size());
    for (size_t i = 0; i < set.size(); ++i) d[i] = set[i] ? 0 : kInf;
    const auto pass = [](std::vector<double>& f, int n) {
        std::vector<double> out(n), z(n + 1);
        std::vector<int> v(n);
        int k = -1;
        for (int q = 0; q < n; ++q) {
            if (!std::isfinite(f[q])) continue;
            double s = -kInf;
            while (k >= 0) {
                s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k]);
                if (s > z[k]) break;
                --k;
            }
            ++k;
            v[k] = q;
            z[k] = k == 0 ? -kInf : s;
            z[k + 1] = kInf;
        }
        if (k < 0) return;  // no finite value in the line
        int j = 0;
        for (int q = 0; q < n; ++q) {
            while (z[j + 1] < q) ++j;
            out[q] = (q - v[j]) * double(q - v[j]) + f[v[j]];
        }
        f = out;
    };
    std::vector<double> line;
    for (int r = 0; r < h; ++r) {
        line.assign(d.begin() + static_cast<size_t>(r) * w, d.begin() + static_cast<size_t>(r + 1) * w);
        pass(line, w);
        std::copy(line.begin(), line.end(), d.begin() + static_cast<size_t>(r) * w);
    }
    line.resize(h);
    for (int c = 0; c < w; ++c) {
        for (int r = 0; r < h; ++r) line[r] = d[static_cast<size_t>(r) * w + c];
        pass(line, h);
        for (int r = 0; r < h; ++r) d[static_cast<size_t>(r) * w + c] = line[r];
    }
    return d;
}

namespace {

/// CIE L*a*b* (D65) of a linear RGB colour.
Vec3d lab(const Vec3d& rgb) {
    const double X = 0.4124 * rgb.x + 0.3576 * rgb.y + 0.1805 * rgb.z;
    const double Y = 0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z;
    const double Z = 0.0193 * rgb.x + 0.1192 * rgb.y + 0.9505 * rgb.z;
    const auto f = [](double t) { return t > 216.0 / 24389 ? std::cbrt(t) : (24389.0 / 27 * t + 16) / 116; };
    const double fx = f(X / 0.95047), fy = f(Y), fz = f(Z / 1.08883);
    return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

/// A JSON string's body: quotes, backslashes and control characters escaped.
std::string escaped(const std::string& s) {
    std::string o;
    for (const char c : s) {
        if (c == '"' || c == '\\') o += '\\', o += c;
        else if (static_cast<unsigned char>(c) < 0x20) o += ' ';
        else o += c;
    }
    return o;
}

std::string json(double v) {
    if (!std::isfinite(v)) return "null";
    return formatNumber(v);
}

}  // namespace

FaceRender renderFace(const LogConfig& config, const BlockFace& face, int threads) {
    (void)threads;
    const std::optional<Placement> toLog = blockPlacement(config);
    if (!toLog) throw InputError::forParameter("BlockFitOptions::rings", "the config has no [block] to render a face of");
    const auto& s = *config.block.sizeMm;
    const SlicePlane plane = planeToLog(blockFacePlane(face.name, {s[0], s[1], s[2]}, face.width), *toLog);
    FaceRender out;
    out.width = plane.widthPx;
    out.height = plane.heightPx;
    const size_t n = static_cast<size_t>(out.width) * out.height;
    std::vector<Vec3d> points(n);
    for (int r = 0; r < out.height; ++r)
        for (int c = 0; c < out.width; ++c) points[static_cast<size_t>(r) * out.width + c] = plane.at(c + 0.5, r + 0.5);
    const BoxMm box = planeBounds(plane);
    const Vec3d pad{1, 1, 1};
    const WoodField field(config, BoxMm{box.lo - pad, box.hi + pad}, plane.pixelMm);
    std::vector<float> age(n), color(3 * n);
    std::vector<uint8_t> inside(n);
    // Rows in parallel: each row's points are one list (the field's results do not depend on it).
    tbb::parallel_for(0, out.height, [&](int r) {
        const size_t at = static_cast<size_t>(r) * out.width;
        FieldOutputs row;
        row.inside = inside.data() + at;
        row.add(*findAttribute("age"), age.data() + at).add(*findAttribute("color"), color.data() + 3 * at);
        field.sample(points.data() + at, nullptr, out.width, row);
    });
    out.age.resize(n);
    out.color.resize(n);
    for (size_t i = 0; i < n; ++i) {
        out.age[i] = inside[i] ? age[i] : std::numeric_limits<double>::quiet_NaN();
        out.color[i] = {color[3 * i], color[3 * i + 1], color[3 * i + 2]};
    }
    return out;
}

double ringAgeRms(const LogConfig& config, const std::vector<Vec3d>& blockPoints) {
    const std::optional<Placement> toLog = blockPlacement(config);
    if (!toLog) throw InputError::forParameter("BlockFitOptions::rings", "the config has no [block] to sample");
    if (blockPoints.empty()) return 0;
    std::vector<Vec3d> log(blockPoints.size());
    BoxMm box{toLog->toLog(blockPoints[0]), toLog->toLog(blockPoints[0])};
    for (size_t i = 0; i < log.size(); ++i) {
        log[i] = toLog->toLog(blockPoints[i]);
        box.lo = {std::min(box.lo.x, log[i].x), std::min(box.lo.y, log[i].y), std::min(box.lo.z, log[i].z)};
        box.hi = {std::max(box.hi.x, log[i].x), std::max(box.hi.y, log[i].y), std::max(box.hi.z, log[i].z)};
    }
    const Vec3d pad{1, 1, 1};
    const WoodField field(config, BoxMm{box.lo - pad, box.hi + pad}, 0.1);
    std::vector<float> age(log.size());
    std::vector<uint8_t> inside(log.size());
    FieldOutputs o;
    o.inside = inside.data();
    o.add(*findAttribute("age"), age.data());
    field.sample(log.data(), nullptr, log.size(), o);
    double ss = 0;
    for (size_t i = 0; i < log.size(); ++i) {
        const double d = inside[i] ? age[i] - std::round(age[i]) : 0.5;
        ss += d * d;
    }
    return std::sqrt(ss / log.size());
}

std::vector<uint8_t> modelBoundaries(const FaceRender& r) {
    std::vector<uint8_t> b(r.age.size(), 0);
    const auto ring = [&](size_t i) { return std::floor(r.age[i]); };
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            const size_t i = static_cast<size_t>(y) * r.width + x;
            if (!std::isfinite(r.age[i])) continue;
            if (x + 1 < r.width && std::isfinite(r.age[i + 1]) && ring(i + 1) != ring(i)) b[i] = 1;
            if (y + 1 < r.height && std::isfinite(r.age[i + r.width]) && ring(i + r.width) != ring(i)) b[i] = 1;
        }
    return b;
}

FaceScore scoreFace(const FaceRender& render, const BlockFace& face, double pixelMm, double ringWidthMm) {
    FaceScore s;
    s.face = face.name;
    const int w = render.width, h = render.height;
    // Colour.
    double de = 0;
    int n = 0;
    for (size_t i = 0; i < render.color.size(); ++i) {
        if (!std::isfinite(render.age[i])) continue;
        const Vec3d a = lab(render.color[i]), b = lab(linearRgb(face, i));
        de += length(a - b);
        ++n;
    }
    if (n > 0) s.deltaE = de / n;
    if (!face.hasRings()) return s;
    // Rings: the map's centre lines against the model's boundaries, both ways.
    std::vector<uint8_t> data(render.age.size(), 0);
    for (const RingPixel& p : ringRidges(face, face.rings, Vec3d{1, 1, 1})) data[static_cast<size_t>(p.row) * w + p.col] = 1;
    const std::vector<uint8_t> model = modelBoundaries(render);
    const std::vector<double> toModel = distanceSquared(model, w, h), toData = distanceSquared(data, w, h);
    const double cap = double(w) * w + double(h) * h;  // a face with no boundary of one kind: the diagonal
    double ss = 0;
    for (size_t i = 0; i < data.size(); ++i) {
        if (data[i]) ++s.dataPixels, ss += std::min(cap, toModel[i]);
        if (model[i]) ++s.modelPixels, ss += std::min(cap, toData[i]);
    }
    if (s.dataPixels + s.modelPixels > 0) {
        s.rmsMm = std::sqrt(ss / (s.dataPixels + s.modelPixels)) * pixelMm;
        s.rmsRings = ringWidthMm > 0 ? s.rmsMm / ringWidthMm : std::numeric_limits<double>::quiet_NaN();
    }
    return s;
}

FaceScore scoreFace(const LogConfig& config, const BlockFace& face, double ringWidthMm, int threads) {
    const FaceRender r = renderFace(config, face, threads);
    const auto& s = *config.block.sizeMm;
    return scoreFace(r, face, blockFacePlane(face.name, {s[0], s[1], s[2]}, face.width).pixelMm, ringWidthMm);
}

void writeBlockFitPicture(const std::string& path, const LogConfig& config, const std::vector<BlockFace>& faces,
                          int threads) {
    // Columns of equal width (the widest face), three rows: photo, fit, boundaries over the photo.
    int cw = 0, ch = 0;
    for (const BlockFace& f : faces) cw = std::max(cw, f.width), ch = std::max(ch, f.height);
    const int gap = 4, W = static_cast<int>(faces.size()) * (cw + gap) - gap, H = 3 * ch + 2 * gap;
    std::vector<uint8_t> rgb(static_cast<size_t>(W) * H * 3, 255);
    const auto put = [&](int x, int y, uint8_t r, uint8_t g, uint8_t b) {
        uint8_t* p = &rgb[(static_cast<size_t>(y) * W + x) * 3];
        p[0] = r, p[1] = g, p[2] = b;
    };
    for (size_t k = 0; k < faces.size(); ++k) {
        const BlockFace& f = faces[k];
        const FaceRender r = renderFace(config, f, threads);
        const std::vector<uint8_t> model = modelBoundaries(r);
        std::vector<uint8_t> data(f.rgb.size() / 3, 0);
        if (f.hasRings())
            for (const RingPixel& p : ringRidges(f, f.rings, Vec3d{1, 1, 1})) data[static_cast<size_t>(p.row) * f.width + p.col] = 1;
        std::vector<float> lr(r.color.size()), lg(r.color.size()), lb(r.color.size());
        for (size_t i = 0; i < r.color.size(); ++i) lr[i] = r.color[i].x, lg[i] = r.color[i].y, lb[i] = r.color[i].z;
        const std::vector<uint8_t> fit = toSrgb8(lr.data(), lg.data(), lb.data(), r.width, r.height);
        const int x0 = static_cast<int>(k) * (cw + gap);
        for (int y = 0; y < f.height; ++y)
            for (int x = 0; x < f.width; ++x) {
                const size_t i = static_cast<size_t>(y) * f.width + x;
                const uint8_t* ph = &f.rgb[3 * i];
                put(x0 + x, y, ph[0], ph[1], ph[2]);
                put(x0 + x, ch + gap + y, fit[3 * i], fit[3 * i + 1], fit[3 * i + 2]);
                // Over the photo, dimmed: the map's lines cyan (the lines found in the photo
                // yellow), the model's magenta, both white.
                uint8_t c[3] = {static_cast<uint8_t>(ph[0] / 2), static_cast<uint8_t>(ph[1] / 2), static_cast<uint8_t>(ph[2] / 2)};
                if (data[i] && model[i]) c[0] = c[1] = c[2] = 255;
                else if (data[i] && f.ringsFound) c[0] = 255, c[1] = 255, c[2] = 0;
                else if (data[i]) c[0] = 0, c[1] = 255, c[2] = 255;
                else if (model[i]) c[0] = 255, c[1] = 0, c[2] = 255;
                put(x0 + x, 2 * (ch + gap) + y, c[0], c[1], c[2]);
            }
    }
    writePng(path, W, H, rgb.data());
}

std::string blockFitJson(const BlockFit& fit, const std::vector<BlockFace>& faces) {
    std::ostringstream o;
    const BlockRingModel& m = fit.rings;
    o << "{\n  \"pith_point_mm\": [" << json(m.pithPoint.x) << ", " << json(m.pithPoint.y) << ", " << json(m.pithPoint.z)
      << "],\n  \"pith_point_se_mm\": [" << json(fit.pithSeMm[0]) << ", 0, " << json(fit.pithSeMm[1])
      << "],\n  \"pith_direction\": [" << json(m.pithDir.x) << ", " << json(m.pithDir.y) << ", " << json(m.pithDir.z)
      << "],\n  \"pith_tilt_se_deg\": [" << json(fit.tiltSeDeg[0]) << ", " << json(fit.tiltSeDeg[1])
      << "],\n  \"rings_seen\": " << (m.boundaryMm.empty() ? 0 : m.boundaryMm.size() - 1)
      << ",\n  \"mean_ring_width_mm\": " << json(m.meanWidthMm()) << ",\n  \"boundary_radii_mm\": [";
    for (size_t k = 0; k < m.boundaryMm.size(); ++k) o << (k ? ", " : "") << json(m.boundaryMm[k]);
    o << "],\n  \"boundary_pixels\": " << fit.boundaryPixels << ",\n  \"residual_rms_mm\": " << json(fit.residualRmsMm)
      << ",\n  \"starts\": " << fit.starts << ",\n  \"iterations\": " << fit.iterations
      << ",\n  \"seconds\": " << json(fit.seconds) << ",\n  \"faces\": [";
    for (size_t k = 0; k < fit.scores.size(); ++k) {
        const FaceScore& s = fit.scores[k];
        std::string photo;
        for (const BlockFace& f : faces)
            if (f.name == s.face) photo = f.photoPath;
        o << (k ? "," : "") << "\n    {\"face\": \"" << s.face << "\", \"photo\": \"" << escaped(photo)
          << "\", \"fitted\": " << (s.fitted ? "true" : "false") << ", \"map_pixels\": " << s.dataPixels
          << ", \"model_pixels\": " << s.modelPixels << ", \"ring_rms_mm\": " << json(s.rmsMm)
          << ", \"ring_rms_rings\": " << json(s.rmsRings) << ", \"color_delta_e\": " << json(s.deltaE) << "}";
    }
    o << "\n  ],\n  \"notes\": [";
    for (size_t k = 0; k < fit.notes.size(); ++k) o << (k ? ", " : "") << "\"" << escaped(fit.notes[k]) << "\"";
    o << "]\n}\n";
    return o.str();
}

}  // namespace xylo
