// `xylo species [NAME]`: the species presets (configs/species), one line each, or one preset's TOML.
#include <iostream>

#include "commands.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"

namespace xylo::cli {

namespace {

int runSpecies(const std::string& name) {
    const std::vector<SpeciesInfo> all = speciesList();
    if (!name.empty()) {
        for (const SpeciesInfo& s : all)
            if (s.name == name) {
                std::cout << s.text;
                return 0;
            }
        // The loader's message: the nearest name and the list.
        ConfigSources probe;
        probe.species = name;
        loadConfig(probe);
        return 2;
    }
    size_t nameWidth = 0, kindWidth = 0;
    for (const SpeciesInfo& s : all) nameWidth = std::max(nameWidth, s.name.size()), kindWidth = std::max(kindWidth, s.kind.size());
    for (const SpeciesInfo& s : all)
        std::cout << s.name << std::string(nameWidth + 2 - s.name.size(), ' ') << s.kind
                  << std::string(kindWidth + 2 - s.kind.size(), ' ') << s.description << "\n";
    return 0;
}

}  // namespace

Runner addSpecies(CLI::App& app) {
    auto* cmd = app.add_subcommand("species", "List the species presets (bake, slice, cut, sample --species NAME; a "
                                              "config's species = \"NAME\"), or print one with its sources");
    auto name = std::make_shared<std::string>();
    cmd->add_option("NAME", *name, "a preset to print (its TOML, every value with its source)");
    return [name] { return runSpecies(*name); };
}

}  // namespace xylo::cli
