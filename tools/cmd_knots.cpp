// `xylo knots CONFIG [--json]`: the branches a config's [knots] places within the log, and where
// their knots are: born, dead and overgrown (years of the stem) and the distances from the pith
// along each branch where it dies and where it is overgrown — to find a knot, cut round one or
// slice through one.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/field/knots_in_log.h"
#include "xylo/field/wood_field.h"
#include "xylo/model/knots.h"

namespace xylo::cli {

namespace {

struct KnotsArgs : ConfigArgs {
    bool json = false;
};

int runKnots(const KnotsArgs& a) {
    const LoadedConfig loaded = loadCommandConfig(a.config, a.sets, a.patches, a.species);
    if (!loaded.config.knotsOn())
        throw InputError(loaded.sourceName + ": knots: none (knots.placement is \"none\" and no [[knots.branch]] is listed)");
    const WoodField field(loaded.config);
    nlohmann::json list = nlohmann::json::array();
    const auto& branches = field.knots()->index().branches();
    const auto toMm = [](double r) { return std::isfinite(r) ? nlohmann::json(r) : nlohmann::json("the bark"); };
    for (const KnotInLog& k : knotsInLog(field)) {
        const BranchParams& p = branches[static_cast<size_t>(k.index)].params();
        nlohmann::json j;
        j["index"] = k.index;
        j["y_mm"] = p.y0;
        j["azimuth_deg"] = p.theta0 * 180 / kPi;
        j["rise"] = p.d;
        j["slope"] = p.e;
        j["twist"] = p.g;
        j["radius_per_year_mm"] = p.radiusRate;
        j["born_years"] = p.t0;
        j["dies_years"] = p.tDeath;
        j["overgrown_years"] = p.tOver;
        j["radius_at_death_mm"] = branches[static_cast<size_t>(k.index)].maxRadius();
        j["live_to_mm"] = toMm(k.liveToMm);
        j["dead_to_mm"] = toMm(k.deadToMm);
        j["death_point_mm"] = {k.deathPointMm.x, k.deathPointMm.y, k.deathPointMm.z};
        list.push_back(j);
    }
    if (a.json) {
        std::cout << nlohmann::json{{"config", loaded.sourceName}, {"branches", list}}.dump(2) << "\n";
        return 0;
    }
    std::cout << loaded.sourceName << ": " << list.size() << " branches reach the log (" << branches.size()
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
    addConfigOptions(cmd, *a, "CONFIG", "log config (.toml)");
    cmd->add_flag("--json", a->json, "print JSON (a list of branches) instead of a table");
    return [a] { return runKnots(*a); };
}

}  // namespace xylo::cli
