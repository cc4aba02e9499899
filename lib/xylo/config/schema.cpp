// The table of the config's keys, and what is made from it alone: the resolved config as TOML
// (toToml), the equality of two configs and docs/config.md's key tables. The reader, which adds
// the rules that bind several keys, is load.cpp.
#include "xylo/config/schema.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "xylo/config/attributes.h"
#include "xylo/config/load.h"
#include "xylo/core/format.h"

namespace xylo {

std::string_view ConfigField::section() const {
    const std::string_view k(key);
    const size_t dot = k.rfind('.');
    return dot == std::string_view::npos ? std::string_view() : k.substr(0, dot);
}

std::string_view ConfigField::name() const {
    const std::string_view k(key);
    const size_t dot = k.rfind('.');
    return dot == std::string_view::npos ? k : k.substr(dot + 1);
}

namespace {

/// A double as the resolved config writes it: its shortest exact text, always a TOML float.
std::string tomlFloat(double v) {
    std::string t = formatNumber(v);
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
    return t;
}

}  // namespace

void TomlWriter::comment(const std::string& text) { mOut += "# " + text + "\n"; }
void TomlWriter::section(const std::string& name) { mOut += (mOut.empty() ? "[" : "\n[") + name + "]\n"; }
void TomlWriter::arraySection(const std::string& name) { mOut += "\n[[" + name + "]]\n"; }
void TomlWriter::number(const std::string& key, double v) { mOut += key + " = " + tomlFloat(v) + "\n"; }
void TomlWriter::integer(const std::string& key, int64_t v) { mOut += key + " = " + std::to_string(v) + "\n"; }
void TomlWriter::boolean(const std::string& key, bool v) { mOut += key + (v ? " = true\n" : " = false\n"); }

void TomlWriter::string(const std::string& key, const std::string& v) {
    mOut += key + " = \"";
    for (char c : v) {
        if (c == '"' || c == '\\') mOut += '\\';
        mOut += c;
    }
    mOut += "\"\n";
}

void TomlWriter::numbers(const std::string& key, const double* values, size_t n) {
    mOut += key + " = [";
    for (size_t i = 0; i < n; ++i) mOut += (i ? ", " : "") + tomlFloat(values[i]);
    mOut += "]\n";
}

void TomlWriter::strings(const std::string& key, const std::vector<std::string>& values) {
    mOut += key + " = [";
    for (size_t i = 0; i < values.size(); ++i) mOut += (i ? ", \"" : "\"") + values[i] + "\"";
    mOut += "]\n";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The accessor of a member: `MEMBER(rings.widthMm)`.
#define MEMBER(path) [](LogConfig& c) -> auto& { return c.path; }

/// A row under construction: the type's constructor, then the parts it has.
struct Row : ConfigField {
    Row(const char* k, FieldType t, FieldBounds b) : ConfigField() {
        key = k;
        ConfigField::type = t;
        bounds = b;
    }
    Row& when(bool (*f)(const LogConfig&)) { return applies = f, *this; }
    Row& companion(const char* effect) { return companionOf = effect, *this; }
    Row& gated(const char* selector, bool isRequired, bool warn) { return gate = {selector, isRequired, warn}, *this; }
    Row& byHand() { return readByHand = true, *this; }
    Row& io(void (*w)(TomlWriter&, const LogConfig&), bool (*s)(const LogConfig&, const LogConfig&)) {
        return write = w, same = s, *this;
    }
    Row& docs(const char* u, const char* text) { return unit = u, doc = text, *this; }
    Row& defaults(const char* text) { return defaultDoc = text, *this; }
    Row& range(const char* text) { return rangeDoc = text, *this; }
    Row& typed(const char* text) { return typeDoc = text, *this; }
    Row& usedBy(const char* text) { return usedByDoc = text, *this; }
};

/// A row of `type` whose member is `m`, held in the accessor slot of that type.
template <typename T>
Row row(const char* key, FieldType type, T& (*FieldMember::*slot)(LogConfig&), T& (*m)(LogConfig&), FieldBounds b) {
    Row r(key, type, b);
    r.member.*slot = m;
    return r;
}
Row number(const char* key, double& (*m)(LogConfig&), FieldBounds b) {
    return row(key, FieldType::Number, &FieldMember::number, m, b);
}
Row optionalNumber(const char* key, std::optional<double>& (*m)(LogConfig&), FieldBounds b) {
    return row(key, FieldType::OptionalNumber, &FieldMember::optionalNumber, m, b);
}
Row integer(const char* key, int& (*m)(LogConfig&), FieldBounds b) {
    return row(key, FieldType::Integer, &FieldMember::integer, m, b);
}
Row boolean(const char* key, bool& (*m)(LogConfig&)) { return row(key, FieldType::Boolean, &FieldMember::boolean, m, {}); }
Row optionalBoolean(const char* key, std::optional<bool>& (*m)(LogConfig&)) {
    return row(key, FieldType::OptionalBoolean, &FieldMember::optionalBoolean, m, {});
}
Row rgb(const char* key, Rgb& (*m)(LogConfig&), FieldBounds b) { return row(key, FieldType::Rgb, &FieldMember::rgb, m, b); }
Row list(const char* key, std::vector<double>& (*m)(LogConfig&), FieldBounds b) {
    return row(key, FieldType::NumberList, &FieldMember::list, m, b);
}
Row text(const char* key, std::string& (*m)(LogConfig&)) { return row(key, FieldType::Text, &FieldMember::text, m, {}); }
Row other(const char* key) { return Row(key, FieldType::Other, {}); }

/// A companion: required (a number > lo) once its effect is non-zero, written only then.
Row companionNumber(const char* key, double& (*m)(LogConfig&), const char* effect, double hi = kInf) {
    return number(key, m, {0, hi, true}).companion(effect).defaults("none");
}

bool deformedLayers(const LogConfig& c) { return c.rings.deformed(); }
void writeDeformationTheta(TomlWriter& w, const LogConfig& c) {
    if (c.rings.deformed()) w.numbers("deformation_theta_deg", c.rings.deformationThetaDeg.data(), 2);
}
bool sameDeformationTheta(const LogConfig& a, const LogConfig& b) {
    return a.rings.deformationThetaDeg == b.rings.deformationThetaDeg;
}
void writeDeformationY(TomlWriter& w, const LogConfig& c) {
    if (c.rings.deformed()) w.numbers("deformation_y_mm", c.rings.deformationYMm.data(), 2);
}
bool sameDeformationY(const LogConfig& a, const LogConfig& b) { return a.rings.deformationYMm == b.rings.deformationYMm; }

bool generatedRings(const LogConfig& c) { return c.rings.widthsMm.empty(); }
bool measuredRings(const LogConfig& c) { return !c.rings.widthsMm.empty(); }
bool vesselsOn(const LogConfig& c) { return c.vesselsOn(); }
bool diffuseVessels(const LogConfig& c) {
    return c.vessels.kind == VesselKind::Diffuse || c.vessels.kind == VesselKind::SemiRing;
}
bool ringVessels(const LogConfig& c) {
    return c.vessels.kind == VesselKind::Ring || c.vessels.kind == VesselKind::SemiRing;
}
bool semiRingVessels(const LogConfig& c) { return c.vessels.kind == VesselKind::SemiRing; }
bool raysOn(const LogConfig& c) { return c.raysOn(); }
bool knotsOn(const LogConfig& c) { return c.knotsOn(); }
bool whorls(const LogConfig& c) { return c.knots.placement == KnotPlacement::Whorls; }
bool scattered(const LogConfig& c) { return c.knots.placement == KnotPlacement::Scattered; }
bool sectionIsDefault(const LogConfig& c, std::string_view section);
/// [elastic] is written only when it differs from the defaults, so that the recorded config
/// (xylo:config) of every output made before it existed stays byte for byte the same.
bool elasticSet(const LogConfig& c) { return !sectionIsDefault(c, "elastic"); }

void writeSeed(TomlWriter& w, const LogConfig& c) { w.integer("seed", static_cast<int64_t>(c.seed)); }
bool sameSeed(const LogConfig& a, const LogConfig& b) { return a.seed == b.seed; }
void writeVesselKind(TomlWriter& w, const LogConfig& c) { w.string("kind", vesselKindName(c.vessels.kind)); }
bool sameVesselKind(const LogConfig& a, const LogConfig& b) { return a.vessels.kind == b.vessels.kind; }
void writePlacement(TomlWriter& w, const LogConfig& c) { w.string("placement", knotPlacementName(c.knots.placement)); }
bool samePlacement(const LogConfig& a, const LogConfig& b) { return a.knots.placement == b.knots.placement; }

void writeBranches(TomlWriter& w, const LogConfig& c) {
    for (const KnotBranchParams& b : c.knots.branches) {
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
bool sameBranches(const LogConfig& a, const LogConfig& b) { return a.knots.branches == b.knots.branches; }

void writeRegion(TomlWriter& w, const LogConfig& c) {
    if (c.bake.regionMm) w.numbers("region_mm", c.bake.regionMm->data(), 6);
}
bool sameRegion(const LogConfig& a, const LogConfig& b) { return a.bake.regionMm == b.bake.regionMm; }

/// The grids named, the default ones where the config names none.
void writeGrids(TomlWriter& w, const LogConfig& c) {
    std::vector<std::string> grids;
    for (const Attribute* a : c.bake.grids.empty() ? defaultAttributes(c) : c.bake.grids) grids.push_back(a->name);
    w.strings("grids", grids);
}
/// The grids a bake writes: none named is every grid whose effect is on, as toToml writes them.
bool sameGrids(const LogConfig& a, const LogConfig& b) {
    return (a.bake.grids.empty() ? defaultAttributes(a) : a.bake.grids) ==
           (b.bake.grids.empty() ? defaultAttributes(b) : b.bake.grids);
}

using Rows = std::vector<ConfigField>;

/// The rows of the top level and [log].
Rows topRows() {
    return {
        // Top level.
        integer("xylo", MEMBER(schema), {1, 1}).byHand().defaults("none: **required**")
            .range("exactly the integer `1` (not `1.0`)").docs("—", "the schema version"),
        other("seed").byHand().io(writeSeed, sameSeed).typed("integer").defaults("`1`").range("[0, 2⁶³ − 1]")
            .docs("—", "structural: every random draw is a hash of (seed, cell)"),
        // Where the keys came from, not a key of the log: written as a comment, not compared.
        other("species").byHand().typed("string").defaults("none").range("a name `xylo species` lists")
            .docs("—", "the preset (`configs/species/NAME.toml`) beneath this config: every key the config (or a "
                       "`--patch`, `--set`) sets wins; `--species NAME` overrides it"),

        number("log.length_mm", MEMBER(log.lengthMm), {0, 1e6, true})
            .docs("mm", "structural: the log spans y ∈ [0, length_mm]"),
        optionalNumber("log.radius_mm", MEMBER(log.radiusMm), {0, 1e5, true}).defaults("unset (no cap)")
            .docs("mm", "structural, optional: caps the radius the rings give: the log is cut to a cylinder of this "
                        "radius (a turned log) wherever the bark lies farther out; the cap does not taper")
    };
}

/// The rows of [rings].
Rows ringRows() {
    return {
        // [rings]: years reads the measured rings first (series … series_source), then the
        // generated rings' keys, which measured rings leave out.
        integer("rings.years", MEMBER(rings.years), {1, 5000}).byHand()
            .docs("years", "structural: rings from the pith to the bark"),
        number("rings.width_mm", MEMBER(rings.widthMm), {0, 1000, true}).byHand().when(generatedRings)
            .docs("mm/year", "structural: mean ring width"),
        number("rings.width_jitter", MEMBER(rings.widthJitter), {0, 1, false, true}).byHand().when(generatedRings)
            .docs("—", "effect: each year's width × (1 + width_jitter·u), u uniform in [−1, 1], hashed per year"),
        number("rings.juvenile", MEMBER(rings.juvenile), {-1, 100, true}).byHand().when(generatedRings)
            .docs("—", "effect: width × (1 + juvenile·exp(−t / juvenile_years)); < 0 narrows the inner rings; "
                       "companion `juvenile_years`"),
        companionNumber("rings.juvenile_years", MEMBER(rings.juvenileYears), "rings.juvenile").byHand()
            .when(generatedRings).docs("years", "companion of `juvenile` (required once it is ≠ 0): e-folding time"),
        other("rings.series").byHand().typed("string").defaults("none")
            .range("a `.rwl` (Tucson) or `.csv` file")
            .docs("path", "measured rings: every ring's width from a core of a tree-ring file, the pith at its first "
                          "year and the bark at its last (`years` is then their count; `width_mm`, `width_jitter`, "
                          "`juvenile` have no effect). Relative to the config's folder. See [Rings from a real "
                          "tree](../README.md#rings-from-a-real-tree)"),
        other("rings.series_id").byHand().typed("string").defaults("the first core")
            .range("a core ID of the file, or `\"mean\"`")
            .docs("—", "which core; `\"mean\"` is the site's chronology: the mean width of the cores measured each "
                       "year, over the longest run of years that at least `series_min_cores` cores cover (the "
                       "summary and `xylo info` say which years, how many cores a year and the radius)"),
        other("rings.series_min_cores").byHand().typed("integer")
            .defaults("half the most cores any year has, rounded up").range("≥ 1; with `series_id = \"mean\"`")
            .docs("cores", "the years the mean keeps: those at least this many cores cover (a core covers its first "
                           "to its last measured year). Where fewer do, the mean is of a few trees, or of one, at "
                           "ages no core measured together"),
        other("rings.series_earlywood").byHand().typed("string").defaults("none").range("a `.rwl` file")
            .docs("path", "earlywood widths, with `series_latewood` (the same core ID): each ring's latewood "
                          "fraction. Without the pair, cores ID`EW` and ID`LW` of `series` are used when the file "
                          "has them"),
        other("rings.series_latewood").byHand().typed("string").defaults("none").range("a `.rwl` file")
            .docs("path", "latewood widths, with `series_earlywood`"),
        list("rings.widths_mm", MEMBER(rings.widthsMm), {0, 1000, true}).byHand().when(measuredRings)
            .defaults("none")
            .docs("mm", "measured rings inline, pith to bark (what the resolved config writes for a series, so a "
                        "bake's `xylo:config` grows the same log without the file)"),
        list("rings.latewood_fractions", MEMBER(rings.latewoodFractions), {0, 1}).byHand()
            .when([](const LogConfig& c) { return measuredRings(c) && !c.rings.latewoodFractions.empty(); })
            .defaults("none").docs("fraction of the ring's width", "with `widths_mm`: each ring's latewood share of "
                                                                    "its width"),
        integer("rings.first_year", MEMBER(rings.firstYear), {-100000, 100000}).byHand().when(measuredRings)
            .docs("calendar year", "with `widths_mm`: the first ring's year (messages, `xylo info`)"),
        text("rings.series_source", MEMBER(rings.seriesSource)).byHand()
            .when([](const LogConfig& c) { return measuredRings(c) && !c.rings.seriesSource.empty(); })
            .defaults("none")
            .docs("—", "with `widths_mm`: where the widths came from (`xylo info` shows it as `xylo:rings`)"),
        list("rings.deformation_mm", MEMBER(rings.deformationMm), {-1e5, 1e5}).byHand().when(deformedLayers)
            .defaults("none: no deformation").range("each in [−1e5, 1e5]; a whole number of rows of `deformation_columns`")
            .docs("mm", "effect: the growth layers' smooth deformation D(θ, y): every layer lies D farther out "
                        "(docs/model.md \"Deformed layers\"); control values of a uniform cubic B-spline, row-major "
                        "(rows along y, `deformation_columns` values of θ each), at least 2 × 2; `xylo fit --block` "
                        "fits one"),
        integer("rings.deformation_columns", MEMBER(rings.deformationColumns), {2, 10000}).byHand().when(deformedLayers)
            .defaults("none: required with `deformation_mm`")
            .docs("—", "companion of `deformation_mm`: control values per row (along θ)"),
        other("rings.deformation_theta_deg").byHand().io(writeDeformationTheta, sameDeformationTheta)
            .typed("[2 numbers]").defaults("none: required with `deformation_mm`").range("θ0 < θ1, within (−180, 180]")
            .docs("degrees", "companion of `deformation_mm`: the θ the first and last columns lie at (from +x "
                             "toward +z); D is constant beyond"),
        other("rings.deformation_y_mm").byHand().io(writeDeformationY, sameDeformationY).typed("[2 numbers]")
            .defaults("none: required with `deformation_mm`").range("y0 < y1")
            .docs("mm", "companion of `deformation_mm`: the heights of the first and last rows; D is constant "
                        "beyond"),
        number("rings.fluctuation", MEMBER(rings.fluctuation), {0, 1, false, true})
            .docs("—", "effect: ε_max, bound of the direction-dependent growth (paper §4.4); companion "
                       "`fluctuation_years`"),
        companionNumber("rings.fluctuation_years", MEMBER(rings.fluctuationYears), "rings.fluctuation")
            .docs("years", "companion of `fluctuation` (required once it is > 0): correlation time in t"),
        integer("rings.fluctuation_harmonics", MEMBER(rings.fluctuationHarmonics), {1, 32})
            .docs("—", "option of `fluctuation`: angular harmonics (1/k spectrum)"),
        number("rings.eccentricity", MEMBER(rings.eccentricity), {0, 1, false, true}).range("[0, 1), and rule 3")
            .docs("—", "effect: ring width × (1 + e·cos(θ − θe)), wider rings toward θe (reaction wood); the pith "
                       "stays at x = z = 0"),
        number("rings.eccentricity_azimuth_deg", MEMBER(rings.eccentricityAzimuthDeg), {-1e6, 1e6})
            .docs("degrees", "option of `eccentricity`: θe, from +x toward +z"),
        number("rings.latewood_fraction", MEMBER(rings.latewoodFraction), {0, 1, true, true})
            .docs("fraction of a year", "structural"),
        number("rings.transition", MEMBER(rings.transition), {0, 1}).range("[0, 1], and rule 4")
            .docs("fraction of a year", "structural: width of the smooth earlywood → latewood step; 0 = a sharp "
                                        "step (the latewood → earlywood boundary is always abrupt)"),
        number("rings.earlywood_reflectance", MEMBER(rings.earlywoodReflectance), {0, 1, true})
            .docs("—", "structural"),
        number("rings.latewood_reflectance", MEMBER(rings.latewoodReflectance), {0, 1, true}).docs("—", "structural"),
        number("rings.taper_mm_per_m", MEMBER(rings.taperMmPerM), {0, 1000})
            .docs("mm/m", "effect: radius lost per metre of height, R − τ·y with τ = taper/1000"),
        integer("rings.sapwood_years", MEMBER(rings.sapwoodYears), {0, 5000}).byHand().defaults("`min(12, years)`")
            .range("[0, years]")
            .docs("years", "structural: outermost rings that are sapwood; 0 = all heartwood, `years` = none (a "
                           "species preset's value is capped at `years`: a young log is sapwood throughout)"),
        number("rings.heartwood_transition_years", MEMBER(rings.heartwoodTransitionYears), {0, 1000})
            .docs("years", "structural: width of the smooth heartwood/sapwood boundary at t = years − "
                           "sapwood_years; 0 = sharp")
    };
}

/// The rows of [grain], [grain.wavy], [grain.interlocked], [grain.noise] and [fiber].
Rows grainRows() {
    return {
        number("grain.spiral", MEMBER(grain.spiral), {-5, 5}).docs("— (slope)", "effect: g1, the spiral grain slope"),
        number("grain.spiral_per_year", MEMBER(grain.spiralPerYear), {-1, 1})
            .docs("1/year", "effect: linear change of the spiral slope with growth time"),
        number("grain.wavy.amplitude", MEMBER(grain.wavy.amplitude), {0, 5})
            .docs("— (slope)", "effect: A, the largest slope; companion `wavelength_mm`"),
        companionNumber("grain.wavy.wavelength_mm", MEMBER(grain.wavy.wavelengthMm), "grain.wavy.amplitude")
            .docs("mm", "companion (required once `amplitude > 0`): L, the period along y"),
        number("grain.wavy.phase", MEMBER(grain.wavy.phase), {-1e3, 1e3}).docs("rad", "option"),
        number("grain.interlocked.amplitude", MEMBER(grain.interlocked.amplitude), {0, 5})
            .docs("— (slope)", "effect: B, the largest slope of the spiral that reverses with growth time (ribbon "
                               "figure); companion `period_years`"),
        companionNumber("grain.interlocked.period_years", MEMBER(grain.interlocked.periodYears),
                        "grain.interlocked.amplitude")
            .docs("years", "companion (required once `amplitude > 0`): P"),
        number("grain.interlocked.phase", MEMBER(grain.interlocked.phase), {-1e3, 1e3}).docs("rad", "option"),
        number("grain.noise.max", MEMBER(grain.noise.max), {0, 5})
            .docs("— (slope)", "effect: Δg_max, the bound of the fractal fluctuation of the slope (paper: 0.02); "
                               "companion `scale_mm`"),
        companionNumber("grain.noise.scale_mm", MEMBER(grain.noise.scaleMm), "grain.noise.max")
            .docs("mm", "companion (required once `max > 0`): largest feature along y; along t it is `scale_mm / "
                        "rings.width_mm` years"),
        integer("grain.noise.octaves", MEMBER(grain.noise.octaves), {1, 8})
            .docs("—", "option: each octave half the size and amplitude of the one before"),

        number("fiber.shift", MEMBER(fiber.shift), {0, 1})
            .docs("reflectance", "effect (paper fig. 7: 0.4); companion `cell_mm`"),
        companionNumber("fiber.cell_mm", MEMBER(fiber.cellMm), "fiber.shift")
            .docs("mm", "companion (required once `shift > 0`): cell size on the end face"),
        number("fiber.length_mm", MEMBER(fiber.lengthMm), {0, 1e6})
            .docs("mm", "option of `shift`: fibre length along y, ends staggered per cell; 0 = the paper's infinite "
                        "fibres")
    };
}

/// The rows of [vessels] and [rays].
Rows vesselAndRayRows() {
    const char* kind = "vessels.kind";
    return {
        // [vessels]: `kind` chooses which keys apply.
        other("vessels.kind").byHand().io(writeVesselKind, sameVesselKind).typed("string").defaults("`\"none\"`")
            .range("`\"none\"`, `\"diffuse\"`, `\"ring\"`, `\"semi-ring\"`").usedBy("—")
            .docs("—", "effect: `\"none\"` = no vessels and no `vessel` grid"),
        number("vessels.radius_mm", MEMBER(vessels.radiusMm), {0, 100, true}).when(vesselsOn).gated(kind, true, true)
            .defaults("none").usedBy("all kinds")
            .docs("mm", "required with any kind but `\"none\"`: mean radius (ring rows; semi-ring: also the diffuse "
                        "radius at the start of the year)"),
        number("vessels.radius_sd_mm", MEMBER(vessels.radiusSdMm), {0, 100}).when(vesselsOn).usedBy("all kinds")
            .docs("mm", "option: spread of the radius"),
        number("vessels.density_per_mm2", MEMBER(vessels.densityPerMm2), {0, 1e6, true}).when(diffuseVessels)
            .gated(kind, true, true).defaults("none").usedBy("diffuse, semi-ring")
            .docs("1/mm²", "required with those kinds: vessels per mm² of end face (semi-ring: at the start of the "
                           "year); warning with `\"ring\"`"),
        number("vessels.per_mm", MEMBER(vessels.perMm), {0, 1e4, true}).when(ringVessels).gated(kind, true, true)
            .defaults("none").usedBy("ring, semi-ring")
            .docs("1/mm", "required with those kinds: vessels per mm of ring circumference, `round(per_mm·2π·R̄(j))` "
                          "on boundary j; warning with `\"diffuse\"`"),
        number("vessels.band", MEMBER(vessels.band), {0, 1}).when(ringVessels).usedBy("ring, semi-ring")
            .docs("fraction of a year", "option: the row spans t ∈ [j, j + band]"),
        number("vessels.jitter", MEMBER(vessels.jitter), {0, 0.5}).when(ringVessels).usedBy("ring, semi-ring")
            .docs("fraction of the spacing", "option: angular jitter of each vessel in the row"),
        number("vessels.latewood_radius_mm", MEMBER(vessels.latewoodRadiusMm), {0, 100}).when(semiRingVessels)
            .gated(kind, true, true).defaults("none").usedBy("semi-ring")
            .docs("mm", "required with `\"semi-ring\"`: diffuse radius at the end of the year (linear across the "
                        "year); warning with other kinds"),
        number("vessels.latewood_density_per_mm2", MEMBER(vessels.latewoodDensityPerMm2), {0, 1e6})
            .when(semiRingVessels).gated(kind, true, true).defaults("none").usedBy("semi-ring")
            .docs("1/mm²", "required with `\"semi-ring\"`: diffuse density at the end of the year; warning with "
                           "other kinds"),
        number("vessels.reflectance", MEMBER(vessels.reflectance), {0, 1}).usedBy("all kinds")
            .docs("—", "option: reflectance inside a vessel (a dark pore)"),

        number("rays.density_per_mm2", MEMBER(rays.densityPerMm2), {0, 1e4})
            .docs("1/mm²", "effect: rays crossing one mm² of a tangential face; companions `width_mm`, `height_mm`, "
                           "`length_years`"),
        companionNumber("rays.width_mm", MEMBER(rays.widthMm), "rays.density_per_mm2", 100)
            .docs("mm", "companion (required once rays are on): mean tangential width"),
        companionNumber("rays.height_mm", MEMBER(rays.heightMm), "rays.density_per_mm2", 1e4)
            .docs("mm", "companion: mean axial height"),
        // Bounded by the log's rings; a preset's longer rays are shortened to them.
        number("rays.length_years", MEMBER(rays.lengthYears), {0, kInf, true}).byHand().when(raysOn)
            .defaults("none").range("(0, rings.years]")
            .docs("years", "companion: radial extent in growth time (a species preset's longer rays are cut to "
                           "`rings.years`)"),
        number("rays.reflectance", MEMBER(rays.reflectance), {0, 1}).docs("—", "option: reflectance inside a ray")
    };
}

/// The rows of [color], [density] and [elastic].
Rows materialRows() {
    return {
        rgb("color.earlywood_rgb", MEMBER(color.earlywoodRgb), {0, 1}).docs("albedo", "structural"),
        rgb("color.latewood_rgb", MEMBER(color.latewoodRgb), {0, 1}).docs("albedo", "structural"),
        rgb("color.heartwood_rgb", MEMBER(color.heartwoodRgb), {0, 2})
            .docs("factor", "structural: **a per-channel multiplier** of the colour inside the heartwood, not an "
                            "albedo"),

        number("density.earlywood_g_cm3", MEMBER(density.earlywoodGcm3), {0, 2, true}).docs("g/cm³", "structural"),
        number("density.latewood_g_cm3", MEMBER(density.latewoodGcm3), {0, 2, true}).docs("g/cm³", "structural"),

        number("elastic.e_l_mpa", MEMBER(elastic.eLMpa), {0, 1e6, true}).when(elasticSet)
            .docs("MPa", "E_L, along the fibre"),
        number("elastic.e_r_mpa", MEMBER(elastic.eRMpa), {0, 1e6, true}).when(elasticSet)
            .docs("MPa", "E_R, normal to the growth layer"),
        number("elastic.e_t_mpa", MEMBER(elastic.eTMpa), {0, 1e6, true}).when(elasticSet)
            .docs("MPa", "E_T, tangential (T = L × R)"),
        number("elastic.g_lr_mpa", MEMBER(elastic.gLRMpa), {0, 1e6, true}).when(elasticSet)
            .docs("MPa", "G_LR, shear modulus"),
        number("elastic.g_lt_mpa", MEMBER(elastic.gLTMpa), {0, 1e6, true}).when(elasticSet)
            .docs("MPa", "G_LT, shear modulus"),
        number("elastic.g_rt_mpa", MEMBER(elastic.gRTMpa), {0, 1e6, true}).when(elasticSet)
            .docs("MPa", "G_RT, rolling shear modulus"),
        number("elastic.nu_lr", MEMBER(elastic.nuLR), {0, 1, true, true}).when(elasticSet)
            .docs("—", "ν_LR = −ε_R/ε_L under stress along L (CalculiX's ν12)"),
        number("elastic.nu_lt", MEMBER(elastic.nuLT), {0, 1, true, true}).when(elasticSet)
            .docs("—", "ν_LT (ν13)"),
        number("elastic.nu_rt", MEMBER(elastic.nuRT), {0, 1, true, true}).when(elasticSet).range("(0, 1), and rule 7")
            .docs("—", "ν_RT (ν23)"),
        boolean("elastic.scale_with_density", MEMBER(elastic.scaleWithDensity)).when(elasticSet)
            .docs("—", "every modulus × ρ/ρ̄: the element's density at its centroid over the config's mean "
                       "density (1 − f)·earlywood_g_cm3 + f·latewood_g_cm3, f the latewood fraction; Poisson "
                       "ratios kept")
    };
}

/// The rows of [knots].
Rows knotRows() {
    const char* placement = "knots.placement";
    return {
        // [knots]: written only when knots are on, so that every knot-free config resolves to the
        // text it did before [knots] existed (outputs' xylo:config and content hashes unchanged).
        other("knots.placement").byHand().when(knotsOn).io(writePlacement, samePlacement).typed("string")
            .defaults("`\"none\"`").range("`none`, `whorls`, `scattered`")
            .docs("—", "effect: `whorls` (softwoods: `per_whorl` branches every `whorl_spacing_mm`), `scattered` "
                       "(hardwoods: a Poisson process of `per_m` a metre, azimuths uniform); placed from the seed"),
        number("knots.whorl_spacing_mm", MEMBER(knots.whorlSpacingMm), {0, 1e5, true}).when(whorls)
            .gated(placement, true, true).defaults("none")
            .docs("mm", "companion (required with whorls): the height of an annual shoot"),
        integer("knots.per_whorl", MEMBER(knots.perWhorl), {1, 16}).when(whorls).gated(placement, false, true)
            .docs("—", "option (whorls): branches a whorl, azimuths evenly spread"),
        number("knots.azimuth_jitter_deg", MEMBER(knots.azimuthJitterDeg), {0, 180}).when(whorls)
            .gated(placement, false, true).docs("degrees", "option (whorls): each branch's azimuth varies by ± this"),
        number("knots.per_m", MEMBER(knots.perM), {0, 1000, true}).when(scattered).gated(placement, true, true)
            .defaults("none").docs("1/m", "companion (required with scattered): branches per metre of log"),
        number("knots.height_jitter_mm", MEMBER(knots.heightJitterMm), {0, 1e4}).when(knotsOn)
            .docs("mm", "option: each placed branch's height varies by ± this"),
        number("knots.rise", MEMBER(knots.rise), {-100, 100}).when(knotsOn)
            .docs("mm^½", "option: D, the steep rise near the pith"),
        number("knots.slope", MEMBER(knots.slope), {-10, 10}).when(knotsOn)
            .docs("—", "option: E, the axis' slope far from the pith (tan of its angle above the horizontal)"),
        number("knots.twist", MEMBER(knots.twist), {-10, 10}).when(knotsOn)
            .docs("radians", "option: G, the azimuth's turn with ln(1 + r / 1 mm)"),
        number("knots.radius_per_year_mm", MEMBER(knots.radiusPerYearMm), {0, 100, true}).when(knotsOn)
            .docs("mm/year", "option: the branch's radius growth per year of the stem's"),
        number("knots.life_years", MEMBER(knots.lifeYears), {0, 5000}).when(knotsOn)
            .docs("years", "option: birth to death (a live knot)"),
        number("knots.occlusion_years", MEMBER(knots.occlusionYears), {0, 5000}).when(knotsOn)
            .docs("years", "option: death to overgrowth (a dead knot)"),
        optionalNumber("knots.length_mm", MEMBER(knots.lengthMm), {0, 1e6, true}).when(knotsOn)
            .docs("mm", "option: where branches end, from the pith (a pruned stub); unset: the bark"),
        number("knots.vary", MEMBER(knots.vary), {0, 0.9}).when(knotsOn)
            .docs("—", "option: placed branches' rise, slope, radius rate and life each scaled by 1 ± vary (hashed "
                       "per branch)"),
        number("knots.bark_mm", MEMBER(knots.barkMm), {0, 100}).when(knotsOn)
            .docs("mm", "option: a dead knot's bark ring"),
        number("knots.flow_reach", MEMBER(knots.flowReach), {1, 20}).when(knotsOn)
            .docs("knot radii", "option: the flow-grain's cut-off (1: no deflection); beyond it the wood is the "
                                "knot-free wood bit for bit"),
        // At most 4: the smooth minimum lowers the growth time by up to a quarter of it, and the
        // vessel tables of a region keep a year beyond it: a shard and the whole bake then agree.
        number("knots.blend_years", MEMBER(knots.blendYears), {0, 4}).when(knotsOn)
            .docs("years", "option: the smooth minimum joining stem and branch growth times in and just round a live "
                           "knot (0: a plain minimum); it lowers the growth time by up to a quarter of itself, "
                           "within the year of margin every region's vessel tables keep"),
        number("knots.density_factor", MEMBER(knots.densityFactor), {0, 10, true}).when(knotsOn)
            .docs("—", "option: knot wood's density over the stem's"),
        rgb("knots.live_rgb", MEMBER(knots.liveRgb), {0, 2}).when(knotsOn)
            .docs("—", "option: multiplies the ring colour in a live knot"),
        rgb("knots.dead_rgb", MEMBER(knots.deadRgb), {0, 2}).when(knotsOn)
            .docs("—", "option: multiplies it in a dead knot"),
        rgb("knots.bark_rgb", MEMBER(knots.barkRgb), {0, 1}).when(knotsOn)
            .docs("linear RGB", "option: the bark ring's albedo"),
        other("knots.branch").byHand().when(knotsOn).io(writeBranches, sameBranches).typed("array of tables")
            .defaults("none").range("each with `y_mm` and `azimuth_deg`")
            .docs("—", "branches listed by hand, `[[knots.branch]]` (below)")
    };
}

/// The rows of [bake].
Rows bakeRows() {
    return {
        number("bake.voxel_mm", MEMBER(bake.voxelMm), {0, 1e4, true})
            .docs("mm", "structural: voxel edge; voxel centres sit at integer multiples of it. In metres (`--units "
                        "m`, the default) OpenVDB cannot represent voxels under about 14.4 µm: use `--units mm`"),
        other("bake.region_mm").byHand().io(writeRegion, sameRegion).typed("[6 numbers]")
            .defaults("unset: the whole log").range("each [−1e7, 1e7], x0 ≤ x1, y0 ≤ y1, z0 ≤ z1")
            .docs("mm", "option: `[x0, y0, z0, x1, y1, z1]` in the log frame; every voxel whose centre lies inside "
                        "it (bounds included) and inside the log is active"),
        other("bake.grids").byHand().io(writeGrids, sameGrids).typed("[strings]")
            .defaults("every grid whose effect is on")
            .range("some of `density`, `color`, `reflectance`, `vessel`, `fiber`, `age`, `ray`; non-empty, no "
                   "repeats")
            .docs("—", "option: `vessel` needs vessels on, `ray` needs rays on"),
        optionalBoolean("bake.half", MEMBER(bake.half))
            .defaults("unset: `false` for `xylo bake`, `true` for `xylo cut`")
            .docs("—", "option: save the float grids as half floats (never `age`); a cut part's grids are half "
                       "unless `false` (a chair's parts at 1 mm in half the disk)"),
        integer("bake.samples", MEMBER(bake.samples), {1, 256})
            .docs("—", "option: subsamples per voxel for the anti-aliased vessel and ray occupancy")
    };
}

void writeBlockSize(TomlWriter& w, const LogConfig& c) {
    if (c.block.sizeMm) w.numbers("size_mm", c.block.sizeMm->data(), 3);
}
bool sameBlockSize(const LogConfig& a, const LogConfig& b) { return a.block.sizeMm == b.block.sizeMm; }
void writeBlockPlacement(TomlWriter& w, const LogConfig& c) {
    if (c.block.placement) w.numbers("placement", c.block.placement->data(), 16);
}
bool sameBlockPlacement(const LogConfig& a, const LogConfig& b) { return a.block.placement == b.block.placement; }

/// The rows of [block].
Rows blockRows() {
    return {
        other("block.size_mm").byHand().io(writeBlockSize, sameBlockSize).typed("[3 numbers]")
            .defaults("unset: no block").range("each in (0, 1e5]; with `placement`")
            .docs("mm", "option: a block the log holds (a photographed cube: `xylo fit --block` writes it), its "
                        "edges `[W, H, D]` along the block frame's x, y, z; the block frame is centred on it"),
        other("block.placement").byHand().io(writeBlockPlacement, sameBlockPlacement).typed("[16 numbers]")
            .defaults("none: required with `size_mm`")
            .range("a rigid map: a rotation (orthonormal to 1e-6, determinant +1), last row `0, 0, 0, 1`")
            .docs("—", "the 4×4 map, row-major, from the block's frame (mm) to the log's, as cutlist.json "
                       "writes placements: `xylo slice --frame block` and `xylo bake --frame block` take "
                       "coordinates in the block's frame")
    };
}

Rows makeTable() {
    Rows table;
    for (Rows (*part)() : {topRows, ringRows, grainRows, vesselAndRayRows, materialRows, knotRows, bakeRows, blockRows}) {
        const Rows rows = part();
        table.insert(table.end(), rows.begin(), rows.end());
    }
    return table;
}

#undef MEMBER

/// A getter only names a member: reading through it leaves the config as it was.
template <typename T>
const T& valueOf(T& (*member)(LogConfig&), const LogConfig& c) {
    return member(const_cast<LogConfig&>(c));
}

/// Whether two configs agree on one row.
bool sameField(const ConfigField& f, const LogConfig& a, const LogConfig& b) {
    const FieldMember& m = f.member;
    if (m.number) return valueOf(m.number, a) == valueOf(m.number, b);
    if (m.optionalNumber) return valueOf(m.optionalNumber, a) == valueOf(m.optionalNumber, b);
    if (m.integer) return valueOf(m.integer, a) == valueOf(m.integer, b);
    if (m.boolean) return valueOf(m.boolean, a) == valueOf(m.boolean, b);
    if (m.optionalBoolean) return valueOf(m.optionalBoolean, a) == valueOf(m.optionalBoolean, b);
    if (m.rgb) return valueOf(m.rgb, a) == valueOf(m.rgb, b);
    if (m.list) return valueOf(m.list, a) == valueOf(m.list, b);
    if (m.text) return valueOf(m.text, a) == valueOf(m.text, b);
    return !f.same || f.same(a, b);
}

bool sectionIsDefault(const LogConfig& c, std::string_view section) {
    static const LogConfig defaults;
    for (const ConfigField& f : configFields())
        if (f.section() == section && !sameField(f, c, defaults)) return false;
    return true;
}

/// Whether the row is written for this config: it applies and, a companion, its effect is on; a
/// row with nothing to write (the species, the series files) never is.
bool written(const ConfigField& f, const LogConfig& c) {
    if (f.applies && !f.applies(c)) return false;
    if (f.companionOf && valueOf(configField(f.companionOf).member.number, c) == 0) return false;
    return f.type != FieldType::Other || f.write;
}

void writeField(TomlWriter& w, const ConfigField& f, const LogConfig& c) {
    const std::string name(f.name());
    const FieldMember& m = f.member;
    if (f.write) f.write(w, c);
    else if (m.number) w.number(name, valueOf(m.number, c));
    else if (m.optionalNumber) {
        if (const auto& v = valueOf(m.optionalNumber, c)) w.number(name, *v);
    } else if (m.integer) w.integer(name, valueOf(m.integer, c));
    else if (m.boolean) w.boolean(name, valueOf(m.boolean, c));
    else if (m.optionalBoolean) {
        if (const auto& v = valueOf(m.optionalBoolean, c)) w.boolean(name, *v);
    }
    else if (m.rgb) w.numbers(name, valueOf(m.rgb, c).data(), 3);
    else if (m.list) w.numbers(name, valueOf(m.list, c).data(), valueOf(m.list, c).size());
    else if (m.text) w.string(name, valueOf(m.text, c));
}

/// A number as the docs write it: "1e6" for a power of ten from 1e4, a true minus sign.
std::string docNumber(double v) {
    if (v < 0) return "−" + docNumber(-v);
    const double e = std::log10(v);
    if (v >= 1e4 && e == std::floor(e)) return "1e" + formatNumber(e);
    return formatNumber(v);
}

std::string docInterval(const FieldBounds& b) {
    if (std::isinf(b.hi)) return (b.loOpen ? "> " : "≥ ") + docNumber(b.lo);
    return (b.loOpen ? "(" : "[") + docNumber(b.lo) + ", " + docNumber(b.hi) + (b.hiOpen ? ")" : "]");
}

std::string docType(const ConfigField& f) {
    if (f.typeDoc) return f.typeDoc;
    switch (f.type) {
        case FieldType::Number:
        case FieldType::OptionalNumber: return "number";
        case FieldType::Integer: return "integer";
        case FieldType::Boolean:
        case FieldType::OptionalBoolean: return "boolean";
        case FieldType::Rgb: return "[3 numbers]";
        case FieldType::NumberList: return "array of numbers";
        case FieldType::Text: return "string";
        case FieldType::Other: break;
    }
    return "—";
}

std::string docDefault(const ConfigField& f) {
    if (f.defaultDoc) return f.defaultDoc;
    static const LogConfig defaults;
    const FieldMember& m = f.member;
    if (m.number) return "`" + docNumber(valueOf(m.number, defaults)) + "`";
    if (m.integer) return "`" + docNumber(valueOf(m.integer, defaults)) + "`";
    if (m.boolean) return valueOf(m.boolean, defaults) ? "`true`" : "`false`";
    if (m.rgb) {
        const Rgb& v = valueOf(m.rgb, defaults);
        return "`[" + docNumber(v[0]) + ", " + docNumber(v[1]) + ", " + docNumber(v[2]) + "]`";
    }
    return "unset";
}

std::string docRange(const ConfigField& f) {
    if (f.rangeDoc) return f.rangeDoc;
    switch (f.type) {
        case FieldType::Number:
        case FieldType::OptionalNumber:
        case FieldType::Integer: return docInterval(f.bounds);
        case FieldType::Rgb:
        case FieldType::NumberList: return "each " + docInterval(f.bounds);
        default: return "—";
    }
}

}  // namespace

const std::vector<ConfigField>& configFields() {
    static const std::vector<ConfigField> table = makeTable();
    return table;
}

const ConfigField& configField(std::string_view key) {
    for (const ConfigField& f : configFields())
        if (key == f.key) return f;
    throw std::logic_error("config schema: no row for the key " + std::string(key));
}

std::vector<std::string> configDifferences(const LogConfig& a, const LogConfig& b) {
    std::vector<std::string> keys;
    for (const ConfigField& f : configFields())
        if (!sameField(f, a, b)) keys.emplace_back(f.key);
    return keys;
}

bool operator==(const LogConfig& a, const LogConfig& b) {
    return std::all_of(configFields().begin(), configFields().end(),
                       [&](const ConfigField& f) { return sameField(f, a, b); });
}

std::string toToml(const LogConfig& c) {
    TomlWriter w;
    if (!c.species.empty()) w.comment("grown from the species preset " + c.species + " (every key resolved below)");
    std::string_view section;
    for (const ConfigField& f : configFields()) {
        if (!written(f, c)) continue;
        if (f.section() != section) w.section(std::string(section = f.section()));
        writeField(w, f, c);
    }
    return w.str();
}

std::vector<std::string> configSections() {
    std::vector<std::string> out;
    for (const ConfigField& f : configFields())
        if (out.empty() || out.back() != f.section()) out.emplace_back(f.section());
    return out;
}

std::string configKeyTable(std::string_view section) {
    bool usedBy = false;
    for (const ConfigField& f : configFields()) usedBy |= f.section() == section && f.usedByDoc;
    std::string out = usedBy ? "| key | type | unit | default | range | used by | kind |\n|---|---|---|---|---|---|---|\n"
                             : "| key | type | unit | default | range | kind |\n|---|---|---|---|---|---|\n";
    for (const ConfigField& f : configFields()) {
        if (f.section() != section) continue;
        out += "| `" + std::string(f.name()) + "` | " + docType(f) + " | " + f.unit + " | " + docDefault(f) + " | " +
               docRange(f) + " | " + (usedBy ? std::string(f.usedByDoc ? f.usedByDoc : "—") + " | " : "") + f.doc +
               " |\n";
    }
    return out;
}

}  // namespace xylo
