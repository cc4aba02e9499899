// The config and bake options shared by `xylo bake` and `xylo plan`.
#include "bake_args.h"

#include <iostream>

#include "args.h"

namespace xylo::cli {

bool BakeConfigArgs::anyGiven() const {
    return !config.empty() || !voxel.empty() || !region.empty() || gridsGiven || units != "m" || up != "y" ||
           !species.empty() || !sets.empty() || !patches.empty() || seed >= 0;
}

void addBakeConfigOptions(CLI::App* cmd, const std::shared_ptr<BakeConfigArgs>& a) {
    addConfigOptions(cmd, *a, "CONFIG", "log config (.toml)");
    cmd->add_option("--voxel", a->voxel, "voxel size in mm (bake.voxel_mm)");
    cmd->add_option("--region", a->region, "x0,y0,z0,x1,y1,z1 in mm, log frame (bake.region_mm)");
    cmd->add_option("--grids", a->grids, "comma-separated grid names (bake.grids)")
        ->each([a](const std::string&) { a->gridsGiven = true; });
    cmd->add_option("--seed", a->seed, "override the config's seed")->check(kNonNegativeInteger);
    cmd->add_option("--units", a->units, "world units of the grids: m (default, renderers' convention) or mm");
    cmd->add_option("--up", a->up,
                    "the world axis the tree's axis is: y (default: the log frame, glTF) or z (Blender, CAD: the log "
                    "stands upright, the fibre turned with it)");
}

ResolvedBake resolveBake(const BakeConfigArgs& a) {
    ConfigSources sources = configSources(a.config, a.sets, a.patches, a.species);
    if (a.seed >= 0) sources.overrides.push_back({"seed", std::to_string(a.seed), "--seed"});
    if (!a.voxel.empty()) sources.overrides.push_back(voxelOverride(a.voxel));
    if (!a.region.empty())
        sources.overrides.push_back(
            {"bake.region_mm", tomlArray(parseNumbers(a.region, 6, "--region", "x0,y0,z0,x1,y1,z1 in mm")),
             "--region " + a.region});
    if (a.gridsGiven) sources.overrides.push_back(gridsOverride(a.grids));
    const WorldUnits units = parseWorldUnits(a.units);
    const WorldUp up = parseWorldUp(a.up);

    ResolvedBake r{loadConfig(sources), {}, {}};
    for (const std::string& w : r.loaded.warnings) std::cerr << "xylo: warning: " << w << "\n";
    r.options = bakeOptionsFrom(r.loaded.config);
    r.options.units = units;
    r.options.up = up;
    bakeTransform(r.options.voxelMm, units);  // refuse unrepresentable voxels before anything else
    requireVoxels(r.loaded.config, r.options);
    r.omitted = omitEmptyGrids(r.loaded.config, r.options);
    return r;
}

}  // namespace xylo::cli
