// Parsing the CLI's comma-separated numbers ("x,y,z", "x0,y0,z0,x1,y1,z1").
#pragma once

#include <string>
#include <vector>

#include "xylo/bake/bake.h"  // WorldUnits
#include "xylo/config/load.h"  // Override
#include "xylo/core/vec.h"

#include <CLI/CLI.hpp>

namespace xylo::cli {

/// Exactly `count` finite numbers separated by commas; InputError "OPTION: expected WHAT, got TEXT".
std::vector<double> parseNumbers(const std::string& text, size_t count, const std::string& option,
                                 const std::string& what);
Vec3d parseVec3(const std::string& text, const std::string& option);

/// Refuses an output name that does not end in `extension` (".vdb", ".exr", ...; the case
/// matters): "OPTION PATH: expected WHAT, a name ending in EXTENSION" — xylo writes what the
/// option says, whatever the name, so a wrong name is a mistake to catch before any work.
void requireExtension(const std::string& path, const std::string& extension, const std::string& option,
                      const std::string& what);
/// The numbers as a TOML array ("[1, 2, 3]"), for overrides.
std::string tomlArray(const std::vector<double>& values);

/// Where a command's config comes from: a file (CONFIG, or a SOURCE that is a .toml; empty: the
/// embedded configs/default.toml), --set, --patch and --species. Every command that takes a
/// config takes these four, registered by addConfigOptions.
struct ConfigArgs {
    std::string config, species;
    std::vector<std::string> sets, patches;
};
/// Registers the positional `name` (never required) with `help`, and --set, --patch, --species.
void addConfigOptions(CLI::App* cmd, ConfigArgs& args, const std::string& name, const std::string& help);

/// --voxel MM as the override of bake.voxel_mm; InputError unless a finite number > 0.
Override voxelOverride(const std::string& text);
/// A command's config: the file (empty: the default), its --patch files, --set options and
/// --species, loaded; warnings printed on stderr.
LoadedConfig loadCommandConfig(const std::string& path, const std::vector<std::string>& sets,
                               const std::vector<std::string>& patches, const std::string& species);
/// --grids a,b,c as the override of bake.grids (empty names skipped; the config checks the rest).
Override gridsOverride(const std::string& text);
/// CLI11 validator: a whole number >= 0 (CLI11's own prints its 300-digit upper bound); for
/// --threads and --seed.
extern const CLI::Validator kNonNegativeInteger;

/// --units m|mm; InputError otherwise.
WorldUnits parseWorldUnits(const std::string& text);
/// --up y|z; InputError otherwise.
WorldUp parseWorldUp(const std::string& text);

/// The flag that sets a parameter of the library's API (the name a library message gives with
/// xylo::option or InputError::forParameter: "SliceOptions::spp" → "--spp"); empty for one no
/// flag sets. main() installs it as the library's spelling of options (setOptionSpelling).
std::string flagOf(const std::string& parameter);

/// The summary line of a NanoVDB file written: "wrote PATH: N grids as NanoVDB, SIZE, ... s".
std::string nanoVdbSummary(const std::string& path, const NanoVdbFile& file);

}  // namespace xylo::cli
