// The config schema: every key, its type, range and default, companion-key rules; merging
// patches and overrides; the resolved config as TOML.
// Over 800 lines because the schema is still written twice, as the reader and as toToml; one
// table of fields serving both (and docs/config.md) will take it well under.
#include "xylo/config/load.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "xylo/config/attributes.h"
#include "xylo/config/ring_series.h"
#include "xylo/config/toml_reader.h"
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"

namespace xylo {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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
        parsed = toml::parse("v = " + o.value, o.label);
    } catch (const toml::parse_error&) {
        if (!isBareWord(o.value))
            throw InputError(o.label + ": expected a TOML value (a number, true or false, a \"string\" or an [array]), got " +
                             o.value);
        parsed = toml::parse("v = \"" + o.value + "\"", o.label);
    }
    if (parsed.size() != 1 || !parsed.get("v"))
        throw InputError(o.label + ": expected a single TOML value, got " + o.value);
    table->insert_or_assign(o.key.substr(start), std::move(*parsed.get("v")));
}

struct Schema {
    TomlReader& r;
    std::vector<std::string>& warnings;
    std::string baseDir;  ///< the config file's folder: files its keys name are relative to it

    LogConfig read() {
        LogConfig c;
        if (const toml::node* v = r.find("xylo")) {
            if (!(v->as_integer() && v->as_integer()->get() == kSchemaVersion))
                r.error("xylo", "expected the schema version " + std::to_string(kSchemaVersion) + " (xylo = " +
                                    std::to_string(kSchemaVersion) + "), got " + toString(*v));
        } else {
            r.requireError("xylo", "missing: a config starts with xylo = " + std::to_string(kSchemaVersion) +
                                       " (the schema version)");
        }
        c.seed = static_cast<uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<int64_t>::max()));
        readLog(c.log);
        readRings(c.rings);
        readGrain(c.grain);
        readFiber(c.fiber);
        readVessels(c.vessels);
        readRays(c.rays, c.rings);
        readColor(c.color);
        readDensity(c.density);
        readElastic(c.elastic);
        readKnots(c.knots, c.log);
        readBake(c);
        return c;
    }

    static std::string toString(const toml::node& n) {
        std::ostringstream os;
        os << toml::toml_formatter{n};
        return os.str();
    }

    /// A companion key: required (> 0) once `effectKey` is non-zero.
    double companion(const std::string& key, bool effectOn, const std::string& effectKey, double lo = 0,
                     double hi = kInf) {
        const auto v = r.optionalNumber(key, lo, hi, true);
        if (effectOn && !v && !r.has(key))
            r.errorAt(effectKey, key, "required (a number > " + formatNumber(lo) + ") once " + effectKey + " is non-zero");
        return v.value_or(0.0);
    }

    void readLog(LogParams& p) {
        p.lengthMm = r.number("log.length_mm", p.lengthMm, 0, 1e6, true);
        p.radiusMm = r.optionalNumber("log.radius_mm", 0, 1e5, true);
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
        const auto widths = r.numberList("rings.widths_mm", 0, 1000, true);
        const auto fractions = r.numberList("rings.latewood_fractions", 0, 1);
        p.firstYear = static_cast<int>(r.integer("rings.first_year", 0, -100000, 100000));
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

    void readRings(RingsParams& p) {
        readMeasuredRings(p);
        const bool measured = !p.widthsMm.empty();
        if (measured) {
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
            p.years = static_cast<int>(r.integer("rings.years", p.years, 1, 5000));
            p.widthMm = r.number("rings.width_mm", p.widthMm, 0, 1000, true);
            p.widthJitter = r.number("rings.width_jitter", p.widthJitter, 0, 1, false, true);
            p.juvenile = r.number("rings.juvenile", p.juvenile, -1, 100, true);
            p.juvenileYears = companion("rings.juvenile_years", p.juvenile != 0, "rings.juvenile");
        }
        p.fluctuation = r.number("rings.fluctuation", p.fluctuation, 0, 1, false, true);
        p.fluctuationYears = companion("rings.fluctuation_years", p.fluctuation > 0, "rings.fluctuation");
        p.fluctuationHarmonics =
            static_cast<int>(r.integer("rings.fluctuation_harmonics", p.fluctuationHarmonics, 1, 32));
        p.eccentricity = r.number("rings.eccentricity", p.eccentricity, 0, 1, false, true);
        p.eccentricityAzimuthDeg = r.number("rings.eccentricity_azimuth_deg", p.eccentricityAzimuthDeg, -1e6, 1e6);
        if (p.fluctuation + p.eccentricity >= 1)
            r.error(r.has("rings.eccentricity") ? "rings.eccentricity" : "rings.fluctuation",
                    "expected rings.fluctuation + rings.eccentricity < 1 (so that every ring grows), got " +
                        formatNumber(p.fluctuation) + " + " + formatNumber(p.eccentricity));
        p.latewoodFraction = r.number("rings.latewood_fraction", p.latewoodFraction, 0, 1, true, true);
        p.transition = r.number("rings.transition", p.transition, 0, 1);
        const double maxTransition = 2 * std::min(p.latewoodFraction, 1 - p.latewoodFraction);
        if (p.transition > maxTransition + 1e-12)
            r.error("rings.transition", "expected <= 2·min(latewood_fraction, 1 − latewood_fraction) = " +
                                            formatNumber(maxTransition) + ", got " + formatNumber(p.transition));
        p.earlywoodReflectance = r.number("rings.earlywood_reflectance", p.earlywoodReflectance, 0, 1, true);
        p.latewoodReflectance = r.number("rings.latewood_reflectance", p.latewoodReflectance, 0, 1, true);
        p.taperMmPerM = r.number("rings.taper_mm_per_m", p.taperMmPerM, 0, 1000);
        // A species preset's sapwood (its typical number of sapwood rings) is capped at the log's
        // rings: a young log is sapwood throughout. A config's own value must fit.
        if (const toml::node* n = r.find("rings.sapwood_years"); n && n->as_integer() && fromSpecies("rings.sapwood_years"))
            p.sapwoodYears = static_cast<int>(std::clamp<int64_t>(n->as_integer()->get(), 0, p.years));
        else
            p.sapwoodYears =
                static_cast<int>(r.integer("rings.sapwood_years", std::min(p.sapwoodYears, p.years), 0, p.years));
        p.heartwoodTransitionYears =
            r.number("rings.heartwood_transition_years", p.heartwoodTransitionYears, 0, 1000);
    }

    void readGrain(GrainParams& p) {
        p.spiral = r.number("grain.spiral", p.spiral, -5, 5);
        p.spiralPerYear = r.number("grain.spiral_per_year", p.spiralPerYear, -1, 1);
        p.wavy.amplitude = r.number("grain.wavy.amplitude", p.wavy.amplitude, 0, 5);
        p.wavy.wavelengthMm = companion("grain.wavy.wavelength_mm", p.wavy.amplitude > 0, "grain.wavy.amplitude");
        p.wavy.phase = r.number("grain.wavy.phase", p.wavy.phase, -1e3, 1e3);
        p.interlocked.amplitude = r.number("grain.interlocked.amplitude", p.interlocked.amplitude, 0, 5);
        p.interlocked.periodYears = companion("grain.interlocked.period_years", p.interlocked.amplitude > 0,
                                              "grain.interlocked.amplitude");
        p.interlocked.phase = r.number("grain.interlocked.phase", p.interlocked.phase, -1e3, 1e3);
        p.noise.max = r.number("grain.noise.max", p.noise.max, 0, 5);
        p.noise.scaleMm = companion("grain.noise.scale_mm", p.noise.max > 0, "grain.noise.max");
        p.noise.octaves = static_cast<int>(r.integer("grain.noise.octaves", p.noise.octaves, 1, 8));
    }

    void readFiber(FiberParams& p) {
        p.shift = r.number("fiber.shift", p.shift, 0, 1);
        p.cellMm = companion("fiber.cell_mm", p.shift > 0, "fiber.shift");
        p.lengthMm = r.number("fiber.length_mm", p.lengthMm, 0, 1e6);
    }

    void readVessels(VesselParams& p) {
        const std::string kind = r.choice("vessels.kind", vesselKindName(p.kind), {"none", "diffuse", "ring", "semi-ring"});
        p.kind = kind == "diffuse" ? VesselKind::Diffuse
               : kind == "ring"    ? VesselKind::Ring
               : kind == "semi-ring" ? VesselKind::SemiRing
                                   : VesselKind::None;
        const bool on = p.kind != VesselKind::None;
        const bool diffuse = p.kind == VesselKind::Diffuse || p.kind == VesselKind::SemiRing;
        const bool ring = p.kind == VesselKind::Ring || p.kind == VesselKind::SemiRing;
        const std::string because = "vessels.kind = \"" + kind + "\"";
        auto needed = [&](const std::string& key, bool need, double hi) {
            const auto v = r.optionalNumber(key, 0, hi, true);
            if (need && !r.has(key)) r.errorAt("vessels.kind", key, "required (a number > 0) with " + because);
            if (!need && r.has(key) && on)
                warnings.push_back(key + " has no effect with " + because);
            return v.value_or(0.0);
        };
        p.radiusMm = needed("vessels.radius_mm", on, 100);
        p.densityPerMm2 = needed("vessels.density_per_mm2", diffuse, 1e6);
        p.perMm = needed("vessels.per_mm", ring, 1e4);
        p.radiusSdMm = r.number("vessels.radius_sd_mm", p.radiusSdMm, 0, 100);
        p.band = r.number("vessels.band", p.band, 0, 1);
        p.jitter = r.number("vessels.jitter", p.jitter, 0, 0.5);
        const bool semi = p.kind == VesselKind::SemiRing;
        p.latewoodRadiusMm = r.number("vessels.latewood_radius_mm", p.latewoodRadiusMm, 0, 100);
        p.latewoodDensityPerMm2 = r.number("vessels.latewood_density_per_mm2", p.latewoodDensityPerMm2, 0, 1e6);
        for (const char* key : {"vessels.latewood_radius_mm", "vessels.latewood_density_per_mm2"}) {
            if (semi && !r.has(key)) r.errorAt("vessels.kind", key, "required (a number >= 0) with " + because);
            if (!semi && on && r.has(key)) warnings.push_back(std::string(key) + " has no effect with " + because);
        }
        p.reflectance = r.number("vessels.reflectance", p.reflectance, 0, 1);
    }

    void readRays(RayParams& p, const RingsParams& rings) {
        p.densityPerMm2 = r.number("rays.density_per_mm2", p.densityPerMm2, 0, 1e4);
        const bool on = p.densityPerMm2 > 0;
        p.widthMm = companion("rays.width_mm", on, "rays.density_per_mm2", 0, 100);
        p.heightMm = companion("rays.height_mm", on, "rays.density_per_mm2", 0, 1e4);
        if (fromSpecies("rays.length_years") && r.find("rays.length_years")->value<double>().value_or(0) > rings.years)
            p.lengthYears = rings.years;  // a preset's long rays in a young log: as long as the log's rings
        else
            p.lengthYears = companion("rays.length_years", on, "rays.density_per_mm2", 0, rings.years);
        p.reflectance = r.number("rays.reflectance", p.reflectance, 0, 1);
    }

    void readColor(ColorParams& p) {
        if (auto v = r.numbers<3>("color.earlywood_rgb", 0, 1)) p.earlywoodRgb = *v;
        if (auto v = r.numbers<3>("color.latewood_rgb", 0, 1)) p.latewoodRgb = *v;
        if (auto v = r.numbers<3>("color.heartwood_rgb", 0, 2)) p.heartwoodRgb = *v;
    }

    void readDensity(DensityParams& p) {
        p.earlywoodGcm3 = r.number("density.earlywood_g_cm3", p.earlywoodGcm3, 0, 2, true);
        p.latewoodGcm3 = r.number("density.latewood_g_cm3", p.latewoodGcm3, 0, 2, true);
    }

    void readElastic(ElasticParams& p) {
        p.eLMpa = r.number("elastic.e_l_mpa", p.eLMpa, 0, 1e6, true);
        p.eRMpa = r.number("elastic.e_r_mpa", p.eRMpa, 0, 1e6, true);
        p.eTMpa = r.number("elastic.e_t_mpa", p.eTMpa, 0, 1e6, true);
        p.gLRMpa = r.number("elastic.g_lr_mpa", p.gLRMpa, 0, 1e6, true);
        p.gLTMpa = r.number("elastic.g_lt_mpa", p.gLTMpa, 0, 1e6, true);
        p.gRTMpa = r.number("elastic.g_rt_mpa", p.gRTMpa, 0, 1e6, true);
        p.nuLR = r.number("elastic.nu_lr", p.nuLR, 0, 1, true, true);
        p.nuLT = r.number("elastic.nu_lt", p.nuLT, 0, 1, true, true);
        p.nuRT = r.number("elastic.nu_rt", p.nuRT, 0, 1, true, true);
        p.scaleWithDensity = r.boolean("elastic.scale_with_density", p.scaleWithDensity);
        // The normal block of the compliance matrix (1 = L, 2 = R, 3 = T) must be positive
        // definite (the shear terms 1/G are, with G > 0): its leading minors positive.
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

    void readKnots(KnotParams& p, const LogParams& log) {
        const std::string placement =
            r.choice("knots.placement", knotPlacementName(p.placement), {"none", "whorls", "scattered"});
        p.placement = placement == "whorls"      ? KnotPlacement::Whorls
                    : placement == "scattered" ? KnotPlacement::Scattered
                                               : KnotPlacement::None;
        const bool whorls = p.placement == KnotPlacement::Whorls, scattered = p.placement == KnotPlacement::Scattered;
        const std::string because = "knots.placement = \"" + placement + "\"";
        auto needed = [&](const std::string& key, bool need, double hi) {
            const auto v = r.optionalNumber(key, 0, hi, true);
            if (need && !r.has(key)) r.errorAt("knots.placement", key, "required (a number > 0) with " + because);
            return v.value_or(0.0);
        };
        p.whorlSpacingMm = needed("knots.whorl_spacing_mm", whorls, 1e5);
        p.perWhorl = static_cast<int>(r.integer("knots.per_whorl", p.perWhorl, 1, 16));
        p.perM = needed("knots.per_m", scattered, 1000);
        p.heightJitterMm = r.number("knots.height_jitter_mm", p.heightJitterMm, 0, 1e4);
        p.azimuthJitterDeg = r.number("knots.azimuth_jitter_deg", p.azimuthJitterDeg, 0, 180);
        for (const char* key : {"knots.whorl_spacing_mm", "knots.per_whorl", "knots.azimuth_jitter_deg"})
            if (!whorls && scattered && r.has(key)) warnings.push_back(std::string(key) + " has no effect with " + because);
        if (whorls && r.has("knots.per_m")) warnings.push_back("knots.per_m has no effect with " + because);
        p.rise = r.number("knots.rise", p.rise, -100, 100);
        p.slope = r.number("knots.slope", p.slope, -10, 10);
        p.twist = r.number("knots.twist", p.twist, -10, 10);
        p.radiusPerYearMm = r.number("knots.radius_per_year_mm", p.radiusPerYearMm, 0, 100, true);
        p.lifeYears = r.number("knots.life_years", p.lifeYears, 0, 5000);
        p.occlusionYears = r.number("knots.occlusion_years", p.occlusionYears, 0, 5000);
        p.lengthMm = r.optionalNumber("knots.length_mm", 0, 1e6, true);
        p.vary = r.number("knots.vary", p.vary, 0, 0.9);
        p.barkMm = r.number("knots.bark_mm", p.barkMm, 0, 100);
        p.flowReach = r.number("knots.flow_reach", p.flowReach, 1, 20);
        // (At most 4: the smooth minimum lowers the growth time by up to a quarter of it, and the
        // vessel tables of a region keep a year beyond it: a shard and the whole bake then agree.)
        p.blendYears = r.number("knots.blend_years", p.blendYears, 0, 4);
        p.densityFactor = r.number("knots.density_factor", p.densityFactor, 0, 10, true);
        if (auto v = r.numbers<3>("knots.live_rgb", 0, 2)) p.liveRgb = *v;
        if (auto v = r.numbers<3>("knots.dead_rgb", 0, 2)) p.deadRgb = *v;
        if (auto v = r.numbers<3>("knots.bark_rgb", 0, 1)) p.barkRgb = *v;
        // Placed branches are held in memory: a bound that no real log comes near.
        constexpr double kMaxBranches = 100000;
        const double placed = whorls ? log.lengthMm / std::max(p.whorlSpacingMm, 1e-300) * p.perWhorl
                            : scattered ? log.lengthMm / 1000 * p.perM
                                        : 0;
        if (placed > kMaxBranches)
            r.error(whorls ? "knots.whorl_spacing_mm" : "knots.per_m",
                    "places about " + formatNumber(std::round(placed)) + " branches along a log of " +
                        formatNumber(log.lengthMm) + " mm; at most " + formatNumber(kMaxBranches) + " are allowed");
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
            b.rise = r.optionalNumber(k + "rise", -100, 100);
            b.slope = r.optionalNumber(k + "slope", -10, 10);
            b.twist = r.optionalNumber(k + "twist", -10, 10);
            b.radiusPerYearMm = r.optionalNumber(k + "radius_per_year_mm", 0, 100, true);
            b.lifeYears = r.optionalNumber(k + "life_years", 0, 5000);
            b.occlusionYears = r.optionalNumber(k + "occlusion_years", 0, 5000);
            b.lengthMm = r.optionalNumber(k + "length_mm", 0, 1e6, true);
            p.branches.push_back(b);
        }
    }

    void readBake(LogConfig& c) {
        BakeParams& p = c.bake;
        p.voxelMm = r.number("bake.voxel_mm", p.voxelMm, 0, 1e4, true);
        if (auto region = r.numbers<6>("bake.region_mm", -1e7, 1e7)) {
            const auto& a = *region;
            if (a[0] > a[3] || a[1] > a[4] || a[2] > a[5])
                r.error("bake.region_mm", "expected [x0, y0, z0, x1, y1, z1] with x0 <= x1, y0 <= y1, z0 <= z1");
            else
                p.regionMm = a;
        }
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
        if (names) {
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
        p.half = r.boolean("bake.half", p.half);
        p.samples = static_cast<int>(r.integer("bake.samples", p.samples, 1, 256));
    }
};

LoadedConfig validate(const toml::table& root, const std::string& sourceName, const std::string& baseDir = "") {
    LoadedConfig out;
    out.sourceName = sourceName;
    TomlReader reader(root, sourceName);
    Schema schema{reader, out.warnings, baseDir};
    out.config = schema.read();
    reader.finish();
    return out;
}

}  // namespace

Override parseSetOption(const std::string& text) {
    const size_t eq = text.find('=');
    Override o;
    o.label = "--set " + text;
    if (eq == std::string::npos || eq == 0)
        throw InputError(o.label + ": expected key=value, e.g. --set grain.wavy.amplitude=0.1");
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

namespace {

/// A small ordered TOML writer: sections in schema order, numbers in their shortest exact form.
class TomlWriter {
public:
    void comment(const std::string& text) { mOut << "# " << text << "\n"; }
    void section(const std::string& name) { mOut << (mOut.tellp() > 0 ? "\n" : "") << "[" << name << "]\n"; }
    /// An element of an array of tables: [[name]].
    void arraySection(const std::string& name) { mOut << "\n[[" << name << "]]\n"; }
    void number(const std::string& key, double v) { mOut << key << " = " << floatText(v) << "\n"; }
    void integer(const std::string& key, int64_t v) { mOut << key << " = " << v << "\n"; }
    void boolean(const std::string& key, bool v) { mOut << key << " = " << (v ? "true" : "false") << "\n"; }
    void string(const std::string& key, const std::string& v) {
        mOut << key << " = \"";
        for (char c : v) mOut << (c == '"' || c == '\\' ? "\\" : "") << c;
        mOut << "\"\n";
    }
    template <typename Container>
    void numbers(const std::string& key, const Container& values) {
        mOut << key << " = [";
        bool first = true;
        for (double v : values) {
            mOut << (first ? "" : ", ") << floatText(v);
            first = false;
        }
        mOut << "]\n";
    }
    void strings(const std::string& key, const std::vector<std::string>& values) {
        mOut << key << " = [";
        for (size_t i = 0; i < values.size(); ++i) mOut << (i ? ", \"" : "\"") << values[i] << "\"";
        mOut << "]\n";
    }
    std::string str() const { return mOut.str(); }

private:
    /// Shortest text that reads back as v, always with a decimal point or exponent (a TOML float).
    static std::string floatText(double v) {
        std::string t = formatNumber(v);
        if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
        return t;
    }
    std::ostringstream mOut;
};

/// [rings]: the measured widths inline, or the generated ones' keys.
void writeRings(TomlWriter& w, const RingsParams& r) {
    w.section("rings");
    w.integer("years", r.years);
    if (r.widthsMm.empty()) {
        w.number("width_mm", r.widthMm);
        w.number("width_jitter", r.widthJitter);
        w.number("juvenile", r.juvenile);
        // Companions are written only when their effect is on (a zero would fail validation).
        if (r.juvenile != 0) w.number("juvenile_years", r.juvenileYears);
    } else {  // measured rings inline: the resolved config needs no file to grow the same log
        w.numbers("widths_mm", r.widthsMm);
        if (!r.latewoodFractions.empty()) w.numbers("latewood_fractions", r.latewoodFractions);
        w.integer("first_year", r.firstYear);
        if (!r.seriesSource.empty()) w.string("series_source", r.seriesSource);
    }
    w.number("fluctuation", r.fluctuation);
    if (r.fluctuation > 0) w.number("fluctuation_years", r.fluctuationYears);
    w.integer("fluctuation_harmonics", r.fluctuationHarmonics);
    w.number("eccentricity", r.eccentricity);
    w.number("eccentricity_azimuth_deg", r.eccentricityAzimuthDeg);
    w.number("latewood_fraction", r.latewoodFraction);
    w.number("transition", r.transition);
    w.number("earlywood_reflectance", r.earlywoodReflectance);
    w.number("latewood_reflectance", r.latewoodReflectance);
    w.number("taper_mm_per_m", r.taperMmPerM);
    w.integer("sapwood_years", r.sapwoodYears);
    w.number("heartwood_transition_years", r.heartwoodTransitionYears);
}

/// [grain] and its [grain.wavy], [grain.interlocked], [grain.noise].
void writeGrain(TomlWriter& w, const GrainParams& g) {
    w.section("grain");
    w.number("spiral", g.spiral);
    w.number("spiral_per_year", g.spiralPerYear);
    w.section("grain.wavy");
    w.number("amplitude", g.wavy.amplitude);
    if (g.wavy.amplitude > 0) w.number("wavelength_mm", g.wavy.wavelengthMm);
    w.number("phase", g.wavy.phase);
    w.section("grain.interlocked");
    w.number("amplitude", g.interlocked.amplitude);
    if (g.interlocked.amplitude > 0) w.number("period_years", g.interlocked.periodYears);
    w.number("phase", g.interlocked.phase);
    w.section("grain.noise");
    w.number("max", g.noise.max);
    if (g.noise.max > 0) w.number("scale_mm", g.noise.scaleMm);
    w.integer("octaves", g.noise.octaves);
}

/// [vessels]: the keys of its kind.
void writeVessels(TomlWriter& w, const VesselParams& v) {
    w.section("vessels");
    w.string("kind", vesselKindName(v.kind));
    if (v.kind != VesselKind::None) {
        const bool diffuse = v.kind == VesselKind::Diffuse || v.kind == VesselKind::SemiRing;
        const bool ring = v.kind == VesselKind::Ring || v.kind == VesselKind::SemiRing;
        w.number("radius_mm", v.radiusMm);
        w.number("radius_sd_mm", v.radiusSdMm);
        if (diffuse) w.number("density_per_mm2", v.densityPerMm2);
        if (ring) {
            w.number("per_mm", v.perMm);
            w.number("band", v.band);
            w.number("jitter", v.jitter);
        }
        if (v.kind == VesselKind::SemiRing) {
            w.number("latewood_radius_mm", v.latewoodRadiusMm);
            w.number("latewood_density_per_mm2", v.latewoodDensityPerMm2);
        }
    }
    w.number("reflectance", v.reflectance);
}

/// [knots] and its [[knots.branch]] tables.
void writeKnots(TomlWriter& w, const KnotParams& k) {
    w.section("knots");
    w.string("placement", knotPlacementName(k.placement));
    if (k.placement == KnotPlacement::Whorls) {
        w.number("whorl_spacing_mm", k.whorlSpacingMm);
        w.integer("per_whorl", k.perWhorl);
        w.number("azimuth_jitter_deg", k.azimuthJitterDeg);
    }
    if (k.placement == KnotPlacement::Scattered) w.number("per_m", k.perM);
    w.number("height_jitter_mm", k.heightJitterMm);
    w.number("rise", k.rise);
    w.number("slope", k.slope);
    w.number("twist", k.twist);
    w.number("radius_per_year_mm", k.radiusPerYearMm);
    w.number("life_years", k.lifeYears);
    w.number("occlusion_years", k.occlusionYears);
    if (k.lengthMm) w.number("length_mm", *k.lengthMm);
    w.number("vary", k.vary);
    w.number("bark_mm", k.barkMm);
    w.number("flow_reach", k.flowReach);
    w.number("blend_years", k.blendYears);
    w.number("density_factor", k.densityFactor);
    w.numbers("live_rgb", k.liveRgb);
    w.numbers("dead_rgb", k.deadRgb);
    w.numbers("bark_rgb", k.barkRgb);
    for (const KnotBranchParams& b : k.branches) {
        w.arraySection("knots.branch");
        w.number("y_mm", b.yMm);
        w.number("azimuth_deg", b.azimuthDeg);
        const std::pair<const char*, const std::optional<double>*> optional[] = {
            {"rise", &b.rise}, {"slope", &b.slope}, {"twist", &b.twist}, {"radius_per_year_mm", &b.radiusPerYearMm},
            {"life_years", &b.lifeYears}, {"occlusion_years", &b.occlusionYears}, {"length_mm", &b.lengthMm}};
        for (const auto& [key, value] : optional)
            if (*value) w.number(key, **value);
    }
}

/// [bake]; the grids named, the default ones where the config names none.
void writeBake(TomlWriter& w, const LogConfig& c) {
    w.section("bake");
    w.number("voxel_mm", c.bake.voxelMm);
    if (c.bake.regionMm) w.numbers("region_mm", *c.bake.regionMm);
    std::vector<std::string> grids;
    for (const Attribute* a : c.bake.grids.empty() ? defaultAttributes(c) : c.bake.grids) grids.push_back(a->name);
    w.strings("grids", grids);
    w.boolean("half", c.bake.half);
    w.integer("samples", c.bake.samples);
}

}  // namespace

std::string toToml(const LogConfig& c) {
    TomlWriter w;
    if (!c.species.empty()) w.comment("grown from the species preset " + c.species + " (every key resolved below)");
    w.integer("xylo", kSchemaVersion);
    w.integer("seed", static_cast<int64_t>(c.seed));

    w.section("log");
    w.number("length_mm", c.log.lengthMm);
    if (c.log.radiusMm) w.number("radius_mm", *c.log.radiusMm);

    writeRings(w, c.rings);
    writeGrain(w, c.grain);
    w.section("fiber");
    w.number("shift", c.fiber.shift);
    if (c.fiber.shift > 0) w.number("cell_mm", c.fiber.cellMm);
    w.number("length_mm", c.fiber.lengthMm);

    writeVessels(w, c.vessels);

    w.section("rays");
    w.number("density_per_mm2", c.rays.densityPerMm2);
    if (c.raysOn()) {
        w.number("width_mm", c.rays.widthMm);
        w.number("height_mm", c.rays.heightMm);
        w.number("length_years", c.rays.lengthYears);
    }
    w.number("reflectance", c.rays.reflectance);

    w.section("color");
    w.numbers("earlywood_rgb", c.color.earlywoodRgb);
    w.numbers("latewood_rgb", c.color.latewoodRgb);
    w.numbers("heartwood_rgb", c.color.heartwoodRgb);

    w.section("density");
    w.number("earlywood_g_cm3", c.density.earlywoodGcm3);
    w.number("latewood_g_cm3", c.density.latewoodGcm3);

    // Written only when it differs from the defaults, so that the recorded config (xylo:config) of
    // every output made before [elastic] existed stays byte for byte the same.
    if (c.elastic != ElasticParams{}) {
        const ElasticParams& e = c.elastic;
        w.section("elastic");
        w.number("e_l_mpa", e.eLMpa);
        w.number("e_r_mpa", e.eRMpa);
        w.number("e_t_mpa", e.eTMpa);
        w.number("g_lr_mpa", e.gLRMpa);
        w.number("g_lt_mpa", e.gLTMpa);
        w.number("g_rt_mpa", e.gRTMpa);
        w.number("nu_lr", e.nuLR);
        w.number("nu_lt", e.nuLT);
        w.number("nu_rt", e.nuRT);
        w.boolean("scale_with_density", e.scaleWithDensity);
    }

    // Written only when knots are on, so that every knot-free config resolves to the text it
    // did before [knots] existed (their outputs' xylo:config and content hashes unchanged).
    if (c.knotsOn()) writeKnots(w, c.knots);
    writeBake(w, c);
    return w.str();
}

}  // namespace xylo
