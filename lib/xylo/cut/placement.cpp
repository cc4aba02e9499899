// Placing parts in the log: sawing patterns, explicit placements checked against the bark and
// the ends, and a deterministic first-fit packing of boxes that never come within the kerf.
#include "xylo/cut/placement.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <utility>

#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/field/wood_field.h"

namespace xylo {

namespace {

constexpr double kDeg = kPi / 180.0;

std::string mm(double v) { return formatDecimals(v, 1); }
std::string point(const Vec3d& p) { return "(" + mm(p.x) + ", " + mm(p.y) + ", " + mm(p.z) + ")"; }

/// The cosine and sine of a sawing pattern's angle between the box's middle axis and the
/// tangential direction: flat 0°, quarter 90°, rift 45°, written out so that flat and quarter
/// placements are exact.
std::pair<double, double> sawingCosSin(Sawing s) {
    if (s == Sawing::Flat) return {1.0, 0.0};
    if (s == Sawing::Quarter) return {0.0, 1.0};
    return {std::sqrt(0.5), std::sqrt(0.5)};
}

/// The end-face footprint's axes for a sawing pattern at azimuth φ: u1 (the box's middle axis)
/// and u2 (its shortest, the widest face's normal), both horizontal. Flat: u2 radial; quarter:
/// tangential; rift: half-way (sawingCosSin).
void sawingAxes(Sawing s, double phiRad, Vec3d& u1, Vec3d& u2) {
    const auto [c, sn] = sawingCosSin(s);
    const Vec3d radial{std::cos(phiRad), 0, std::sin(phiRad)}, tangential{-std::sin(phiRad), 0, std::cos(phiRad)};
    u1 = tangential * c + radial * sn;
    u2 = cross(Vec3d{0, 1, 0}, u1);  // = radial·c − tangential·s: horizontal, y exactly 0
}

/// R = U · Aᵀ: the box's axes A (part frame) onto U = (ŷ, u1, u2) (log frame).
Placement placementFor(const PartBox& box, Sawing s, double phiRad, double distanceMm, double heightMm) {
    Vec3d u[3];
    u[0] = Vec3d{0, 1, 0};
    sawingAxes(s, phiRad, u[1], u[2]);
    Placement p;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double v = 0;
            for (int k = 0; k < 3; ++k) v += u[k][i] * box.axis[k][j];
            p.r[i][j] = v;
        }
    const Vec3d centre{distanceMm * std::cos(phiRad), heightMm, distanceMm * std::sin(phiRad)};
    p.tMm = centre - p.dirToLog(box.centre);
    return p;
}

/// R = Rz(rz) · Ry(ry) · Rx(rx), degrees.
Placement explicitPlacement(const PartBox& box, const std::array<double, 6>& v) {
    auto rot = [](int axis, double deg, double m[3][3]) {
        const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) m[i][j] = i == j ? 1.0 : 0.0;
        const int a = (axis + 1) % 3, b = (axis + 2) % 3;
        if (deg == 0) return;
        m[a][a] = c, m[a][b] = -s, m[b][a] = s, m[b][b] = c;
    };
    auto mul = [](const double x[3][3], const double y[3][3], double out[3][3]) {
        double t[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) t[i][j] = x[i][0] * y[0][j] + x[i][1] * y[1][j] + x[i][2] * y[2][j];
        std::copy(&t[0][0], &t[0][0] + 9, &out[0][0]);
    };
    double rx[3][3], ry[3][3], rz[3][3];
    rot(0, v[3], rx);
    rot(1, v[4], ry);
    rot(2, v[5], rz);
    Placement p;
    mul(ry, rx, p.r);
    mul(rz, p.r, p.r);
    p.tMm = Vec3d{v[0], v[1], v[2]} - p.dirToLog(box.centre);
    return p;
}

/// The footprint's least distance from the pith: a box centred `d` from the pith along r̂ with
/// half-extents h1 (along u1) and h2 (along u2); r̂·u1 = s, r̂·u2 = c (sawingAxes).
double pithClearance(Sawing s, double d, double h1, double h2) {
    const auto [c, sn] = sawingCosSin(s);
    return std::hypot(std::max(d * sn - h1, 0.0), std::max(d * c - h2, 0.0));
}

/// The farthest corner's distance from the pith of a box centred `d` from it (sawingAxes' frame).
double cornerRadius(Sawing s, double d, double h1, double h2) {
    const auto [c, sn] = sawingCosSin(s);
    double r = 0;
    for (int a = -1; a <= 1; a += 2)
        for (int b = -1; b <= 1; b += 2)
            r = std::max(r, std::hypot(d + a * h1 * sn + b * h2 * c, a * h1 * c - b * h2 * sn));
    return r;
}

/// The bark's radius at the box's two ends, less the margin, sampled around the circle: the
/// quick bounds of the packing's bark test.
struct Bark {
    const WoodField& field;
    double margin;
    /// minAt's results by height: the packer asks for the same heights part after part.
    mutable std::unordered_map<double, double> memo = {};
    double minAt(double y) const {
        if (const auto it = memo.find(y); it != memo.end()) return it->second;
        double r = 1e300;
        for (int i = 0; i < 720; ++i) r = std::min(r, field.barkRadius(i * kTwoPi / 720, y));
        return memo[y] = r - margin;
    }
};

/// The box's end-face outline (its edges sampled every 2 mm or closer) at both ends: how far the
/// worst of its points lies beyond the bark less the margin (> 0: that far out; ≤ 0: inside).
/// The corners are tried first, and the outline is left as soon as the worst reaches `enough`
/// (then at least that). `rInside`: the bark less the margin at both ends is nowhere nearer the
/// pith (Bark::minAt): a point within it is inside without the bark's radius being evaluated
/// (its excess is then bounded, not exact: the result is exact when positive).
double barkExcess(const WoodField& field, double margin, const Vec3d& centre, const Vec3d& a1, double h1,
                  const Vec3d& a2, double h2, double yLo, double yHi, double enough = 1e300,
                  double rInside = 0) {
    double worst = -1e300;
    const int n1 = std::max(8, static_cast<int>(std::ceil(2 * h1 / 2.0))), n2 = std::max(8, static_cast<int>(std::ceil(2 * h2 / 2.0)));
    auto test = [&](const Vec3d& p) {
        const double r = std::hypot(p.x, p.z);
        if (r <= rInside) {
            worst = std::max(worst, r - rInside);
            return worst >= enough;
        }
        const double theta = std::atan2(p.z, p.x);
        for (double y : {yLo, yHi}) worst = std::max(worst, r - (field.barkRadius(wrapTwoPi(theta), y) - margin));
        return worst >= enough;
    };
    for (int a = -1; a <= 1; a += 2)
        for (int b = -1; b <= 1; b += 2)
            if (test(centre + a1 * (a * h1) + a2 * (b * h2))) return worst;
    for (int i = 0; i <= n1; ++i) {
        const double t = -h1 + 2 * h1 * i / n1;
        if (test(centre + a1 * t + a2 * h2) || test(centre + a1 * t - a2 * h2)) return worst;
    }
    for (int i = 0; i <= n2; ++i) {
        const double t = -h2 + 2 * h2 * i / n2;
        if (test(centre + a2 * t + a1 * h1) || test(centre + a2 * t - a1 * h1)) return worst;
    }
    return worst;
}

Sawing classify(const Placement& p, const PartBox& box) {
    // The widest face's normal against the radial direction at the box's centre, on the end face.
    const Vec3d c = p.toLog(box.centre), n = p.dirToLog(box.axis[2]);
    const double r = std::hypot(c.x, c.z);
    if (r == 0) return Sawing::Flat;
    const double radial = std::fabs(n.x * c.x + n.z * c.z) / r, tangential = std::fabs(-n.x * c.z + n.z * c.x) / r;
    const double angle = std::atan2(tangential, radial) / kDeg;
    return angle < 30 ? Sawing::Flat : angle > 60 ? Sawing::Quarter : Sawing::Rift;
}

void describe(PlacedPart& out) {
    const Vec3d c = out.placement.toLog(out.box.centre);
    out.pithDistanceMm = std::hypot(c.x, c.z);
    out.heightMm = c.y;
    out.azimuthDeg = out.pithDistanceMm > 0 ? wrapTwoPi(std::atan2(c.z, c.x)) / kDeg : 0;
}

}  // namespace

const char* sawingName(Sawing s) {
    switch (s) {
        case Sawing::Flat: return "flat";
        case Sawing::Quarter: return "quarter";
        case Sawing::Rift: return "rift";
    }
    return "?";
}

Sawing sawingFromName(const std::string& name, const std::string& what) {
    if (name == "flat" || name == "plain" || name == "flat-sawn" || name == "plain-sawn") return Sawing::Flat;
    if (name == "quarter" || name == "quarter-sawn" || name == "quartersawn") return Sawing::Quarter;
    if (name == "rift" || name == "rift-sawn") return Sawing::Rift;
    throw InputError(what + ": expected flat, quarter or rift, got \"" + name + "\"");
}

bool boxesOverlap(const PlacedPart& a, const PlacedPart& b, double gapMm) {
    Vec3d A[3], B[3];
    double ha[3], hb[3];
    for (int i = 0; i < 3; ++i) {
        A[i] = a.placement.dirToLog(a.box.axis[i]);
        B[i] = b.placement.dirToLog(b.box.axis[i]);
        ha[i] = a.box.halfMm[i] + gapMm / 2;
        hb[i] = b.box.halfMm[i] + gapMm / 2;
    }
    const Vec3d d = b.placement.toLog(b.box.centre) - a.placement.toLog(a.box.centre);
    auto separates = [&](const Vec3d& axis) {
        const double l = length(axis);
        if (l < 1e-9) return false;  // parallel edges: covered by the face axes
        const Vec3d n = axis / l;
        double ra = 0, rb = 0;
        for (int i = 0; i < 3; ++i) ra += ha[i] * std::fabs(dot(A[i], n)), rb += hb[i] * std::fabs(dot(B[i], n));
        return std::fabs(dot(d, n)) > ra + rb;
    };
    for (int i = 0; i < 3; ++i)
        if (separates(A[i]) || separates(B[i])) return false;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (separates(cross(A[i], B[j]))) return false;
    return true;
}

namespace {

/// A part placed as given (--place): refused, naming the vertex and how far, where it leaves the log.
PlacedPart placeAsGiven(const WoodField& field, const std::vector<MeshPart>& parts, size_t i,
                        const std::array<double, 6>& place) {
    const double lengthMm = field.config().log.lengthMm;
    PlacedPart p;
    p.part = i;
    p.box = partBox(parts[i].mesh);
    p.placement = explicitPlacement(p.box, place);
    p.explicitPlace = true;
    p.sawing = classify(p.placement, p.box);
    describe(p);
    // Every vertex inside the log: between its ends, within the bark.
    double worst = 0;
    std::string what;
    for (size_t v = 0; v < parts[i].mesh.points.size(); ++v) {
        const Vec3d q3 = p.placement.toLog(parts[i].mesh.points[v]);
        const double r = std::hypot(q3.x, q3.z);
        const double bark = q3.y >= 0 && q3.y <= lengthMm ? field.barkRadius(wrapTwoPi(std::atan2(q3.z, q3.x)), q3.y) : 0;
        const double below = -q3.y, above = q3.y - lengthMm, out = r - bark;
        if (below > worst)
            worst = below, what = "vertex " + std::to_string(v) + " lies " + mm(below) + " mm below the log's bottom end (at " + point(q3) + " mm, log frame)";
        if (above > worst)
            worst = above, what = "vertex " + std::to_string(v) + " lies " + mm(above) + " mm above the log's top end, y = " + mm(lengthMm) + " (at " + point(q3) + " mm, log frame)";
        if (q3.y >= 0 && q3.y <= lengthMm && out > worst)
            worst = out, what = "vertex " + std::to_string(v) + " lies " + mm(out) + " mm outside the bark (at radius " + mm(r) + " mm, the bark at " + mm(bark) + " mm; " + point(q3) + " mm, log frame)";
    }
    if (worst > 0) throw InputError("part " + parts[i].name + " leaves the log: " + what);
    return p;
}

/// The heights a part's box centre may take: the asked one (refused if the part then leaves the
/// log's ends), or mid-log, then 10 mm steps up and down alternately.
std::vector<double> candidateHeights(const PlacementRequest& q, const std::string& name, double h0, double lengthMm,
                                     const PackOptions& o, size_t partIndex) {
    const double yLo = h0 + o.barkMarginMm, yHi = lengthMm - h0 - o.barkMarginMm;
    std::vector<double> heights;
    if (yLo > yHi)
        throw PartDoesNotFit("part " + name + " does not fit in the log: it is " + mm(2 * h0) + " mm long, the log " +
                                 mm(lengthMm) + " mm (log.length_mm, with " + mm(o.barkMarginMm) +
                                 " mm kept at each end): " + mm(yLo - yHi) + " mm short; log.length_mm = " +
                                 mm(std::ceil(2 * h0 + 2 * o.barkMarginMm)) + " would hold it",
                             partIndex, PartDoesNotFit::Lack::Length, std::ceil(2 * h0 + 2 * o.barkMarginMm),
                             lengthMm / 2, h0);
    if (q.heightMm) {
        if (*q.heightMm < yLo - 1e-9 || *q.heightMm > yHi + 1e-9)
            throw InputError("part " + name + ": at height " + mm(*q.heightMm) + " mm its " + mm(2 * h0) +
                             " mm length (with " + mm(o.barkMarginMm) + " mm kept at each end) leaves the log, "
                             "which spans y in [0, " + mm(lengthMm) + "] mm: give a height in [" + mm(yLo) + ", " +
                             mm(yHi) + "] mm");
        heights.push_back(*q.heightMm);
    } else if (o.fromBottom) {
        for (double y = yLo; y <= yHi; y += 10.0) heights.push_back(y);
    } else {
        const double mid = std::clamp(lengthMm / 2, yLo, yHi);
        heights.push_back(mid);
        for (int k = 1;; ++k) {
            bool any = false;
            for (double y : {mid + 10.0 * k, mid - 10.0 * k})
                if (y >= yLo && y <= yHi) heights.push_back(y), any = true;
            if (!any) break;
        }
    }
    return heights;
}

/// The least distance of the box centre from the pith that keeps o.pithMarginMm clear of it.
double leastPithDistance(Sawing s, double h1, double h2, const PackOptions& o) {
    double lo = 0, hi = o.pithMarginMm + h1 + h2 + 1;
    for (int it = 0; it < 60; ++it) {
        const double m = (lo + hi) / 2;
        (pithClearance(s, m, h1, h2) >= o.pithMarginMm ? hi : lo) = m;
    }
    return hi;
}

/// The distances from the pith a part's box centre may take: the asked one (refused if it comes
/// too near the pith), or from the middle of the room there is; a part too wide for the log
/// anywhere refused with what it lacks.
std::vector<double> candidateDistances(const WoodField& field, const PlacementRequest& q, const std::string& name,
                                       Sawing s, double h1, double h2, double dMin, double lengthMm,
                                       const PackOptions& o, size_t partIndex, double h0, const Bark& bark) {
    std::vector<double> distances;
    const double dFar = field.maxRadius();
    if (q.pithDistanceMm) {
        if (pithClearance(s, *q.pithDistanceMm, h1, h2) < o.pithMarginMm - 1e-9)
            throw InputError("part " + name + ": at " + mm(*q.pithDistanceMm) + " mm from the pith its box comes within " +
                             mm(pithClearance(s, *q.pithDistanceMm, h1, h2)) + " mm of it (" + mm(o.pithMarginMm) +
                             " mm kept clear; at least " + mm(dMin) + " mm for this part sawn " + sawingName(s) + ")");
        distances.push_back(*q.pithDistanceMm);
    } else {
        // Halfway between the least distance that clears the pith and the greatest that keeps
        // the box inside the bark (at its narrowest): mature wood, clear of the juvenile core
        // and of the sapwood under the bark, where a flat-sawn board's rings curve least
        // across its face for the room there is; then alternately farther and nearer, 1 mm
        // at a time. Packed from the bottom: the narrowest along its lowest place, so that where
        // a part goes does not depend on how long the log is (a log grown or trimmed above it).
        const double rLeast = o.fromBottom ? std::min(bark.minAt(0), bark.minAt(2 * (h0 + o.barkMarginMm)))
                                           : std::min(bark.minAt(0), bark.minAt(lengthMm));
        double lo = dMin, hi = rLeast;
        double dMax = dMin;
        if (cornerRadius(s, dMin, h1, h2) <= rLeast) {
            for (int it = 0; it < 60; ++it) {
                const double m = (lo + hi) / 2;
                (cornerRadius(s, m, h1, h2) <= rLeast ? lo : hi) = m;
            }
            dMax = lo;
        }
        const double mid = (dMin + dMax) / 2;
        distances.push_back(mid);
        for (int k = 1;; ++k) {
            bool any = false;
            for (double d : {mid + k, mid - k})
                if (d >= dMin && d <= dFar) distances.push_back(d), any = true;
            if (!any) break;
        }
    }
    // Too wide for the log anywhere: refused at once, with what it lacks.
    {
        const double rOuter = field.maxRadius() - o.barkMarginMm;
        const double least = cornerRadius(s, q.pithDistanceMm.value_or(dMin), h1, h2);
        if (least > rOuter)
            throw PartDoesNotFit("part " + name + " does not fit in the log: sawn " + sawingName(s) + ", its " + mm(2 * h1) +
                             " × " + mm(2 * h2) + " mm end-face box reaches " + mm(least) + " mm from the pith" +
                             (q.pithDistanceMm ? " where asked" : " at the least") + ", the bark " +
                             mm(field.maxRadius()) + " mm at the most: it lacks " + mm(least - rOuter) +
                             " mm of the log's radius (" + mm(o.barkMarginMm) + " mm kept under the bark)",
                                 partIndex, PartDoesNotFit::Lack::Radius, least + o.barkMarginMm,
                                 q.heightMm.value_or(lengthMm / 2), h0);
        distances.erase(std::remove_if(distances.begin(), distances.end(),
                                       [&](double d) { return !q.pithDistanceMm && cornerRadius(s, d, h1, h2) > rOuter; }),
                        distances.end());
    }
    return distances;
}

/// What the search of one part's place found: `found` (cand placed), else whether any place was
/// inside the bark, what the log lacked where none was, and the first part in the way.
struct PlaceSearch {
    bool found = false, anyInside = false;
    double leastExcess = 1e300;  // over places beyond the bark: what the log lacks
    std::string blocker;
};

/// The first free place of `cand` (its box and sawing set) over heights, then distances, then
/// angles: inside the bark and no nearer the parts placed so far than the kerf.
PlaceSearch searchPlace(const WoodField& field, const std::vector<MeshPart>& parts, const std::vector<PlacedPart>& placed,
                        const std::vector<size_t>& fixed, const std::vector<double>& heights,
                        const std::vector<double>& distances, const std::vector<double>& angles, PlacedPart& cand,
                        const PackOptions& o, const Bark& bark) {
    const PartBox& box = cand.box;
    const Sawing s = cand.sawing;
    const double h0 = box.halfMm[0], h1 = box.halfMm[1], h2 = box.halfMm[2];
    PlaceSearch r;
    // The placed parts' bounding spheres (centre, radius with half the kerf): most pairs are
    // told apart by them before the boxes' separating-axis test.
    std::vector<std::pair<Vec3d, double>> spheres;
    for (size_t j : fixed)
        spheres.emplace_back(placed[j].placement.toLog(placed[j].box.centre),
                             length(Vec3d{placed[j].box.halfMm[0], placed[j].box.halfMm[1], placed[j].box.halfMm[2]}) +
                                 o.kerfMm / 2);
    const double radius = length(Vec3d{h0, h1, h2}) + o.kerfMm / 2;
    for (double y : heights) {
        const double rInside = std::min(bark.minAt(y - h0), bark.minAt(y + h0));
        for (double d : distances) {
            for (double phiDeg : angles) {
                Vec3d u1, u2;
                sawingAxes(s, phiDeg * kDeg, u1, u2);
                const Vec3d c{d * std::cos(phiDeg * kDeg), 0, d * std::sin(phiDeg * kDeg)};
                // The farthest corner: within the least bark radius of both ends, the box is
                // inside; else its outline is tested against the bark.
                double corner = 0;
                for (int a = -1; a <= 1; a += 2)
                    for (int b = -1; b <= 1; b += 2) {
                        const Vec3d p = c + u1 * (a * h1) + u2 * (b * h2);
                        corner = std::max(corner, std::hypot(p.x, p.z));
                    }
                if (corner > rInside) {
                    // Stopped once it is no less than the least excess so far: the least is exact.
                    const double excess =
                        barkExcess(field, o.barkMarginMm, c, u1, h1, u2, h2, y - h0, y + h0, std::max(r.leastExcess, 1e-300),
                                   rInside);
                    if (excess > 0) {
                        r.leastExcess = std::min(r.leastExcess, excess);
                        continue;
                    }
                }
                r.anyInside = true;
                cand.placement = placementFor(box, s, phiDeg * kDeg, d, y);
                const Vec3d centre = cand.placement.toLog(box.centre);
                bool free = true;
                for (size_t k = 0; k < fixed.size() && free; ++k) {
                    if (length(centre - spheres[k].first) > radius + spheres[k].second) continue;
                    if (boxesOverlap(placed[fixed[k]], cand, o.kerfMm)) {
                        free = false;
                        if (r.blocker.empty()) r.blocker = parts[fixed[k]].name;
                    }
                }
                if (!free) continue;
                r.found = true;
                break;
            }
            if (r.found) break;
        }
        if (r.found) break;
    }
    return r;
}

}  // namespace

std::array<Vec3d, 8> cornersInLog(const PlacedPart& p) {
    std::array<Vec3d, 8> out;
    for (int c = 0; c < 8; ++c) {
        Vec3d q = p.box.centre;
        for (int k = 0; k < 3; ++k) q += p.box.axis[k] * (((c >> k) & 1 ? 1.0 : -1.0) * p.box.halfMm[k]);
        out[c] = p.placement.toLog(q);
    }
    return out;
}

std::vector<PlacedPart> placeParts(const WoodField& field, const std::vector<MeshPart>& parts,
                                   const std::vector<PlacementRequest>& requests, const PackOptions& o) {
    if (requests.size() != parts.size()) throw std::invalid_argument("placeParts: one request per part");
    const double lengthMm = field.config().log.lengthMm;
    std::vector<PlacedPart> placed(parts.size());
    std::vector<bool> done(parts.size(), false);
    std::vector<size_t> fixed;  // indices placed so far, in placing order
    const Bark bark{field, o.barkMarginMm};

    // Explicit placements first, as given.
    for (size_t i = 0; i < parts.size(); ++i) {
        if (!requests[i].place) continue;
        placed[i] = placeAsGiven(field, parts, i, *requests[i].place);
        for (size_t j : fixed)
            if (boxesOverlap(placed[j], placed[i], 0.0))
                throw InputError("the boxes of parts " + parts[j].name + " and " + parts[i].name +
                                 " overlap where they are placed (xylo keeps parts' boxes apart: place them farther apart)");
        fixed.push_back(i);
        done[i] = true;
    }

    // The others, longest first (then by volume, then by name: a fixed order).
    std::vector<size_t> order;
    for (size_t i = 0; i < parts.size(); ++i)
        if (!done[i]) order.push_back(i);
    std::vector<PartBox> boxes(parts.size());
    for (size_t i : order) boxes[i] = partBox(parts[i].mesh);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        if (boxes[a].halfMm[0] != boxes[b].halfMm[0]) return boxes[a].halfMm[0] > boxes[b].halfMm[0];
        if (parts[a].volumeMm3 != parts[b].volumeMm3) return parts[a].volumeMm3 > parts[b].volumeMm3;
        return parts[a].name < parts[b].name;
    });
    for (size_t i : order) {
        const PlacementRequest& q = requests[i];
        const PartBox& box = boxes[i];
        const Sawing s = q.sawing.value_or(Sawing::Flat);
        const double h0 = box.halfMm[0], h1 = box.halfMm[1], h2 = box.halfMm[2];
        const std::string& name = parts[i].name;
        const std::vector<double> heights = candidateHeights(q, name, h0, lengthMm, o, i);
        const double dMin = leastPithDistance(s, h1, h2, o);
        const std::vector<double> distances = candidateDistances(field, q, name, s, h1, h2, dMin, lengthMm, o, i, h0, bark);
        std::vector<double> angles;
        if (q.azimuthDeg) angles.push_back(*q.azimuthDeg);
        else
            for (int k = 0; k < 144; ++k) angles.push_back(2.5 * k);

        PlacedPart cand;
        cand.part = i;
        cand.box = box;
        cand.sawing = s;
        const PlaceSearch found = searchPlace(field, parts, placed, fixed, heights, distances, angles, cand, o, bark);
        const std::string asked = q.heightMm || q.pithDistanceMm || q.azimuthDeg ? " where asked" : "";
        if (!found.found && !found.anyInside)
            throw PartDoesNotFit("part " + name + " does not fit in the log: sawn " + sawingName(s) + ", its " + mm(2 * h1) +
                             " × " + mm(2 * h2) + " mm end-face box lacks " +
                             mm(found.leastExcess < 1e299 ? found.leastExcess : 0) + " mm of the log's radius" + asked,
                             i, PartDoesNotFit::Lack::Radius,
                             cornerRadius(s, q.pithDistanceMm.value_or(dMin), h1, h2) + o.barkMarginMm,
                             q.heightMm.value_or(lengthMm / 2), h0);
        if (!found.found) {
            std::string beside;
            for (size_t j : fixed) beside += (beside.empty() ? "" : ", ") + parts[j].name;
            double longer = std::ceil(lengthMm + 2 * h0 + o.kerfMm);
            if (o.fromBottom && !q.heightMm) {
                // Above the highest corner of every part placed: the first height of the scan there.
                double top = 0;
                for (size_t j : fixed)
                    for (const Vec3d& p : cornersInLog(placed[j])) top = std::max(top, p.y);
                const double yLo = h0 + o.barkMarginMm;
                const double y = yLo + 10.0 * std::ceil((top + o.kerfMm + h0 - yLo) / 10.0 + 1e-9);
                longer = std::ceil(y + h0 + o.barkMarginMm);
            }
            throw PartDoesNotFit("part " + name + " does not fit in the log beside the parts placed before it (" +
                                     beside + "): every place inside the bark" + asked + " comes within the kerf (" +
                                     mm(o.kerfMm) + " mm) of one of them (the first: " + found.blocker +
                                     "); a longer log (log.length_mm = " + mm(longer) + ", say; or " + option("CutOptions::growLog") +
                                     "), or fewer parts",
                                 i, PartDoesNotFit::Lack::Room, longer, q.heightMm.value_or(lengthMm / 2), h0);
        }
        describe(cand);
        placed[i] = cand;
        fixed.push_back(i);
    }
    return placed;
}

}  // namespace xylo
