// Config loading: defaults, validation messages, overrides, patches and the resolved round trip.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "test_util.h"
#include "xylo/config/attributes.h"
#include "xylo/config/schema.h"
#include "xylo/core/error.h"
#include "xylo/core/vec.h"

namespace xylo {
namespace {

std::string errorOf(const std::string& text, const std::vector<Override>& overrides = {}) {
    try {
        parseConfig(text, "oak.toml", overrides);
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Config, EffectsAreOffWhenLeftOut) {
    const LogConfig c = test::config("xylo = 1\n");
    EXPECT_EQ(c.grain.spiral, 0);
    EXPECT_EQ(c.grain.wavy.amplitude, 0);
    EXPECT_EQ(c.grain.interlocked.amplitude, 0);
    EXPECT_EQ(c.grain.noise.max, 0);
    EXPECT_EQ(c.rings.fluctuation, 0);
    EXPECT_EQ(c.rings.eccentricity, 0);
    EXPECT_EQ(c.rings.widthJitter, 0);
    EXPECT_EQ(c.rings.juvenile, 0);
    EXPECT_EQ(c.rings.taperMmPerM, 0);
    EXPECT_EQ(c.fiber.shift, 0);
    EXPECT_EQ(c.vessels.kind, VesselKind::None);
    EXPECT_FALSE(c.raysOn());
    // Structural keys have wood-like defaults.
    EXPECT_GT(c.rings.years, 0);
    EXPECT_GT(c.rings.widthMm, 0);
    EXPECT_GT(c.log.lengthMm, 0);
    EXPECT_GT(c.density.latewoodGcm3, c.density.earlywoodGcm3);
    EXPECT_GT(c.rings.earlywoodReflectance, c.rings.latewoodReflectance);
    const std::vector<const Attribute*> expected = {&attribute("density"), &attribute("color"),
                                                    &attribute("reflectance"), &attribute("fiber"), &attribute("age")};
    EXPECT_EQ(defaultAttributes(c), expected);
}

TEST(Attributes, TheTableIsConsistent) {
    std::set<std::string> names;
    for (const Attribute& a : attributeTable()) {
        EXPECT_TRUE(names.insert(a.name).second) << a.name << " is in the table twice";
        EXPECT_EQ(findAttribute(a.name), &a);
        // The value is whole doubles inside WoodSample.
        EXPECT_EQ(a.sampleOffset % alignof(double), 0u) << a.name;
        EXPECT_LE(a.sampleOffset + a.components() * sizeof(double), sizeof(WoodSample)) << a.name;
        EXPECT_FALSE(std::string(a.unit).empty()) << a.name;
        EXPECT_EQ(a.available == nullptr, std::string(a.requirement).empty()) << a.name << ": a condition says what it needs";
    }
    EXPECT_EQ(findAttribute("knots"), nullptr);
    EXPECT_THROW(attribute("knots"), std::logic_error);
    EXPECT_EQ(attribute("density").channel(0), "density.V");
    EXPECT_EQ(attribute("color").channel(1), "color.G");
    EXPECT_EQ(attribute("fiber").channel(2), "fiber.Z");
    // value(): the member the row names, rounded to float, clamped where the row says.
    WoodSample s;
    s.reflectance = 1.7;
    s.ageYears = 12.3;
    s.fiber = {0.6, 0.8, 0};
    float v[3];
    attribute("reflectance").value(s, v);
    EXPECT_EQ(v[0], 1.0f);
    attribute("age").value(s, v);
    EXPECT_EQ(v[0], 12.3f);
    attribute("fiber").value(s, v);
    EXPECT_EQ(v[0], 0.6f);
    EXPECT_EQ(v[1], 0.8f);
    EXPECT_EQ(v[2], 0.0f);
    // Available only with its effect.
    const LogConfig plain = test::config("xylo = 1\n");
    EXPECT_FALSE(attribute("vessel").availableIn(plain));
    EXPECT_TRUE(attribute("density").availableIn(plain));
}

TEST(Config, UnknownKeySuggestsNearest) {
    const std::string e = errorOf("xylo = 1\n[rings]\nwidht_mm = 3\n");
    EXPECT_NE(e.find("oak.toml:3"), std::string::npos) << e;
    EXPECT_NE(e.find("rings.widht_mm: unknown key"), std::string::npos) << e;
    EXPECT_NE(e.find("did you mean rings.width_mm"), std::string::npos) << e;
}

TEST(Config, UnknownSectionIsAnError) {
    const std::string e = errorOf("xylo = 1\n[vessel]\nkind = \"ring\"\n");
    EXPECT_NE(e.find("vessel: unknown key"), std::string::npos) << e;
    EXPECT_NE(e.find("did you mean vessels"), std::string::npos) << e;
}

TEST(Config, WrongTypeNamesKeyAndValue) {
    const std::string e = errorOf("xylo = 1\n[grain.wavy]\namplitude = \"big\"\nwavelength_mm = 20\n");
    EXPECT_NE(e.find("oak.toml:3: grain.wavy.amplitude: expected a finite number"), std::string::npos) << e;
    EXPECT_NE(e.find("got \"big\""), std::string::npos) << e;
}

TEST(Config, OutOfRangeAndNaN) {
    EXPECT_NE(errorOf("xylo = 1\n[grain.wavy]\namplitude = -0.2\n").find("grain.wavy.amplitude: expected a finite number in [0, 5], got -0.2"),
              std::string::npos);
    EXPECT_NE(errorOf("xylo = 1\n[rings]\nwidth_mm = nan\n").find("rings.width_mm: expected a finite number"),
              std::string::npos);
    EXPECT_NE(errorOf("xylo = 1\n[rings]\nyears = 2.5\n").find("rings.years: expected an integer"), std::string::npos);
}

TEST(Config, CompanionKeyRequired) {
    const std::string e = errorOf("xylo = 1\n[grain.wavy]\namplitude = 0.1\n");
    EXPECT_NE(e.find("grain.wavy.wavelength_mm: required"), std::string::npos) << e;
    EXPECT_NE(e.find("once grain.wavy.amplitude is non-zero"), std::string::npos) << e;
    EXPECT_NE(errorOf("xylo = 1\n[vessels]\nkind = \"ring\"\nradius_mm = 0.1\n").find("vessels.per_mm: required"),
              std::string::npos);
    EXPECT_NE(errorOf("xylo = 1\n[rays]\ndensity_per_mm2 = 1\nwidth_mm = 0.1\nlength_years = 5\n")
                  .find("rays.height_mm: required"),
              std::string::npos);
}

TEST(Config, FluctuationPlusEccentricityBelowOne) {
    const std::string e = errorOf("xylo = 1\n[rings]\nfluctuation = 0.6\nfluctuation_years = 3\neccentricity = 0.5\n");
    EXPECT_NE(e.find("rings.fluctuation + rings.eccentricity < 1"), std::string::npos) << e;
}

TEST(Config, SchemaVersionRequired) {
    EXPECT_NE(errorOf("seed = 3\n").find("xylo: missing"), std::string::npos);
    EXPECT_NE(errorOf("xylo = 2\n").find("expected the schema version 1"), std::string::npos);
}

TEST(Config, SyntaxErrorHasLineAndColumn) {
    const std::string e = errorOf("xylo = 1\n[rings\n");
    EXPECT_NE(e.find("oak.toml:2:"), std::string::npos) << e;
    EXPECT_NE(e.find("TOML syntax error"), std::string::npos) << e;
}

TEST(Config, OverridesApplyInOrderAndNameThemselves) {
    const LogConfig c = parseConfig("xylo = 1\n", "t.toml",
                                    {parseSetOption("grain.wavy.amplitude=0.1"),
                                     parseSetOption("grain.wavy.wavelength_mm=20"), parseSetOption("vessels.kind=ring"),
                                     parseSetOption("vessels.per_mm=2"), parseSetOption("vessels.radius_mm=0.1"),
                                     parseSetOption("grain.wavy.amplitude=0.2")})
                            .config;
    EXPECT_DOUBLE_EQ(c.grain.wavy.amplitude, 0.2);
    EXPECT_EQ(c.vessels.kind, VesselKind::Ring);  // a bare word is a string
    const std::string e = errorOf("xylo = 1\n", {parseSetOption("rings.years=-3")});
    EXPECT_NE(e.find("ConfigSources::overrides rings.years=-3: rings.years: expected an integer"), std::string::npos)
        << e;
    EXPECT_THROW(parseSetOption("noequals"), InputError);
}

TEST(Config, PatchMergesOverTheConfig) {
    const auto dir = std::filesystem::temp_directory_path() / "xylo_test_patch";
    std::filesystem::create_directories(dir);
    const auto base = dir / "log.toml", patch = dir / "fit.toml";
    std::ofstream(base) << "xylo = 1\n[grain.wavy]\namplitude = 0.1\nwavelength_mm = 30\nphase = 1\n";
    std::ofstream(patch) << "[grain.wavy]\namplitude = 0.25\n";
    ConfigSources src;
    src.path = base.string();
    src.patches = {patch.string()};
    const LogConfig c = loadConfig(src).config;
    EXPECT_DOUBLE_EQ(c.grain.wavy.amplitude, 0.25);  // patched
    EXPECT_DOUBLE_EQ(c.grain.wavy.wavelengthMm, 30);  // kept
    EXPECT_DOUBLE_EQ(c.grain.wavy.phase, 1);
    // An error in the patch names the patch file and its line.
    std::ofstream(patch) << "[grain.wavy]\namplitude = -1\n";
    try {
        loadConfig(src);
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("fit.toml:2: grain.wavy.amplitude"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
}

TEST(Config, ResolvedTomlRoundTrips) {
    // Every effect on: the resolved text reads back to the same config, and is stable.
    const LoadedConfig a = parseConfig(std::string(defaultConfigText()), "default.toml");
    const std::string text = toToml(a.config);
    const LoadedConfig b = parseConfig(text, "resolved.toml");
    EXPECT_EQ(toToml(b.config), text);
    EXPECT_TRUE(b.warnings.empty());
    EXPECT_EQ(b.config.seed, a.config.seed);
    EXPECT_DOUBLE_EQ(b.config.vessels.radiusSdMm, a.config.vessels.radiusSdMm);
    EXPECT_EQ(text.find("0.029999"), std::string::npos) << "numbers are written in their shortest form";
}

std::string joined(const std::vector<std::string>& keys) {
    std::string out;
    for (const std::string& k : keys) out += (out.empty() ? "" : ", ") + k;
    return out.empty() ? "(nothing)" : out;
}

/// Every config xylo ships (configs/, the paper's presets) and every species preset on the
/// default log, resolved.
std::vector<std::pair<std::string, LoadedConfig>> shippedConfigs() {
    std::vector<std::pair<std::string, LoadedConfig>> out;
    for (const auto& dir : {std::string(XYLO_CONFIGS_DIR), std::string(XYLO_CONFIGS_DIR) + "/kawai2000"})
        for (const auto& entry : std::filesystem::directory_iterator(dir)) {
            if (entry.path().extension() != ".toml") continue;
            ConfigSources src;
            src.path = entry.path().string();
            out.emplace_back(entry.path().filename().string(), loadConfig(src));
        }
    for (const SpeciesInfo& s : speciesList()) {
        ConfigSources src;
        src.species = s.name;
        out.emplace_back("--species " + s.name, loadConfig(src));
    }
    return out;
}

TEST(ConfigSchema, EveryShippedConfigReadsBackEqualFromItsResolvedText) {
    // The resolved TOML (every output's xylo:config) grows the same log: every key of the schema
    // agrees (operator==), not only the text. A key the reader knows and the writer left out, or
    // wrote with another value, shows here by name.
    const auto configs = shippedConfigs();
    ASSERT_GE(configs.size(), 30u);
    for (const auto& [name, loaded] : configs) {
        LogConfig back = parseConfig(toToml(loaded.config), "resolved.toml").config;
        EXPECT_TRUE(back == loaded.config) << name << " differs in " << joined(configDifferences(loaded.config, back));
        back.species = loaded.config.species;  // written as a comment line, not a key
        EXPECT_EQ(toToml(back), toToml(loaded.config)) << name;
    }
}

TEST(ConfigSchema, EqualityComparesEveryKey) {
    // Changing any one key of the reference config makes the configs differ on that key alone;
    // the species a config was grown from is provenance, not a key.
    ConfigSources src;
    src.path = std::string(XYLO_CONFIGS_DIR) + "/reference.toml";
    const LogConfig base = loadConfig(src).config;
    ASSERT_FALSE(base.bake.grids.empty()) << "the reference lists its grids (else vessels.kind would change them)";
    int changed = 0;
    for (const ConfigField& f : configFields()) {
        LogConfig c = base;
        const FieldMember& m = f.member;
        const std::string key = f.key;
        if (m.number) m.number(c) += 1;
        else if (m.optionalNumber) m.optionalNumber(c) = m.optionalNumber(c).value_or(0) + 1;
        else if (m.integer) m.integer(c) += 1;
        else if (m.boolean) m.boolean(c) = !m.boolean(c);
        else if (m.optionalBoolean) m.optionalBoolean(c) = !m.optionalBoolean(c).value_or(false);
        else if (m.rgb) m.rgb(c)[1] += 1;
        else if (m.list) m.list(c).push_back(1);
        else if (m.text) m.text(c) += "x";
        else if (key == "seed") c.seed += 1;
        else if (key == "vessels.kind") c.vessels.kind = base.vessels.kind == VesselKind::Ring ? VesselKind::Diffuse : VesselKind::Ring;
        else if (key == "knots.placement") c.knots.placement = base.knots.placement == KnotPlacement::Whorls ? KnotPlacement::Scattered : KnotPlacement::Whorls;
        else if (key == "knots.branch") c.knots.branches.push_back(KnotBranchParams{});
        else if (key == "bake.region_mm") c.bake.regionMm = std::array<double, 6>{0, 0, 0, 1, 2, 3};
        else if (key == "bake.grids") c.bake.grids.pop_back();
        else if (key == "block.size_mm") (*c.block.sizeMm)[1] += 1;
        else if (key == "rings.deformation_theta_deg") c.rings.deformationThetaDeg[1] += 1;
        else if (key == "rings.deformation_y_mm") c.rings.deformationYMm[1] += 1;
        else if (key == "block.placement") (*c.block.placement)[7] += 1;
        else if (key == "species") {
            c.species = "another";
            EXPECT_TRUE(c == base) << "the species is not compared";
            continue;
        } else {
            EXPECT_EQ(key.rfind("rings.series", 0), 0u) << key << ": a row with nothing to compare";
            continue;  // the series keys are read into the widths, which are compared
        }
        EXPECT_FALSE(c == base) << key;
        EXPECT_EQ(joined(configDifferences(base, c)), key);
        ++changed;
    }
    EXPECT_EQ(changed, static_cast<int>(configFields().size()) - 6) << "all but species and the five series keys";
}

TEST(ConfigSchema, TheReferenceShowsEveryKey) {
    // configs/reference.toml sets every key, or shows it in a comment where setting it would
    // change the log it documents (measured rings, whorls): `key =` or `# key =` under its table.
    std::ifstream in(std::string(XYLO_CONFIGS_DIR) + "/reference.toml");
    std::map<std::string, std::set<std::string>> shown;  // section -> keys
    std::string section;
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("[[", 0) == 0) section = line.substr(2, line.find("]]") - 2);
        else if (line.rfind("[", 0) == 0) section = line.substr(1, line.find(']') - 1);
        size_t start = line.rfind("# ", 0) == 0 ? 2 : 0;
        const size_t eq = line.find(" =", start);
        if (eq != std::string::npos && eq > start && line.find_first_of(" #", start) == eq)
            shown[section].insert(line.substr(start, eq - start));
    }
    for (const ConfigField& f : configFields()) {
        if (std::string(f.key) == "species") continue;  // merged before the schema sees the file
        const std::string sec(f.section()), name(f.name());
        const bool isTable = std::string(f.key) == "knots.branch";
        EXPECT_TRUE(isTable ? shown.count("knots.branch") > 0 : shown[sec].count(name) > 0)
            << f.key << " is not shown in configs/reference.toml";
    }
}

/// The generated tables of docs/config.md: after each marker line, the table down to its end.
TEST(ConfigDocs, KeyTablesAreTheSchemas) {
    const std::string path = std::string(XYLO_CONFIGS_DIR) + "/../docs/config.md";
    std::ifstream in(path);
    ASSERT_TRUE(in) << path;
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    const std::string marker = "generated from lib/xylo/config/schema.cpp";
    std::set<std::string> seen;
    std::vector<std::string> out;
    bool stale = false;
    for (size_t i = 0; i < lines.size(); ++i) {
        out.push_back(lines[i]);
        if (lines[i].rfind("<!--", 0) != 0 || lines[i].find(marker) == std::string::npos) continue;
        const size_t open = lines[i].find("keys of ["), close = lines[i].find("]:");
        const std::string section = open == std::string::npos ? "" : lines[i].substr(open + 9, close - open - 9);
        seen.insert(section);
        std::string table;
        while (i + 1 < lines.size() && lines[i + 1].rfind("|", 0) == 0) table += lines[++i] + "\n";
        const std::string expected = configKeyTable(section);
        if (table != expected) {
            stale = true;
            ADD_FAILURE() << "docs/config.md's table of [" << section << "] is not the schema's; expected:\n" << expected;
        }
        std::istringstream rows(expected);
        for (std::string row; std::getline(rows, row);) out.push_back(row);
    }
    for (const std::string& section : configSections())
        EXPECT_TRUE(seen.count(section)) << "docs/config.md has no generated table of [" << section << "]";
    if (stale && std::getenv("XYLO_UPDATE_DOCS")) {
        std::ofstream o(path);
        for (const std::string& l : out) o << l << "\n";
        std::cout << "wrote " << path << "\n";
    } else if (stale) {
        ADD_FAILURE() << "XYLO_UPDATE_DOCS=1 build/tests/xylo_model_tests --gtest_filter='ConfigDocs.*' writes them";
    }
}

/// Every leaf of a TOML table by its dotted path ("rings.width_mm", "knots.branch[1].y_mm"), as text.
void leavesOf(const toml::node& node, const std::string& path, std::map<std::string, std::string>& out) {
    if (const toml::table* t = node.as_table()) {
        for (const auto& [k, v] : *t) leavesOf(v, path.empty() ? std::string(k.str()) : path + "." + std::string(k.str()), out);
    } else if (const toml::array* a = node.as_array()) {
        if (a->is_array_of_tables()) {
            for (size_t i = 0; i < a->size(); ++i) leavesOf(*a->get(i), path + "[" + std::to_string(i) + "]", out);
        } else {
            for (size_t i = 0; i < a->size(); ++i) leavesOf(*a->get(i), path + "[" + std::to_string(i) + "]", out);
            out[path + ".size"] = std::to_string(a->size());
        }
    } else if (const auto* d = node.as_floating_point()) {
        out[path] = std::to_string(d->get());  // 1.0 and 1 alike
    } else if (const auto* n = node.as_integer()) {
        out[path] = std::to_string(static_cast<double>(n->get()));
    } else if (const auto* str = node.as_string()) {
        out[path] = "\"" + str->get() + "\"";
    } else if (const auto* b = node.as_boolean()) {
        out[path] = b->get() ? "true" : "false";
    } else {
        out[path] = "(another kind of value)";
    }
}

TEST(Config, EveryKeyOfTheReferenceIsWrittenBackWithItsValue) {
    // configs/reference.toml sets every key of the schema; the resolved TOML (what every output's
    // xylo:config holds) must write each back with the value read: a key the reader knows and the
    // writer forgets would drop out of every output unnoticed. And every key written is one the
    // reference documents.
    const std::string path = std::string(XYLO_CONFIGS_DIR) + "/reference.toml";
    std::map<std::string, std::string> given, resolved;
    leavesOf(toml::parse_file(path), "", given);
    ConfigSources src;
    src.path = path;
    const LoadedConfig loaded = loadConfig(src);
    const std::string text = toToml(loaded.config);
    leavesOf(toml::parse(text), "", resolved);
    ASSERT_GT(given.size(), 90u) << "the reference config sets every key (97 in schema 1)";
    for (const auto& [key, value] : given) {
        const auto it = resolved.find(key);
        // [elastic] is written only when it is not the default (so that outputs made before it
        // existed stay the same); the reference's values are the defaults.
        if (it == resolved.end() && key.rfind("elastic.", 0) == 0 && toToml(loaded.config).find("[elastic]") == std::string::npos) continue;
        if (it == resolved.end()) {
            ADD_FAILURE() << key << " (= " << value << " in reference.toml) is not in the resolved TOML";
            continue;
        }
        EXPECT_EQ(it->second, value) << key;
    }
    for (const auto& [key, value] : resolved)
        EXPECT_TRUE(given.count(key)) << key << " (= " << value << ") is written but not in reference.toml";
}

TEST(Config, GridsValidated) {
    EXPECT_NE(errorOf("xylo = 1\n[bake]\ngrids = [\"age\", \"dnesity\"]\n").find("unknown grid \"dnesity\""),
              std::string::npos);
    EXPECT_NE(errorOf("xylo = 1\n[bake]\ngrids = [\"vessel\"]\n").find("needs vessels"), std::string::npos);
    EXPECT_NE(errorOf("xylo = 1\n[bake]\ngrids = [\"age\", \"age\"]\n").find("named twice"), std::string::npos);
}

TEST(Config, EveryShippedConfigLoadsCleanly) {
    int n = 0;
    for (const auto& dir : {std::string(XYLO_CONFIGS_DIR), std::string(XYLO_CONFIGS_DIR) + "/kawai2000"})
        for (const auto& entry : std::filesystem::directory_iterator(dir)) {
            if (entry.path().extension() != ".toml") continue;
            ConfigSources src;
            src.path = entry.path().string();
            const LoadedConfig c = loadConfig(src);
            EXPECT_TRUE(c.warnings.empty()) << entry.path() << ": " << c.warnings.front();
            ++n;
        }
    EXPECT_GE(n, 14);
    // The embedded default is configs/default.toml itself.
    std::ifstream in(std::string(XYLO_CONFIGS_DIR) + "/default.toml");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text, std::string(defaultConfigText()));
}

LogConfig preset(const std::string& name) {
    ConfigSources src;
    src.path = std::string(XYLO_CONFIGS_DIR) + "/kawai2000/" + name + ".toml";
    return loadConfig(src).config;
}

TEST(Config, Kawai2000PresetsCarryThePapersParameters) {
    // docs/model.md "The paper's figure parameters": λ read as the period L (L = 2πλ in *-literal).
    for (const char* fig : {"fig5", "fig6"}) {
        const std::string f = fig;
        const VesselKind kind = f == "fig5" ? VesselKind::Diffuse : VesselKind::Ring;
        const LogConfig straight = preset(f + "-straight");
        EXPECT_EQ(straight.vessels.kind, kind);
        EXPECT_EQ(straight.grain.spiral, 0);
        EXPECT_EQ(straight.grain.wavy.amplitude, 0);
        EXPECT_EQ(straight.grain.noise.max, 0);
        const LogConfig spiral = preset(f + "-spiral");
        EXPECT_EQ(spiral.vessels.kind, kind);
        EXPECT_DOUBLE_EQ(spiral.grain.spiral, 0.12);
        EXPECT_DOUBLE_EQ(spiral.grain.noise.max, 0.02);
        const LogConfig wavy = preset(f + "-wavy");
        EXPECT_DOUBLE_EQ(wavy.grain.wavy.amplitude, 0.20);
        EXPECT_DOUBLE_EQ(wavy.grain.wavy.wavelengthMm, 40);
        EXPECT_DOUBLE_EQ(wavy.grain.noise.max, 0.02);
        EXPECT_EQ(wavy.grain.spiral, 0);
        const LogConfig literal = preset(f + "-wavy-literal");
        EXPECT_NEAR(literal.grain.wavy.wavelengthMm, kTwoPi * 40, 1e-9);
        EXPECT_DOUBLE_EQ(literal.grain.wavy.amplitude, 0.20);
    }
    const LogConfig fig7 = preset("fig7-shift");
    EXPECT_DOUBLE_EQ(fig7.fiber.shift, 0.4);
    EXPECT_GT(fig7.fiber.cellMm, 0);
    EXPECT_DOUBLE_EQ(fig7.grain.wavy.amplitude, 0.15);
    EXPECT_DOUBLE_EQ(fig7.grain.wavy.wavelengthMm, 15);
    EXPECT_NEAR(preset("fig7-shift-literal").grain.wavy.wavelengthMm, kTwoPi * 15, 1e-9);
    const LogConfig fig9 = preset("fig9-moku");
    EXPECT_DOUBLE_EQ(fig9.grain.wavy.amplitude, 0.15);
    EXPECT_DOUBLE_EQ(fig9.grain.wavy.wavelengthMm, 20);
    EXPECT_NEAR(preset("fig9-moku-literal").grain.wavy.wavelengthMm, kTwoPi * 20, 1e-9);
    // Figure 9 is a radial face through the pith: its bake region contains the plane z = 0.
    ASSERT_TRUE(fig9.bake.regionMm.has_value());
    EXPECT_LE((*fig9.bake.regionMm)[2], 0);
    EXPECT_GE((*fig9.bake.regionMm)[5], 0);
}

}  // namespace
}  // namespace xylo
