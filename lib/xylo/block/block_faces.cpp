// Reading a block's photographed faces and the ring-boundary pixels of their maps.
#include "xylo/block/block_faces.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/image/png.h"

namespace xylo {

namespace {

/// A PNG's luminance-free grey: the mean of its R, G, B, in [0, 1].
std::vector<float> readGrey(const std::string& path, int width, int height) {
    int w = 0, h = 0;
    const std::vector<uint8_t> rgb = readPng(path, w, h);
    if (w != width || h != height)
        throw InputError(path + ": expected " + std::to_string(width) + " × " + std::to_string(height) +
                         " pixels (its photo's size), got " + std::to_string(w) + " × " + std::to_string(h));
    std::vector<float> grey(static_cast<size_t>(w) * h);
    for (size_t i = 0; i < grey.size(); ++i)
        grey[i] = static_cast<float>((rgb[3 * i] + rgb[3 * i + 1] + rgb[3 * i + 2]) / (3.0 * 255.0));
    return grey;
}

double srgbToLinear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

}  // namespace

std::vector<BlockFace> readBlockFaces(const std::string& dir, const std::string& faces) {
    namespace fs = std::filesystem;
    if (!fs::is_directory(dir)) throw InputError(dir + ": expected a folder of face photos (A_col.png … F_col.png)");
    std::vector<BlockFace> out;
    for (const char name : std::string("ABCDEF")) {
        if (faces.find(name) == std::string::npos) continue;
        const fs::path photo = fs::path(dir) / (std::string(1, name) + "_col.png");
        if (!fs::exists(photo)) continue;
        BlockFace f;
        f.name = name;
        f.photoPath = photo.string();
        f.rgb = readPng(f.photoPath, f.width, f.height);
        for (const char* suffix : {"_arl-unet.png", "_rings.png"}) {
            const fs::path map = fs::path(dir) / (std::string(1, name) + suffix);
            if (!fs::exists(map)) continue;
            f.ringsPath = map.string();
            f.rings = readGrey(f.ringsPath, f.width, f.height);
            break;
        }
        const fs::path knot = fs::path(dir) / (std::string(1, name) + "_knot.png");
        if (fs::exists(knot)) {
            f.knotPath = knot.string();
            f.knot = readGrey(f.knotPath, f.width, f.height);
        }
        out.push_back(std::move(f));
    }
    if (out.size() < 2) {
        std::string looked;
        for (const char name : faces) looked += (looked.empty() ? "" : ", ") + std::string(1, name) + "_col.png";
        throw InputError(dir + ": expected photos of at least two faces (" + looked + "), found " +
                         std::to_string(out.size()));
    }
    return out;
}

SlicePlane facePlane(const BlockFace& face, const Vec3d& sizeMm) { return blockFacePlane(face.name, sizeMm, face.width); }

void checkFaceShapes(const std::vector<BlockFace>& faces, const Vec3d& sizeMm) {
    for (const BlockFace& f : faces) {
        const double aspectMm = (f.name == 'B' || f.name == 'D') ? sizeMm.x / sizeMm.z
                                : (f.name == 'A' || f.name == 'F') ? sizeMm.x / sizeMm.y
                                                                   : sizeMm.z / sizeMm.y;
        const double aspectPx = static_cast<double>(f.width) / f.height;
        if (std::fabs(aspectPx / aspectMm - 1) > 0.02)
            throw InputError(f.photoPath + ": face " + std::string(1, f.name) + " is " + std::to_string(f.width) +
                             " × " + std::to_string(f.height) + " px, but the block's size gives it a width / height of " +
                             formatNumber(aspectMm) + " (" + option("BlockFitOptions::sizeMm") + " W,H,D)");
    }
}

std::vector<RingPixel> ringRidges(const BlockFace& face, const std::vector<float>& m, const Vec3d& sizeMm) {
    const SlicePlane plane = facePlane(face, sizeMm);
    const int w = face.width, h = face.height;
    std::vector<RingPixel> out;
    const auto at = [&](double c, double r) {  // bilinear, clamped to the image
        c = std::clamp(c, 0.0, w - 1.0), r = std::clamp(r, 0.0, h - 1.0);
        const int c0 = std::min(static_cast<int>(c), w - 2), r0 = std::min(static_cast<int>(r), h - 2);
        const double u = c - c0, v = r - r0;
        const auto p = [&](int cc, int rr) { return static_cast<double>(m[static_cast<size_t>(rr) * w + cc]); };
        return (1 - v) * ((1 - u) * p(c0, r0) + u * p(c0 + 1, r0)) + v * ((1 - u) * p(c0, r0 + 1) + u * p(c0 + 1, r0 + 1));
    };
    if (w < 3 || h < 3) return out;
    for (int r = 2; r + 2 < h; ++r)
        for (int c = 2; c + 2 < w; ++c) {
            const double v = at(c, r);
            if (!(v > 0.5)) continue;
            // The Hessian over two pixels (the maps' lines are a few pixels wide).
            const double hxx = (at(c + 2, r) - 2 * v + at(c - 2, r)) / 4;
            const double hyy = (at(c, r + 2) - 2 * v + at(c, r - 2)) / 4;
            const double hxy = (at(c + 2, r + 2) - at(c + 2, r - 2) - at(c - 2, r + 2) + at(c - 2, r - 2)) / 16;
            // The eigenvector of the smaller (most negative) eigenvalue: across the line.
            const double tr = 0.5 * (hxx + hyy), disc = std::sqrt(0.25 * (hxx - hyy) * (hxx - hyy) + hxy * hxy);
            const double lambda = tr - disc;
            double nx = hxy, ny = lambda - hxx;
            if (std::hypot(nx, ny) < 1e-12) nx = lambda - hyy, ny = hxy;
            const double len = std::hypot(nx, ny);
            if (!(len > 1e-12) || !(lambda < 0)) continue;
            nx /= len, ny /= len;
            if (!(v >= at(c + nx, r + ny) && v > at(c - nx, r - ny))) continue;
            RingPixel p;
            p.pBlock = plane.at(c + 0.5, r + 0.5);
            p.normalBlock = plane.normal;
            p.acrossBlock = normalize(plane.right * nx - plane.up * ny);  // image rows run down
            p.col = c, p.row = r;
            out.push_back(p);
        }
    // The lines: 8-connected ridge pixels, numbered in the order their first pixel comes.
    std::vector<int> index(static_cast<size_t>(w) * h, -1);
    for (size_t i = 0; i < out.size(); ++i) index[static_cast<size_t>(out[i].row) * w + out[i].col] = static_cast<int>(i);
    int lines = 0;
    std::vector<size_t> stack;
    for (size_t seed = 0; seed < out.size(); ++seed) {
        if (out[seed].line >= 0) continue;
        const int id = (static_cast<int>(face.name) << 20) + lines++;
        out[seed].line = id;
        stack.assign(1, seed);
        while (!stack.empty()) {
            const RingPixel& q = out[stack.back()];
            stack.pop_back();
            for (int dr = -1; dr <= 1; ++dr)
                for (int dc = -1; dc <= 1; ++dc) {
                    const int rr = q.row + dr, cc = q.col + dc;
                    if (rr < 0 || cc < 0 || rr >= h || cc >= w) continue;
                    const int j = index[static_cast<size_t>(rr) * w + cc];
                    if (j >= 0 && out[j].line < 0) out[j].line = id, stack.push_back(static_cast<size_t>(j));
                }
        }
    }
    return out;
}

Vec3d linearRgb(const BlockFace& face, size_t i) {
    return {srgbToLinear(face.rgb[3 * i] / 255.0), srgbToLinear(face.rgb[3 * i + 1] / 255.0),
            srgbToLinear(face.rgb[3 * i + 2] / 255.0)};
}

}  // namespace xylo
