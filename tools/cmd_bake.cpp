// `xylo bake CONFIG -o OUT.vdb`: load and resolve the config, estimate, bake, write atomically.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "args.h"
#include "interrupt.h"
#include "xylo/bake/bake.h"
#include "xylo/bake/estimate.h"
#include "xylo/bake/vdb_io.h"  // checkWritable
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/progress.h"

namespace xylo::cli {

namespace {

struct BakeArgs {
    std::string config, output, voxel, region, grids, units = "m", report, up = "y";
    std::vector<std::string> sets, patches;
    std::string species;
    int64_t seed = -1;
    int threads = 0;
    bool dryRun = false, quiet = false, gridsGiven = false, nanovdb = false;
};


int runBake(const BakeArgs& a) {
    ConfigSources sources;
    sources.path = a.config;
    sources.patches = a.patches;
    sources.species = a.species;
    for (const std::string& s : a.sets) sources.overrides.push_back(parseSetOption(s));
    if (a.seed >= 0) sources.overrides.push_back({"seed", std::to_string(a.seed), "--seed"});
    if (!a.voxel.empty()) sources.overrides.push_back(voxelOverride(a.voxel));
    if (!a.region.empty())
        sources.overrides.push_back(
            {"bake.region_mm", tomlArray(parseNumbers(a.region, 6, "--region", "x0,y0,z0,x1,y1,z1 in mm")),
             "--region " + a.region});
    if (a.gridsGiven) sources.overrides.push_back(gridsOverride(a.grids));
    const WorldUnits units = parseWorldUnits(a.units);
    const WorldUp up = parseWorldUp(a.up);

    const LoadedConfig loaded = loadConfig(sources);
    for (const std::string& w : loaded.warnings) std::cerr << "xylo: warning: " << w << "\n";
    const LogConfig& config = loaded.config;
    BakeOptions options = bakeOptionsFrom(config);
    options.units = units;
    options.up = up;
    options.threads = a.threads;
    options.progress = !a.quiet && Progress::stderrIsTerminal();
    options.interrupt = nullptr;  // set once the handler is installed, just before the work
    bakeTransform(options.voxelMm, units);  // refuse unrepresentable voxels before anything else

    requireVoxels(config, options);
    const BakeEstimate est = estimateBake(config, options);
    const double available = availableMemoryBytes();
    std::string gridList;
    for (const Attribute* g : options.grids) gridList += (gridList.empty() ? "" : ",") + std::string(g->name);

    if (a.dryRun) {
        std::cout << "# resolved config (" << loaded.sourceName << ")\n" << toToml(config) << "\n\n";
        std::cout << "# voxels: " << (est.exact ? "" : "about ") << est.activeVoxels << " active in " << est.leaves
                  << " leaves, grids " << gridList << "\n";
        std::cout << "# memory: about " << formatBytes(est.totalBytes) << " (grids " << formatBytes(est.gridBytes)
                  << ", tables " << formatBytes(est.tableBytes) << "); available " << formatBytes(available) << "\n";
        return 0;
    }
    if (a.output.empty()) throw InputError("bake: expected -o OUT.vdb (or --dry-run)");
    requireExtension(a.output, ".vdb", "-o", "an OpenVDB file (--nanovdb adds the .nvdb)");
    requireMemory(est, options, available);
    checkWritable(a.output);
    if (vdbFileEstimate(est.gridBytes) > 64e6) requireDiskSpace(a.output, vdbFileEstimate(est.gridBytes));
    if (!a.report.empty()) checkWritable(a.report);
    // --nanovdb: OUT.nvdb beside OUT.vdb.
    const std::string nanoPath = a.nanovdb ? nanoVdbPathFor(a.output) : "";
    if (!nanoPath.empty()) checkWritable(nanoPath);

    options.interrupt = installInterruptHandler();
    const BakeFile baked = bakeToFile(config, options, a.output, nanoPath);
    if (!a.report.empty()) writeBakeReport(a.report, a.output, baked, est.totalBytes);
    if (!a.quiet) {
        char line[512];
        std::snprintf(line, sizeof line, "wrote %s: %llu voxels, %zu grids (%s), %s, %.2f s (compute %.2f s, write %.2f s)",
                      a.output.c_str(), static_cast<unsigned long long>(baked.stats.activeVoxels), options.grids.size(),
                      gridList.c_str(), formatBytes(static_cast<double>(baked.fileBytes)).c_str(), baked.totalSeconds,
                      baked.stats.setupSeconds + baked.stats.computeSeconds, baked.writeSeconds);
        std::cout << line << "\n";
        if (!nanoPath.empty()) std::cout << nanoVdbSummary(nanoPath, baked.nano) << "\n";
    }
    return 0;
}

}  // namespace

Runner addBake(CLI::App& app) {
    auto* cmd = app.add_subcommand("bake", "Bake a log config into sparse OpenVDB grids");
    auto a = std::make_shared<BakeArgs>();
    cmd->add_option("CONFIG", a->config, "log config (.toml); default: the embedded configs/default.toml");
    cmd->add_option("-o,--output", a->output, "the .vdb to write (appears only when complete)");
    cmd->add_option("--voxel", a->voxel, "voxel size in mm (bake.voxel_mm)");
    cmd->add_option("--region", a->region, "x0,y0,z0,x1,y1,z1 in mm, log frame (bake.region_mm)");
    cmd->add_option("--grids", a->grids, "comma-separated grid names (bake.grids)")
        ->each([a](const std::string&) { a->gridsGiven = true; });
    cmd->add_option("--set", a->sets, "override a config key: --set grain.wavy.amplitude=0.1 (repeatable)")
        ->expected(1)
        ->take_all();
    cmd->add_option("--species", a->species,
                    "start from a species preset (xylo species lists them): beneath the config, or without one "
                    "beneath the default's log");
    cmd->add_option("--patch", a->patches, "merge a TOML fragment over the config (repeatable)")
        ->expected(1)
        ->take_all();
    cmd->add_flag("--dry-run", a->dryRun, "print the resolved config, voxel count and memory estimate; write nothing");
    cmd->add_option("--threads", a->threads, "worker threads (default: all cores)")->check(kNonNegativeInteger);
    cmd->add_option("--seed", a->seed, "override the config's seed")->check(kNonNegativeInteger);
    cmd->add_option("--units", a->units, "world units of the grids: m (default, renderers' convention) or mm");
    cmd->add_option("--up", a->up,
                    "the world axis the tree's axis is: y (default: the log frame, glTF) or z (Blender, CAD: the log "
                    "stands upright, the fibre turned with it)");
    cmd->add_option("--report", a->report, "also write the bake's statistics as JSON to this file");
    cmd->add_flag("--nanovdb", a->nanovdb,
                  "also write the grids as NanoVDB beside the .vdb (OUT.nvdb), for GPU renderers such as pbrt-v4");
    cmd->add_flag("-q,--quiet", a->quiet, "no progress bar and no summary line");
    return [a] { return runBake(*a); };
}

}  // namespace xylo::cli
