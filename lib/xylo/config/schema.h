// The config schema as one table: every key of a log config with its type, range, the member it
// fills, when it applies (is written, is required), what effect it is a companion of, and its
// documentation. The reader (load.cpp), the writer (toToml), the equality of two configs and the
// key tables of docs/config.md all come from this table, so none can forget a key another knows.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "xylo/config/config.h"

namespace xylo {

class TomlWriter;

enum class FieldType {
    Number,          ///< a double; integers are accepted
    OptionalNumber,  ///< a double that may be unset (written only when set)
    Integer,         ///< an int
    Boolean,
    OptionalBoolean, ///< a bool that may be unset (each command's own default; written only when set)
    Rgb,             ///< an array of exactly 3 numbers
    NumberList,      ///< an array of numbers of any length
    Text,            ///< a string
    Other,           ///< read, written and compared by the row's own functions (kinds, lists of tables)
};

/// A closed or open interval; `hi` may be infinite.
struct FieldBounds {
    double lo = 0, hi = 0;
    bool loOpen = false, hiOpen = false;
};

/// The member a row fills: one accessor, of the row's type. An accessor only names a member.
struct FieldMember {
    double& (*number)(LogConfig&) = nullptr;
    std::optional<double>& (*optionalNumber)(LogConfig&) = nullptr;
    int& (*integer)(LogConfig&) = nullptr;
    bool& (*boolean)(LogConfig&) = nullptr;
    std::optional<bool>& (*optionalBoolean)(LogConfig&) = nullptr;
    Rgb& (*rgb)(LogConfig&) = nullptr;
    std::vector<double>& (*list)(LogConfig&) = nullptr;
    std::string& (*text)(LogConfig&) = nullptr;
};

/// A key whose presence depends on another key's choice (`vessels.kind`, `knots.placement`).
struct FieldGate {
    const char* selector = nullptr;  ///< the choosing key; null: not gated
    bool required = false;           ///< required when the choice uses it
    bool warnUnused = false;         ///< a warning when set but the (non-"none") choice does not use it
};

struct ConfigField {
    const char* key = "";  ///< dotted: "rings.width_mm"; its section is everything before the last dot
    FieldType type = FieldType::Other;
    FieldBounds bounds;
    FieldMember member;
    /// When the key applies: it is written, and (a companion, a gated key) required. Null: always.
    bool (*applies)(const LogConfig&) = nullptr;
    /// The effect key this one is a companion of: required (> bounds.lo) once that is non-zero,
    /// written only then.
    const char* companionOf = nullptr;
    FieldGate gate;
    /// The reader's own code reads it (load.cpp: its rule is more than a range and a default).
    bool readByHand = false;
    /// FieldType::Other: writes the key; and whether two configs agree on it.
    void (*write)(TomlWriter&, const LogConfig&) = nullptr;
    bool (*same)(const LogConfig&, const LogConfig&) = nullptr;
    // Documentation (docs/config.md's tables): the unit, then the default and range where they are
    // not the member's default and the bounds, the row's text, and which choices use it.
    const char* unit = "—";
    const char* defaultDoc = nullptr;
    const char* rangeDoc = nullptr;
    const char* typeDoc = nullptr;
    const char* doc = "";
    const char* usedByDoc = nullptr;

    std::string_view section() const;  ///< "rings", "grain.wavy", "" at the top level
    std::string_view name() const;     ///< the key within its section
};

/// Every key of schema 1, in the order the resolved config writes them (and the reader reads).
const std::vector<ConfigField>& configFields();

/// The row of a dotted key; throws std::logic_error for a key the table does not have.
const ConfigField& configField(std::string_view key);

/// The keys on which two configs differ, in table order (empty: a == b).
std::vector<std::string> configDifferences(const LogConfig& a, const LogConfig& b);

/// A small ordered TOML writer: sections in schema order, numbers in their shortest exact form.
class TomlWriter {
public:
    void comment(const std::string& text);
    /// [name], preceded by a blank line unless it is the first thing written.
    void section(const std::string& name);
    /// An element of an array of tables: [[name]].
    void arraySection(const std::string& name);
    void number(const std::string& key, double v);
    void integer(const std::string& key, int64_t v);
    void boolean(const std::string& key, bool v);
    void string(const std::string& key, const std::string& v);
    void numbers(const std::string& key, const double* values, size_t n);
    void strings(const std::string& key, const std::vector<std::string>& values);
    const std::string& str() const { return mOut; }

private:
    std::string mOut;
};

/// The markdown table of a section's keys for docs/config.md (key, type, unit, default, range,
/// [used by,] kind), generated from the rows.
std::string configKeyTable(std::string_view section);

/// The sections that have rows, in table order ("" is the top level).
std::vector<std::string> configSections();

}  // namespace xylo
