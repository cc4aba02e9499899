// Fit speed: unevenly sampled wavy + spiral slope profiles (noise 0.01, 2 % gross outliers) of
// 1,000, 10,000 and 100,000 points, written as CSV, read back and fitted as `xylo fit` does
// (--model wavy+spiral, and auto, which fits four models). Reports the median of several runs
// in ms, the 10,000-point fit as a fraction of the one-second budget, and the cost per
// point against the 1,000-point fit (how the work scales), all measured in this run.
//   fit_speed [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "xylo/fit/fit.h"
#include "xylo/fit/profile.h"

namespace {

/// G = 0.02 + 0.15 sin(2πy/23.7 + 0.6) over 0–500 mm (21 periods), uneven y.
std::string writeProfile(int n, uint64_t seed) {
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("xylo_fit_speed_" + std::to_string(getpid()) + "_" + std::to_string(n) + ".csv"))
                                 .string();
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> noise(0, 0.01);
    std::vector<double> ys(n);
    for (double& y : ys) y = 500 * u(rng);
    std::sort(ys.begin(), ys.end());
    std::ofstream out(path);
    out << "y_mm,angle_deg\n";
    char line[64];
    for (double y : ys) {
        double g = 0.02 + 0.15 * std::sin(6.283185307179586 * y / 23.7 + 0.6) + noise(rng);
        if (u(rng) < 0.02) g += (u(rng) < 0.5 ? -1 : 1) * (0.3 + 0.3 * u(rng));
        std::snprintf(line, sizeof line, "%.6f,%.6f\n", y, std::atan(g) * 57.29577951308232);
        out << line;
    }
    return path;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct Timing {
    double readMs, fitMs, autoMs;
    xylo::FitReport report;
};

Timing measure(const std::string& path, int repeats) {
    using clock = std::chrono::steady_clock;
    auto ms = [](clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };
    std::vector<double> read, fit, autoFit;
    Timing t{};
    for (int r = 0; r < repeats; ++r) {
        auto start = clock::now();
        const xylo::Profile p = xylo::readProfileCsv(path, std::nullopt);
        read.push_back(ms(clock::now() - start));
        xylo::FitOptions o;
        o.model = xylo::FitModel::WavySpiral;
        start = clock::now();
        t.report = xylo::fitProfile(p, o);
        fit.push_back(ms(clock::now() - start));
        start = clock::now();
        const xylo::FitReport a = xylo::fitProfile(p, xylo::FitOptions{});
        autoFit.push_back(ms(clock::now() - start));
        if (a.model != xylo::FitModel::WavySpiral) std::fprintf(stderr, "warning: auto chose %s\n", xylo::fitModelName(a.model));
    }
    t.readMs = median(read), t.fitMs = median(fit), t.autoMs = median(autoFit);
    return t;
}

}  // namespace

int main(int argc, char** argv) {
    const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
    const int repeats = quick ? 1 : 5;
    std::vector<int> sizes = {1000, 10000};
    if (!quick) sizes.push_back(100000);
    std::printf("%8s %9s %12s %10s %9s %9s\n", "points", "read ms", "wavy+spiral", "auto ms", "A", "L mm");
    double perPoint1k = 0, fit10k = 0, auto10k = 0, read10k = 0, perPoint10k = 0;
    for (int n : sizes) {
        const std::string path = writeProfile(n, 42);
        const Timing t = measure(path, repeats);
        std::filesystem::remove(path);
        std::printf("%8d %9.2f %9.2f ms %10.2f %9.5f %9.4f\n", n, t.readMs, t.fitMs, t.autoMs, t.report.a, t.report.l);
        if (n == 1000) perPoint1k = t.fitMs / n;
        if (n == 10000) fit10k = t.fitMs, auto10k = t.autoMs, read10k = t.readMs, perPoint10k = t.fitMs / n;
    }
    std::printf("10,000 points: read + fit %.0f ms = %.3f of the 1 s budget; read + auto (4 models) %.0f ms = %.3f\n",
                read10k + fit10k, (read10k + fit10k) / 1000, read10k + auto10k, (read10k + auto10k) / 1000);
    std::printf("cost per point, 10,000 vs 1,000 points: %.2f\n", perPoint10k / perPoint1k);
    return 0;
}
