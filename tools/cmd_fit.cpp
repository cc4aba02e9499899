// `xylo fit PROFILE.csv -o FIT.toml [--plot FIT.png]` and `xylo fit --image FACE.exr`: grain
// parameters fitted to measurements, written as config keys `xylo bake --patch` merges.
#include <iostream>

#include <glog/logging.h>

#include "args.h"
#include "commands.h"
#include "xylo/core/atomic_file.h"  // checkWritable
#include "xylo/core/error.h"
#include "progress_bar.h"
#include "xylo/block/block_fit.h"
#include "xylo/block/block_score.h"
#include "xylo/block/ring_detect.h"
#include "xylo/fit/face_survey.h"
#include "xylo/fit/fit.h"
#include "xylo/fit/image_profile.h"
#include "xylo/plot/chart.h"
#include "xylo/fit/report.h"

namespace xylo::cli {

namespace {

struct FitArgs {
    std::string block, sizeMm, report, rings = "auto", faces = "ABCDEF", species;
    bool null = false;
    uint64_t seed = 1;
    int threads = 0;
    std::string profile, image, output, plot, saveProfile, model = "auto", loss = "huber", axis, channel, face;
    std::optional<double> ringWidth, pixelMm, smoothingPx;
    std::optional<int> bandPx;
    double outlierSigma = 4;
    bool quiet = false;
};

/// Ceres logs through glog; xylo reports every failure itself, so only fatal logs pass.
void quietCeres() {
    static bool done = false;
    if (done) return;
    done = true;
    FLAGS_minloglevel = google::GLOG_FATAL;
    FLAGS_logtostderr = true;
    google::InitGoogleLogging("xylo");
}

/// `xylo fit --block DIR --size-mm S|W,H,D -o FIT.toml`.
int runBlockFit(const FitArgs& a) {
    if (!a.profile.empty() || !a.image.empty())
        throw InputError("fit: --block fits a folder of face photos; give no profile CSV or --image with it");
    if (a.sizeMm.empty()) throw InputError("--block: needs --size-mm S or W,H,D (the block's edges in mm)");
    const size_t commas = std::count(a.sizeMm.begin(), a.sizeMm.end(), ',');
    std::vector<double> s = parseNumbers(a.sizeMm, commas == 0 ? 1 : 3, "--size-mm", "S or W,H,D in mm");
    if (s.size() == 1) s = {s[0], s[0], s[0]};
    BlockFitOptions o;
    o.sizeMm = {s[0], s[1], s[2]};
    if (a.rings == "auto") o.rings = BlockRings::Auto;
    else if (a.rings == "maps") o.rings = BlockRings::Maps;
    else if (a.rings == "detect") o.rings = BlockRings::Detect;
    else throw InputError("--rings: expected auto, maps or detect, got " + a.rings);
    for (const char c : a.faces)
        if (c < 'A' || c > 'F') throw InputError("--faces: expected some of the letters ABCDEF, got " + a.faces);
    o.fitFaces = a.faces;
    o.species = a.species;
    o.seed = a.seed;
    o.threads = a.threads;
    if (a.output.empty() && a.report.empty() && a.plot.empty())
        throw InputError("fit --block: expected an output: -o FIT.toml, --report FIT.json or --plot FIT.png");
    if (!a.output.empty()) requireExtension(a.output, ".toml", "-o", "the fitted config");
    if (!a.report.empty()) requireExtension(a.report, ".json", "--report", "the fit's report");
    if (!a.plot.empty()) requireExtension(a.plot, ".png", "--plot", "a PNG picture of each face and its fit");
    for (const std::string* out : {&a.output, &a.report, &a.plot})
        if (!out->empty()) checkWritable(*out);
    const std::vector<BlockFace> faces = readBlockFaces(a.block);
    ProgressBar bar(!a.quiet && ProgressBar::stderrIsTerminal());
    o.reporter = &bar;
    const BlockFit fit = a.null ? fitBlockNull(faces, o) : fitBlock(faces, o);
    if (!a.output.empty())
        writeFileAtomic(a.output, "# fitted by xylo fit --block " + a.block + (a.null ? " (the null model)" : "") +
                                      " to faces " + a.faces + "\n" + fit.toml);
    if (!a.report.empty()) writeFileAtomic(a.report, blockFitJson(fit, faces));
    if (!a.plot.empty()) writeBlockFitPicture(a.plot, fit.config, withRingLines(faces, o.rings), a.threads);
    if (!a.quiet) {
        const BlockRingModel& m = fit.rings;
        char line[512];
        std::snprintf(line, sizeof line,
                      "fitted %s: pith through (%.1f, 0, %.1f) mm ± (%.2g, %.2g), tilted %.2f° toward x, %.2f° toward z; "
                      "%zu rings seen, %.3g mm wide on average; %.1f s",
                      a.block.c_str(), m.pithPoint.x, m.pithPoint.z, fit.pithSeMm[0], fit.pithSeMm[1],
                      std::atan(m.pithDir.x / m.pithDir.y) * 180 / kPi, std::atan(m.pithDir.z / m.pithDir.y) * 180 / kPi,
                      m.boundaryMm.size() - 1, m.meanWidthMm(), fit.seconds);
        std::cout << line << "\n";
        for (const FaceScore& sc : fit.scores) {
            std::snprintf(line, sizeof line, "  face %c%s: rings %.3g mm RMS (%.3g rings), colour ΔE %.3g", sc.face,
                          sc.fitted ? "" : " (predicted)", sc.rmsMm, sc.rmsRings, sc.deltaE);
            std::cout << line << "\n";
        }
        for (const std::string& n : fit.notes) std::cout << "  note: " << n << "\n";
    }
    return 0;
}

int runFit(const FitArgs& a) {
    quietCeres();
    if (!a.block.empty()) return runBlockFit(a);
    if (!a.sizeMm.empty() || !a.report.empty() || a.null || a.rings != "auto" || a.faces != "ABCDEF")
        throw InputError("fit: --size-mm, --report, --rings, --faces and --null go with --block DIR");
    if (a.profile.empty() == a.image.empty())
        throw InputError("fit: expected a profile CSV or --image FACE.(png|exr), not both and not neither");
    if (!a.profile.empty() &&
        (a.pixelMm || !a.axis.empty() || !a.channel.empty() || !a.face.empty() || a.smoothingPx || a.bandPx))
        throw InputError("fit: --pixel-mm, --axis, --face, --channel, --smoothing-px and --band-px describe an "
                         "--image, not a profile CSV");
    if (!a.image.empty() && a.ringWidth)
        throw InputError("fit: --ring-width turns a CSV's r_mm column into growth times; an --image has none");
    const auto model = fitModelFromName(a.model);
    if (!model) throw InputError("--model: expected spiral, wavy, wavy+spiral, interlocked or auto, got " + a.model);
    if (!(a.outlierSigma > 0)) throw InputError("--outlier-sigma: expected a number > 0");
    if (!a.output.empty()) {
        requireExtension(a.output, ".toml", "-o", "the TOML fragment of the fitted grain");
        checkWritable(a.output);
    }
    if (!a.plot.empty()) {
        checkPlotPath(a.plot);
        checkWritable(a.plot);
    }
    if (!a.saveProfile.empty()) {
        if (a.image.empty()) throw InputError("fit: --save-profile writes the profile measured in an --image");
        requireExtension(a.saveProfile, ".csv", "--save-profile", "a profile CSV");
        checkWritable(a.saveProfile);
    }

    Profile profile;
    std::string method;
    FaceSurvey survey;
    bool surveyed = false;
    if (!a.profile.empty()) {
        profile = readProfileCsv(a.profile, a.ringWidth);
        method = "profile";
    } else {
        FaceImageOptions fo;
        fo.pixelMm = a.pixelMm;
        if (!a.axis.empty()) fo.axis = a.axis;
        if (!a.channel.empty()) fo.channel = a.channel;
        if (!a.face.empty()) fo.face = a.face;
        ProgressBar bar(!a.quiet && ProgressBar::stderrIsTerminal());
        fo.reporter = &bar;
        if (a.smoothingPx) fo.smoothingPx = *a.smoothingPx;
        if (a.bandPx) fo.rowBandPx = *a.bandPx;
        const FaceProfile face = profileFromImage(a.image, fo);
        profile = face.profile;
        method = face.face + " face, " + face.method;
        for (const std::string& w : face.warnings) std::cerr << "xylo: warning: " << w << "\n";
        survey = face.survey;
        surveyed = face.method != "dive.V";
    }
    FitOptions o;
    o.model = *model;
    const std::optional<FitLoss> loss = fitLossFromName(a.loss);
    if (!loss) throw InputError("--loss: expected huber, cauchy or none, got " + a.loss);
    o.loss = *loss;
    o.outlierSigma = a.outlierSigma;
    FitReport r = fitProfile(profile, o);
    if (surveyed && !survey.grainReadable()) {
        // A face that shows more than fibre streaks: no model is decisive from it.
        std::cerr << "xylo: warning: " << a.image << ": the face shows " << survey.shows()
                  << ": a slope fit reads those lines as grain (bands as wavy grain); the grain fitted is not "
                     "the fibres' alone\n";
        for (std::string& note : r.notes) {
            const size_t at = note.find("(a difference above ~10 is decisive");
            if (at != std::string::npos)
                note = note.substr(0, at) + "(not decisive: the face shows " + survey.shows() + ")";
        }
    }

    // Written once the fit stands and its fragment is one a config accepts (fitToToml refuses a
    // value out of a key's range): a refusal writes nothing.
    const std::string fragment = fitToToml(r, profile, a.image.empty() ? "" : method);
    if (!a.saveProfile.empty())
        writeProfileCsv(a.saveProfile, profile, "measured by xylo fit in " + a.image + " (" + method + ")");
    if (!a.output.empty()) writeFileAtomic(a.output, fragment);
    if (!a.plot.empty()) writeFitPlot(a.plot, fitPlot(r, profile, method));
    if (!a.quiet) {
        if (!a.image.empty())
            std::cout << "measured " << profile.points.size() << " bands of " << a.image << " (" << method << ")\n";
        if (surveyed) {
            char line[200];
            std::snprintf(line, sizeof line,
                          "  (fine detail %.0f %%; coarse lines leaning %.0f° from the axis, %.0f° from the fine streaks; "
                          "streaks over 45° %.0f %%; knot index %.2f)",
                          100 * survey.fineShare, survey.coarseLeanDeg, survey.crossDeg, 100 * survey.steepFraction,
                          survey.knotIndex);
            std::cout << "the face shows " << survey.shows() << "\n" << line << "\n";
        }
        for (const std::string& line : fitSummary(r)) std::cout << line << "\n";
    }
    return 0;
}

}  // namespace

Runner addFit(CLI::App& app) {
    auto* cmd = app.add_subcommand("fit", "Fit grain parameters to a measured profile or a face image (Ceres)");
    auto a = std::make_shared<FitArgs>();
    cmd->add_option("PROFILE", a->profile, "CSV: y_mm and angle_deg or offset_mm; optional t_years or r_mm, weight");
    cmd->add_option("--image", a->image, "a face image (.png, or an .exr from xylo slice) instead of a CSV");
    cmd->add_option("--model", a->model, "spiral | wavy | wavy+spiral | interlocked | auto (default: compared by AICc)");
    cmd->add_option("-o,--output", a->output, "the TOML fragment to write (merge it with xylo bake --patch)");
    cmd->add_option("--plot", a->plot, "draw points, fitted curve and residuals (.png or .svg)");
    cmd->add_option("--loss", a->loss, "robust loss: huber (default), cauchy or none");
    cmd->add_option("--outlier-sigma", a->outlierSigma, "reject residuals beyond this many robust σ (default 4)");
    cmd->add_option("--ring-width", a->ringWidth, "mm per year, to turn an r_mm column into growth times");
    cmd->add_option("--pixel-mm", a->pixelMm, "an image's pixel size (an EXR from xylo slice has it)");
    cmd->add_option("--axis", a->axis, "the tree axis in a PNG: up (default), right or degrees counter-clockwise from image right; a PNG's "
                    "slope is positive where the grain leans left as it rises (seen from the bark side)");
    cmd->add_option("--channel", a->channel,
                    "the EXR channel whose streaks are measured (default: vessel.V if the face has pores, else "
                    "reflectance.V; or luminance)");
    cmd->add_option("--face", a->face,
                    "a PNG's kind of face: tangential (default), rift or custom (radial needs an EXR's dive.V)");
    cmd->add_option("--smoothing-px", a->smoothingPx,
                    "an image's structure-tensor window: Gaussian σ in pixels (default 3)");
    cmd->add_option("--band-px", a->bandPx, "pixels along the tree axis averaged into one profile point (default 1)");
    cmd->add_option("--save-profile", a->saveProfile,
                    "also write the slope profile measured in the image as CSV (y_mm, angle_deg, weight)");
    cmd->add_option("--block", a->block, "a folder of a block's face photos (A_col.png … F_col.png, optional "
                    "A_arl-unet.png … ring maps, X_knot.png): fit a log to them");
    cmd->add_option("--size-mm", a->sizeMm, "--block: the block's edges, S (a cube) or W,H,D along its x, y, z (mm)");
    cmd->add_option("--report", a->report, "--block: the fit's report as JSON (pith, rings, each face's ring distance and ΔE)");
    cmd->add_option("--rings", a->rings, "--block: where the ring boundaries come from: auto (maps where there are), maps, detect");
    cmd->add_option("--faces", a->faces, "--block: the faces the fit uses (default ABCDEF); the others are predicted and scored");
    cmd->add_option("--species", a->species, "--block: the preset whose wood (vessels, rays, density) the fitted log has");
    cmd->add_option("--seed", a->seed, "--block: the fitted config's seed");
    cmd->add_option("--threads", a->threads, "--block: worker threads (default: all cores)");
    cmd->add_flag("--null", a->null, "--block: fit the null model instead (concentric even rings, pith along y)");
    cmd->add_flag("-q,--quiet", a->quiet, "no summary");
    return [a] { return runFit(*a); };
}

}  // namespace xylo::cli
