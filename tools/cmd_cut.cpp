// `xylo cut [CONFIG] --mesh PART.obj ... -o DIR`: parts cut from the log into part grids.
#include <cmath>
#include <iostream>
#include <sstream>

#include "args.h"
#include "commands.h"
#include "interrupt.h"
#include "progress_bar.h"
#include "xylo/bake/bake.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/cut/cut.h"

namespace xylo::cli {

namespace {

struct CutArgs : ConfigArgs {
    std::string output, voxel, grids, units = "m", up = "y", meshUnits, scale, sawing, pithDistance, height, azimuth,
        place, cutlist, layout, rebuildVoxel, kerf, report, outputs = "vdb,glb,exr,tet", tetSize, tetQuality, texels;
    std::vector<std::string> meshes, parts;
    int64_t seed = -1;
    int threads = 0, maxTexturePx = CutOptions{}.maxTexturePx;
    bool repair = false, skipUnrepairable = false, growLog = false, quiet = false, gridsGiven = false, tetLinear = false;
};

double positive(const std::string& text, const std::string& option, bool allowZero = false) {
    const double v = parseNumbers(text, 1, option, "a number")[0];
    if (!(allowZero ? v >= 0 : v > 0)) throw InputError(option + ": expected a number " + (allowZero ? ">= 0" : "> 0") + ", got " + text);
    return v;
}

int runCut(const CutArgs& a) {
    ConfigSources sources = configSources(a.config, a.sets, a.patches, a.species);
    if (a.seed >= 0) sources.overrides.push_back({"seed", std::to_string(a.seed), "--seed"});
    if (!a.voxel.empty()) sources.overrides.push_back(voxelOverride(a.voxel));
    if (a.gridsGiven) sources.overrides.push_back(gridsOverride(a.grids));
    CutOptions o;
    o.bake.units = parseWorldUnits(a.units);
    o.bake.up = parseWorldUp(a.up);
    if (!a.meshUnits.empty() && !a.scale.empty()) throw InputError("--mesh-units and --scale: give one of them");
    if (!a.meshUnits.empty()) o.intake.mmPerUnit = mmPerMeshUnit(a.meshUnits), o.unitsGiven = true;
    if (!a.scale.empty()) o.intake.mmPerUnit = positive(a.scale, "--scale"), o.unitsGiven = true;
    o.intake.repair = a.repair;
    o.intake.skipUnrepairable = a.skipUnrepairable;
    if (!a.rebuildVoxel.empty()) o.intake.rebuildVoxelMm = positive(a.rebuildVoxel, "--rebuild-voxel");
    o.meshes = a.meshes;
    o.only = a.parts;
    o.cutlist = a.cutlist;
    o.layout = a.layout;
    o.report = a.report;
    o.outDir = a.output;
    if (!a.sawing.empty()) o.place.sawing = sawingFromName(a.sawing, "--sawing");
    if (!a.pithDistance.empty()) o.place.pithDistanceMm = positive(a.pithDistance, "--pith-distance", true);
    if (!a.height.empty()) o.place.heightMm = parseNumbers(a.height, 1, "--height", "a height in mm")[0];
    if (!a.azimuth.empty()) o.place.azimuthDeg = parseNumbers(a.azimuth, 1, "--azimuth", "an angle in degrees")[0];
    if (!a.place.empty()) {
        if (o.place.sawing || o.place.pithDistanceMm || o.place.heightMm || o.place.azimuthDeg)
            throw InputError("--place says everything: leave out --sawing, --pith-distance, --height and --azimuth beside it");
        const std::vector<double> v = parseNumbers(a.place, 6, "--place", "x,y,z,rx,ry,rz (mm, degrees)");
        o.place.place = std::array<double, 6>{v[0], v[1], v[2], v[3], v[4], v[5]};
    }
    o.growLog = a.growLog;
    if (!a.kerf.empty()) o.pack.kerfMm = positive(a.kerf, "--kerf", true), o.kerfGiven = true;
    {
        o.vdb = o.tet = o.glb = o.obj = o.exr = false;
        std::stringstream ss(a.outputs);
        for (std::string w; std::getline(ss, w, ',');) {
            if (w == "vdb") o.vdb = true;
            else if (w == "tet") o.tet = true;
            else if (w == "glb") o.glb = true;
            else if (w == "obj") o.obj = true;
            else if (w == "exr") o.exr = true;
            else if (!w.empty())
                throw InputError("--outputs: expected some of vdb, glb, obj, exr, tet (comma-separated), got \"" + w + "\"");
        }
        if (!o.vdb && !o.tet && !o.glb && !o.obj && !o.exr)
            throw InputError("--outputs: expected some of vdb, glb, obj, exr, tet, got \"" + a.outputs + "\"");
    }
    if (!a.tetSize.empty()) o.fe.tet.tetSizeMm = positive(a.tetSize, "--tet-size");
    if (!a.tetQuality.empty()) {
        const double q = positive(a.tetQuality, "--tet-quality", true);
        if (q != 0 && q < 1.1)
            throw InputError("--tet-quality: expected a radius-edge bound of 1.1 or more (TetGen may not end below "
                             "it; 1.414 by default), or 0 for none, got " + a.tetQuality);
        o.fe.tet.radiusEdgeRatio = q;
    }
    if (!a.texels.empty()) o.texelsPerMm = positive(a.texels, "--texels-per-mm"), o.texelsPerMmGiven = true;
    o.maxTexturePx = a.maxTexturePx;
    o.fe.quadratic = !a.tetLinear;

    const LoadedConfig loaded = loadConfig(sources);
    for (const std::string& w : loaded.warnings) std::cerr << "xylo: warning: " << w << "\n";
    BakeOptions bo = bakeOptionsFrom(loaded.config);
    bo.grids = partDefaultGrids(loaded.config);
    bo.regionMm.reset();  // parts come from anywhere in the log, whatever bake.region_mm says
    for (const OmittedGrid& g : omitEmptyGrids(loaded.config, bo))
        if (!a.quiet) std::cout << omittedGridNote(g) << "\n";
    o.bake.voxelMm = bo.voxelMm;
    o.bake.grids = bo.grids;
    o.bake.half = loaded.config.bake.half.value_or(true);  // a chair's parts: half the disk
    o.bake.threads = a.threads;
    ProgressBar bar(!a.quiet && ProgressBar::stderrIsTerminal());
    o.bake.reporter = &bar;
    bakeTransform(o.bake.voxelMm, o.bake.units);  // refuse unrepresentable voxels before anything else
    bar.watch(installInterruptHandler());

    const CutResult r = cutParts(loaded.config, o, [&](const std::string& line) {
        if (!a.quiet) std::cout << line << "\n" << std::flush;
    });
    for (const std::string& w : r.warnings) std::cerr << "xylo: warning: " << w << "\n";
    if (!a.quiet) {
        double voxels = 0, compute = 0;
        for (const CutPart& p : r.parts) voxels += static_cast<double>(p.activeVoxels), compute += p.computeSeconds;
        std::cout << "cut " << r.parts.size() << " part" << (r.parts.size() == 1 ? "" : "s") << " into " << a.output << " ("
                  << formatNumber(voxels) << " voxels) in " << formatNumber(std::round(r.totalSeconds * 100) / 100)
                  << " s (intake " << formatNumber(std::round(r.intakeSeconds * 100) / 100) << " s, placing "
                  << formatNumber(std::round(r.placeSeconds * 100) / 100) << " s, field "
                  << formatNumber(std::round(compute * 100) / 100) << " s)\n";
    }
    return 0;
}

}  // namespace

Runner addCut(CLI::App& app) {
    auto* cmd = app.add_subcommand("cut", "Cut part meshes from the log into part grids, with a cutting list");
    auto a = std::make_shared<CutArgs>();
    addConfigOptions(cmd, *a, "CONFIG", "log config (.toml)");
    cmd->add_option("--mesh", a->meshes, "a part mesh: OBJ, PLY, OFF, STL, glTF/.glb (repeatable; each component is a part)")
        ->expected(1)
        ->take_all();
    cmd->add_option("-o,--output", a->output, "the folder for PART.vdb and cutlist.json (appear only when all are complete)");
    cmd->add_option("--mesh-units", a->meshUnits, "the meshes' units: mm (default), cm, m, in");
    cmd->add_option("--scale", a->scale, "mm per mesh unit (instead of --mesh-units)");
    cmd->add_flag("--repair", a->repair,
                  "drop pieces that enclose no volume (fins, lone triangles, internal sheets); fix holes, "
                  "self-intersections and worse, and say how much the shape changed");
    cmd->add_flag("--skip-unrepairable", a->skipUnrepairable,
                  "leave out a part that is refused (after --repair, with it), its reasons in cutlist.json's "
                  "skipped, and cut the others");
    cmd->add_option("--rebuild-voxel", a->rebuildVoxel, "the level-set rebuild's voxel in mm (default: the part's smallest extent / 64, never so fine that over 250 000 voxels cover the surface)");
    cmd->add_option("--part", a->parts, "cut only this part (repeatable)")->expected(1)->take_all();
    cmd->add_option("--sawing", a->sawing, "flat (default), quarter or rift");
    cmd->add_option("--pith-distance", a->pithDistance, "the part's box centre's distance from the pith, mm");
    cmd->add_option("--height", a->height, "the part's box centre's height above the log's bottom end, mm");
    cmd->add_option("--azimuth", a->azimuth, "the side of the log the part is cut from, degrees (θ, from +x toward +z)");
    cmd->add_option("--place", a->place,
                    "x,y,z,rx,ry,rz: the part's box centre in the log (mm) and its rotations about the log's x, then y, "
                    "then z axis (degrees)");
    cmd->add_option("--cutlist", a->cutlist, "a TOML cutting list: meshes and each part's placement");
    cmd->add_option("--kerf", a->kerf, "the least gap between two parts, mm (default 3)");
    cmd->add_flag("--grow-log", a->growLog,
                  "grow the log just enough to hold the parts (more rings.years for a part too wide, more "
                  "log.length_mm for one too long or crowded out), said in the summary and cutlist.json");
    cmd->add_option("--layout", a->layout, "draw the cutting list: the end face and a side view (.png or .svg)");
    cmd->add_option("--outputs", a->outputs,
                    "what to write per part: vdb (the part grids), glb (its surface textured from the field), obj "
                    "(the same as OBJ + MTL + PNG), exr (the baked maps as data: colour, fibre, anisotropy, vessel, "
                    "ray, dive angle), tet (TetGen's tetrahedra with the material axes, .vtu and CalculiX .inp); "
                    "default vdb,glb,exr,tet (obj on request: its mesh and texture are the .glb's again)");
    cmd->add_option("--texels-per-mm", a->texels, "the textures' resolution on the surface (default 4)");
    cmd->add_option("--max-texture-px", a->maxTexturePx,
                    "the largest width or height of a part's texture, texels (default 8192; a part that needs more "
                    "is made at the finest resolution that fits, with a warning; at a --texels-per-mm given, "
                    "refused)")
        ->check(CLI::Range(16, 65536));
    cmd->add_option("--tet-size", a->tetSize, "the FE mesh's element size in mm (default: the part's least extent / 4)");
    cmd->add_option("--tet-quality", a->tetQuality,
                    "the FE mesh's bound on each tetrahedron's circumradius / shortest edge (TetGen's -q; default "
                    "1.414, 0: none)");
    cmd->add_flag("--tet-linear", a->tetLinear, "linear tetrahedra (C3D4) instead of quadratic (C3D10)");
    cmd->add_option("--report", a->report, "also write where the time went as JSON to this file");
    cmd->add_option("--voxel", a->voxel, "voxel size in mm (bake.voxel_mm)");
    cmd->add_option("--grids", a->grids,
                    "comma-separated grid names (bake.grids; default: a bake's without age and reflectance, which a "
                    "part's renders and analyses do not read)")
        ->each([a](const std::string&) { a->gridsGiven = true; });
    cmd->add_option("--units", a->units, "world units of the grids: m (default) or mm");
    cmd->add_option("--up", a->up,
                    "the parts' grids: y (default: the mesh's own frame) or z (the frame turned as Blender imports a "
                    "Y-up glTF or OBJ, so the .vdb lies on the part's .glb there; the fibre turned with it)");
    cmd->add_option("--seed", a->seed, "override the config's seed")->check(kNonNegativeInteger);
    cmd->add_option("--threads", a->threads, "worker threads (default: all cores)")->check(kNonNegativeInteger);
    cmd->add_flag("-q,--quiet", a->quiet, "no progress bar and no summary");
    return [a] { return runCut(*a); };
}

}  // namespace xylo::cli
