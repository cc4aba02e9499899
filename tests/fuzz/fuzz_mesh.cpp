// libFuzzer target: the mesh readers and the cleaner of `xylo cut` (readMeshParts: read, clean,
// check, and in bit 3 of the first byte, repair); the input's layout and the property checked are
// in mesh_case.h.
#include <cstdint>
#include <cstdlib>

#include <tbb/global_control.h>

#include "mesh_case.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // One thread: the level-set rebuild's parallel code covers what the scheduler gives each
    // thread, and scripts/fuzz.sh --ci's runs are to be the same every time.
    static const tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
    if (!xylo::fuzz::runMeshCase(data, size).empty()) std::abort();  // a part that cannot be cut got through
    return 0;
}
