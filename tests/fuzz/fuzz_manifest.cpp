// libFuzzer target: a plan's manifest (readManifest, what `xylo bake --manifest`, merge, info,
// verify and slice read). A manifest reads into a plan whose shards lie in its box and tile it,
// or is refused with an InputError, never anything else.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "xylo/shard/shard.h"
#include "xylo/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string path =
        (std::filesystem::temp_directory_path() / ("xylo-fuzz-manifest-" + std::to_string(getpid()))).string() + ".json";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    try {
        const xylo::ShardPlan p = xylo::readManifest(path);
        uint64_t volume = 0;
        for (const xylo::Shard& s : p.shards) {
            if (s.box.empty() || !p.box.isInside(s.box)) std::abort();  // a shard outside its plan got through
            volume += s.box.volume();
        }
        if (p.shards.empty() || volume != p.box.volume()) std::abort();
    } catch (const xylo::InputError&) {
    }
    std::remove(path.c_str());
    return 0;
}
