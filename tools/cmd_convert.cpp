// `xylo convert IN.vdb -o OUT.nvdb [--grids a,b]`: a .vdb's grids as NanoVDB, for GPU renderers.
#include <algorithm>
#include <iostream>
#include <sstream>

#include "args.h"
#include "commands.h"
#include "interrupt.h"
#include "progress_bar.h"
#include "xylo/vdb/nanovdb_io.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"

namespace xylo::cli {

namespace {

struct ConvertArgs {
    std::string input, output, grids;
    std::string stats = "minmax";
    bool quiet = false;
};

int runConvert(const ConvertArgs& a) {
    if (a.output.empty()) throw InputError("convert: expected -o OUT.nvdb");
    requireExtension(a.output, ".nvdb", "-o", "a NanoVDB file");
    checkWritable(a.output);
    VdbContents in = readVdb(a.input);
    if (!in.note.empty()) std::cerr << "xylo: warning: " << a.input << ": unverifiable: " << in.note << "\n";
    openvdb::GridPtrVec grids;
    if (a.grids.empty()) {
        grids = in.grids;
    } else {
        std::stringstream ss(a.grids);
        for (std::string name; std::getline(ss, name, ',');) {
            if (name.empty()) continue;
            auto it = std::find_if(in.grids.begin(), in.grids.end(), [&](const auto& g) { return g->getName() == name; });
            if (it == in.grids.end()) {
                std::string have;
                for (const auto& g : in.grids) have += (have.empty() ? "" : ", ") + g->getName();
                throw InputError("--grids: " + a.input + " has no grid " + name + "; it has " + have);
            }
            grids.push_back(*it);
        }
    }
    ProgressBar bar(false);  // one step: no bar, only Ctrl-C
    bar.watch(installInterruptHandler());
    const NanoVdbFile out = writeNanoVdb(a.output, grids, &bar, a.stats == "all");
    for (const std::string& s : out.skipped)
        std::cerr << "xylo: warning: " << a.input << ": grid " << s << " left out: NanoVDB's converter takes float, double, "
                  << "int32, bool and vec3s grids (no vec3d in this version)\n";
    if (!a.quiet) std::cout << nanoVdbSummary(a.output, out) << "\n";
    return 0;
}

}  // namespace

Runner addConvert(CLI::App& app) {
    auto* cmd = app.add_subcommand("convert", "Write a .vdb's grids as NanoVDB (.nvdb) for GPU renderers such as pbrt-v4");
    auto a = std::make_shared<ConvertArgs>();
    cmd->add_option("IN", a->input, "the .vdb to read")->required();
    cmd->add_option("-o,--output", a->output, "the .nvdb to write (appears only when complete)");
    cmd->add_option("--grids", a->grids, "comma-separated grid names (default: every grid NanoVDB takes)");
    cmd->add_option("--stats", a->stats,
                    "minmax: every node's bounding box, minimum and maximum (what renderers use); all: also the "
                    "average and standard deviation (three times slower)")
        ->check(CLI::IsMember({"minmax", "all"}));
    cmd->add_flag("-q,--quiet", a->quiet, "no summary line");
    return [a] { return runConvert(*a); };
}

}  // namespace xylo::cli
