// libFuzzer target: xylo's own part of the .vdb read path — the scan of a file's bytes for its
// digest record and the digest (the block reading, the record cut by a block's end or by the
// file's end) and the parsing of hashes. OpenVDB's parser itself is run by xylo only where a
// crash cannot take it down (vdb_io.h); tests/cli/test_reliability.py damages files for it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "xylo/vdb/vdb_hash.h"
#include "xylo/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string path = (std::filesystem::temp_directory_path() / ("xylo-fuzz-digest-" + std::to_string(getpid()))).string() + ".vdb";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    using namespace xylo;
    const DigestCheck c = checkFileDigest(path);
    if (c.status != DigestCheck::Absent && (c.stored.size() != 32 || c.computed.size() != 32)) std::abort();
    if (c.status == DigestCheck::Mismatch) {
        // Writing the digest in, then checking again, must match.
        writeFileDigest(path);
        if (checkFileDigest(path).status != DigestCheck::Match) std::abort();
    }
    const auto h = Hash128::parse(std::string(reinterpret_cast<const char*>(data), size < 40 ? size : 40));
    if (h && Hash128::parse(h->hex()) != h) std::abort();
    std::remove(path.c_str());
    return 0;
}
