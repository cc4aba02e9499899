// The generic TOML reader: typed look-ups, source locations, unknown-key suggestions.
#include "xylo/config/toml_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "xylo/core/error.h"

namespace xylo {

namespace {
constexpr char kSettingTag = '\x1e';  // starts a setting's source path (settingSource)
}

std::string settingSource(const std::string& label) { return kSettingTag + label; }

std::string describeSource(const toml::source_region& source) {
    std::string path = source.path ? *source.path : std::string();
    if (!path.empty() && path[0] == kSettingTag) return path.substr(1);
    if (path.empty()) return std::string();
    if (source.begin.line > 0) path += ":" + std::to_string(source.begin.line);
    return path;
}

int editDistance(const std::string& a, const std::string& b) {
    std::vector<int> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
    for (size_t i = 1; i <= a.size(); ++i) {
        int diagonal = row[0];
        row[0] = static_cast<int>(i);
        for (size_t j = 1; j <= b.size(); ++j) {
            const int up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = up;
        }
    }
    return row[b.size()];
}

TomlReader::TomlReader(const toml::table& root, std::string fallbackSource)
    : mRoot(root), mFallbackSource(std::move(fallbackSource)) {}

namespace {
/// The child `part` of a table, or element `part` (a decimal index) of an array: an array of
/// tables' elements are addressed as knots.branch.0.y_mm.
const toml::node* child(const toml::node& node, const std::string& part) {
    if (const toml::table* table = node.as_table()) return table->get(part);
    const toml::array* array = node.as_array();
    if (!array || part.empty() || part.size() > 9 ||
        !std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; }))
        return nullptr;
    return array->get(static_cast<size_t>(std::stoul(part)));
}
}  // namespace

const toml::node* TomlReader::find(const std::string& key) {
    mKnown.insert(key);
    const toml::node* node = &mRoot;
    size_t start = 0;
    while (node) {
        const size_t dot = key.find('.', start);
        node = child(*node, key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    return node;
}

std::string TomlReader::where(const std::string& key) const {
    // Walk without marking: the source of the deepest node that exists.
    const toml::node* node = &mRoot;
    const toml::node* deepest = nullptr;
    size_t start = 0;
    while (node) {
        const size_t dot = key.find('.', start);
        node = child(*node, key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
        if (node) deepest = node;
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    std::string src = deepest ? describeSource(deepest->source()) : std::string();
    if (src.empty()) src = mFallbackSource;
    return src;
}

std::string TomlReader::got(const toml::node& node) const {
    std::ostringstream os;
    if (auto s = node.as_string()) {
        os << '"' << s->get() << '"';
    } else if (auto f = node.as_floating_point()) {
        os << formatNumber(f->get());
    } else if (node.is_table()) {
        os << "a table";
    } else if (node.is_array()) {
        os << toml::toml_formatter{*node.as_array(), toml::format_flags::none};
    } else {
        os << toml::toml_formatter{node};
    }
    return os.str();
}

void TomlReader::error(const std::string& key, const std::string& message) {
    if (mFirstError) return;
    mFirstError = where(key) + ": " + key + ": " + message;
}

void TomlReader::requireError(const std::string& key, const std::string& message) {
    if (mFirstError) return;
    mFirstError = mFallbackSource + ": " + key + ": " + message;
}

void TomlReader::errorAt(const std::string& sourceKey, const std::string& key, const std::string& message) {
    if (mFirstError) return;
    mFirstError = where(sourceKey) + ": " + key + ": " + message;
}

static std::string rangeText(double lo, double hi, bool loOpen, bool hiOpen) {
    const bool hasLo = lo > -1e300, hasHi = hi < 1e300;
    if (hasLo && hasHi)
        return std::string(loOpen ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) + (hiOpen ? ")" : "]");
    if (hasLo) return std::string(loOpen ? "> " : ">= ") + formatNumber(lo);
    if (hasHi) return std::string(hiOpen ? "< " : "<= ") + formatNumber(hi);
    return "";
}

std::optional<double> TomlReader::optionalNumber(const std::string& key, double lo, double hi, bool loOpen,
                                                 bool hiOpen) {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    std::optional<double> v;
    if (auto f = node->as_floating_point()) v = f->get();
    if (auto n = node->as_integer()) v = static_cast<double>(n->get());
    const std::string range = rangeText(lo, hi, loOpen, hiOpen);
    const bool interval = !range.empty() && (range[0] == '[' || range[0] == '(');
    const std::string expected = "expected a finite number" + (range.empty() ? "" : (interval ? " in " : " ") + range);
    if (!v || !std::isfinite(*v)) {
        error(key, expected + ", got " + got(*node));
        return std::nullopt;
    }
    const bool okLo = loOpen ? *v > lo : *v >= lo;
    const bool okHi = hiOpen ? *v < hi : *v <= hi;
    if (!okLo || !okHi) {
        error(key, expected + ", got " + got(*node));
        return std::nullopt;
    }
    return v;
}

double TomlReader::number(const std::string& key, double fallback, double lo, double hi, bool loOpen,
                          bool hiOpen) {
    return optionalNumber(key, lo, hi, loOpen, hiOpen).value_or(fallback);
}

int64_t TomlReader::integer(const std::string& key, int64_t fallback, int64_t lo, int64_t hi) {
    const toml::node* node = find(key);
    if (!node) return fallback;
    std::optional<int64_t> v;
    if (auto n = node->as_integer()) v = n->get();
    if (auto f = node->as_floating_point()) {
        // 3.0 is an integer to a user; 3.5 is not.
        if (std::isfinite(f->get()) && std::floor(f->get()) == f->get() && std::fabs(f->get()) < 9e15)
            v = static_cast<int64_t>(f->get());
    }
    const std::string expected = "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!v || *v < lo || *v > hi) {
        error(key, expected + ", got " + got(*node));
        return fallback;
    }
    return *v;
}

bool TomlReader::boolean(const std::string& key, bool fallback) {
    const toml::node* node = find(key);
    if (!node) return fallback;
    if (auto b = node->as_boolean()) return b->get();
    error(key, "expected true or false, got " + got(*node));
    return fallback;
}

std::string TomlReader::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& allowed) {
    const toml::node* node = find(key);
    if (!node) return fallback;
    std::string list;
    for (size_t i = 0; i < allowed.size(); ++i) list += (i ? " | \"" : "\"") + allowed[i] + "\"";
    const auto s = node->as_string();
    if (!s || std::find(allowed.begin(), allowed.end(), s->get()) == allowed.end()) {
        error(key, "expected one of " + list + ", got " + got(*node));
        return fallback;
    }
    return s->get();
}

std::optional<std::vector<std::string>> TomlReader::strings(const std::string& key) {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    const toml::array* arr = node->as_array();
    std::vector<std::string> out;
    bool ok = arr != nullptr;
    if (arr) {
        for (const toml::node& e : *arr) {
            if (auto s = e.as_string()) out.push_back(s->get());
            else ok = false;
        }
    }
    if (!ok) {
        error(key, "expected an array of strings, got " + got(*node));
        return std::nullopt;
    }
    return out;
}

std::optional<std::string> TomlReader::string(const std::string& key) {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    if (auto v = node->as_string()) return v->get();
    error(key, "expected a string, got " + got(*node));
    return std::nullopt;
}

std::optional<std::vector<double>> TomlReader::numberList(const std::string& key, double lo, double hi, bool loOpen) {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    const toml::array* arr = node->as_array();
    std::vector<double> out;
    bool ok = arr != nullptr && !arr->empty();
    if (arr) {
        for (const toml::node& e : *arr) {
            std::optional<double> v;
            if (auto f = e.as_floating_point()) v = f->get();
            if (auto n = e.as_integer()) v = static_cast<double>(n->get());
            if (!v || !(loOpen ? *v > lo : *v >= lo) || !(*v <= hi)) {
                ok = false;
                break;
            }
            out.push_back(*v);
        }
    }
    if (!ok) {
        error(key, "expected a non-empty array of numbers in " + std::string(loOpen ? "(" : "[") + formatNumber(lo) +
                       ", " + formatNumber(hi) + "], got " + got(*node));
        return std::nullopt;
    }
    return out;
}

void TomlReader::collectUnknown(const toml::table& table, const std::string& prefix,
                                std::vector<std::pair<int, std::string>>& out) const {
    for (const auto& [k, node] : table) {
        const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        // An array of tables whose elements' keys are known ([[knots.branch]]): each element's.
        if (const toml::array* array = node.as_array(); array && array->is_array_of_tables() &&
                                                        std::any_of(mKnown.begin(), mKnown.end(), [&](const std::string& known) {
                                                            return known.rfind(key + ".", 0) == 0;
                                                        })) {
            for (size_t i = 0; i < array->size(); ++i) {
                const std::string element = key + "." + std::to_string(i);
                if (std::any_of(mKnown.begin(), mKnown.end(),
                                [&](const std::string& known) { return known.rfind(element + ".", 0) == 0; }))
                    collectUnknown(*array->get(i)->as_table(), element, out);
            }
            continue;
        }
        if (mKnown.count(key)) continue;
        // A table is known when some known key lies beneath it.
        const bool isKnownTable =
            node.is_table() && std::any_of(mKnown.begin(), mKnown.end(),
                                           [&](const std::string& known) { return known.rfind(key + ".", 0) == 0; });
        if (isKnownTable) {
            collectUnknown(*node.as_table(), key, out);
            continue;
        }
        const bool isTableName = std::any_of(mKnown.begin(), mKnown.end(),
                                             [&](const std::string& known) { return known.rfind(key + ".", 0) == 0; });
        if (isTableName) {
            // A known section given as a value (rings = 5, or [[rings]]).
            std::string message = describeSource(node.source());
            if (message.empty()) message = mFallbackSource;
            out.emplace_back(node.source().begin.line,
                             message + ": " + key + ": expected a table [" + key + "], got " + got(node));
            continue;
        }
        std::string message = describeSource(node.source());
        if (message.empty()) message = mFallbackSource;
        message += ": " + key + ": unknown key";
        // Suggest the nearest known key: compare the whole path and the last component.
        const std::string leaf = std::string(k.str());
        std::string best;
        int bestDistance = 1 << 30;
        std::set<std::string> candidates = mKnown;  // keys and the tables that hold them
        for (const std::string& known : mKnown)
            for (size_t dot = known.find('.'); dot != std::string::npos; dot = known.find('.', dot + 1))
                candidates.insert(known.substr(0, dot));
        for (const std::string& known : candidates) {
            const std::string knownLeaf = known.substr(known.rfind('.') + 1);
            // A leaf of the key's own table is nearer than the same leaf of another table.
            const size_t kd = key.rfind('.'), nd = known.rfind('.');
            const bool sameTable = kd != std::string::npos && nd != std::string::npos && key.compare(0, kd, known, 0, nd) == 0 && kd == nd;
            const int d = std::min(editDistance(key, known), editDistance(leaf, knownLeaf) + (sameTable ? 1 : 2));
            if (d < bestDistance) { bestDistance = d; best = known; }
        }
        if (!best.empty() && bestDistance <= std::max<int>(3, static_cast<int>(leaf.size()) / 2))
            message += " (did you mean " + best + "?)";
        out.emplace_back(node.source().begin.line, message);
    }
}

void TomlReader::finish() {
    std::vector<std::pair<int, std::string>> unknown;
    collectUnknown(mRoot, "", unknown);
    if (!unknown.empty()) {
        std::stable_sort(unknown.begin(), unknown.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        std::string message = unknown.front().second;
        if (unknown.size() > 1) message += " (and " + std::to_string(unknown.size() - 1) + " more unknown keys)";
        throw InputError(message);
    }
    if (mFirstError) throw InputError(*mFirstError);
}

}  // namespace xylo
