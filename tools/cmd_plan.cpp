// `xylo plan CONFIG [--max-memory GB] [--shards N] [-o MANIFEST.json] [--slurm DIR]`: a bake split
// into shards that each fit a machine, and the Slurm job array that bakes them.
#include <climits>
#include <filesystem>
#include <iostream>

#include <unistd.h>

#include "args.h"
#include "bake_args.h"
#include "commands.h"
#include "xylo/bake/estimate.h"
#include "xylo/shard/shard.h"
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"

namespace xylo::cli {

namespace {

struct PlanArgs {
    std::shared_ptr<BakeConfigArgs> cfg = std::make_shared<BakeConfigArgs>();
    std::string output, slurm, partition, mergeOutput, xylo, bricks, shardFolder, maxMemory;
    int shards = 1, threadsPerShard = 1, retries = 2;
    bool noCalibrate = false, json = false;
};

/// This program's absolute path (what the Slurm scripts run).
std::string selfPath() {
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    return n > 0 ? std::string(buf, static_cast<size_t>(n)) : "xylo";
}

int runPlan(const PlanArgs& a) {
    const ResolvedBake r = resolveBake(*a.cfg);
    PlanRequest request;
    if (!a.maxMemory.empty()) {
        const double gb = parseNumbers(a.maxMemory, 1, "--max-memory", "GB per shard")[0];
        if (!(gb > 0 && gb < 1e6)) throw InputError("--max-memory: expected GB per shard, a number > 0, got " + a.maxMemory);
        request.maxMemoryBytes = gb * 1e9;
    } else {
        request.maxMemoryBytes = availableMemoryBytes();
    }
    if (a.shards < 1 || a.shards > 1000000) throw InputError("--shards: expected 1 … 1000000, got " + std::to_string(a.shards));
    request.shards = a.shards;
    if (a.threadsPerShard < 1 || a.threadsPerShard > 1024)
        throw InputError("--threads-per-shard: expected 1 … 1024, got " + std::to_string(a.threadsPerShard));
    request.threadsPerShard = a.threadsPerShard;
    if (!a.bricks.empty()) {
        const size_t x = a.bricks.find('x');
        auto whole = [&](const std::string& t) {
            if (t.empty() || t.size() > 4 || t.find_first_not_of("0123456789") != std::string::npos || std::stoi(t) < 1)
                throw InputError("--bricks: expected AxB, bricks across x and z (e.g. 2x2), got \"" + a.bricks + "\"");
            return std::stoi(t);
        };
        if (x == std::string::npos) whole("");
        request.bricksX = whole(a.bricks.substr(0, x));
        request.bricksZ = whole(a.bricks.substr(x + 1));
    }
    request.calibrate = !a.noCalibrate;
    if (a.retries < 0 || a.retries > 100) throw InputError("--retries: expected 0 … 100, got " + std::to_string(a.retries));
    if (!a.slurm.empty() && a.output.empty()) throw InputError("--slurm: expected -o MANIFEST.json too (the jobs read it)");
    if (!a.slurm.empty()) checkFolderWritable(a.slurm);  // before the manifest is written
    if (!a.output.empty()) {
        requireExtension(a.output, ".json", "-o", "a manifest (JSON)");
        checkWritable(a.output);
    }
    if (!a.mergeOutput.empty()) requireExtension(a.mergeOutput, ".vdb", "--merge-output", "an OpenVDB file");
    if (!a.shardFolder.empty() && std::filesystem::path(a.shardFolder).is_absolute())
        throw InputError("--shard-folder: expected a folder relative to the manifest's, got " + a.shardFolder);
    // Shard files: in a folder beside the manifest named after it (plan.json → plan-shards/).
    request.shardFolder = a.shardFolder;
    if (request.shardFolder.empty() && !a.output.empty())
        request.shardFolder = std::filesystem::path(a.output).stem().string() + "-shards";

    const ShardPlan plan = planShards(r.loaded.config, r.options, request);
    if (static_cast<int>(plan.shards.size()) < a.shards)
        std::cerr << "xylo: warning: --shards " << a.shards << ": the bake has only " << plan.shards.size()
                  << " leaf layers (8 voxels each) to split" << (plan.layout == "bricks" ? " in each column" : "")
                  << "; planned " << plan.shards.size() << " shards (--bricks AxB splits across too)\n";
    if (a.json) std::cout << manifestJson(plan).dump(2) << "\n";
    else std::cout << formatPlan(plan);
    if (!a.json)
        for (const OmittedGrid& g : r.omitted) std::cout << omittedGridNote(g) << "\n";
    if (!a.output.empty()) {
        writeManifest(a.output, plan);
        if (!a.json) std::cout << "wrote " << a.output << "\n";
    }
    if (!a.slurm.empty()) {
        std::string merged = a.mergeOutput;
        if (merged.empty()) merged = (std::filesystem::path(a.output).parent_path() /
                                      (std::filesystem::path(a.output).stem().string() + ".vdb")).string();
        const SlurmFiles f =
            writeSlurmScripts(a.slurm, a.output, plan, a.xylo.empty() ? selfPath() : a.xylo, merged, a.retries, a.partition);
        if (!a.json)
            std::cout << "wrote " << f.bake << " (" << plan.shards.size() << " array tasks), " << f.merge << " and "
                      << f.submit << ": run " << f.submit << " to submit\n";
    }
    return 0;
}

}  // namespace

Runner addPlan(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "plan", "Split a bake into leaf-aligned shards that each fit a machine's memory, write their manifest and "
                "a Slurm job array that bakes them");
    auto a = std::make_shared<PlanArgs>();
    addBakeConfigOptions(cmd, a->cfg);
    cmd->add_option("--max-memory", a->maxMemory, "GB per shard (default: this machine's available memory)");
    cmd->add_option("--shards", a->shards, "at least this many shards (default 1: as few as the memory allows)");
    cmd->add_option("--bricks", a->bricks,
                    "AxB: split across x and z too, into A × B columns of slabs (default: only where one slab "
                    "would not fit)");
    cmd->add_option("--threads-per-shard", a->threadsPerShard, "cores each shard's bake uses (its time and Slurm's "
                                                                "--cpus-per-task; default 1)");
    cmd->add_flag("--no-calibrate", a->noCalibrate,
                  "do not time a small bake here (about a second); state xylo's own figure instead");
    cmd->add_option("-o,--output", a->output, "write the manifest (.json) here");
    cmd->add_option("--shard-folder", a->shardFolder,
                    "the shards' folder, relative to the manifest's (default: NAME-shards for -o NAME.json)");
    cmd->add_option("--slurm", a->slurm, "write the Slurm scripts (bake.sbatch, merge.sbatch, submit.sh) into this folder");
    cmd->add_option("--partition", a->partition, "the Slurm partition the jobs ask for (default: the cluster's)");
    cmd->add_option("--retries", a->retries, "times a failed shard requeues itself (default 2)");
    cmd->add_option("--merge-output", a->mergeOutput,
                    "the merged .vdb the Slurm merge job writes (default: NAME.vdb beside NAME.json)");
    cmd->add_option("--xylo", a->xylo, "the xylo program the jobs run (default: this one's absolute path)");
    cmd->add_flag("--json", a->json, "print the manifest instead of the table");
    return [a] { return runPlan(*a); };
}

}  // namespace xylo::cli
