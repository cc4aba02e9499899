// xylo: volumetric baking of procedural solid wood. main() is one try/catch that maps the
// library's exceptions to exit codes: 0 success, 1 runtime failure, 2 usage or input error,
// 130 interrupted.
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "args.h"
#include "commands.h"
#include "help.h"
#include "xylo/core/error.h"
#include "xylo/core/option_name.h"
#include "xylo/shard/shard.h"

int main(int argc, char** argv) {
    xylo::setOptionSpelling(xylo::cli::flagOf);  // the library's messages name its options by their flags
    CLI::App app{"xylo " XYLO_VERSION " — volumetric baking of procedural solid wood (Kawai 2000 and beyond)", "xylo"};
    app.set_version_flag("--version", "xylo " XYLO_VERSION);
    app.require_subcommand(0, 1);
    namespace cli = xylo::cli;
    std::vector<std::pair<CLI::App*, cli::Runner>> commands;
    using Add = cli::Runner (*)(CLI::App&);
    for (const auto& [name, add] : std::initializer_list<std::pair<const char*, Add>>{
             {"bake", cli::addBake}, {"info", cli::addInfo}, {"slice", cli::addSlice}, {"fit", cli::addFit},
             {"cut", cli::addCut}, {"convert", cli::addConvert}, {"sample", cli::addSample},
             {"species", cli::addSpecies}, {"knots", cli::addKnots}, {"verify", cli::addVerify}, {"plan", cli::addPlan},
             {"merge", cli::addMerge}, {"__check-vdb", cli::addCheckVdb}}) {
        cli::Runner run = add(app);  // registers the subcommand `name`
        commands.emplace_back(app.get_subcommand(name), std::move(run));
    }
    cli::tidyHelp(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "xylo: error: " << e.what() << "\n(see xylo --help)\n";
        return 2;
    }
    try {
        for (auto& [sub, run] : commands)
            if (sub->parsed()) return run();
        std::cout << app.help();  // a bare `xylo`: the overview
        return 0;
    } catch (const xylo::IncompleteShards& e) {
        std::cerr << "xylo: error: " << e.what() << "\nbake them with: xylo bake --manifest " << e.manifest()
                  << " --shard K (each K above)\n";
        return 2;
    } catch (const xylo::InputError& e) {
        std::cerr << "xylo: error: " << e.what() << "\n";
        return 2;
    } catch (const xylo::Interrupted&) {
        std::cerr << "\nxylo: interrupted; nothing was written\n";
        return 130;
    } catch (const xylo::RuntimeError& e) {
        std::cerr << "xylo: failed: " << e.what() << "\n";
        return 1;
    } catch (const std::bad_alloc&) {
        std::cerr << "xylo: failed: out of memory (try a larger --voxel, a smaller --region or fewer --grids)\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "xylo: failed: " << e.what() << "\n";
        return 1;
    }
}
