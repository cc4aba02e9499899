// What `xylo bake` and `xylo plan` share: the config and its bake options from the command line
// (CONFIG, --set, --patch, --species, --seed, --voxel, --region, --grids, --units, --up).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "xylo/bake/bake.h"
#include "xylo/config/load.h"
#include "args.h"

namespace xylo::cli {

struct BakeConfigArgs : ConfigArgs {
    std::string voxel, region, grids, units = "m", up = "y";
    int64_t seed = -1;
    bool gridsGiven = false;
    /// True when any option that changes the config or the options was given (a manifest
    /// fixes them all).
    bool anyGiven() const;
};

/// Registers CONFIG and the config options on `cmd`.
void addBakeConfigOptions(CLI::App* cmd, const std::shared_ptr<BakeConfigArgs>& args);

struct ResolvedBake {
    LoadedConfig loaded;
    BakeOptions options;  ///< the config's [bake] section, with --units and --up
    std::vector<OmittedGrid> omitted;  ///< default grids left out: they would hold nothing
};
/// Loads the config (warnings printed on stderr) and its bake options; refuses unrepresentable
/// voxels and a region that holds none; leaves out the default grids that would hold nothing.
ResolvedBake resolveBake(const BakeConfigArgs& args);

}  // namespace xylo::cli
