// `xylo fit PROFILE.csv -o FIT.toml [--plot FIT.png]` and `xylo fit --image FACE.exr`: grain
// parameters fitted to measurements, written as config keys `xylo bake --patch` merges.
#include <iostream>

#include <glog/logging.h>

#include "args.h"
#include "commands.h"
#include "xylo/core/atomic_file.h"  // checkWritable
#include "xylo/core/error.h"
#include "progress_bar.h"
#include "xylo/fit/fit.h"
#include "xylo/fit/image_profile.h"
#include "xylo/plot/chart.h"
#include "xylo/fit/report.h"

namespace xylo::cli {

namespace {

struct FitArgs {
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

int runFit(const FitArgs& a) {
    quietCeres();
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
    }
    FitOptions o;
    o.model = *model;
    const std::optional<FitLoss> loss = fitLossFromName(a.loss);
    if (!loss) throw InputError("--loss: expected huber, cauchy or none, got " + a.loss);
    o.loss = *loss;
    o.outlierSigma = a.outlierSigma;
    const FitReport r = fitProfile(profile, o);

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
    cmd->add_flag("-q,--quiet", a->quiet, "no summary");
    return [a] { return runFit(*a); };
}

}  // namespace xylo::cli
