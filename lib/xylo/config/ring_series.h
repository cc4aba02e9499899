// Measured ring widths (dendrochronology): the Tucson decadal format (.rwl) of the International
// Tree-Ring Data Bank, and the CSV tree-ring tools export (a year column, a column per core).
//
// Tucson: each line is a core's ID (columns 1–8), a year (9–12) and up to ten widths of six
// characters each, the first for that year; a series ends with a stop marker, 999 when the
// widths are in 0.01 mm and −9999 when in 0.001 mm (the units are read from it, as dendro
// software does). Up to three ITRDB header lines (site code, line number 1–3, site name and
// species) may come first. A width of 0 is a missing (locally absent) ring; negative values
// other than the stop markers and years with no line are not measured (gaps).
// CSV: a header row `year,CORE1,CORE2,…` (the first column the calendar year) and widths in mm,
// empty or NA where not measured.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace xylo {

struct RingCore {
    std::string id;
    int firstYear = 0;
    std::vector<double> widthsMm;  ///< from firstYear on; NaN where not measured
    int firstLine = 0;             ///< where the core starts in its file (1-based)
};

struct RingWidthFile {
    std::string path;
    std::string format;        ///< "tucson" or "csv"
    double unitMm = 0.01;      ///< the file's unit (0.01 or 0.001 mm for Tucson, 1 for CSV)
    std::string site, species; ///< from an ITRDB header, when the file has one
    std::vector<RingCore> cores;  ///< in the file's order
    std::vector<std::string> warnings;
};

/// Reads a .rwl (Tucson) or .csv file. InputError with the file, line and what was expected for
/// a malformed line, a core whose years go backwards, mixed units, or no core at all.
RingWidthFile readRingWidths(const std::string& path);

/// One series as the rings of a log: every year from the pith (firstYear) to the bark.
struct RingSeries {
    int firstYear = 0;
    std::vector<double> widthsMm;           ///< every ring > 0 (missing rings and gaps filled)
    std::vector<double> latewoodFractions;  ///< per ring, from earlywood and latewood widths; empty if none
    std::string description;                ///< "site.rwl, core ABC01A, 1650–1990 (341 rings, 0.01 mm units, radius 312.5 mm)"
    double radiusMm = 0;                    ///< the widths' sum: the log's radius they grow
    int coresPerYearLo = 1, coresPerYearHi = 1;  ///< the mean: the fewest and most cores in a year
    std::vector<std::string> warnings;      ///< what was filled and how, by year
};

/// Whether a series ID asks for the site's mean ("mean", in any case).
bool isMeanSeriesId(const std::string& id);

/// Which widths: `id` a core of `total` ("" = the first), or "mean": the site's chronology, the
/// mean width of the cores measured each year, over the longest run of years that at least
/// `minCores` cores cover (a core covers its first to its last measured year; 0: half the most
/// cores any year has, rounded up) — not over every year some core has, where the mean would be
/// of one core at the ends and the log a tree no core measured. The description says which years,
/// how many cores a year and the radius; InputError when no year has minCores cores. Earlywood and latewood come from `earlywood`/`latewood` files
/// (the same core ID) or, when those are null, from cores ID+"EW" and ID+"LW" of `total`; a file
/// with only those two gives the total as their sum. A missing ring (0) is grown as one of the
/// file's unit (the narrowest it can measure) and gaps are interpolated linearly between the
/// measured years on either side; both are said in warnings. InputError names the file and the
/// core for an unknown ID (listing those there are) or a series with no measured year.
RingSeries selectRingSeries(const RingWidthFile& total, const std::string& id, const RingWidthFile* earlywood = nullptr,
                            const RingWidthFile* latewood = nullptr, int minCores = 0);

}  // namespace xylo
