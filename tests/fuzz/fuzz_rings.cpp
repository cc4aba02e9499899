// libFuzzer target: the measured ring widths (Tucson .rwl and CSV) and the choice of a series
// from them. The input's first byte picks the format (even: Tucson, odd: CSV); the rest is the
// file. A file that reads must give a series or a refusal, never a crash.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "xylo/config/ring_series.h"
#include "xylo/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    static const std::string base = (std::filesystem::temp_directory_path() / ("xylo-fuzz-rings-" + std::to_string(getpid()))).string();
    const std::string path = base + ((data[0] & 1) ? ".csv" : ".rwl");
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
    using namespace xylo;
    try {
        const RingWidthFile file = readRingWidths(path);
        for (const std::string id : {"", "mean"}) {
            try {
                (void)selectRingSeries(file, id);
            } catch (const InputError&) {
            }
        }
        if (!file.cores.empty()) {
            try {
                (void)selectRingSeries(file, file.cores.back().id, &file, &file);
            } catch (const InputError&) {
            }
        }
    } catch (const InputError&) {
    }
    std::remove(path.c_str());
    return 0;
}
