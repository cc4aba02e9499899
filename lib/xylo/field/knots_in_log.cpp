// The branches that leave a knot in the log, and how far out their live and dead knots go.
#include "xylo/field/knots_in_log.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "xylo/model/knots.h"
#include "xylo/model/rings.h"

namespace xylo {

std::vector<KnotInLog> knotsInLog(const WoodField& field, const std::optional<BoxMm>& box) {
    std::vector<KnotInLog> out;
    const Knots* knots = field.knots();
    if (!knots) return out;
    const Rings& rings = field.rings();
    const double length = field.config().log.lengthMm;
    const double yLo = box ? std::max(0.0, box->lo.y) : 0.0, yHi = box ? std::min(length, box->hi.y) : length;
    // The stem's growth time at a point of the axis (+inf outside the log: no knot there).
    auto stemAge = [&](const Vec3d& p) {
        const double r = std::hypot(p.x, p.z);
        const double theta = wrapTwoPi(std::atan2(p.z, p.x));
        if (p.y < 0 || p.y > length || r > field.barkRadius(theta, p.y)) return std::numeric_limits<double>::infinity();
        return rings.growthTime(r + rings.taper() * p.y, rings.angle(theta));
    };
    // Where along the axis (distance from the pith) the stem's growth time first exceeds t: it
    // grows outward, so bisect on [0, the axis' end in the log]; +inf if it never does.
    const auto& branches = knots->index().branches();
    for (size_t i = 0; i < branches.size(); ++i) {
        const Branch& b = branches[i];
        const double end = std::min(b.params().rEnd, field.maxRadius());
        auto reach = [&](double t) {
            if (stemAge(b.axisPoint(end)) <= t) return std::numeric_limits<double>::infinity();
            double lo = 0, hi = end;
            for (int k = 0; k < 50; ++k) (stemAge(b.axisPoint(0.5 * (lo + hi))) <= t ? lo : hi) = 0.5 * (lo + hi);
            return 0.5 * (lo + hi);
        };
        const BranchParams& p = b.params();
        const double deadTo = reach(p.tOver), liveTo = reach(p.tDeath);
        // In the log: some of its knot (to its overgrowth, within the log's radius) between its ends.
        const double rOver = std::min(deadTo, end);
        const double ya = b.axisY(0), yb = b.axisY(rOver), rho = b.maxRadius();
        if (std::max(ya, yb) + 2 * rho < yLo || std::min(ya, yb) - 2 * rho > yHi) continue;
        KnotInLog k;
        k.index = static_cast<int>(i);
        k.liveToMm = liveTo;
        k.deadToMm = deadTo;
        k.deathPointMm = b.axisPoint(std::isfinite(liveTo) ? liveTo : rOver);
        out.push_back(k);
    }
    return out;
}

}  // namespace xylo
