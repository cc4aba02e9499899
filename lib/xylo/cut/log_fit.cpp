// The log a cutting list needs: the setting that fits a part the log refused, and the log grown
// just enough to hold them all.
#include "xylo/cut/log_fit.h"

#include <algorithm>
#include <cmath>

#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/field/wood_field.h"

namespace xylo {

namespace {

/// Whether the log of `c` holds a part's end-face box of PartDoesNotFit `e` (Radius): its bark,
/// on every side of the log (the box's corners lie on several), at the part's ends and middle.
bool barkHolds(const LogConfig& c, const PartDoesNotFit& e) {
    const WoodField f(c, BoxMm{Vec3d{0, 0, 0}, Vec3d{0, 0, 0}}, 0);
    double least = 1e300;
    for (int k = 0; k < 144; ++k)  // the placement's sides
        for (double y : {e.heightMm() - e.halfLengthMm(), e.heightMm(), e.heightMm() + e.halfLengthMm()})
            least = std::min(least, f.barkRadius(2.5 * k * M_PI / 180, y));
    return least >= e.needMm();
}

/// The least rings.years (log.radius_mm lifted) whose log holds the part of `e` (Radius), found
/// in the logs it makes (the rings' own growth, taper and waves): perhaps a ring or two more than
/// the least that places it. 0 where no number of rings does (a measured series, over 5000).
int yearsThatFit(const LogConfig& config, const PartDoesNotFit& e) {
    if (!config.rings.widthsMm.empty()) return 0;
    LogConfig bigger = config;
    bigger.log.radiusMm.reset();
    int lo = config.rings.years, hi = lo;  // barkHolds(lo) is false; double hi until it holds, then bisect
    for (bigger.rings.years = hi = std::max(lo + 1, lo * 5 / 4); hi <= 5000; bigger.rings.years = hi = hi * 2)
        if (barkHolds(bigger, e)) break;
    if (hi > 5000) return 0;
    while (hi - lo > 1) {
        bigger.rings.years = (lo + hi) / 2;
        (barkHolds(bigger, e) ? hi : lo) = bigger.rings.years;
    }
    return hi;
}

}  // namespace

double ringsRadiusMm(const Rings& rings) { return (1 + rings.angularBound()) * rings.meanRadius(rings.years()); }

std::string logThatFits(const WoodField& logField, const PartDoesNotFit& e) {
    const LogConfig& config = logField.config();
    const std::string where = "; the log's radius is its rings' (rings.years " + std::to_string(config.rings.years) +
                              (config.rings.widthsMm.empty() ? " × rings.width_mm " + formatNumber(config.rings.widthMm)
                                                             : " measured") +
                              ", about " + formatDecimals(ringsRadiusMm(logField.rings()), 1) +
                              " mm at the most; log.radius_mm only caps it)";
    if (config.log.radiusMm) {
        LogConfig uncapped = config;
        uncapped.log.radiusMm.reset();
        if (barkHolds(uncapped, e)) return where + ": without log.radius_mm = " + formatNumber(*config.log.radiusMm) + " it fits";
    }
    if (!config.rings.widthsMm.empty()) return where + ": a longer measured series, or a smaller part";
    const int years = yearsThatFit(config, e);
    if (!years) return where;
    return where + ": rings.years = " + std::to_string(years) + (config.log.radiusMm ? " without log.radius_mm" : "") +
           " would fit it (or " + option("CutOptions::growLog") + ")";
}

std::vector<PlacedPart> placeGrowing(LogConfig& config, bool grow, const std::vector<MeshPart>& parts,
                                     const std::vector<PlacementRequest>& requests, PackOptions pack,
                                     double voxelMm, std::vector<std::string>& grew) {
    pack.fromBottom = pack.fromBottom || grow;  // a part's place then does not depend on the length
    const LogConfig asked = config;
    std::vector<PlacedPart> placed;
    for (int round = 0;; ++round) {
        const WoodField logField(config, BoxMm{Vec3d{0, 0, 0}, Vec3d{0, 0, 0}}, voxelMm);
        try {
            placed = placeParts(logField, parts, requests, pack);
            break;
        } catch (const PartDoesNotFit& e) {
            const bool radius = e.lack() == PartDoesNotFit::Lack::Radius;
            const std::string refusal = std::string(e.what()) + (radius ? logThatFits(logField, e) : "");
            if (!grow) throw InputError(refusal);
            if (round == 64) throw InputError(refusal + " (after growing the log 64 times)");
            if (radius) {
                if (config.log.radiusMm) {
                    config.log.radiusMm.reset();
                    if (barkHolds(config, e)) continue;
                }
                const int years = yearsThatFit(config, e);
                if (!years)
                    throw InputError(refusal + "; " + option("CutOptions::growLog") +
                                     " adds rings only to a log of rings.width_mm");
                config.rings.years = years;
            } else if (e.lack() == PartDoesNotFit::Lack::Room) {
                // Room above the others for every part, stacked end to end (kerfs between): one
                // round more, not one a part crowded out (each a search of every place that
                // fails); the log is trimmed below to where the parts end.
                double stack = e.needMm();
                for (size_t i = 0; i < parts.size(); ++i)
                    if (!requests[i].place) stack += 2 * partBox(parts[i].mesh).halfMm[0] + pack.kerfMm;
                config.log.lengthMm = std::ceil(stack / 10) * 10;  // whole centimetres
            } else {
                config.log.lengthMm = std::ceil(e.needMm() / 10) * 10;
            }
        }
    }
    if (config.log.lengthMm > asked.log.lengthMm) {
        // Packed from the bottom, every place holds in any log that reaches the highest part: the
        // length grown for one part crowded out may hold more than the parts need (a lower place
        // came free beside a longer part), so the log ends where they do (its margin above).
        double top = 0;
        for (const PlacedPart& p : placed)
            for (const Vec3d& q : cornersInLog(p)) top = std::max(top, q.y);
        const double trimmed = std::max(asked.log.lengthMm, std::ceil((top + pack.barkMarginMm) / 10) * 10);
        if (trimmed < config.log.lengthMm) {
            config.log.lengthMm = trimmed;
            const WoodField logField(config, BoxMm{Vec3d{0, 0, 0}, Vec3d{0, 0, 0}}, voxelMm);
            placed = placeParts(logField, parts, requests, pack);  // the same places, in the log as it is
        }
    }
    if (asked.log.radiusMm && !config.log.radiusMm)
        grew.push_back("log.radius_mm " + formatNumber(*asked.log.radiusMm) + " lifted");
    if (config.rings.years != asked.rings.years)
        grew.push_back("rings.years " + std::to_string(asked.rings.years) + " -> " + std::to_string(config.rings.years));
    if (config.log.lengthMm != asked.log.lengthMm)
        grew.push_back("log.length_mm " + formatNumber(asked.log.lengthMm) + " -> " + formatNumber(config.log.lengthMm));
    return placed;
}

}  // namespace xylo
