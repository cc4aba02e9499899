// A fit's report: the names of its options, its predictions, its TOML fragment, summary and
// picture.
#include "xylo/fit/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "xylo/config/load.h"
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/vec.h"

namespace xylo {

const char* fitModelName(FitModel m) {
    switch (m) {
        case FitModel::Spiral: return "spiral";
        case FitModel::Wavy: return "wavy";
        case FitModel::WavySpiral: return "wavy+spiral";
        case FitModel::Interlocked: return "interlocked";
        case FitModel::Auto: return "auto";
    }
    return "?";
}

const char* fitLossName(FitLoss loss) {
    switch (loss) {
        case FitLoss::Huber: return "huber";
        case FitLoss::Cauchy: return "cauchy";
        case FitLoss::None: return "none";
    }
    return "?";
}

std::optional<FitLoss> fitLossFromName(const std::string& name) {
    for (FitLoss l : {FitLoss::Huber, FitLoss::Cauchy, FitLoss::None})
        if (name == fitLossName(l)) return l;
    return std::nullopt;
}

std::optional<FitModel> fitModelFromName(const std::string& name) {
    for (FitModel m : {FitModel::Spiral, FitModel::Wavy, FitModel::WavySpiral, FitModel::Interlocked, FitModel::Auto})
        if (name == fitModelName(m)) return m;
    return std::nullopt;
}

double FitReport::predict(double y, double t) const {
    if (kind == ProfileKind::Offset)
        return c + g1 * y + (a * l / kTwoPi) * (std::cos(phi) - std::cos(kTwoPi * y / l + phi));
    return g1 + g1PerYear * t + a * std::sin(kTwoPi * y / l + phi) + b * std::sin(kTwoPi * t / p + psi);
}

double FitReport::value(const std::string& key) const {
    for (const FitParameter& q : params)
        if (q.key == key) return q.value;
    return 0;
}

std::string fitToToml(const FitReport& r, const Profile& prof, const std::string& method) {
    // The fitted keys, and the grain terms the model held at zero: a bake of the patched config
    // has the measured grain, not the fit plus whatever the base config had.
    struct Entry {
        std::string key, value, comment;
    };
    std::vector<Entry> entries;
    auto number = [](double v) {
        std::string text = formatNumber(v);
        if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
        return text;
    };
    for (const FitParameter& p : r.params)
        entries.push_back({p.key, number(p.value),
                           "± " + (std::isfinite(p.stdError) ? formatNumber(p.stdError) : std::string("undetermined"))});
    const char* model = fitModelName(r.model);
    for (const char* key : {"grain.spiral", "grain.spiral_per_year", "grain.wavy.amplitude", "grain.interlocked.amplitude"})
        if (std::none_of(r.params.begin(), r.params.end(), [&](const FitParameter& p) { return p.key == key; }))
            entries.push_back({key, "0.0", std::string("held at zero by the ") + model + " model"});
    // Every value must be one a config accepts (e.g. |spiral| <= 5): check against the default.
    std::vector<Override> overrides;
    for (const Entry& e : entries) overrides.push_back({e.key, e.value, "xylo fit: " + e.key + " = " + e.value});
    try {
        parseConfig(defaultConfigText(), "<default>", overrides);
    } catch (const InputError& e) {
        throw InputError(prof.source + ": the fitted grain is outside what a log config accepts (" +
                         std::string(e.what()) + "): check the profile's units (mm, degrees) and sign");
    }
    std::ostringstream os;
    const std::string rms = formatSignificant(r.rms, 3);
    os << "# xylo fit of " << prof.source << (method.empty() ? "" : " (" + method + ")") << ": model " << model << ", "
       << r.used << " points used, " << r.outliers << " rejected as outliers, RMS residual " << rms << "\n";
    os << "# each value ± its standard error (Ceres' covariance, scaled by the residual variance";
    if (r.correlation >= kCorrelatedResiduals) os << ", widened for correlated residuals";
    os << ")\n";
    for (const std::string& n : r.notes) os << "# " << n << "\n";
    for (const char* table : {"grain", "grain.wavy", "grain.interlocked"}) {
        bool first = true;
        for (const Entry& e : entries) {
            const size_t dot = e.key.rfind('.');
            if (e.key.substr(0, dot) != table) continue;
            if (first) os << "\n[" << table << "]\n";
            first = false;
            os << e.key.substr(dot + 1) << " = " << e.value << "  # " << e.comment << "\n";
        }
    }
    return os.str();
}

std::vector<std::string> fitSummary(const FitReport& r) {
    std::vector<std::string> lines;
    lines.push_back(std::string("model ") + fitModelName(r.model) + ": " + std::to_string(r.used) + " points used, " +
                    std::to_string(r.outliers) + (r.outliers == 1 ? " outlier" : " outliers") + " rejected, RMS " +
                    formatSignificant(r.rms, 3));
    for (const FitParameter& p : r.params) {
        char buf[160];
        if (std::isfinite(p.stdError))
            std::snprintf(buf, sizeof buf, "%s = %.6g ± %.2g", p.key.c_str(), p.value, p.stdError);
        else
            std::snprintf(buf, sizeof buf, "%s = %.6g ± undetermined", p.key.c_str(), p.value);
        lines.push_back(buf);
    }
    for (const std::string& n : r.notes) lines.push_back(n);
    return lines;
}

FitPlot fitPlot(const FitReport& r, const Profile& profile, const std::string& method) {
    FitPlot p;
    const bool byTime = r.model == FitModel::Interlocked;
    p.title = "xylo fit: " + std::string(fitModelName(r.model)) + " (" +
              std::filesystem::path(profile.source).filename().string() + ", " + method + ")";
    p.xLabel = byTime ? "growth time t (years)" : "y (mm)";
    p.yLabel = r.kind == ProfileKind::Slope ? "grain slope G = tan(angle)" : "tangential offset (mm)";
    p.residualLabel = "residual";
    double lo = 1e300, hi = -1e300;
    for (size_t i = 0; i < profile.points.size(); ++i) {
        const ProfilePoint& q = profile.points[i];
        const double x = byTime ? q.tYears.value_or(0) : q.yMm;
        lo = std::min(lo, x), hi = std::max(hi, x);
        PlotSeries& s = r.inlier[i] ? p.points : p.outliers;
        s.x.push_back(x);
        s.y.push_back(q.value);
        if (r.inlier[i]) {
            p.residuals.x.push_back(x);
            p.residuals.y.push_back(q.value - r.predict(q.yMm, q.tYears.value_or(0)));
        }
    }
    // The model, densely: along y at the mean growth time, or along t.
    double tMean = 0;
    for (const ProfilePoint& q : profile.points) tMean += q.tYears.value_or(0);
    tMean /= profile.points.size();
    for (int k = 0; k <= 2000; ++k) {
        const double x = lo + (hi - lo) * k / 2000.0;
        p.curve.x.push_back(x);
        p.curve.y.push_back(byTime ? r.predict(0, x) : r.predict(x, tMean));
    }
    p.notes = fitSummary(r);
    return p;
}

}  // namespace xylo
