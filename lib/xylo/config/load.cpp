// Loading a config: the file, patches and overrides merged, the species preset beneath, and the
// reader that validates the merged document against the schema table (config/schema.h) into a
// LogConfig, with the rules that bind several keys.
#include "xylo/config/load.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "xylo/config/attributes.h"
#include "xylo/config/ring_series.h"
#include "xylo/config/schema.h"
#include "xylo/config/toml_reader.h"
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/option_name.h"

namespace xylo {

namespace {

#include "default_config.inc"  // defines kDefaultConfigText, generated from configs/default.toml
#include "species.inc"         // defines kEmbeddedSpecies, generated from configs/species/*.toml

toml::table parseText(std::string_view text, const std::string& sourceName) {
    try {
        return toml::parse(text, sourceName);
    } catch (const toml::parse_error& e) {
        const auto& b = e.source().begin;
        throw InputError(sourceName + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                         ": TOML syntax error: " + std::string(e.description()));
    }
}

toml::table parseFile(const std::string& path) {
    checkReadable(path);
    try {
        return toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        const auto& b = e.source().begin;
        throw InputError(path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                         ": TOML syntax error: " + std::string(e.description()));
    }
}

/// Merges `src` over `dst`: tables merge key by key, everything else replaces. Nodes are moved,
/// which keeps their source (file and line) for messages.
void mergeInto(toml::table& dst, toml::table&& src) {
    for (auto&& [key, node] : src) {
        toml::node* existing = dst.get(key);
        if (existing && existing->is_table() && node.is_table()) {
            mergeInto(*existing->as_table(), std::move(*node.as_table()));
        } else {
            dst.insert_or_assign(key, std::move(node));
        }
    }
}

bool isBareWord(const std::string& s) {
    return !s.empty() && std::isalpha(static_cast<unsigned char>(s[0])) && std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == ',' || c == '.';
    });
}

void applyOverride(toml::table& root, const Override& o) {
    if (o.key.empty() || o.key.front() == '.' || o.key.back() == '.' || o.key.find("..") != std::string::npos)
        throw InputError(o.label + ": expected key=value with a dotted key such as grain.wavy.amplitude");
    toml::table* table = &root;
    size_t start = 0;
    for (size_t dot; (dot = o.key.find('.', start)) != std::string::npos; start = dot + 1) {
        const std::string part = o.key.substr(start, dot - start);
        toml::node* next = table->get(part);
        if (!next) {
            table->insert(part, toml::table{});
            next = table->get(part);
        }
        if (!next->is_table())
            throw InputError(o.label + ": " + o.key.substr(0, dot) + " is a value, not a table");
        table = next->as_table();
    }
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + o.value, settingSource(o.label));
    } catch (const toml::parse_error&) {
        if (!isBareWord(o.value))
            throw InputError(o.label + ": expected a TOML value (a number, true or false, a \"string\" or an [array]), got " +
                             o.value);
        parsed = toml::parse("v = \"" + o.value + "\"", settingSource(o.label));
    }
    if (parsed.size() != 1 || !parsed.get("v"))
        throw InputError(o.label + ": expected a single TOML value, got " + o.value);
    table->insert_or_assign(o.key.substr(start), std::move(*parsed.get("v")));
}

/// The reader: each row of the schema table (config/schema.h) in its order, by its type and
/// range, or by its own code here where its rule binds other keys (`readByHand`); then, after the
/// row that completes them, the rules that bind several keys.
struct Schema {
    TomlReader& r;
    std::vector<std::string>& warnings;
    std::string baseDir;  ///< the config file's folder: files its keys name are relative to it
    /// What each choosing key chose, for the keys it gates: "vessels.kind" → "ring".
    std::map<std::string, std::string> chosen;

    using Step = void (Schema::*)(LogConfig&);

    LogConfig read() {
        // The rows read by their own code (the others of their group are read with them: the
        // measured rings' keys with rings.years, species before validation).
        static const std::map<std::string_view, Step> byHand = {
            {"xylo", &Schema::readVersion},
            {"seed", &Schema::readSeed},
            {"rings.years", &Schema::readRingCount},
            {"rings.sapwood_years", &Schema::readSapwood},
            {"vessels.kind", &Schema::readVesselKind},
            {"rays.length_years", &Schema::readRayLength},
            {"knots.placement", &Schema::readPlacement},
            {"knots.branch", &Schema::readBranches},
            {"bake.region_mm", &Schema::readRegion},
            {"bake.grids", &Schema::readGrids},
            {"block.size_mm", &Schema::readBlock},
            {"rings.deformation_mm", &Schema::readDeformation},
            {"rings.deformation_columns", &Schema::readNothing},
            {"rings.deformation_theta_deg", &Schema::readNothing},
            {"rings.deformation_y_mm", &Schema::readNothing},
            {"block.placement", &Schema::readNothing},
        };
        static const std::map<std::string_view, Step> rulesAfter = {
            {"rings.eccentricity_azimuth_deg", &Schema::checkEveryRingGrows},
            {"rings.transition", &Schema::checkTransition},
            {"elastic.scale_with_density", &Schema::checkCompliance},
            {"knots.bark_rgb", &Schema::checkBranchCount},
        };
        LogConfig c;
        for (const ConfigField& f : configFields()) {
            if (!f.readByHand) readField(f, c);
            else if (const auto it = byHand.find(f.key); it != byHand.end()) (this->*it->second)(c);
            if (const auto it = rulesAfter.find(f.key); it != rulesAfter.end()) (this->*it->second)(c);
        }
        return c;
    }

    static std::string toString(const toml::node& n) {
        std::ostringstream os;
        os << toml::toml_formatter{n};
        return os.str();
    }

    /// A row by its type and range; a companion or a gated key also by whether it is needed.
    void readField(const ConfigField& f, LogConfig& c) {
        const std::string key = f.key;
        const FieldBounds& b = f.bounds;
        const FieldMember& m = f.member;
        switch (f.type) {
            case FieldType::Number:
                if (f.companionOf) {
                    m.number(c) = companion(key, configField(f.companionOf).member.number(c) != 0, f.companionOf, b);
                } else {
                    m.number(c) = r.number(key, m.number(c), b.lo, b.hi, b.loOpen, b.hiOpen);
                }
                break;
            case FieldType::OptionalNumber: m.optionalNumber(c) = r.optionalNumber(key, b.lo, b.hi, b.loOpen, b.hiOpen); break;
            case FieldType::Integer:
                m.integer(c) = static_cast<int>(
                    r.integer(key, m.integer(c), static_cast<int64_t>(b.lo), static_cast<int64_t>(b.hi)));
                break;
            case FieldType::Boolean: m.boolean(c) = r.boolean(key, m.boolean(c)); break;
            case FieldType::OptionalBoolean:
                if (r.has(key)) m.optionalBoolean(c) = r.boolean(key, false);
                break;
            case FieldType::Rgb:
                if (auto v = r.numbers<3>(key, b.lo, b.hi)) m.rgb(c) = *v;
                break;
            default: throw std::logic_error("config schema: " + key + " needs its own reader");
        }
        if (f.gate.selector) checkGate(f, c);
    }

    /// A companion key: required (> lo) once `effectKey` is non-zero.
    double companion(const std::string& key, bool effectOn, const std::string& effectKey, const FieldBounds& b) {
        const auto v = r.optionalNumber(key, b.lo, b.hi, b.loOpen, b.hiOpen);
        if (effectOn && !v && !r.has(key))
            r.errorAt(effectKey, key, "required (a number > " + formatNumber(b.lo) + ") once " + effectKey + " is non-zero");
        return v.value_or(0.0);
    }

    /// A key gated by a choice: required where the choice uses it, a warning where another
    /// choice (not "none") does not.
    void checkGate(const ConfigField& f, const LogConfig& c) {
        const std::string& choice = chosen[f.gate.selector];
        const std::string because = std::string(f.gate.selector) + " = \"" + choice + "\"";
        const bool used = !f.applies || f.applies(c);
        if (used && f.gate.required && !r.has(f.key))
            r.errorAt(f.gate.selector, f.key, std::string("required (a number ") + (f.bounds.loOpen ? "> " : ">= ") +
                                                  formatNumber(f.bounds.lo) + ") with " + because);
        if (!used && f.gate.warnUnused && choice != "none" && r.has(f.key))
            warnings.push_back(std::string(f.key) + " has no effect with " + because);
    }

    void readVersion(LogConfig&) {
        if (const toml::node* v = r.find("xylo")) {
            if (!(v->as_integer() && v->as_integer()->get() == kSchemaVersion))
                r.error("xylo", "expected the schema version " + std::to_string(kSchemaVersion) + " (xylo = " +
                                    std::to_string(kSchemaVersion) + "), got " + toString(*v));
        } else {
            r.requireError("xylo", "missing: a config starts with xylo = " + std::to_string(kSchemaVersion) +
                                       " (the schema version)");
        }
    }

    void readSeed(LogConfig& c) {
        c.seed = static_cast<uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<int64_t>::max()));
    }

    /// A number the generic reader would read: by its row's range.
    double number(const char* key, double fallback) {
        const FieldBounds& b = configField(key).bounds;
        return r.number(key, fallback, b.lo, b.hi, b.loOpen, b.hiOpen);
    }

    /// Whether `key` was set by a species preset (not by the config, a patch or --set).
    bool fromSpecies(const std::string& key) {
        const toml::node* n = r.find(key);
        return n && n->source().path && n->source().path->rfind("species ", 0) == 0;
    }

    /// A file a key names: relative to the config's own folder (or the working folder).
    std::string pathOf(const std::string& file) const {
        const std::filesystem::path f(file);
        return f.is_absolute() || baseDir.empty() ? file : (std::filesystem::path(baseDir) / f).string();
    }

    /// Measured rings: `series` (a .rwl or .csv file) or `widths_mm` inline.
    void readMeasuredRings(RingsParams& p) {
        const auto series = r.string("rings.series");
        const auto id = r.string("rings.series_id");
        const bool mean = id && isMeanSeriesId(*id);
        const int minCores = static_cast<int>(r.integer("rings.series_min_cores", 0, 1, 1000000));
        if (r.has("rings.series_min_cores") && !mean)
            r.error("rings.series_min_cores", "is for series_id = \"mean\" (the years at least that many cores cover)");
        const auto ewFile = r.string("rings.series_earlywood");
        const auto lwFile = r.string("rings.series_latewood");
        const FieldBounds& wb = configField("rings.widths_mm").bounds;
        const FieldBounds& fb = configField("rings.latewood_fractions").bounds;
        const FieldBounds& yb = configField("rings.first_year").bounds;
        const auto widths = r.numberList("rings.widths_mm", wb.lo, wb.hi, wb.loOpen);
        const auto fractions = r.numberList("rings.latewood_fractions", fb.lo, fb.hi, fb.loOpen);
        p.firstYear = static_cast<int>(r.integer("rings.first_year", 0, static_cast<int64_t>(yb.lo), static_cast<int64_t>(yb.hi)));
        p.seriesSource = r.string("rings.series_source").value_or("");
        for (const char* key : {"rings.series_id", "rings.series_earlywood", "rings.series_latewood"})
            if (!series && r.has(key)) r.error(key, "needs rings.series (the file of ring widths it refers to)");
        if (series && widths) r.error("rings.widths_mm", "give rings.series or rings.widths_mm, not both");
        if (fractions && !widths) r.error("rings.latewood_fractions", "needs rings.widths_mm (one fraction per ring)");
        if (ewFile.has_value() != lwFile.has_value())
            r.error(ewFile ? "rings.series_earlywood" : "rings.series_latewood",
                    "expected both rings.series_earlywood and rings.series_latewood (a pair of files)");
        if (series) {
            try {
                const RingWidthFile total = readRingWidths(pathOf(*series));
                std::optional<RingWidthFile> ew, lw;
                if (ewFile && lwFile) ew = readRingWidths(pathOf(*ewFile)), lw = readRingWidths(pathOf(*lwFile));
                const RingSeries s =
                    selectRingSeries(total, id.value_or(""), ew ? &*ew : nullptr, lw ? &*lw : nullptr, minCores);
                p.widthsMm = s.widthsMm;
                p.latewoodFractions = s.latewoodFractions;
                p.firstYear = s.firstYear;
                p.seriesSource = s.description;
                using Files = std::initializer_list<const RingWidthFile*>;
                for (const RingWidthFile* f : Files{&total, ew ? &*ew : nullptr, lw ? &*lw : nullptr})
                    if (f) warnings.insert(warnings.end(), f->warnings.begin(), f->warnings.end());
                warnings.insert(warnings.end(), s.warnings.begin(), s.warnings.end());
            } catch (const InputError& e) {
                r.error("rings.series", e.what());
            }
        } else if (widths) {
            p.widthsMm = *widths;
            if (fractions) {
                if (fractions->size() != widths->size())
                    r.error("rings.latewood_fractions", "expected one fraction per ring: " + std::to_string(widths->size()) +
                                                            ", got " + std::to_string(fractions->size()));
                p.latewoodFractions = *fractions;
            }
        }
    }

    /// rings.years and the keys that make the widths: the measured rings' count and mean, or the
    /// generated rings' keys (which measured rings leave without effect).
    void readRingCount(LogConfig& c) {
        RingsParams& p = c.rings;
        readMeasuredRings(p);
        if (!p.widthsMm.empty()) {
            const int n = static_cast<int>(p.widthsMm.size());
            if (r.has("rings.years") && r.integer("rings.years", n, 1, 100000) != n)
                r.error("rings.years", "the measured widths have " + std::to_string(n) + " rings; leave years out");
            p.years = n;
            double sum = 0;
            for (double w : p.widthsMm) sum += w;
            p.widthMm = sum / n;
            for (const char* key : {"rings.width_mm", "rings.width_jitter", "rings.juvenile", "rings.juvenile_years"})
                if (r.has(key)) {
                    warnings.push_back(std::string(key) + " has no effect with measured ring widths (" +
                                       (p.seriesSource.empty() ? std::string("rings.widths_mm") : p.seriesSource) + ")");
                }
            p.widthJitter = 0;
            p.juvenile = 0;
            p.juvenileYears = 0;
        } else {
            const FieldBounds& yb = configField("rings.years").bounds;
            p.years = static_cast<int>(r.integer("rings.years", p.years, static_cast<int64_t>(yb.lo), static_cast<int64_t>(yb.hi)));
            p.widthMm = number("rings.width_mm", p.widthMm);
            p.widthJitter = number("rings.width_jitter", p.widthJitter);
            p.juvenile = number("rings.juvenile", p.juvenile);
            p.juvenileYears = companion("rings.juvenile_years", p.juvenile != 0, "rings.juvenile",
                                        configField("rings.juvenile_years").bounds);
        }
    }

    void checkEveryRingGrows(LogConfig& c) {
        const RingsParams& p = c.rings;
        if (p.fluctuation + p.eccentricity >= 1)
            r.error(r.has("rings.eccentricity") ? "rings.eccentricity" : "rings.fluctuation",
                    "expected rings.fluctuation + rings.eccentricity < 1 (so that every ring grows), got " +
                        formatNumber(p.fluctuation) + " + " + formatNumber(p.eccentricity));
    }

    void checkTransition(LogConfig& c) {
        const RingsParams& p = c.rings;
        const double maxTransition = 2 * std::min(p.latewoodFraction, 1 - p.latewoodFraction);
        if (p.transition > maxTransition + 1e-12)
            r.error("rings.transition", "expected <= 2·min(latewood_fraction, 1 − latewood_fraction) = " +
                                            formatNumber(maxTransition) + ", got " + formatNumber(p.transition));
    }

    /// A species preset's sapwood (its typical number of sapwood rings) is capped at the log's
    /// rings: a young log is sapwood throughout. A config's own value must fit.
    void readSapwood(LogConfig& c) {
        RingsParams& p = c.rings;
        if (const toml::node* n = r.find("rings.sapwood_years"); n && n->as_integer() && fromSpecies("rings.sapwood_years"))
            p.sapwoodYears = static_cast<int>(std::clamp<int64_t>(n->as_integer()->get(), 0, p.years));
        else
            p.sapwoodYears =
                static_cast<int>(r.integer("rings.sapwood_years", std::min(p.sapwoodYears, p.years), 0, p.years));
    }

    void readVesselKind(LogConfig& c) {
        const std::string kind = r.choice("vessels.kind", vesselKindName(c.vessels.kind), {"none", "diffuse", "ring", "semi-ring"});
        c.vessels.kind = kind == "diffuse"   ? VesselKind::Diffuse
                       : kind == "ring"      ? VesselKind::Ring
                       : kind == "semi-ring" ? VesselKind::SemiRing
                                             : VesselKind::None;
        chosen["vessels.kind"] = kind;
    }

    /// A companion of the rays bounded by the log's rings: a preset's long rays in a young log
    /// are as long as the log's rings.
    void readRayLength(LogConfig& c) {
        if (fromSpecies("rays.length_years") && r.find("rays.length_years")->value<double>().value_or(0) > c.rings.years)
            c.rays.lengthYears = c.rings.years;
        else
            c.rays.lengthYears = companion("rays.length_years", c.raysOn(), "rays.density_per_mm2", {0, double(c.rings.years), true});
    }

    /// The normal block of the compliance matrix (1 = L, 2 = R, 3 = T) must be positive definite
    /// (the shear terms 1/G are, with G > 0): its leading minors positive.
    void checkCompliance(LogConfig& c) {
        const ElasticParams& p = c.elastic;
        const double s11 = 1 / p.eLMpa, s22 = 1 / p.eRMpa, s33 = 1 / p.eTMpa;
        const double s12 = -p.nuLR / p.eLMpa, s13 = -p.nuLT / p.eLMpa, s23 = -p.nuRT / p.eRMpa;
        const double minor2 = s11 * s22 - s12 * s12;
        const double det = s11 * (s22 * s33 - s23 * s23) - s12 * (s12 * s33 - s23 * s13) + s13 * (s12 * s23 - s22 * s13);
        if (!(minor2 > 0 && det > 0)) {
            const char* key = r.has("elastic.nu_rt") ? "elastic.nu_rt"
                            : r.has("elastic.nu_lt") ? "elastic.nu_lt"
                            : r.has("elastic.nu_lr") ? "elastic.nu_lr"
                                                     : "elastic.e_l_mpa";
            r.error(key, "expected elastic.e_l_mpa, e_r_mpa, e_t_mpa, nu_lr, nu_lt, nu_rt to give a positive-definite "
                         "orthotropic compliance matrix (e.g. nu_lr < sqrt(e_l_mpa / e_r_mpa) and 1 - nu_lr·nu_rl - "
                         "nu_rt·nu_tr - nu_lt·nu_tl - 2·nu_rl·nu_tr·nu_lt > 0), got E = " +
                             formatNumber(p.eLMpa) + ", " + formatNumber(p.eRMpa) + ", " + formatNumber(p.eTMpa) +
                             " MPa, nu = " + formatNumber(p.nuLR) + ", " + formatNumber(p.nuLT) + ", " +
                             formatNumber(p.nuRT));
        }
    }

    void readPlacement(LogConfig& c) {
        const std::string placement =
            r.choice("knots.placement", knotPlacementName(c.knots.placement), {"none", "whorls", "scattered"});
        c.knots.placement = placement == "whorls"    ? KnotPlacement::Whorls
                          : placement == "scattered" ? KnotPlacement::Scattered
                                                     : KnotPlacement::None;
        chosen["knots.placement"] = placement;
    }

    /// Placed branches are held in memory: a bound that no real log comes near.
    void checkBranchCount(LogConfig& c) {
        const KnotParams& p = c.knots;
        constexpr double kMaxBranches = 100000;
        const bool whorls = p.placement == KnotPlacement::Whorls, scattered = p.placement == KnotPlacement::Scattered;
        const double placed = whorls ? c.log.lengthMm / std::max(p.whorlSpacingMm, 1e-300) * p.perWhorl
                            : scattered ? c.log.lengthMm / 1000 * p.perM
                                        : 0;
        if (placed > kMaxBranches)
            r.error(whorls ? "knots.whorl_spacing_mm" : "knots.per_m",
                    "places about " + formatNumber(std::round(placed)) + " branches along a log of " +
                        formatNumber(c.log.lengthMm) + " mm; at most " + formatNumber(kMaxBranches) + " are allowed");
    }

    /// `[[knots.branch]]`: each with y_mm and azimuth_deg, the rest by the [knots] keys' ranges.
    void readBranches(LogConfig& c) {
        const toml::node* list = r.find("knots.branch");
        if (!list) return;
        const toml::array* array = list->as_array();
        if (!array || !array->is_array_of_tables()) {
            r.error("knots.branch", "expected branches as an array of tables, [[knots.branch]] with y_mm and azimuth_deg");
            return;
        }
        for (size_t i = 0; i < array->size(); ++i) {
            const std::string k = "knots.branch." + std::to_string(i) + ".";
            KnotBranchParams b;
            for (const char* key : {"y_mm", "azimuth_deg"})
                if (!r.has(k + key))
                    r.error("knots.branch", "branch " + std::to_string(i + 1) + " (of [[knots.branch]]): " + key +
                                                " required");
            b.yMm = r.number(k + "y_mm", 0, -1e6, 1e6);
            b.azimuthDeg = r.number(k + "azimuth_deg", 0, -1e6, 1e6);
            const std::pair<const char*, std::optional<double>*> optional[] = {
                {"rise", &b.rise}, {"slope", &b.slope}, {"twist", &b.twist}, {"radius_per_year_mm", &b.radiusPerYearMm},
                {"life_years", &b.lifeYears}, {"occlusion_years", &b.occlusionYears}, {"length_mm", &b.lengthMm}};
            for (const auto& [key, value] : optional) {
                const FieldBounds& kb = configField(std::string("knots.") + key).bounds;
                *value = r.optionalNumber(k + key, kb.lo, kb.hi, kb.loOpen, kb.hiOpen);
            }
            c.knots.branches.push_back(b);
        }
    }

    /// [block]: the size and the placement, both or neither; the placement a rigid map.
    void readBlock(LogConfig& c) {
        const auto size = r.numbers<3>("block.size_mm", 0, 1e5);
        const auto m = r.numbers<16>("block.placement", -1e7, 1e7);
        if (size && !((*size)[0] > 0 && (*size)[1] > 0 && (*size)[2] > 0)) {
            r.error("block.size_mm", "expected [W, H, D] in mm, each > 0");
            return;
        }
        if (size.has_value() != m.has_value()) {
            if (size) r.requireError("block.placement", "is required with block.size_mm (where the block lies in the log)");
            else r.error("block.placement", "needs block.size_mm (the block's size)");
            return;
        }
        if (!m) return;
        const auto& a = *m;
        // The rotation's rows orthonormal, its determinant +1, the last row 0 0 0 1.
        double worst = 0;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                double d = 0;
                for (int k = 0; k < 3; ++k) d += a[4 * i + k] * a[4 * j + k];
                worst = std::max(worst, std::fabs(d - (i == j ? 1.0 : 0.0)));
            }
        const double det = a[0] * (a[5] * a[10] - a[6] * a[9]) - a[1] * (a[4] * a[10] - a[6] * a[8]) +
                           a[2] * (a[4] * a[9] - a[5] * a[8]);
        if (!(worst < 1e-6) || !(det > 0) || a[12] != 0 || a[13] != 0 || a[14] != 0 || a[15] != 1) {
            r.error("block.placement", "expected a rigid map, row-major: a rotation (orthonormal rows, determinant "
                                       "+1) and a translation, last row 0, 0, 0, 1");
            return;
        }
        c.block.sizeMm = *size;
        c.block.placement = a;
    }
    void readNothing(LogConfig&) {}  ///< read with the row before it

    /// The layers' deformation: the controls, their columns, the θ and y spans, all or none.
    void readDeformation(LogConfig& c) {
        RingsParams& p = c.rings;
        const auto values = r.numberList("rings.deformation_mm", -1e5, 1e5);
        const bool any = r.has("rings.deformation_columns") || r.has("rings.deformation_theta_deg") ||
                         r.has("rings.deformation_y_mm");
        if (!values) {
            if (any) r.error(r.has("rings.deformation_columns") ? "rings.deformation_columns"
                             : r.has("rings.deformation_theta_deg") ? "rings.deformation_theta_deg" : "rings.deformation_y_mm",
                             "needs rings.deformation_mm (the deformation's control values)");
            return;
        }
        const int cols = static_cast<int>(r.integer("rings.deformation_columns", 0, 0, 10000));
        const auto theta = r.numbers<2>("rings.deformation_theta_deg", -180, 180);
        const auto y = r.numbers<2>("rings.deformation_y_mm", -1e7, 1e7);
        for (const char* key : {"rings.deformation_columns", "rings.deformation_theta_deg", "rings.deformation_y_mm"})
            if (!r.has(key)) r.requireError(key, "is required with rings.deformation_mm");
        if (!theta || !y || cols == 0) return;
        if (cols < 2 || values->size() % cols != 0 || values->size() / cols < 2) {
            r.error("rings.deformation_mm", "expected a whole number (at least 2) of rows of rings.deformation_columns = " +
                                                std::to_string(cols) + " values, got " + std::to_string(values->size()));
            return;
        }
        if (!((*theta)[0] < (*theta)[1])) r.error("rings.deformation_theta_deg", "expected [θ0, θ1] with θ0 < θ1");
        if (!((*y)[0] < (*y)[1])) r.error("rings.deformation_y_mm", "expected [y0, y1] with y0 < y1");
        p.deformationMm = *values;
        p.deformationColumns = cols;
        p.deformationThetaDeg = *theta;
        p.deformationYMm = *y;
    }

    void readRegion(LogConfig& c) {
        if (auto region = r.numbers<6>("bake.region_mm", -1e7, 1e7)) {
            const auto& a = *region;
            if (a[0] > a[3] || a[1] > a[4] || a[2] > a[5])
                r.error("bake.region_mm", "expected [x0, y0, z0, x1, y1, z1] with x0 <= x1, y0 <= y1, z0 <= z1");
            else
                c.bake.regionMm = a;
        }
    }

    void readGrids(LogConfig& c) {
        BakeParams& p = c.bake;
        std::optional<std::vector<std::string>> names;
        if (const toml::node* g = r.find("bake.grids"); g && g->is_string()) {
            // A single string is a comma-separated list (handy with --set bake.grids=age,density).
            names.emplace();
            std::stringstream ss(g->as_string()->get());
            for (std::string part; std::getline(ss, part, ',');)
                if (!part.empty()) names->push_back(part);
        } else {
            names = r.strings("bake.grids");
        }
        if (!names) return;
        for (const std::string& name : *names) {
            const Attribute* a = findAttribute(name);
            if (!a) {
                r.error("bake.grids", "unknown grid \"" + name + "\" (expected some of " + attributeNames() + ")");
                break;
            }
            if (std::find(p.grids.begin(), p.grids.end(), a) != p.grids.end()) {
                r.error("bake.grids", "grid \"" + name + "\" named twice");
                break;
            }
            if (!a->availableIn(c)) {
                r.error("bake.grids", "grid \"" + name + "\" needs " + a->requirement);
                break;
            }
            p.grids.push_back(a);
        }
        if (names->empty()) r.error("bake.grids", "expected at least one grid name (" + attributeNames() + ")");
    }
};

LoadedConfig validate(const toml::table& root, const std::string& sourceName, const std::string& baseDir = "") {
    LoadedConfig out;
    out.sourceName = sourceName;
    TomlReader reader(root, sourceName);
    Schema schema{reader, out.warnings, baseDir, {}};
    out.config = schema.read();
    reader.finish();
    return out;
}

}  // namespace

Override parseSetOption(const std::string& text) {
    const size_t eq = text.find('=');
    Override o;
    o.label = option("ConfigSources::overrides") + " " + text;
    if (eq == std::string::npos || eq == 0)
        throw InputError(o.label + ": expected key=value, e.g. " + option("ConfigSources::overrides") +
                         " grain.wavy.amplitude=0.1");
    o.key = text.substr(0, eq);
    o.value = text.substr(eq + 1);
    return o;
}

ConfigSources configSources(const std::string& path, const std::vector<std::string>& sets,
                            const std::vector<std::string>& patches, const std::string& species) {
    ConfigSources src;
    src.path = path;
    src.patches = patches;
    src.species = species;
    for (const std::string& s : sets) src.overrides.push_back(parseSetOption(s));
    return src;
}

std::string_view defaultConfigText() { return kDefaultConfigText; }

namespace {

/// The log `xylo … --species NAME` grows without a config: the default's log and bake, every
/// other key the species'.
constexpr const char* kSpeciesBaseText = "xylo = 1\nseed = 7\n[log]\nlength_mm = 200\n[rings]\nyears = 40\n"
                                         "[bake]\nvoxel_mm = 0.5\n";

const EmbeddedSpecies* findSpecies(const std::string& name) {
    for (const EmbeddedSpecies& s : kEmbeddedSpecies)
        if (name == s.name) return &s;
    return nullptr;
}

std::string unknownSpecies(const std::string& name) {
    std::string nearest, all;
    int best = 1 << 30;
    for (const EmbeddedSpecies& s : kEmbeddedSpecies) {
        const int d = editDistance(name, s.name);
        if (d < best) best = d, nearest = s.name;
        all += (all.empty() ? "" : ", ") + std::string(s.name);
    }
    return "no species \"" + name + "\"" + (best <= std::max<int>(3, static_cast<int>(name.size()) / 3)
                                               ? "; did you mean " + nearest + "?"
                                               : "") +
           " (xylo species lists them: " + all + ")";
}

/// The preset's keys, without its [species] table, as a TOML table whose nodes name the preset.
toml::table speciesTable(const EmbeddedSpecies& s) {
    toml::table t = parseText(s.text, std::string("species ") + s.name);
    t.erase("species");
    return t;
}

/// A config that names a species (its `species` key, or `--species`): the species' preset
/// beneath it, every key the config sets over the preset's.
toml::table withSpecies(toml::table&& root, const std::string& cliSpecies, std::string& speciesOut) {
    std::string name = cliSpecies;
    if (const toml::node* v = root.get("species")) {
        if (!v->as_string())
            throw InputError(describeSource(v->source()) + ": species: expected a species name (a string; xylo species "
                                                           "lists them)");
        if (name.empty()) name = v->as_string()->get();
        if (!findSpecies(v->as_string()->get()) && cliSpecies.empty())
            throw InputError(describeSource(v->source()) + ": species: " + unknownSpecies(name));
    }
    root.erase("species");
    if (name.empty()) return std::move(root);
    const EmbeddedSpecies* s = findSpecies(name);
    if (!s) throw InputError::forParameter("ConfigSources::species", unknownSpecies(name));
    toml::table merged = speciesTable(*s);
    mergeInto(merged, std::move(root));
    speciesOut = name;
    return merged;
}

}  // namespace

std::vector<SpeciesInfo> speciesList() {
    std::vector<SpeciesInfo> out;
    for (const EmbeddedSpecies& s : kEmbeddedSpecies) {
        const toml::table t = parseText(s.text, s.name);
        SpeciesInfo i;
        i.name = s.name;
        i.kind = t["species"]["kind"].value_or(std::string());
        i.description = t["species"]["description"].value_or(std::string());
        i.text = s.text;
        out.push_back(std::move(i));
    }
    return out;
}

LoadedConfig parseConfig(std::string_view text, const std::string& sourceName, const std::vector<Override>& overrides) {
    toml::table root = parseText(text, sourceName);
    for (const Override& o : overrides) applyOverride(root, o);
    std::string species;
    root = withSpecies(std::move(root), "", species);
    LoadedConfig out = validate(root, sourceName);
    out.config.species = species;
    return out;
}

LoadedConfig loadConfig(const ConfigSources& sources) {
    const std::string name = !sources.path.empty()    ? sources.path
                             : sources.species.empty() ? std::string("<default config>")
                                                       : "<" + sources.species + " on the default log>";
    toml::table root = sources.path.empty() ? parseText(sources.species.empty() ? std::string_view(kDefaultConfigText)
                                                                               : std::string_view(kSpeciesBaseText),
                                                        sources.species.empty() ? name : "<species base log>")
                                            : parseFile(sources.path);
    for (const std::string& patch : sources.patches) {
        toml::table fragment = parseFile(patch);
        if (const toml::node* v = fragment.get("xylo")) {
            if (!(v->as_integer() && v->as_integer()->get() == kSchemaVersion))
                throw InputError(describeSource(v->source()) + ": xylo: a patch for schema " +
                                 std::to_string(kSchemaVersion) + " cannot set another schema version");
        }
        mergeInto(root, std::move(fragment));
    }
    for (const Override& o : sources.overrides) applyOverride(root, o);
    std::string species;
    root = withSpecies(std::move(root), sources.species, species);
    LoadedConfig out =
        validate(root, name, sources.path.empty() ? "" : std::filesystem::path(sources.path).parent_path().string());
    out.config.species = species;
    return out;
}

}  // namespace xylo
