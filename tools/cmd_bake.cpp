// `xylo bake CONFIG -o OUT.vdb`: load and resolve the config, estimate, bake, write atomically.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "args.h"
#include "bake_args.h"
#include "interrupt.h"
#include "progress_bar.h"
#include "xylo/bake/bake.h"
#include "xylo/bake/estimate.h"
#include "xylo/shard/shard.h"
#include "xylo/vdb/vdb_io.h"  // checkWritable
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"

namespace xylo::cli {

namespace {

struct BakeArgs {
    std::shared_ptr<BakeConfigArgs> cfg = std::make_shared<BakeConfigArgs>();
    std::string output, report, shard, manifest;
    int threads = 0;
    bool dryRun = false, quiet = false, nanovdb = false;
};

/// --shard K (with --manifest) or K/N (of a config): K and N.
std::pair<int, int> parseShard(const std::string& text, bool withManifest) {
    const std::string what = withManifest ? "a shard index K (0 … N−1 of the manifest's N)"
                                          : "K/N: shard K (0 … N−1) of N slabs along the tree's axis";
    const size_t slash = text.find('/');
    auto whole = [&](const std::string& t) {
        if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos)
            throw InputError("--shard: expected " + what + ", got \"" + text + "\"");
        return std::stoi(t);
    };
    if (withManifest) {
        if (slash != std::string::npos) throw InputError("--shard: with --manifest, expected " + what + ", got \"" + text + "\"");
        return {whole(text), 0};
    }
    if (slash == std::string::npos) throw InputError("--shard: expected " + what + " (or --manifest M --shard K), got \"" + text + "\"");
    const int k = whole(text.substr(0, slash)), n = whole(text.substr(slash + 1));
    if (n < 1 || k >= n) throw InputError("--shard: expected " + what + ", got \"" + text + "\"");
    return {k, n};
}

int runBake(const BakeArgs& a) {
    // What to bake: a config (whole, or shard K of N slabs), or shard K of a manifest.
    ShardPlan plan;
    int shard = -1;
    std::string manifestNote;
    LogConfig config;
    BakeOptions options;
    std::string sourceName, output = a.output;
    std::vector<OmittedGrid> omitted;
    bool makeShardFolder = false;  // a manifest's shard into its own file: the plan's shard folder
    double plannedDiskBytes = -1;  // a manifest's shard: the disk its plan measured
    if (!a.manifest.empty()) {
        if (a.cfg->anyGiven())
            throw InputError("--manifest: the manifest fixes the config and its options (CONFIG, --set, --voxel, …); "
                             "give only --shard K, and -o, --threads, --report, -q");
        if (a.shard.empty()) throw InputError("--manifest: expected --shard K (0 … N−1)");
        if (a.dryRun || a.nanovdb) throw InputError("--manifest: --dry-run and --nanovdb are for whole bakes");
        plan = readManifest(a.manifest);
        shard = parseShard(a.shard, true).first;
        const int n = static_cast<int>(plan.shards.size());
        if (shard >= n)
            throw InputError("--shard " + a.shard + ": the manifest " + a.manifest + " has shards 0 … " + std::to_string(n - 1));
        const std::string own = shardPath(a.manifest, plan, shard);
        if (output.empty()) output = own;
        if (output == own) {
            const ShardCheck c = checkShard(a.manifest, plan, shard);
            if (c.status == ShardCheck::Complete) {
                if (!a.quiet)
                    std::cout << "shard " << shard << "/" << n << " of plan " << plan.id << ": " << output
                              << " is complete and verified (content hash " << c.contentHash << "); skipped\n";
                return 0;
            }
            if (c.status != ShardCheck::Missing)
                std::cerr << "xylo: " << output << ": " << c.message << "; baking it again\n";
            makeShardFolder = true;  // once the refusals below are past
        }
        plannedDiskBytes = plan.shards[static_cast<size_t>(shard)].diskBytes;
        config = plan.config;
        options = shardOptions(plan, shard);
        sourceName = a.manifest;
        manifestNote = " (shard " + std::to_string(shard) + "/" + std::to_string(n) + " of plan " + plan.id + ")";
    } else {
        ResolvedBake r = resolveBake(*a.cfg);
        config = r.loaded.config;
        config.bake.half = r.options.half;  // resolved: a bake's default is float
        options = r.options;
        omitted = r.omitted;
        sourceName = r.loaded.sourceName;
        if (!a.shard.empty()) {
            const auto [k, n] = parseShard(a.shard, false);
            PlanRequest request;
            request.shards = n;
            request.calibrate = false;
            plan = planShards(config, options, request);
            if (static_cast<int>(plan.shards.size()) != n)
                throw InputError("--shard " + a.shard + ": the bake is " + std::to_string(plan.shards.size()) +
                                 " leaf layers (8 voxels) long along the tree's axis: at most that many slabs");
            shard = k;
            options = shardOptions(plan, k);
            manifestNote = " (shard " + a.shard + " of plan " + plan.id + ")";
        }
    }
    options.threads = a.threads;
    ProgressBar bar(!a.quiet && ProgressBar::stderrIsTerminal());
    options.reporter = &bar;  // Ctrl-C watched once the handler is installed, just before the work

    const BakeEstimate est = estimateBake(config, options);
    const double available = availableMemoryBytes();
    std::string gridList;
    for (const Attribute* g : options.grids) gridList += (gridList.empty() ? "" : ",") + std::string(g->name);
    // What the summary says besides the counts: the measured rings grown, the grids left out.
    std::vector<std::string> notes;
    if (!config.rings.seriesSource.empty()) notes.push_back("rings: " + config.rings.seriesSource);
    for (const OmittedGrid& g : omitted) notes.push_back(omittedGridNote(g));

    if (a.dryRun) {
        std::cout << "# resolved config (" << sourceName << ")\n" << toToml(config) << "\n\n";
        if (shard >= 0) std::cout << "#" << manifestNote << "\n";
        std::cout << "# voxels: " << (est.exact ? "" : "about ") << est.activeVoxels << " active in " << est.leaves
                  << " leaves, grids " << gridList << "\n";
        std::cout << "# memory: about " << formatBytes(est.totalBytes) << " (grids " << formatBytes(est.gridBytes)
                  << ", tables " << formatBytes(est.tableBytes) << "); available " << formatBytes(available) << "\n";
        for (const std::string& n : notes) std::cout << "# " << n << "\n";
        return 0;
    }
    if (output.empty()) throw InputError("bake: expected -o OUT.vdb (or --dry-run)");
    requireExtension(output, ".vdb", "-o", "an OpenVDB file (--nanovdb adds the .nvdb)");
    requireMemory(est, options, available);
    if (makeShardFolder) {
        std::error_code ec;
        std::filesystem::create_directories(std::filesystem::path(output).parent_path(), ec);
    }
    checkWritable(output);
    const double disk = plannedDiskBytes >= 0 ? plannedDiskBytes : vdbFileEstimate(est.gridBytes);
    if (disk > 64e6) requireDiskSpace(output, disk);
    if (!a.report.empty()) checkWritable(a.report);
    // --nanovdb: OUT.nvdb beside OUT.vdb.
    const std::string nanoPath = a.nanovdb ? nanoVdbPathFor(output) : "";
    if (!nanoPath.empty()) checkWritable(nanoPath);

    bar.watch(installInterruptHandler());
    const BakeFile baked = bakeToFile(config, options, output, nanoPath);
    if (!a.report.empty()) writeBakeReport(a.report, output, baked, est.totalBytes);
    if (!a.quiet) {
        char line[512];
        std::snprintf(line, sizeof line, "wrote %s: %llu voxels, %zu grids (%s), %s, %.2f s (compute %.2f s, write %.2f s)",
                      output.c_str(), static_cast<unsigned long long>(baked.stats.activeVoxels), options.grids.size(),
                      gridList.c_str(), formatBytes(static_cast<double>(baked.fileBytes)).c_str(), baked.totalSeconds,
                      baked.stats.setupSeconds + baked.stats.computeSeconds, baked.writeSeconds);
        std::cout << line << manifestNote << "\n";
        for (const std::string& n : notes) std::cout << "  " << n << "\n";
        if (!nanoPath.empty()) std::cout << nanoVdbSummary(nanoPath, baked.nano) << "\n";
    }
    return 0;
}

}  // namespace

Runner addBake(CLI::App& app) {
    auto* cmd = app.add_subcommand("bake", "Bake a log config into sparse OpenVDB grids");
    auto a = std::make_shared<BakeArgs>();
    addBakeConfigOptions(cmd, a->cfg);
    cmd->add_option("-o,--output", a->output, "the .vdb to write (appears only when complete)");
    cmd->add_option("--shard", a->shard,
                    "bake one shard: K/N, slab K (0 … N−1) of N along the tree's axis; or K of --manifest "
                    "(xylo plan). Shards together are the whole bake, voxel for voxel (xylo merge)");
    cmd->add_option("--manifest", a->manifest,
                    "a plan's manifest (xylo plan): bake its shard --shard K into the file it names (skipped when "
                    "that is complete and verified)");
    cmd->add_flag("--dry-run", a->dryRun, "print the resolved config, voxel count and memory estimate; write nothing");
    cmd->add_option("--threads", a->threads, "worker threads (default: all cores)")->check(kNonNegativeInteger);
    cmd->add_option("--report", a->report, "also write the bake's statistics as JSON to this file");
    cmd->add_flag("--nanovdb", a->nanovdb,
                  "also write the grids as NanoVDB beside the .vdb (OUT.nvdb), for GPU renderers such as pbrt-v4");
    cmd->add_flag("-q,--quiet", a->quiet, "no progress bar and no summary line");
    return [a] { return runBake(*a); };
}

}  // namespace xylo::cli
