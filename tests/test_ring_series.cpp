// Measured ring widths: the Tucson (.rwl) and CSV readers on hand-written files (both units, a
// header, a missing ring, a gap, earlywood and latewood as a pair of files and as suffixed
// cores, a malformed line), and a log grown from a series: each ring's width on the end face,
// averaged around the ring, and its latewood fraction are the series'.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "test_util.h"
#include "xylo/config/load.h"
#include "xylo/config/ring_series.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/field/wood_field.h"

namespace xylo {
namespace {

using ::testing::HasSubstr;

const std::string kData = XYLO_TEST_DATA_DIR "/rings/";

std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(RingSeries, TucsonInHundredthsWithAHeaderAMissingRingAndAGap) {
    const RingWidthFile f = readRingWidths(kData + "oak-site.rwl");
    EXPECT_EQ(f.format, "tucson");
    EXPECT_DOUBLE_EQ(f.unitMm, 0.01);  // 999 stop markers
    EXPECT_EQ(f.site, "Test site, hand-written for xylo's tests");
    EXPECT_EQ(f.species, "QUPE");
    ASSERT_EQ(f.cores.size(), 2u);
    EXPECT_EQ(f.cores[0].id, "XYZ01A");
    EXPECT_EQ(f.cores[0].firstYear, 1953);
    ASSERT_EQ(f.cores[0].widthsMm.size(), 19u);  // 1953–1971
    EXPECT_DOUBLE_EQ(f.cores[0].widthsMm[0], 2.12);
    EXPECT_DOUBLE_EQ(f.cores[0].widthsMm[18], 1.72);
    EXPECT_EQ(f.cores[0].widthsMm[9], 0.0);  // 1962: a missing ring
    EXPECT_TRUE(std::isnan(f.cores[1].widthsMm[5]));  // XYZ01B: 1956–1969 not measured

    const RingSeries a = selectRingSeries(f, "");
    EXPECT_EQ(a.firstYear, 1953);
    ASSERT_EQ(a.widthsMm.size(), 19u);
    EXPECT_DOUBLE_EQ(a.widthsMm[9], 0.01);  // grown one unit wide
    EXPECT_THAT(a.warnings.at(0), HasSubstr("missing ring (width 0) in 1962"));
    EXPECT_THAT(a.description, HasSubstr("core XYZ01A"));
    EXPECT_THAT(a.description, HasSubstr("1953–1971 (19 rings, 0.01 mm units, radius "));

    const RingSeries b = selectRingSeries(f, "XYZ01B");
    ASSERT_EQ(b.widthsMm.size(), 22u);  // 1951–1972
    // The gap, linear from 1.70 (1955) to 2.00 (1970) over 15 steps.
    EXPECT_NEAR(b.widthsMm[5], 1.70 + 0.30 / 15, 1e-12);
    EXPECT_NEAR(b.widthsMm[18], 1.70 + 0.30 * 14 / 15, 1e-12);
    EXPECT_THAT(b.warnings.at(0), HasSubstr("not measured in 1956–1969"));

    // The mean: year by year over the cores measured then (1951–1952 XYZ01B alone).
    const RingSeries m = selectRingSeries(f, "mean");
    EXPECT_EQ(m.firstYear, 1951);
    ASSERT_EQ(m.widthsMm.size(), 22u);
    EXPECT_DOUBLE_EQ(m.widthsMm[0], 2.50);
    EXPECT_DOUBLE_EQ(m.widthsMm[2], (2.12 + 2.10) / 2);  // 1953
    EXPECT_DOUBLE_EQ(m.widthsMm[5], 1.99);               // 1956: XYZ01A alone
    EXPECT_DOUBLE_EQ(m.widthsMm[21], 2.20);              // 1972: XYZ01B alone

    EXPECT_THAT(messageOf([&] { selectRingSeries(f, "XYZ02"); }), HasSubstr("no core XYZ02; it has XYZ01A, XYZ01B"));
}

/// Tucson text of one core: ten widths (0.01 mm) a decade line, then the 999 stop marker.
std::string tucsonCore(const std::string& id, int first, const std::vector<int>& widths) {
    std::string out;
    for (size_t i = 0; i < widths.size();) {
        const int year = first + static_cast<int>(i);
        char head[16];
        std::snprintf(head, sizeof head, "%-8s%4d", id.c_str(), year);
        out += head;
        do {
            char v[8];
            std::snprintf(v, sizeof v, "%6d", widths[i]);
            out += v;
            ++i;
        } while (i < widths.size() && (first + static_cast<int>(i)) % 10 != 0);
        if (i == widths.size()) out += "   999";
        out += "\n";
    }
    return out;
}

TEST(RingSeries, TheMeanIsTheChronologyOverTheYearsMostCoresCover) {
    // Four cores over 1900–1950, one alone in 1800–1850, one 1940–2000: a mean over every year
    // some core has would be 201 rings, its ends each one tree's. Half the most cores any year
    // has (5, in 1940–1950) is 3: the mean keeps 1900–1950, each year of 4 or 5 cores.
    const test::TempPath f("site.rwl");
    auto ramp = [](int n, int base, int step) {
        std::vector<int> w(static_cast<size_t>(n));
        for (int i = 0; i < n; ++i) w[static_cast<size_t>(i)] = base + step * (i % 7);
        return w;
    };
    std::ofstream(f.path()) << tucsonCore("A", 1900, ramp(51, 100, 3)) << tucsonCore("B", 1900, ramp(51, 150, 2))
                            << tucsonCore("C", 1900, ramp(51, 80, 5)) << tucsonCore("D", 1900, ramp(51, 120, 1))
                            << tucsonCore("E", 1800, ramp(51, 400, 0)) << tucsonCore("F", 1940, ramp(61, 60, 4));
    const RingWidthFile file = readRingWidths(f.path());
    ASSERT_EQ(file.cores.size(), 6u);
    const RingSeries m = selectRingSeries(file, "mean");
    EXPECT_EQ(m.firstYear, 1900);
    ASSERT_EQ(m.widthsMm.size(), 51u);
    auto width = [&](const std::string& id, int year) {
        for (const RingCore& c : file.cores)
            if (c.id == id) return c.widthsMm[static_cast<size_t>(year - c.firstYear)];
        return std::nan("");
    };
    for (int y = 1900; y <= 1950; ++y) {
        std::vector<double> in = {width("A", y), width("B", y), width("C", y), width("D", y)};
        if (y >= 1940) in.push_back(width("F", y));
        const double mean = std::accumulate(in.begin(), in.end(), 0.0) / static_cast<double>(in.size());
        EXPECT_NEAR(m.widthsMm[static_cast<size_t>(y - 1900)], mean, 1e-12) << y;
    }
    EXPECT_EQ(m.coresPerYearLo, 4);
    EXPECT_EQ(m.coresPerYearHi, 5);
    EXPECT_NEAR(m.radiusMm, std::accumulate(m.widthsMm.begin(), m.widthsMm.end(), 0.0), 1e-9);
    EXPECT_THAT(m.description, HasSubstr("the mean of 5 cores"));
    EXPECT_THAT(m.description, HasSubstr("1900–1950 (51 rings"));
    EXPECT_THAT(m.description, HasSubstr("4–5 cores a year, over the 51 years at least 3 cores cover (half the most any year has, 5)"));
    EXPECT_THAT(m.description, HasSubstr("the site's cores span 1800–2000, the years outside left out"));
    EXPECT_THAT(m.description, HasSubstr("radius " + formatDecimals(m.radiusMm, 1) + " mm"));

    // series_min_cores = 1: the longest run any core covers, 1900–2000 (F alone after 1950).
    const RingSeries one = selectRingSeries(file, "mean", nullptr, nullptr, 1);
    EXPECT_EQ(one.firstYear, 1900);
    EXPECT_EQ(one.widthsMm.size(), 101u);
    EXPECT_NEAR(one.widthsMm.back(), width("F", 2000), 1e-12);
    // More cores than any year has is refused, with the most there are.
    EXPECT_THAT(messageOf([&] { selectRingSeries(file, "mean", nullptr, nullptr, 6); }),
                HasSubstr("rings.series_min_cores = 6: no year has that many cores measured (at most 5 of the 6)"));

    // Through a config: the key, and its refusal without "mean".
    const test::TempPath dir("mean_cfg");
    std::filesystem::create_directories(dir.path());
    std::filesystem::copy_file(f.path(), dir.path() + "/site.rwl");
    const std::string cfg = dir.path() + "/log.toml";
    std::ofstream(cfg) << "xylo = 1\n[rings]\nseries = \"site.rwl\"\nseries_id = \"mean\"\nseries_min_cores = 4\n";
    const LoadedConfig loaded = loadConfig(ConfigSources{cfg, {}, {}, {}});
    EXPECT_EQ(loaded.config.rings.firstYear, 1900);
    EXPECT_EQ(loaded.config.rings.widthsMm.size(), 51u);
    EXPECT_THAT(loaded.config.rings.seriesSource, HasSubstr("at least 4 cores cover (rings.series_min_cores)"));
    std::ofstream(cfg) << "xylo = 1\n[rings]\nseries = \"site.rwl\"\nseries_id = \"A\"\nseries_min_cores = 4\n";
    EXPECT_THAT(messageOf([&] { loadConfig(ConfigSources{cfg, {}, {}, {}}); }),
                HasSubstr("rings.series_min_cores: is for series_id = \"mean\""));
}

// dplR writes a 7-character site code, so the header's line number sits right after it.
TEST(RingSeries, AHeaderWithASevenCharacterSiteCodeKeepsTheSiteName) {
    const test::TempPath f("seven.rwl");
    std::ofstream(f.path()) << "abc12341 Some Ridge (north slope)\nabc12342 Nowhere      Abies\n"
                            << "abc12343 AH\nAB01    2000   100   120 -9999\n";
    const RingWidthFile r = readRingWidths(f.path());
    EXPECT_EQ(r.site, "Some Ridge (north slope)");
    ASSERT_EQ(r.cores.size(), 1u);
    EXPECT_THAT(r.cores[0].widthsMm, ::testing::ElementsAre(0.1, 0.12));
}

TEST(RingSeries, TucsonInThousandthsWhere999IsAWidth) {
    const RingWidthFile f = readRingWidths(kData + "fine.rwl");
    EXPECT_DOUBLE_EQ(f.unitMm, 0.001);  // a −9999 stop marker
    ASSERT_EQ(f.cores.size(), 1u);
    EXPECT_THAT(f.cores[0].widthsMm, ::testing::ElementsAre(1.205, 0.999, 1.4, 0.85, 1.01));
    EXPECT_TRUE(f.warnings.empty());
}

TEST(RingSeries, AMalformedLineIsRefusedWithItsNumber) {
    const std::string m = messageOf([&] { readRingWidths(kData + "bad-line.rwl"); });
    EXPECT_THAT(m, HasSubstr("bad-line.rwl:2: "));
    EXPECT_THAT(m, HasSubstr("\"1x2\""));
    // Years going backwards, and a line that is not Tucson at all.
    const test::TempPath back("back.rwl"), prose("prose.rwl");
    std::ofstream(back.path()) << "AB      1960   100   100\nAB      1955   100   999\n";
    EXPECT_THAT(messageOf([&] { readRingWidths(back.path()); }), HasSubstr(":2: core AB: the line starts at 1955"));
    std::ofstream(prose.path()) << "AB      1960   100   100\n\nthis is not a ring-width line\n";
    EXPECT_THAT(messageOf([&] { readRingWidths(prose.path()); }), HasSubstr(":3: expected a core ID in columns 1–8"));
    EXPECT_THAT(messageOf([&] { readRingWidths(kData + "none.rwl"); }), HasSubstr("none.rwl: cannot read"));
    // Found by tests/fuzz/fuzz_rings: a number of more digits than a long holds threw
    // std::out_of_range from std::stol (exit 1, "stol") instead of naming the line.
    const test::TempPath huge("huge.rwl");
    std::ofstream(huge.path()) << "FI0" << std::string(125, '5') << "   999   1010 -9999\n";
    EXPECT_THAT(messageOf([&] { readRingWidths(huge.path()); }), HasSubstr("huge.rwl:1: "));
    // Also found by it: a year that leaves a gap of millions of years asked for gigabytes to
    // fill it.
    const test::TempPath gap("gap.csv");
    std::ofstream(gap.path()) << "year,A\n1904,0.1\n190511904,0.2\n";
    EXPECT_THAT(messageOf([&] { readRingWidths(gap.path()); }), HasSubstr("gap.csv:3: core A would span the years 1904–190511904"));
    // And: the mean of cores over 58 000 years copied every core once a year (minutes; now
    // linear). Its values: B alone where A is not measured, the two's mean where both are.
    const test::TempPath longCsv("long.csv");
    std::ofstream(longCsv.path()) << "year,A,B\n1901,1.0,\n1914,,1.5\n59905,1.1,1.6\n";
    const RingSeries mean = selectRingSeries(readRingWidths(longCsv.path()), "mean");
    ASSERT_EQ(mean.widthsMm.size(), 59905u - 1901u + 1u);
    EXPECT_DOUBLE_EQ(mean.widthsMm[0], 1.0);                 // 1901: A alone
    EXPECT_DOUBLE_EQ(mean.widthsMm[1914 - 1901], 1.5);       // 1914: B alone
    EXPECT_DOUBLE_EQ(mean.widthsMm.back(), (1.1 + 1.6) / 2);  // 59905: both
}

TEST(RingSeries, EarlywoodAndLatewoodAsAPairOrAsSuffixedCores) {
    const RingWidthFile ew = readRingWidths(kData + "pair-ew.rwl"), lw = readRingWidths(kData + "pair-lw.rwl");
    // The pair: the total is EW + LW when the total file has no such core; here ew itself is the
    // total file too (a site's .rwl would be), so the total is ew's core.
    const RingSeries pair = selectRingSeries(ew, "PAIR01", &ew, &lw);
    ASSERT_EQ(pair.latewoodFractions.size(), 5u);
    EXPECT_DOUBLE_EQ(pair.latewoodFractions[0], 0.8 / 2.0);
    EXPECT_DOUBLE_EQ(pair.latewoodFractions[3], 0.4 / 2.0);
    const RingSeries suffixed = selectRingSeries(readRingWidths(kData + "suffixes.rwl"), "SUF01");
    ASSERT_EQ(suffixed.widthsMm.size(), 5u);
    EXPECT_DOUBLE_EQ(suffixed.widthsMm[4], 1.30 + 1.70);  // no total core: EW + LW
    EXPECT_DOUBLE_EQ(suffixed.latewoodFractions[4], 1.70 / 3.0);
    EXPECT_THAT(suffixed.description, HasSubstr("earlywood and latewood"));
    // The first core when none is named: the series, not one of its parts.
    EXPECT_EQ(selectRingSeries(readRingWidths(kData + "suffixes.rwl"), "").widthsMm.size(), 5u);
    // The mean of a file of parts alone: the chronology of each ID's EW + LW (one here).
    const RingSeries mean = selectRingSeries(readRingWidths(kData + "suffixes.rwl"), "mean");
    ASSERT_EQ(mean.widthsMm.size(), 5u);
    EXPECT_DOUBLE_EQ(mean.widthsMm[4], 1.30 + 1.70);
    EXPECT_THAT(mean.description, HasSubstr("the mean of 1 core, 2000–2004 (5 rings"));
    EXPECT_THAT(mean.description, HasSubstr("1 core a year, over the 5 years at least 1 core covers"));
}

TEST(RingSeries, CsvAsTreeRingToolsExportIt) {
    const RingWidthFile f = readRingWidths(kData + "cores.csv");
    EXPECT_EQ(f.format, "csv");
    ASSERT_EQ(f.cores.size(), 2u);
    EXPECT_EQ(f.cores[1].id, "B2");
    const RingSeries a = selectRingSeries(f, "A1");
    EXPECT_THAT(a.widthsMm, ::testing::ElementsAre(1.25, 0.95, 1.40, 0.001, 1.10));  // 1904 missing
    const RingSeries b = selectRingSeries(f, "B2");
    EXPECT_THAT(b.widthsMm, ::testing::ElementsAre(2.0, 2.0 - 0.5 / 3, 2.0 - 1.0 / 3, 1.5, 1.6));
    const test::TempPath bad("bad.csv");
    std::ofstream(bad.path()) << "year,A\n1901,1.2\n1902,wide\n";
    EXPECT_THAT(messageOf([&] { readRingWidths(bad.path()); }), HasSubstr("bad.csv:3: column A: expected a width in mm"));
    // A width beyond a metre is refused where it stands (it used to reach the bake, which then
    // blamed bake.voxel_mm for the log it made).
    std::ofstream(bad.path()) << "year,A\n1901,1.2\n1902,1e300\n";
    EXPECT_THAT(messageOf([&] { readRingWidths(bad.path()); }),
                HasSubstr("bad.csv:3: column A: expected a width in mm (>= 0 and at most 1000, or empty / NA), got \"1e300\""));
    std::ofstream(bad.path()) << "year,A\n1901,1.2\n1902,1000\n";
    EXPECT_EQ(readRingWidths(bad.path()).cores[0].widthsMm[1], 1000.0);
}

// A config naming a series: the widths become the rings (years their count, width_mm their
// mean), and the resolved config carries them inline (it grows the same log without the file).
TEST(RingSeries, AConfigGrowsItsRingsFromASeriesAndWritesThemInline) {
    const test::TempPath dir("series_cfg");
    std::filesystem::create_directories(dir.path());
    std::filesystem::copy_file(kData + "oak-site.rwl", dir.path() + "/site.rwl");
    const std::string cfg = dir.path() + "/log.toml";
    std::ofstream(cfg) << "xylo = 1\n[rings]\nseries = \"site.rwl\"\nseries_id = \"XYZ01B\"\nwidth_mm = 3\n";
    const LoadedConfig c = loadConfig(ConfigSources{cfg, {}, {}, {}});
    EXPECT_EQ(c.config.rings.years, 22);
    EXPECT_EQ(c.config.rings.firstYear, 1951);
    EXPECT_NEAR(c.config.rings.widthMm,
                std::accumulate(c.config.rings.widthsMm.begin(), c.config.rings.widthsMm.end(), 0.0) / 22, 1e-12);
    bool said = false;
    for (const std::string& w : c.warnings) said = said || w.find("rings.width_mm has no effect") != std::string::npos;
    EXPECT_TRUE(said);
    const LogConfig again = parseConfig(toToml(c.config), "resolved.toml").config;
    EXPECT_EQ(again.rings.widthsMm, c.config.rings.widthsMm);
    EXPECT_EQ(again.rings.seriesSource, c.config.rings.seriesSource);
    EXPECT_EQ(toToml(again), toToml(c.config));

    // The earlywood and latewood files' own warnings are said too (here: no stop marker).
    std::ofstream(dir.path() + "/ew.rwl") << "XYZ01B  1951   100   100   100   100   100\n";
    std::ofstream(dir.path() + "/lw.rwl") << "XYZ01B  1951    50    50    50    50    50   999\n";
    std::ofstream(cfg) << "xylo = 1\n[rings]\nseries = \"site.rwl\"\nseries_id = \"XYZ01B\"\n"
                       << "series_earlywood = \"ew.rwl\"\nseries_latewood = \"lw.rwl\"\n";
    const LoadedConfig pair = loadConfig(ConfigSources{cfg, {}, {}, {}});
    said = false;
    for (const std::string& w : pair.warnings) said = said || w.find("ew.rwl: core XYZ01B (line 1) has no stop marker") != std::string::npos;
    EXPECT_TRUE(said);
    EXPECT_EQ(pair.config.rings.latewoodFractions.size(), 22u);

    std::ofstream(cfg) << "xylo = 1\n[rings]\nseries = \"site.rwl\"\nyears = 30\n";
    EXPECT_THAT(messageOf([&] { loadConfig(ConfigSources{cfg, {}, {}, {}}); }),
                HasSubstr("rings.years: the measured widths have 19 rings"));
    std::ofstream(cfg) << "xylo = 1\n[rings]\nseries = \"missing.rwl\"\n";
    EXPECT_THAT(messageOf([&] { loadConfig(ConfigSources{cfg, {}, {}, {}}); }), HasSubstr("rings.series: "));
    std::ofstream(cfg) << "xylo = 1\n[rings]\nseries_id = \"A\"\n";
    EXPECT_THAT(messageOf([&] { loadConfig(ConfigSources{cfg, {}, {}, {}}); }), HasSubstr("needs rings.series"));
}

/// Where along direction θ of the end face at height y the field's `value` crosses `level`,
/// between radii lo and hi (mm) where it is below and above: bisection to 1e-7 mm.
template <typename F>
double crossing(F&& value, double level, double lo, double hi) {
    for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        (value(mid) < level ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

// The Done-when of issue 16: grown from a series with swings of 3× from year to year, a missing
// ring, direction-dependent growth and eccentricity, every ring's width on the end face
// averaged around it (64 directions: the fluctuation's 8 harmonics and the eccentricity average
// out exactly over them) is the series' within 2 %, and its latewood fraction (from the
// earlywood–latewood boundary, where the latewood weight is ½) the EW/LW pair's within 0.05.
TEST(RingSeries, ALogGrownFromASeriesHasItsRingWidthsAndLatewoodFractions) {
    std::vector<double> ew = {0.9, 1.6, 0.3, 1.2, 0.4, 2.0, 0.002, 0.8, 1.1, 0.5, 1.3, 0.7},
                        lw = {0.5, 1.2, 0.1, 0.9, 0.6, 1.0, 0.001, 0.3, 1.0, 0.2, 0.4, 0.9};
    std::string widths, fractions;
    for (size_t j = 0; j < ew.size(); ++j) {
        widths += (j ? ", " : "") + formatNumber(ew[j] + lw[j]);
        fractions += (j ? ", " : "") + formatNumber(lw[j] / (ew[j] + lw[j]));
    }
    const LogConfig c = test::config("xylo = 1\nseed = 3\n[log]\nlength_mm = 100\n[rings]\nwidths_mm = [" + widths +
                                     "]\nlatewood_fractions = [" + fractions +
                                     "]\nfluctuation = 0.15\nfluctuation_years = 3\neccentricity = 0.1\n"
                                     "taper_mm_per_m = 5\ntransition = 0.1\n");
    const WoodField field(c);
    const double y = 0;  // the end face: below it the taper has not yet narrowed the first ring
    const int directions = 64;
    std::vector<double> width(ew.size(), 0.0), late(ew.size(), 0.0);
    for (int d = 0; d < directions; ++d) {
        const double th = 2 * kPi * d / directions;
        auto at = [&](double r) { return field.sample(Vec3d{r * std::cos(th), y, r * std::sin(th)}); };
        auto age = [&](double r) {  // beyond the bark (t = years), past every ring
            const WoodSample s = at(r);
            return s.inside ? s.ageYears : 1e9;
        };
        std::vector<double> edge(ew.size() + 1);
        edge[0] = 0;  // the pith
        for (size_t j = 1; j <= ew.size(); ++j) edge[j] = crossing(age, static_cast<double>(j), edge[j - 1], 40);
        for (size_t j = 0; j < ew.size(); ++j) {
            width[j] += (edge[j + 1] - edge[j]) / directions;
            const double boundary = crossing([&](double r) { return at(r).latewood; }, 0.5, edge[j] + 1e-9, edge[j + 1] - 1e-9);
            late[j] += (edge[j + 1] - boundary) / (edge[j + 1] - edge[j]) / directions;
        }
    }
    double worstWidth = 0, worstLate = 0;
    for (size_t j = 0; j < ew.size(); ++j) {
        const double want = ew[j] + lw[j];
        worstWidth = std::max(worstWidth, std::fabs(width[j] / want - 1));
        worstLate = std::max(worstLate, std::fabs(late[j] - lw[j] / want));
        EXPECT_NEAR(width[j], want, 0.02 * want) << "ring " << j;
        EXPECT_NEAR(late[j], lw[j] / want, 0.05) << "ring " << j;
    }
    std::cout << "worst ring width error " << worstWidth * 100 << " %, worst latewood fraction error " << worstLate << "\n";
}

}  // namespace
}  // namespace xylo
