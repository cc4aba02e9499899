// `xylo knots CONFIG [--json]`: the branches a config's [knots] places within the log, and where
// their knots are: born, dead and overgrown (years of the stem) and the distances from the pith
// along each branch where it dies and where it is overgrown — to find a knot, cut round one or
// slice through one.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/field/wood_field.h"

namespace xylo::cli {

namespace {

struct KnotsArgs {
    std::string config, species;
    std::vector<std::string> sets, patches;
    bool json = false;
};

int runKnots(const KnotsArgs& a) {
    const LoadedConfig loaded = loadCommandConfig(a.config, a.sets, a.patches, a.species);
    if (!loaded.config.knotsOn())
        throw InputError(a.config + ": knots: none (knots.placement is \"none\" and no [[knots.branch]] is listed)");
    const WoodField field(loaded.config);
    LogConfig stemConfig = loaded.config;
    stemConfig.knots = KnotParams{};
    const WoodField stem(stemConfig);  // the stem's own growth time along a branch's axis
    const double length = loaded.config.log.lengthMm;
    // Where along the axis (distance from the pith, mm) the stem's growth time first exceeds t:
    // the axis' growth time grows outward (a bisection on [0, its end]); +inf if it never does.
    auto reach = [&](const Branch& b, double t) {
        const double end = std::min(b.params().rEnd, field.maxRadius());
        auto age = [&](double r) {
            const WoodSample s = stem.sample(b.axisPoint(r));
            return s.inside ? s.ageYears : 1e300;
        };
        if (age(end) <= t) return std::numeric_limits<double>::infinity();
        double lo = 0, hi = end;
        for (int i = 0; i < 50; ++i) (age(0.5 * (lo + hi)) <= t ? lo : hi) = 0.5 * (lo + hi);
        return 0.5 * (lo + hi);
    };
    nlohmann::json list = nlohmann::json::array();
    const auto& branches = field.knots()->index().branches();
    for (size_t i = 0; i < branches.size(); ++i) {
        const Branch& b = branches[i];
        // In the log: some of its knot (to its overgrowth, within the log's radius) between its ends.
        const double rOver = std::min(reach(b, b.params().tOver), std::min(b.params().rEnd, field.maxRadius()));
        const double yA = b.axisY(0), yB = b.axisY(rOver);
        const double rho = b.maxRadius();
        if (std::max(yA, yB) + 2 * rho < 0 || std::min(yA, yB) - 2 * rho > length) continue;
        const BranchParams& p = b.params();
        const double rDeath = reach(b, p.tDeath);
        nlohmann::json j;
        j["index"] = i;
        j["y_mm"] = p.y0;
        j["azimuth_deg"] = p.theta0 * 180 / kPi;
        j["rise"] = p.d;
        j["slope"] = p.e;
        j["twist"] = p.g;
        j["radius_per_year_mm"] = p.radiusRate;
        j["born_years"] = p.t0;
        j["dies_years"] = p.tDeath;
        j["overgrown_years"] = p.tOver;
        j["radius_at_death_mm"] = rho;
        j["live_to_mm"] = std::isfinite(rDeath) ? nlohmann::json(rDeath) : nlohmann::json("the bark");
        j["dead_to_mm"] = std::isfinite(reach(b, p.tOver)) ? nlohmann::json(reach(b, p.tOver)) : nlohmann::json("the bark");
        const Vec3d at = b.axisPoint(std::isfinite(rDeath) ? rDeath : rOver);
        j["death_point_mm"] = {at.x, at.y, at.z};
        list.push_back(j);
    }
    if (a.json) {
        std::cout << nlohmann::json{{"config", a.config}, {"branches", list}}.dump(2) << "\n";
        return 0;
    }
    std::cout << a.config << ": " << list.size() << " branches reach the log (" << branches.size()
              << " placed in all)\n";
    std::cout << "  #     y mm  azimuth°  born  dies  overgrown  radius mm  live to mm  dead to mm\n";
    for (const auto& j : list) {
        auto mm = [](const nlohmann::json& v) {
            std::ostringstream os;
            if (v.is_number()) os << std::fixed << std::setprecision(1) << v.get<double>();
            else os << v.get<std::string>();
            return os.str();
        };
        std::cout << std::fixed << std::setprecision(1) << "  " << std::setw(3) << j["index"].get<size_t>() << std::setw(9)
                  << j["y_mm"].get<double>() << std::setw(10) << j["azimuth_deg"].get<double>() << std::setw(6)
                  << j["born_years"].get<double>() << std::setw(6) << j["dies_years"].get<double>() << std::setw(11)
                  << j["overgrown_years"].get<double>() << std::setw(11) << j["radius_at_death_mm"].get<double>()
                  << std::setw(12) << mm(j["live_to_mm"]) << std::setw(12) << mm(j["dead_to_mm"]) << "\n";
    }
    return 0;
}

}  // namespace

Runner addKnots(CLI::App& app) {
    auto* cmd = app.add_subcommand("knots", "List the branches a config's [knots] places in the log: where each leaves "
                                            "the pith, when it dies and is overgrown, and how far out its live and dead "
                                            "knots go");
    auto a = std::make_shared<KnotsArgs>();
    cmd->add_option("CONFIG", a->config, "a log config (.toml)")->required();
    cmd->add_flag("--json", a->json, "print JSON (a list of branches) instead of a table");
    cmd->add_option("--set", a->sets, "override a config key");
    cmd->add_option("--patch", a->patches, "merge a TOML fragment over the config");
    cmd->add_option("--species", a->species, "start from a species preset beneath the config");
    return [a] { return runKnots(*a); };
}

}  // namespace xylo::cli
