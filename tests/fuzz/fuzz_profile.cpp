// libFuzzer target: the profile CSV of `xylo fit` (readProfileCsv). The input's first byte says
// whether a ring width is given (odd: 2 mm, so that r_mm columns read); the rest is the file. A
// file reads into finite points with positive weights and the lines they came from, or is
// refused with an InputError, never anything else.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "xylo/core/error.h"
#include "xylo/fit/profile.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    static const std::string path = (std::filesystem::temp_directory_path() / ("xylo-fuzz-profile-" + std::to_string(getpid()))).string() + ".csv";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
    const std::optional<double> ringWidth = (data[0] & 1) ? std::optional<double>(2.0) : std::nullopt;
    try {
        const xylo::Profile p = xylo::readProfileCsv(path, ringWidth);
        for (const xylo::ProfilePoint& q : p.points)
            if (!std::isfinite(q.yMm) || !std::isfinite(q.value) || !(q.weight > 0) || !std::isfinite(q.weight) ||
                q.line < 1 || (q.tYears && !std::isfinite(*q.tYears)))
                std::abort();  // a point the fit cannot use got through
    } catch (const xylo::InputError&) {
    }
    std::remove(path.c_str());
    return 0;
}
