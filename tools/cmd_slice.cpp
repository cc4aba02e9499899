// `xylo slice SOURCE -o OUT.exr`: a plane of a config or a .vdb into EXR data, a PNG preview,
// a light sweep (PNG sequence and GIF) and a line-integral-convolution picture of the flow.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "args.h"
#include "commands.h"
#include "interrupt.h"
#include "progress_bar.h"
#include "xylo/core/atomic_file.h"  // checkWritable
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/image/exr.h"
#include "xylo/slice/slice.h"

namespace xylo::cli {

namespace {

struct SliceArgs : ConfigArgs {
    std::string output, png, lic, preset, channels, report;
    std::string origin, normal, up, size, light, view, sweep, frame = "log";
    std::optional<double> height, azimuth, distance, angle;
    int px = 1024, spp = 4, threads = 0, delay = 8, licLength = 20;
    std::optional<double> kd, ks, shininess, eta, fiberWeight, fiberWidthDeg;
    std::string model = "phong";
    bool grey = false, quiet = false;
};

std::string stemOf(const std::string& path) {
    const std::filesystem::path p(path);
    return (p.parent_path() / p.stem()).string();
}

int runSlice(const SliceArgs& a) {
    if (a.output.empty() && a.png.empty() && a.lic.empty())
        throw InputError("slice: expected an output: -o OUT.exr, --png OUT.png or --lic OUT.png");
    if (!a.output.empty()) requireExtension(a.output, ".exr", "-o", "the EXR of the slice's data (--png for a picture)");
    if (!a.png.empty()) requireExtension(a.png, ".png", "--png", "a PNG picture");
    if (!a.lic.empty()) requireExtension(a.lic, ".png", "--lic", "a PNG picture");
    for (const std::string* out : {&a.output, &a.png, &a.lic, &a.report})
        if (!out->empty()) checkWritable(*out);

    // The plane (the log's bounds come from the source; the config's are cheap to know first).
    PlaneRequest request;
    request.preset = a.preset;
    if (!a.origin.empty()) request.origin = parseVec3(a.origin, "--origin");
    if (!a.normal.empty()) request.normal = parseVec3(a.normal, "--normal");
    if (!a.up.empty()) request.up = parseVec3(a.up, "--up");
    if (!a.size.empty()) {
        const auto wh = parseNumbers(a.size, 2, "--size", "W,H in mm");
        request.widthMm = wh[0];
        request.heightMm = wh[1];
    }
    request.widthPx = a.px;
    request.height = a.height;
    request.azimuthDeg = a.azimuth;
    request.distanceMm = a.distance;
    request.angleDeg = a.angle;
    if (a.frame == "block") request.frame = PlaneRequest::Frame::Block;
    else if (a.frame != "log") throw InputError("--frame: expected log or block, got " + a.frame);

    const OpenedSource opened = openSliceSource(a.config, a.patches, a.sets, request, a.species);
    for (const std::string& w : opened.warnings) std::cerr << "xylo: warning: " << w << "\n";
    const SliceSource& source = *opened.source;
    const SlicePlane& plane = opened.plane;

    SliceOptions o;
    o.plane = plane;
    o.spp = a.spp;
    o.threads = a.threads;
    ProgressBar bar(!a.quiet && ProgressBar::stderrIsTerminal());
    o.reporter = &bar;
    if (!a.channels.empty()) {
        std::stringstream ss(a.channels);
        for (std::string name; std::getline(ss, name, ',');) {
            const auto c = sliceChannelFromName(name);
            if (!c)
                throw InputError("--channels: unknown channel \"" + name + "\" (expected some of " +
                                 sliceChannelNames() + ")");
            o.channels.push_back(*c);
        }
    }
    const std::optional<ShadingModel> model = shadingModelFromName(a.model);
    if (!model) throw InputError("--model: expected phong or marschner, got " + a.model);
    o.shading.model = *model;
    // --kd, --ks, --shininess mean the same for both models; their defaults are the model's.
    if (o.shading.model == ShadingModel::Phong) {
        o.shading.kd = a.kd.value_or(o.shading.kd);
        o.shading.ks = a.ks.value_or(o.shading.ks);
        o.shading.shininess = a.shininess.value_or(o.shading.shininess);
        if (a.eta || a.fiberWeight || a.fiberWidthDeg)
            throw InputError("--eta, --fiber-weight, --fiber-width: only with --model marschner");
    } else {
        MarschnerParams& m = o.shading.marschner;
        m.diffuseWeight = a.kd.value_or(m.diffuseWeight);
        m.surfaceWeight = a.ks.value_or(m.surfaceWeight);
        m.surfaceShininess = a.shininess.value_or(m.surfaceShininess);
        m.eta = a.eta.value_or(m.eta);
        m.fiberWeight = a.fiberWeight.value_or(m.fiberWeight);
        if (a.fiberWidthDeg) m.fiberWidthRad = *a.fiberWidthDeg * kPi / 180.0;
        validateMarschnerParams(m, "--model marschner");
    }
    for (const auto& [name, v] : {std::pair{"--kd", a.kd}, std::pair{"--ks", a.ks}, std::pair{"--shininess", a.shininess}})
        if (v && !(*v >= 0 && std::isfinite(*v))) throw InputError(std::string(name) + ": expected a number >= 0");
    o.shading.greyAlbedo = a.grey;
    if (!a.view.empty()) {
        const Vec3d v = parseVec3(a.view, "--view");
        if (!(length(v) > 0)) throw InputError("--view: expected a non-zero direction");
        o.shading.view = normalize(v);
    }
    // The light: an incidence in degrees (in the plane of the normal and up), or a direction.
    Vec3d light = lightAtIncidenceDeg(plane, 30.0);
    if (!a.light.empty()) {
        if (a.light.find(',') != std::string::npos) {
            const Vec3d l = parseVec3(a.light, "--light");
            if (!(length(l) > 0)) throw InputError("--light: expected a non-zero direction");
            light = normalize(l);
        } else {
            light = lightAtIncidenceDeg(plane, parseNumbers(a.light, 1, "--light", "an incidence in degrees or x,y,z")[0]);
        }
    }
    o.lights = {light};
    int sweepSteps = 0;
    if (!a.sweep.empty()) {
        const auto s = parseNumbers(a.sweep, 3, "--sweep", "FROM,TO,STEPS in degrees");
        sweepSteps = static_cast<int>(s[2]);
        if (s[2] != sweepSteps || sweepSteps < 2 || sweepSteps > 1000)
            throw InputError("--sweep: expected a whole number of steps in [2, 1000], got " + formatNumber(s[2]));
        for (const Vec3d& l : sweepLights(plane, s[0], s[1], sweepSteps)) o.lights.push_back(l);
    }

    if (a.delay < 0 || a.delay > 65535)
        throw InputError("--delay: expected a GIF frame delay in 1/100 s in [0, 65535], got " + std::to_string(a.delay));
    if (a.licLength < 0 || a.licLength > 4096)
        throw InputError("--lic-length: expected a half length in pixels in [0, 4096], got " + std::to_string(a.licLength));

    // What each picture needs, before anything is written: a refusal writes nothing.
    const std::vector<SliceChannel> groups = sliceChannelGroups(source, o);
    const auto has = [&](const SliceChannel& c) { return std::find(groups.begin(), groups.end(), c) != groups.end(); };
    const auto missing = [&](const char* option, const SliceChannel& c, const char* grids) {
        if (has(c)) return;
        throw InputError(std::string(option) + ": needs the " + c.name() + " channel" +
                         (a.channels.empty() ? std::string(" (made from ") + grids + ", which the source lacks)"
                                             : " (--channels " + a.channels + " leaves it out)"));
    };
    const char* shadedGrids = a.grey ? "the fiber and reflectance grids" : "the fiber and color grids";
    if (!a.png.empty()) missing("--png", SliceChannel::shaded(), shadedGrids);
    if (sweepSteps > 0) missing("--sweep", SliceChannel::shaded(), shadedGrids);
    if (sweepSteps > 0 && (plane.widthPx > 65535 || plane.heightPx > 65535))
        throw InputError("--sweep: a GIF is at most 65535 pixels a side; the plane is " + std::to_string(plane.widthPx) +
                         " × " + std::to_string(plane.heightPx) + " px (a smaller --px or --size)");
    if (!a.lic.empty()) missing("--lic", SliceChannel::flow(), "the fiber grid");

    bar.watch(installInterruptHandler());
    const SliceResult r = slice(source, o);
    if (!a.output.empty()) writeExr(a.output, r.image, sliceAttributes(source, o));
    if (!a.png.empty()) writeSlicePng(a.png, r);
    if (sweepSteps > 0) writeSweep(stemOf(a.png.empty() ? (a.output.empty() ? a.lic : a.output) : a.png) + "-sweep", r, a.delay);
    if (!a.lic.empty()) writeFlowPicture(a.lic, r, a.licLength);
    if (!a.report.empty()) writeSliceReport(a.report, r, o);
    if (!a.quiet) {
        char line[512];
        std::snprintf(line, sizeof line, "sliced %s: %d × %d px at %s mm, %zu channels, %.0f %% inside, %.2f s",
                      source.description().c_str(), r.image.width(), r.image.height(),
                      formatNumber(plane.pixelMm).c_str(), r.image.planes().size(),
                      100.0 * r.insidePixels / r.image.pixels(), r.seconds);
        std::cout << line << "\n";
    }
    return 0;
}

}  // namespace

Runner addSlice(CLI::App& app) {
    auto* cmd = app.add_subcommand("slice", "Cut a plane of a config or a .vdb into EXR data and PNG pictures");
    auto a = std::make_shared<SliceArgs>();
    addConfigOptions(cmd, *a, "SOURCE",
                     "a log config (.toml, exact at any resolution), a baked .vdb, or a plan's manifest (.json: only "
                     "the shards the plane touches are read)");
    cmd->add_option("-o,--output", a->output, "the EXR to write (FLOAT data channels, ZIP)");
    cmd->add_option("--png", a->png, "an 8-bit sRGB preview of the shaded colour");
    cmd->add_option("--lic", a->lic, "a line-integral-convolution picture of the fibre flow");
    cmd->add_option("--preset", a->preset, "end | radial | tangential | rift (the woodworker's faces); with --frame "
                    "block, the block's face A … F");
    cmd->add_option("--frame", a->frame, "log (default) or block: --origin, --normal, --up in the frame of the config's "
                    "[block] (mm, centred; xylo fit --block writes it)");
    cmd->add_option("--height", a->height, "end face: its y; others: the centre's y (mm)");
    cmd->add_option("--azimuth", a->azimuth, "radial, tangential, rift: direction from the pith (degrees)");
    cmd->add_option("--distance", a->distance, "tangential, rift: distance of the face from the pith (mm)");
    cmd->add_option("--angle", a->angle, "rift: 0 = radial, 90 = tangential (degrees, default 45)");
    cmd->add_option("--origin", a->origin, "x,y,z: the image centre (mm, log frame)");
    cmd->add_option("--normal", a->normal, "nx,ny,nz: toward the viewer");
    cmd->add_option("--up", a->up, "ux,uy,uz: up in the image (default: the tree axis projected into the face)");
    cmd->add_option("--size", a->size, "W,H: the image's size in mm");
    cmd->add_option("--px", a->px, "pixels along the width (square pixels)");
    cmd->add_option("--spp", a->spp, "samples per pixel (1, 4, 9, 16, …; a k×k sub-grid)");
    cmd->add_option("--channels", a->channels, "comma-separated channel groups (default: all the source has)");
    cmd->add_option("--light", a->light, "incidence δ in degrees (above the normal toward up), or x,y,z toward the light");
    cmd->add_option("--view", a->view, "x,y,z toward the eye (default: the normal)");
    cmd->add_option("--kd", a->kd, "diffuse weight (phong 0.7; marschner 1)");
    cmd->add_option("--ks", a->ks, "specular weight (phong 0.3, the paper's 30 %; marschner: the finish, 1)");
    cmd->add_option("--shininess", a->shininess, "specular exponent (phong: n of eq. 4, 20; marschner: finish, 100)");
    cmd->add_option("--model", a->model, "phong (eq. 4 in 3D, default) or marschner (fibre highlight, 2005)");
    cmd->add_option("--eta", a->eta, "marschner: refractive index of the finish (1.5)");
    cmd->add_option("--fiber-weight", a->fiberWeight, "marschner: strength of the fibre highlight (0.15)");
    cmd->add_option("--fiber-width", a->fiberWidthDeg, "marschner: width β of the fibre highlight, degrees (5)");
    cmd->add_flag("--grey", a->grey, "shade the reflectance (the paper's grey pictures) instead of the colour");
    cmd->add_option("--sweep", a->sweep, "FROM,TO,STEPS: a light sweep in degrees (PNG sequence and GIF)");
    cmd->add_option("--delay", a->delay, "sweep GIF frame delay in 1/100 s");
    cmd->add_option("--lic-length", a->licLength, "LIC streamline half length in pixels");
    cmd->add_option("--threads", a->threads, "worker threads (default: all cores)");
    cmd->add_option("--report", a->report, "also write the slice's statistics as JSON to this file");
    cmd->add_flag("-q,--quiet", a->quiet, "no progress bar and no summary line");
    return [a] { return runSlice(*a); };
}

}  // namespace xylo::cli
