// Reads typed values from a parsed TOML document, records every key it is asked for, and
// reports errors with the file, line and key: the machinery beneath the config schema.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "xylo/core/format.h"

namespace xylo {

/// Where a TOML node came from, as a prefix for messages: "oak.toml:12", or a setting's label
/// alone ("--set rings.years=3") for a text parsed with settingSource.
std::string describeSource(const toml::source_region& source);

/// The source path to parse a one-line setting's text with (a command-line override): its nodes
/// are then described by `label` alone, without the line that every such text has.
std::string settingSource(const std::string& label);

/// Levenshtein distance, for "did you mean" suggestions.
int editDistance(const std::string& a, const std::string& b);

class TomlReader {
public:
    /// @param root the merged document; @param fallbackSource names it when a node has no source
    TomlReader(const toml::table& root, std::string fallbackSource);

    /// The node at a dotted key path, or null. Marks the key as known.
    const toml::node* find(const std::string& key);
    bool has(const std::string& key) { return find(key) != nullptr; }

    /// A number (integers are accepted) in [lo, hi]; `loOpen`/`hiOpen` exclude the bound.
    double number(const std::string& key, double fallback, double lo, double hi, bool loOpen = false,
                  bool hiOpen = false);
    std::optional<double> optionalNumber(const std::string& key, double lo, double hi, bool loOpen = false,
                                         bool hiOpen = false);
    int64_t integer(const std::string& key, int64_t fallback, int64_t lo, int64_t hi);
    bool boolean(const std::string& key, bool fallback);
    std::string choice(const std::string& key, const std::string& fallback,
                       const std::vector<std::string>& allowed);
    /// An array of exactly N numbers, each in [lo, hi].
    template <size_t N>
    std::optional<std::array<double, N>> numbers(const std::string& key, double lo, double hi);
    std::optional<std::vector<std::string>> strings(const std::string& key);
    /// A string (any), or nullopt when absent or not a string (an error recorded then).
    std::optional<std::string> string(const std::string& key);
    /// An array of numbers of any length, each in [lo, hi] (open at `lo` when `loOpen`).
    std::optional<std::vector<double>> numberList(const std::string& key, double lo, double hi, bool loOpen = false);

    /// Records an error about `key` (the first one wins; reading goes on so every key is known).
    void error(const std::string& key, const std::string& message);
    /// Records an error about a key that need not be present: names the key, not a line.
    void requireError(const std::string& key, const std::string& message);
    /// Records an error about `key` located where `sourceKey` was set (a missing companion is
    /// reported at the file, line or --set that turned its effect on).
    void errorAt(const std::string& sourceKey, const std::string& key, const std::string& message);

    /// Throws InputError: unknown keys first (with the nearest known key), then the first error.
    void finish();

private:
    std::string where(const std::string& key) const;
    std::string got(const toml::node& node) const;
    void collectUnknown(const toml::table& table, const std::string& prefix,
                        std::vector<std::pair<int, std::string>>& out) const;

    const toml::table& mRoot;
    std::string mFallbackSource;
    std::set<std::string> mKnown;
    std::optional<std::string> mFirstError;
};

template <size_t N>
std::optional<std::array<double, N>> TomlReader::numbers(const std::string& key, double lo, double hi) {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    const toml::array* arr = node->as_array();
    std::array<double, N> out{};
    auto expected = [&] {
        return "expected an array of " + std::to_string(N) + " numbers" +
               (lo > -1e300 || hi < 1e300 ? " in [" + formatNumber(lo) + ", " + formatNumber(hi) + "]"
                                          : std::string());
    };
    if (!arr || arr->size() != N) {
        error(key, expected() + ", got " + got(*node));
        return std::nullopt;
    }
    for (size_t i = 0; i < N; ++i) {
        const toml::node& e = *arr->get(i);
        std::optional<double> v;
        if (auto f = e.as_floating_point()) v = f->get();
        if (auto n = e.as_integer()) v = static_cast<double>(n->get());
        if (!v || !(*v >= lo && *v <= hi)) {
            error(key, expected() + ", got " + got(*node));
            return std::nullopt;
        }
        out[i] = *v;
    }
    return out;
}

}  // namespace xylo
