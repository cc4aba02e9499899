// libFuzzer target: xylo's whole .vdb read path, as `xylo verify`, `info` and `slice` run it:
// the digest scan, then — for bytes that are not those xylo wrote — OpenVDB's reader in the
// helper's child process (this binary started as `__check-vdb`, as xylo is), and the verdict.
// Whatever the bytes: verifyVdb returns (no signal, no exception), a refusal says why, and
// readVdb agrees with the verdict — grids for a verified or unverifiable file, an InputError
// naming the file otherwise. The fuzzer's coverage is that of xylo's side (the children are
// separate processes); tests/cli/test_reliability.py damages real bakes for the reader itself.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "xylo/vdb/vdb_io.h"
#include "xylo/core/error.h"

// The helper's children run under ASan without an address-space limit (vdb_io.cpp): ASan's own
// cap on one allocation stands in for it (the inputs are at most 16 kB; a grid they hold needs
// far less, while a damaged count that asks for gigabytes would have the child fill them for
// seconds), and an allocation refused returns null (bad_alloc).
extern "C" const char* __asan_default_options() { return "max_allocation_size_mb=256:allocator_may_return_null=1"; }

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
    if (*argc >= 2 && std::string((*argv)[1]) == "__check-vdb") std::exit(xylo::runVdbCheckHelper());
    xylo::setVdbCheckExecutable(std::filesystem::read_symlink("/proc/self/exe").string());
    // Two reads per input (verifyVdb, readVdb), each of a file of at most 16 kB that a good reader
    // takes milliseconds over: 5 s each leaves the fuzzer's 70-s timeout for real hangs.
    xylo::setVdbCheckBaseSeconds(5);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string path = (std::filesystem::temp_directory_path() / ("xylo-fuzz-vdb-" + std::to_string(getpid()))).string() + ".vdb";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    using namespace xylo;
    const VdbCheck c = verifyVdb(path);
    const bool readable = c.verdict == VdbCheck::Verified || c.verdict == VdbCheck::Unverifiable;
    if (c.verdict != VdbCheck::Verified && c.message.empty()) std::abort();  // a refusal without a reason
    if (c.verdict == VdbCheck::Verified && c.contentHash.size() != 32) std::abort();
    try {
        const VdbContents contents = readVdb(path);
        if (!readable || contents.trust != c.verdict || contents.contentHash != c.contentHash) std::abort();
    } catch (const InputError& e) {
        if (readable || std::string(e.what()).find(path) == std::string::npos) std::abort();
    }
    std::remove(path.c_str());
    return 0;
}
