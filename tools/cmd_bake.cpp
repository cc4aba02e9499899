// `xylo bake CONFIG -o OUT.vdb`: load and resolve the config, estimate, bake, write atomically.
#include <chrono>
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
#include "xylo/cut/part_bake.h"
#include "xylo/field/wood_field.h"
#include "xylo/mesh/obb.h"
#include "xylo/shard/shard.h"
#include "xylo/vdb/vdb_io.h"  // checkWritable
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"

namespace xylo::cli {

namespace {

struct BakeArgs {
    std::shared_ptr<BakeConfigArgs> cfg = std::make_shared<BakeConfigArgs>();
    std::string output, report, shard, manifest, frame = "log";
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

/// The block of a config's [block] as a part: a box mesh of its size about its centre, placed
/// in the log by the block's placement.
void blockAsPart(const LogConfig& config, const std::string& source, MeshPart& part, PlacedPart& placed) {
    const auto& size = *config.block.sizeMm;
    const Vec3d h{0.5 * size[0], 0.5 * size[1], 0.5 * size[2]};
    part.name = "block";
    part.source = source;
    for (int k = 0; k < 8; ++k) part.mesh.points.push_back({k & 1 ? h.x : -h.x, k & 2 ? h.y : -h.y, k & 4 ? h.z : -h.z});
    // Two triangles per face, wound outward (right-handed about the outward normal).
    part.mesh.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                           {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
    part.volumeMm3 = size[0] * size[1] * size[2];
    placed.box = partBox(part.mesh);
    placed.placement = *blockPlacement(config);
    placed.explicitPlace = true;
}

/// `xylo bake CONFIG --frame block -o BLOCK.vdb`: the block's voxels in the block's frame (its
/// centre the origin), as `xylo cut` bakes a part, with the `surface` level set of its faces.
int runBlockBake(const BakeArgs& a) {
    if (!a.manifest.empty() || !a.shard.empty() || a.dryRun || a.nanovdb)
        throw InputError("--frame block: bakes the block whole into one .vdb; --manifest, --shard, --dry-run and "
                         "--nanovdb are for the log's frame");
    if (!a.cfg->region.empty()) throw InputError("--frame block: the block is the region; give no --region");
    const ResolvedBake r = resolveBake(*a.cfg);
    const LogConfig& config = r.loaded.config;
    if (!config.block.sizeMm)
        throw InputError("--frame: block: " + r.loaded.sourceName + " has no [block] table (block.size_mm, block.placement)");
    if (a.output.empty()) throw InputError("bake: expected -o OUT.vdb");
    requireExtension(a.output, ".vdb", "-o", "an OpenVDB file");
    checkWritable(a.output);
    if (!a.report.empty()) throw InputError("--frame block: --report is for the log's frame");
    MeshPart part;
    PlacedPart placed;
    blockAsPart(config, r.loaded.sourceName, part, placed);
    PartBakeOptions po;
    po.voxelMm = r.options.voxelMm;
    po.grids = r.options.grids;
    po.half = r.options.half;
    po.units = r.options.units;
    po.up = r.options.up;
    po.threads = a.threads;
    ProgressBar bar(!a.quiet && ProgressBar::stderrIsTerminal());
    po.reporter = &bar;
    const BoxMm box = logBoxOf(placed);
    const Vec3d pad{2 * po.voxelMm, 2 * po.voxelMm, 2 * po.voxelMm};
    const WoodField field(config, BoxMm{box.lo - pad, box.hi + pad}, po.voxelMm);
    bar.watch(installInterruptHandler());
    const auto t0 = std::chrono::steady_clock::now();
    PartBakeResult baked = bakePart(field, part, placed, po);
    // The block's frame, not a sawn part's: no sawing, pith distance or height of its own.
    for (const char* key : {"xylo:sawing", "xylo:pith_distance_mm", "xylo:height_mm"}) baked.metadata.removeMeta(key);
    baked.metadata.removeMeta("xylo:frame");
    baked.metadata.insertMeta("xylo:frame", openvdb::StringMetadata("block"));
    const uint64_t bytes = writeVdbAtomic(a.output, baked.grids, baked.metadata, &bar);
    if (!a.quiet) {
        char line[400];
        std::snprintf(line, sizeof line, "wrote %s: the block (%s mm) in its own frame, %llu voxels, %zu grids and surface, %s, %.2f s",
                      a.output.c_str(),
                      (formatNumber((*config.block.sizeMm)[0]) + " × " + formatNumber((*config.block.sizeMm)[1]) + " × " +
                       formatNumber((*config.block.sizeMm)[2])).c_str(),
                      static_cast<unsigned long long>(baked.activeVoxels), po.grids.size(),
                      formatBytes(static_cast<double>(bytes)).c_str(),
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        std::cout << line << "\n";
    }
    return 0;
}

int runBake(const BakeArgs& a) {
    if (a.frame == "block") return runBlockBake(a);
    if (a.frame != "log") throw InputError("--frame: expected log or block, got " + a.frame);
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
    cmd->add_option("--frame", a->frame,
                    "log (default): the log's frame; block: the config's [block] in its own frame (centred, as xylo "
                    "cut bakes a part, with its surface)");
    cmd->add_flag("-q,--quiet", a->quiet, "no progress bar and no summary line");
    return [a] { return runBake(*a); };
}

}  // namespace xylo::cli
