// Plane construction: the presets, the default up (the tree axis projected into the face), checks;
// and the plane in an image's header.
#include "xylo/image/plane.h"

#include <algorithm>
#include <cmath>

#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/core/vec.h"

namespace xylo {

namespace {

constexpr double kDeg = kPi / 180.0;

std::string vecText(const Vec3d& v) {
    return formatNumber(v.x) + "," + formatNumber(v.y) + "," + formatNumber(v.z);
}

template <class T>
const T* findAttribute(const std::vector<std::pair<std::string, T>>& list, const std::string& name) {
    for (const auto& [k, v] : list)
        if (k == name) return &v;
    return nullptr;
}

Vec3d toVec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

bool intersects(const SlicePlane& p, const BoxMm& box) {
    // The rectangle is a flat oriented box: centre, half extents along right and up, zero
    // along the normal. Separating axes: the box's 3, the rectangle's normal, and the cross
    // products of the rectangle's two edges with the box's 3 (degenerate ones skipped).
    const Vec3d c = (box.lo + box.hi) * 0.5, h = (box.hi - box.lo) * 0.5;
    const Vec3d d = p.origin - c;
    const Vec3d e[2] = {p.right * (0.5 * p.widthMm()), p.up * (0.5 * p.heightMm())};
    const Vec3d axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    auto separated = [&](const Vec3d& a) {
        if (length(a) < 1e-12) return false;
        const double boxR = std::fabs(a.x) * h.x + std::fabs(a.y) * h.y + std::fabs(a.z) * h.z;
        const double rectR = std::fabs(dot(a, e[0])) + std::fabs(dot(a, e[1]));
        return std::fabs(dot(a, d)) > boxR + rectR;
    };
    for (const Vec3d& a : axes)
        if (separated(a)) return false;
    if (separated(p.normal)) return false;
    for (const Vec3d& edge : e)
        for (const Vec3d& a : axes)
            if (separated(cross(edge, a))) return false;
    return true;
}

BoxMm planeBounds(const SlicePlane& plane) {
    BoxMm box{plane.origin, plane.origin};
    for (double c : {0.0, 1.0})
        for (double r : {0.0, 1.0}) {
            const Vec3d p = plane.at(c * plane.widthPx, r * plane.heightPx);
            box.lo = {std::min(box.lo.x, p.x), std::min(box.lo.y, p.y), std::min(box.lo.z, p.z)};
            box.hi = {std::max(box.hi.x, p.x), std::max(box.hi.y, p.y), std::max(box.hi.z, p.z)};
        }
    return box;
}

void addPlaneAttributes(const SlicePlane& p, ImageAttributes& a) {
    auto vec = [](const Vec3d& v) { return std::array<double, 3>{v.x, v.y, v.z}; };
    a.vectors.push_back({"xylo:plane:origin", vec(p.origin)});
    a.vectors.push_back({"xylo:plane:normal", vec(p.normal)});
    a.vectors.push_back({"xylo:plane:up", vec(p.up)});
    a.vectors.push_back({"xylo:plane:right", vec(p.right)});
    // The tree axis (+y) in image axes (right, up), for tools that read the face.
    a.vectors.push_back({"xylo:plane:tree_axis", {p.right.y, p.up.y, p.normal.y}});
    a.numbers.push_back({"xylo:plane:width_mm", p.widthMm()});
    a.numbers.push_back({"xylo:plane:height_mm", p.heightMm()});
    a.numbers.push_back({"xylo:plane:pixel_mm", p.pixelMm});
    a.strings.push_back({"xylo:plane:face", p.face});
}

std::optional<SlicePlane> planeFromAttributes(const ImageAttributes& attrs, int width, int height,
                                              const std::string& path) {
    bool any = false;
    auto anyIn = [&](const auto& list) {
        for (const auto& kv : list) any |= kv.first.rfind("xylo:plane:", 0) == 0;
    };
    anyIn(attrs.strings);
    anyIn(attrs.numbers);
    anyIn(attrs.vectors);
    if (!any) return std::nullopt;
    auto missing = [&](const std::string& name) {
        return InputError(path + ": incomplete xylo header: no " + name +
                          " (a face from `xylo slice` has the whole xylo:plane:* set)");
    };
    SlicePlane p;
    const char* vectors[4] = {"xylo:plane:origin", "xylo:plane:normal", "xylo:plane:up", "xylo:plane:right"};
    Vec3d* fields[4] = {&p.origin, &p.normal, &p.up, &p.right};
    for (int i = 0; i < 4; ++i) {
        const auto* v = findAttribute(attrs.vectors, vectors[i]);
        if (!v) throw missing(vectors[i]);
        *fields[i] = toVec(*v);
        for (double c : *v)
            if (!std::isfinite(c)) throw InputError(path + ": " + vectors[i] + " is not finite");
    }
    const double* px = findAttribute(attrs.numbers, std::string("xylo:plane:pixel_mm"));
    if (!px) throw missing("xylo:plane:pixel_mm");
    const std::string* face = findAttribute(attrs.strings, std::string("xylo:plane:face"));
    if (!face) throw missing("xylo:plane:face");
    if (!(*px > 0) || !std::isfinite(*px))
        throw InputError(path + ": xylo:plane:pixel_mm: expected a size > 0, got " + formatNumber(*px));
    for (const Vec3d* v : {&p.normal, &p.up, &p.right})
        if (std::fabs(length(*v) - 1) > 1e-6)
            throw InputError(path + ": xylo:plane:normal, up and right must be unit vectors");
    if (length(p.right - cross(p.up, p.normal)) > 1e-6)
        throw InputError(path + ": xylo:plane:right is not up × normal");
    p.widthPx = width;
    p.heightPx = height;
    p.pixelMm = *px;
    p.face = *face;
    const double* w = findAttribute(attrs.numbers, std::string("xylo:plane:width_mm"));
    const double* h = findAttribute(attrs.numbers, std::string("xylo:plane:height_mm"));
    if ((w && std::fabs(*w - p.widthMm()) > 1e-6 * p.widthMm()) ||
        (h && std::fabs(*h - p.heightMm()) > 1e-6 * p.heightMm()))
        throw InputError(path + ": the header's xylo:plane:width_mm/height_mm do not match " + std::to_string(width) +
                         " × " + std::to_string(height) + " pixels of " + formatNumber(*px) + " mm");
    return p;
}


namespace {
/// makePlane in the log frame.
SlicePlane makeLogPlane(const PlaneRequest& q, const BoxMm& log);
}  // namespace

bool isBlockFace(const std::string& name) { return name.size() == 1 && name[0] >= 'A' && name[0] <= 'F'; }

SlicePlane blockFacePlane(char face, const Vec3d& size, int widthPx) {
    // Normal (outward) and up per face; right = up × normal.
    struct Face {
        Vec3d normal, up;
        double widthMm, heightMm;
    };
    Face f;
    switch (face) {
        case 'A': f = {{0, 0, 1}, {0, 1, 0}, size.x, size.y}; break;
        case 'B': f = {{0, 1, 0}, {0, 0, -1}, size.x, size.z}; break;
        case 'C': f = {{-1, 0, 0}, {0, 1, 0}, size.z, size.y}; break;
        case 'D': f = {{0, -1, 0}, {0, 0, 1}, size.x, size.z}; break;
        case 'E': f = {{1, 0, 0}, {0, 1, 0}, size.z, size.y}; break;
        case 'F': f = {{0, 0, -1}, {0, 1, 0}, size.x, size.y}; break;
        default:
            throw InputError::forParameter("PlaneRequest::preset", std::string("expected a block face A to F, got \"") +
                                                                       face + "\"");
    }
    if (widthPx < 1 || widthPx > 65536)
        throw InputError::forParameter("PlaneRequest::widthPx", "expected a width in pixels in [1, 65536], got " + std::to_string(widthPx));
    SlicePlane p;
    p.normal = f.normal;
    p.up = f.up;
    p.right = cross(f.up, f.normal);
    const Vec3d half{0.5 * size.x, 0.5 * size.y, 0.5 * size.z};
    p.origin = {f.normal.x * half.x, f.normal.y * half.y, f.normal.z * half.z};
    p.widthPx = widthPx;
    p.pixelMm = f.widthMm / widthPx;
    p.heightPx = std::max(1, static_cast<int>(std::lround(f.heightMm / p.pixelMm)));
    p.face = "custom";
    return p;
}

SlicePlane planeToLog(const SlicePlane& p, const Placement& toLog) {
    SlicePlane q = p;
    q.origin = toLog.toLog(p.origin);
    q.normal = toLog.dirToLog(p.normal);
    q.up = toLog.dirToLog(p.up);
    q.right = toLog.dirToLog(p.right);
    return q;
}

SlicePlane makePlane(const PlaneRequest& request, const BoxMm& log) {
    if (!request.block) return makeLogPlane(request, log);
    // In the block's frame: its faces, or a custom plane about its centre; then into the log.
    const PlaneRequest::Block& b = *request.block;
    if (request.height || request.azimuthDeg || request.distanceMm || request.angleDeg)
        throw InputError::forParameter("PlaneRequest::block", "takes a block face (A to F) or origin, normal and up, "
                                                              "not the log's height, azimuth, distance or angle");
    if (isBlockFace(request.preset)) {
        if (request.origin || request.normal || request.up || request.widthMm)
            throw InputError::forParameter("PlaneRequest::preset", "a block face (" + request.preset +
                                                                       ") is the whole face: give no origin, normal, up or size");
        return planeToLog(blockFacePlane(request.preset[0], b.sizeMm, request.widthPx), b.toLog);
    }
    if (!request.preset.empty())
        throw InputError::forParameter("PlaneRequest::preset", "in a block's frame, expected a face A to F, got " +
                                                                   request.preset);
    PlaneRequest q = request;
    q.block.reset();
    if (!q.origin) q.origin = Vec3d{0, 0, 0};
    if (!q.widthMm) q.widthMm = std::max({b.sizeMm.x, b.sizeMm.y, b.sizeMm.z});
    const Vec3d h = b.sizeMm * 0.5;
    return planeToLog(makeLogPlane(q, {Vec3d{-h.x, -h.y, -h.z}, h}), b.toLog);
}

namespace {
SlicePlane makeLogPlane(const PlaneRequest& q, const BoxMm& log) {
    SlicePlane p;
    // Numbers first: a NaN height or azimuth would make a plane of NaNs that no check below sees.
    auto finite = [](const std::optional<double>& v, const char* option, const char* expected) {
        if (v && !(std::fabs(*v) < 1e7))
            throw InputError::forParameter(option, std::string("expected ") + expected + ", got " + formatNumber(*v));
    };
    finite(q.height, "PlaneRequest::height", "a height in mm");
    finite(q.azimuthDeg, "PlaneRequest::azimuthDeg", "an angle in degrees");
    finite(q.distanceMm, "PlaneRequest::distanceMm", "a distance in mm");
    if (q.angleDeg && !(*q.angleDeg >= 0 && *q.angleDeg <= 90))
        throw InputError::forParameter("PlaneRequest::angleDeg", "expected degrees in [0, 90] (0 = radial, 90 = tangential), got " +
                                                               formatNumber(*q.angleDeg));
    const double radius = std::max(log.hi.x, log.hi.z);
    const double lengthMm = log.hi.y - log.lo.y;
    const double height = q.height.value_or(0.5 * (log.lo.y + log.hi.y));
    const double azimuth = q.azimuthDeg.value_or(0.0) * kDeg;
    const Vec3d rHat{std::cos(azimuth), 0, std::sin(azimuth)};
    const Vec3d thetaHat{-std::sin(azimuth), 0, std::cos(azimuth)};
    Vec3d origin, normal;
    std::optional<Vec3d> up = q.up;
    double defaultW = 2 * radius, defaultH = 2 * radius;
    if (q.preset.empty()) {
        if (!q.origin || !q.normal)
            throw InputError("slice: expected " + option("PlaneRequest::origin") + " and " +
                             option("PlaneRequest::normal") + " (or a " + option("PlaneRequest::preset") +
                             ": end, radial, tangential, rift)");
        origin = *q.origin;
        normal = *q.normal;
        p.face = "custom";
    } else if (q.preset == "end") {
        // The cross-section at --height, seen from above (+y), +x to the right.
        origin = {0, height, 0};
        normal = {0, 1, 0};
        p.face = "end";
    } else if (q.preset == "radial") {
        // Quarter-sawn: the plane through the pith containing r̂(azimuth); seen from +θ̂, the
        // tree axis up and r̂ to the right.
        origin = {0, height, 0};
        normal = thetaHat;
        defaultH = std::min(lengthMm, 2 * radius);
        p.face = "radial";
    } else if (q.preset == "tangential" || q.preset == "rift") {
        // Flat-sawn: the plane at --distance from the pith, facing r̂; rift: turned from the
        // radial plane (angle 0) toward the tangential one (90°) about the tree axis.
        const double distance = q.distanceMm.value_or(0.5 * radius);
        const double angle = (q.preset == "tangential" ? 90.0 : q.angleDeg.value_or(45.0)) * kDeg;
        origin = rHat * distance + Vec3d{0, height, 0};
        normal = thetaHat * std::cos(angle) + rHat * std::sin(angle);
        defaultH = std::min(lengthMm, 2 * radius);
        // The chord of the log's circle along the face.
        const double half = std::sqrt(std::max(0.0, radius * radius - distance * distance * std::pow(std::sin(angle), 2)));
        defaultW = std::max(2 * half, 1.0);
        p.face = q.preset;
    } else {
        throw InputError::forParameter("PlaneRequest::preset", "expected end, radial, tangential or rift, got " + q.preset);
    }
    if (q.origin) origin = *q.origin;
    if (q.normal) normal = *q.normal;
    if (!(std::fabs(origin.x) < 1e7 && std::fabs(origin.y) < 1e7 && std::fabs(origin.z) < 1e7))
        throw InputError::forParameter("PlaneRequest::origin", "expected a point in mm, got " + vecText(origin));

    if (!(length(normal) > 1e-12) || !std::isfinite(length(normal)))
        throw InputError::forParameter("PlaneRequest::normal", "expected a non-zero direction, got " + vecText(normal));
    normal = normalize(normal);
    if (!up) {
        // The tree axis projected into the face; for an end face −z (normal +y) or +z (−y),
        // so that +x is to the right either way (docs/model.md "Dive angle and chatoyancy").
        const Vec3d axis{0, 1, 0};
        const Vec3d projected = axis - normal * dot(axis, normal);
        if (length(projected) > 1e-9) up = projected;
        else up = normal.y > 0 ? Vec3d{0, 0, -1} : Vec3d{0, 0, 1};
    }
    if (!(length(*up) > 1e-12) || !std::isfinite(length(*up)))
        throw InputError::forParameter("PlaneRequest::up", "expected a non-zero direction, got " + vecText(*up));
    const Vec3d inPlane = *up - normal * dot(*up, normal);
    if (length(inPlane) < 1e-9 * length(*up))
        throw InputError::forParameter("PlaneRequest::up", vecText(*up) + " is parallel to the normal " + vecText(normal) +
                                                         "; give a direction that lies in the face");
    p.up = normalize(inPlane);
    p.normal = normal;
    p.right = normalize(cross(p.up, p.normal));
    p.origin = origin;

    const double w = q.widthMm.value_or(defaultW), h = q.heightMm.value_or(q.widthMm ? w : defaultH);
    if (!(w > 0) || !(h > 0) || !std::isfinite(w) || !std::isfinite(h))
        throw InputError::forParameter("PlaneRequest::widthMm", "expected W,H in mm, both > 0, got " + formatNumber(w) + "," + formatNumber(h));
    if (q.widthPx < 1 || q.widthPx > 65536)
        throw InputError::forParameter("PlaneRequest::widthPx", "expected a width in pixels in [1, 65536], got " + std::to_string(q.widthPx));
    p.widthPx = q.widthPx;
    p.pixelMm = w / q.widthPx;
    p.heightPx = std::max(1, static_cast<int>(std::lround(h / p.pixelMm)));
    if (static_cast<double>(p.widthPx) * p.heightPx > 1.0e9)
        throw InputError::forParameter("PlaneRequest::widthPx", std::to_string(p.widthPx) + " × " + std::to_string(p.heightPx) +
                                                   " pixels is over 1e9; use fewer pixels or a smaller size");
    return p;
}

}  // namespace

}  // namespace xylo
