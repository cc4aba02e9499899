// Loading a log config: the TOML file, `--patch` fragments merged over it, `--set` overrides,
// validation into a LogConfig, and the resolved config written back as TOML.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "xylo/config/config.h"

namespace xylo {

/// One `key=value` override; `label` names it in messages ("--set", "--voxel").
struct Override {
    std::string key;    ///< dotted path, e.g. "grain.wavy.amplitude"
    std::string value;  ///< TOML value text ("0.1", "\"ring\"", "[1, 2]"); a bare word is a string
    std::string label;  ///< e.g. "--set grain.wavy.amplitude=0.1"
};

/// Parses "key=value" as given to --set.
Override parseSetOption(const std::string& text);

struct ConfigSources {
    std::string path;                  ///< the config file; empty: the embedded default
    /// --species NAME: that preset beneath the config (over the config's own `species` key);
    /// without a config file, beneath the default's log and bake (not its wood).
    std::string species;
    std::vector<std::string> patches;  ///< TOML fragments merged over it, in order
    std::vector<Override> overrides;   ///< applied last, in order
};

/// The sources of a command's config: its file, `--set KEY=VALUE` texts (parsed, in order),
/// `--patch` files and `--species`.
ConfigSources configSources(const std::string& path, const std::vector<std::string>& sets,
                            const std::vector<std::string>& patches, const std::string& species);

struct LoadedConfig {
    LogConfig config;
    std::vector<std::string> warnings;  ///< keys that are set but have no effect
    std::string sourceName;             ///< the config's file name (or "<default>")
};

/// Loads, merges, validates. Throws InputError naming file, key and what was expected.
LoadedConfig loadConfig(const ConfigSources& sources);

/// Parses one TOML document (the whole config) from text; for tests and the embedded default.
LoadedConfig parseConfig(std::string_view text, const std::string& sourceName,
                         const std::vector<Override>& overrides = {});

/// The fully resolved config as TOML, every key written: reading it back gives the same LogConfig.
std::string toToml(const LogConfig& config);

/// A species preset (configs/species/NAME.toml, embedded in the program).
struct SpeciesInfo {
    std::string name, kind, description;
    std::string text;  ///< the preset's TOML, with its sources
};
/// Every preset, sorted by name.
std::vector<SpeciesInfo> speciesList();

/// The embedded default config (configs/default.toml at build time).
std::string_view defaultConfigText();

}  // namespace xylo
