// libFuzzer target: the image readers of `xylo fit --image` (PNG by libpng, OpenEXR) and the face
// profile they feed. The input's first byte picks the format (even: PNG, odd: EXR) and, in bit 1,
// whether --pixel-mm is given; the rest is the file. A file is read or refused with an
// InputError; an image that reads and is small (at most 256 × 256 pixels: the structure tensor
// of a large one would take the fuzzer's time, not test more of the readers) goes on through
// profileFromImage, which gives finite points or an InputError.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "xylo/core/error.h"
#include "xylo/fit/image_profile.h"
#include "xylo/image/exr.h"
#include "xylo/image/png.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    const bool exr = data[0] & 1;
    static const std::string base = (std::filesystem::temp_directory_path() / ("xylo-fuzz-image-" + std::to_string(getpid()))).string();
    const std::string path = base + (exr ? ".exr" : ".png");
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
    using namespace xylo;
    try {
        long pixels = 0;
        if (exr) {
            const ImageF image = readExr(path);
            pixels = long(image.width()) * image.height();
        } else {
            int w = 0, h = 0;
            const std::vector<uint8_t> rgb = readPng(path, w, h);
            if (rgb.size() != size_t(w) * size_t(h) * 3) std::abort();  // the reader's own promise
            pixels = long(w) * h;
        }
        if (pixels <= 256 * 256) {
            FaceImageOptions options;
            if (data[0] & 2) options.pixelMm = 0.1;
            const FaceProfile face = profileFromImage(path, options);
            for (const ProfilePoint& q : face.profile.points)
                if (!std::isfinite(q.yMm) || !std::isfinite(q.value) || !(q.weight >= 0)) std::abort();
        }
    } catch (const InputError&) {
    }
    std::remove(path.c_str());
    return 0;
}
