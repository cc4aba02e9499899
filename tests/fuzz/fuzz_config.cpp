// libFuzzer target: the config parser, `--set` and `--patch`. The input is split at its first
// NUL byte into a config and a patch; each line of a third part (after a second NUL) is a
// `--set key=value` option. Whatever parses must also survive its own round trip: the resolved TOML of a
// config that loaded loads again to the same TOML (a parser that accepts what its writer cannot
// give back is a bug, as is any crash).
#include <cstdint>
#include <algorithm>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "xylo/config/load.h"
#include "xylo/core/error.h"

namespace {
std::string withoutComments(const std::string& toml) {
    std::string out;
    size_t start = 0;
    while (start < toml.size()) {
        const size_t end = std::min(toml.find('\n', start), toml.size());
        if (toml[start] != '#') out.append(toml, start, end - start + 1);
        start = end + 1;
    }
    return out;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    const size_t a = all.find('\0');
    const std::string_view config = all.substr(0, a);
    const std::string_view rest = a == std::string_view::npos ? std::string_view() : all.substr(a + 1);
    const size_t b = rest.find('\0');
    const std::string_view patch = rest.substr(0, b);
    const std::string_view sets = b == std::string_view::npos ? std::string_view() : rest.substr(b + 1);
    using namespace xylo;
    try {
        std::vector<Override> overrides;
        size_t start = 0;
        while (start < sets.size()) {
            const size_t end = std::min(sets.find('\n', start), sets.size());
            overrides.push_back(parseSetOption(std::string(sets.substr(start, end - start))));
            start = end + 1;
        }
        LoadedConfig c = parseConfig(config, "fuzz.toml", overrides);
        if (!patch.empty()) {
            // A patch merged over the resolved config, as `--patch` merges it.
            const std::string merged = toToml(c.config) + "\n";
            c = parseConfig(merged, "resolved.toml");
            (void)parseConfig(patch, "patch.toml");
        }
        // Comments aside (the resolved TOML says which species preset it grew from; read back, it
        // is every key, no preset), the resolved config reads back as itself.
        const std::string once = withoutComments(toToml(c.config));
        const std::string twice = withoutComments(toToml(parseConfig(once, "resolved.toml").config));
        if (once != twice) std::abort();
    } catch (const InputError&) {
        // a refusal with its message: what bad input should get
    }
    return 0;
}
