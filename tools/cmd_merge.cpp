// `xylo merge MANIFEST -o OUT.vdb`: every shard checked, then merged grid by grid into the file
// a single bake would have written (its content hash).
#include <cstdio>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "interrupt.h"
#include "progress_bar.h"
#include "xylo/shard/shard.h"
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"

namespace xylo::cli {

Runner addMerge(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "merge", "Merge a plan's shards into one .vdb (each shard verified first; one grid in memory at a time): the "
                 "single bake's file, content hash included");
    struct Args {
        std::string manifest, output;
        bool quiet = false;
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("MANIFEST", a->manifest, "the plan's manifest (xylo plan -o)")->required();
    cmd->add_option("-o,--output", a->output, "the .vdb to write (appears only when complete)")->required();
    cmd->add_flag("-q,--quiet", a->quiet, "no progress bar and no summary line");
    return [a] {
        requireExtension(a->output, ".vdb", "-o", "an OpenVDB file");
        const ShardPlan plan = readManifest(a->manifest);
        checkWritable(a->output);
        ProgressBar bar(!a->quiet && ProgressBar::stderrIsTerminal());
        bar.watch(installInterruptHandler());
        const MergeStats m = mergeShards(a->manifest, plan, a->output, &bar);
        if (!a->quiet) {
            char line[512];
            std::snprintf(line, sizeof line, "wrote %s: %llu voxels, %zu grids from %zu shards, %s, %.2f s (largest grid %s in memory); content hash %s",
                          a->output.c_str(), static_cast<unsigned long long>(m.activeVoxels), plan.options.grids.size(),
                          plan.shards.size(), formatBytes(static_cast<double>(m.fileBytes)).c_str(), m.seconds,
                          formatBytes(m.peakGridBytes).c_str(), m.contentHash.c_str());
            std::cout << line << "\n";
        }
        return 0;
    };
}

}  // namespace xylo::cli
