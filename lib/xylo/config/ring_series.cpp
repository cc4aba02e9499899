// Tucson (.rwl) and CSV ring-width files, and one series of them as a log's rings.
#include "xylo/config/ring_series.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"

namespace xylo {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string trim(const std::string& s) {
    size_t a = 0, b = s.size();
    while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
    return s.substr(a, b - a);
}

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::optional<long> parseInteger(const std::string& text) {
    const std::string t = trim(text);
    if (t.empty()) return std::nullopt;
    size_t i = (t[0] == '-' || t[0] == '+') ? 1 : 0;
    if (i == t.size()) return std::nullopt;
    for (size_t k = i; k < t.size(); ++k)
        if (!std::isdigit(static_cast<unsigned char>(t[k]))) return std::nullopt;
    if (t.size() - i > 9) return std::nullopt;  // no year or width has ten digits (and stol would throw)
    return std::stol(t);
}

std::optional<double> parseDecimal(const std::string& text) {
    const std::string t = trim(text);
    if (t.empty()) return std::nullopt;
    std::istringstream in(t);
    in.imbue(std::locale::classic());
    double v = 0;
    in >> v;
    if (!in || in.peek() != std::char_traits<char>::eof()) return std::nullopt;
    return v;
}

std::vector<std::string> readLines(const std::string& path) {
    checkReadable(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot read: " + std::strerror(errno));
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        lines.push_back(line);
    }
    return lines;
}

/// A core from `first` to `last` spans at most kMaxSpanYears (the oldest trees measured are under
/// 5000 years; a log grown from a series has at most 100000 rings): past that a year is a typo,
/// and filling the gap would ask for gigabytes. Found by tests/fuzz/fuzz_rings.
constexpr long kMaxSpanYears = 100000;
void requireSpan(const std::string& where, const std::string& id, long first, long last) {
    if (last - first > kMaxSpanYears)
        throw InputError(where + "core " + id + " would span the years " + std::to_string(first) + "–" +
                         std::to_string(last) + ": over " + std::to_string(kMaxSpanYears) + " years (a mistyped year?)");
}

std::string show(const std::string& s) { return "\"" + (s.size() > 40 ? s.substr(0, 40) + "…" : s) + "\""; }

struct TucsonLine {
    int number;
    std::string id;
    long year;
    std::vector<long> values;
};

RingWidthFile readTucson(const std::string& path, const std::vector<std::string>& lines) {
    RingWidthFile f;
    f.path = path;
    f.format = "tucson";
    std::vector<TucsonLine> data;
    for (size_t n = 0; n < lines.size(); ++n) {
        const std::string& line = lines[n];
        const int number = static_cast<int>(n + 1);
        if (trim(line).empty()) continue;
        const std::string where = path + ":" + std::to_string(number) + ": ";
        const auto year = line.size() >= 12 ? parseInteger(line.substr(8, 4)) : std::nullopt;
        if (!year) {
            if (data.empty() && number <= 3) {  // an ITRDB header line: site code, 1–3 in column 8, text
                if (line.size() > 9 && line[7] == '1' && (line[8] == ' ' || line[8] == '\t')) {
                    f.site = trim(line.substr(9, std::min<size_t>(52, line.size() - 9)));
                    if (line.size() > 61) f.species = trim(line.substr(61, 4));
                }
                continue;
            }
            throw InputError(where + "expected a core ID in columns 1–8 and a year in columns 9–12 (Tucson format), got " +
                             show(line));
        }
        TucsonLine t{number, trim(line.substr(0, 8)), *year, {}};
        if (t.id.empty()) throw InputError(where + "no core ID in columns 1–8");
        // Widths: six characters each from column 13; or, where a file's fields drift, separated
        // by spaces (dendro software reads both).
        const std::string rest = line.substr(12);
        bool fixed = true;
        for (size_t k = 0; k < rest.size(); k += 6) {
            const std::string field = rest.substr(k, 6);
            if (trim(field).empty()) continue;
            const auto v = parseInteger(field);
            if (!v) {
                fixed = false;
                break;
            }
            t.values.push_back(*v);
        }
        if (!fixed) {
            t.values.clear();
            std::istringstream words(rest);
            for (std::string w; words >> w;) {
                const auto v = parseInteger(w);
                if (!v)
                    throw InputError(where + "expected ring widths as whole numbers (six characters each from column 13), got " +
                                     show(w));
                t.values.push_back(*v);
            }
        }
        if (t.values.size() > 10)
            throw InputError(where + "expected at most ten widths on a line (a decade), got " +
                             std::to_string(t.values.size()));
        data.push_back(std::move(t));
    }
    // The units, as dendro software tells them: a file with a −9999 stop marker is in 0.001 mm
    // (999 is then a width), otherwise in 0.01 mm with 999 as the stop marker.
    bool thousandths = false;
    for (const TucsonLine& t : data)
        for (long v : t.values) thousandths = thousandths || v == -9999;
    f.unitMm = thousandths ? 0.001 : 0.01;
    const long stop = thousandths ? -9999 : 999;

    std::map<std::string, size_t> index;
    std::vector<bool> stopped;
    std::vector<int> stopLine;
    for (const TucsonLine& t : data) {
        const std::string where = path + ":" + std::to_string(t.number) + ": ";
        auto it = index.find(t.id);
        if (it == index.end()) {
            it = index.emplace(t.id, f.cores.size()).first;
            f.cores.push_back(RingCore{t.id, static_cast<int>(t.year), {}, t.number});
            stopped.push_back(false);
            stopLine.push_back(0);
        }
        RingCore& core = f.cores[it->second];
        if (stopped[it->second])
            throw InputError(where + "core " + t.id + " goes on after its stop marker (line " +
                             std::to_string(stopLine[it->second]) + ")");
        const long expected = core.firstYear + static_cast<long>(core.widthsMm.size());
        if (t.year < expected)
            throw InputError(where + "core " + t.id + ": the line starts at " + std::to_string(t.year) +
                             ", but its widths already reach " + std::to_string(expected - 1) + " (years must increase)");
        requireSpan(where, core.id, core.firstYear, t.year + static_cast<long>(t.values.size()));
        while (core.firstYear + static_cast<long>(core.widthsMm.size()) < t.year) core.widthsMm.push_back(kNaN);
        for (long v : t.values) {
            if (stopped[it->second]) break;
            if (v == stop) {
                stopped[it->second] = true;
                stopLine[it->second] = t.number;
            } else if (v < 0) {
                core.widthsMm.push_back(kNaN);  // not measured
            } else {
                core.widthsMm.push_back(static_cast<double>(v) / (thousandths ? 1000.0 : 100.0));  // correctly rounded
            }
        }
    }
    if (f.cores.empty()) throw InputError(path + ": no ring widths (expected Tucson lines: ID, year, widths)");
    for (size_t c = 0; c < f.cores.size(); ++c)
        if (!stopped[c])
            f.warnings.push_back(path + ": core " + f.cores[c].id + " (line " + std::to_string(f.cores[c].firstLine) +
                                 ") has no stop marker (999 or -9999): read to the end of its lines");
    return f;
}

std::vector<std::string> splitCsv(const std::string& line) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char ch : line) {
        if (ch == '"') quoted = !quoted;
        else if (ch == ',' && !quoted) cells.push_back(trim(cell)), cell.clear();
        else cell += ch;
    }
    cells.push_back(trim(cell));
    return cells;
}

// A ring a metre wide is no tree's: a CSV value beyond it is a mistake (a unit, a column), not a
// measurement. (A Tucson field has six digits of 0.01 mm at most.)
constexpr double kMaxCsvWidthMm = 1000;

RingWidthFile readCsv(const std::string& path, const std::vector<std::string>& lines) {
    RingWidthFile f;
    f.path = path;
    f.format = "csv";
    f.unitMm = 1.0;
    size_t n = 0;
    while (n < lines.size() && trim(lines[n]).empty()) ++n;
    if (n == lines.size()) throw InputError(path + ": empty (expected a header row year,CORE,... and widths in mm)");
    std::vector<std::string> header = splitCsv(lines[n]);
    if (header.size() < 2 || parseDecimal(header[0]))
        throw InputError(path + ":" + std::to_string(n + 1) +
                         ": expected a header row naming the columns, year first (year,CORE1,CORE2,...), got " +
                         show(lines[n]));
    for (size_t c = 1; c < header.size(); ++c) {
        if (header[c].empty()) throw InputError(path + ":" + std::to_string(n + 1) + ": column " + std::to_string(c + 1) + " has no name");
        f.cores.push_back(RingCore{header[c], 0, {}, static_cast<int>(n + 1)});
    }
    std::optional<long> previous;
    long first = 0;
    for (++n; n < lines.size(); ++n) {
        if (trim(lines[n]).empty()) continue;
        const std::string where = path + ":" + std::to_string(n + 1) + ": ";
        const std::vector<std::string> cells = splitCsv(lines[n]);
        if (cells.size() != header.size())
            throw InputError(where + "expected " + std::to_string(header.size()) + " columns as the header has, got " +
                             std::to_string(cells.size()));
        const auto year = parseInteger(cells[0]);
        if (!year) throw InputError(where + "expected a year in the first column, got " + show(cells[0]));
        if (previous && *year <= *previous)
            throw InputError(where + "year " + std::to_string(*year) + " after " + std::to_string(*previous) +
                             " (years must increase)");
        if (!previous) first = *year;
        for (size_t c = 1; c < cells.size(); ++c) {
            RingCore& core = f.cores[c - 1];
            core.firstYear = static_cast<int>(first);
            requireSpan(where, core.id, first, *year);
            while (first + static_cast<long>(core.widthsMm.size()) < *year) core.widthsMm.push_back(kNaN);
            const std::string v = lower(cells[c]);
            if (v.empty() || v == "na" || v == "nan") {
                core.widthsMm.push_back(kNaN);
                continue;
            }
            const auto w = parseDecimal(cells[c]);
            if (!w || *w < 0 || *w > kMaxCsvWidthMm)
                throw InputError(where + "column " + header[c] +
                                 ": expected a width in mm (>= 0 and at most 1000, or empty / NA), got " + show(cells[c]));
            core.widthsMm.push_back(*w);
        }
        previous = year;
    }
    if (!previous) throw InputError(path + ": a header but no rows of widths");
    return f;
}

const RingCore* findCore(const RingWidthFile& f, const std::string& id) {
    for (const RingCore& c : f.cores)
        if (c.id == id) return &c;
    for (const RingCore& c : f.cores)
        if (lower(c.id) == lower(id)) return &c;
    return nullptr;
}

bool isPart(const std::string& id) {
    const std::string l = lower(id);
    return l.size() > 2 && (l.compare(l.size() - 2, 2, "ew") == 0 || l.compare(l.size() - 2, 2, "lw") == 0);
}

std::string coreList(const RingWidthFile& f) {
    std::string s;
    for (size_t i = 0; i < f.cores.size() && i < 12; ++i) s += (i ? ", " : "") + f.cores[i].id;
    if (f.cores.size() > 12) s += ", … (" + std::to_string(f.cores.size()) + " in all)";
    return s;
}

/// A year-indexed series: values from `first` on, NaN where not measured.
/// The width of `year` in widths starting at `first`; NaN outside them.
double widthIn(int first, const std::vector<double>& widths, int year) {
    const long i = static_cast<long>(year) - first;
    return i >= 0 && i < static_cast<long>(widths.size()) ? widths[static_cast<size_t>(i)] : kNaN;
}

struct Years {
    int first = 0;
    std::vector<double> v;
    double at(int year) const { return widthIn(first, v, year); }
    int last() const { return first + static_cast<int>(v.size()) - 1; }
};

Years yearsOf(const RingCore& c) { return Years{c.firstYear, c.widthsMm}; }

/// [a, b): the indices from the first to the last measured (finite) width; a == b when none is.
std::pair<size_t, size_t> measuredSpan(const std::vector<double>& widths) {
    size_t a = 0, b = widths.size();
    while (a < b && !std::isfinite(widths[a])) ++a;
    while (b > a && !std::isfinite(widths[b - 1])) --b;
    return {a, b};
}

/// The site's chronology: the mean of the cores' widths year by year (over those measured that
/// year), over the longest run of years that at least `minCores` cores cover (a core covers
/// the years from its first to its last measured ring); 0: half the most any year has, rounded
/// up. The years before and after are left out: there the mean is of a few cores, or of one.
struct Chronology {
    Years years;
    int minCores = 0;           ///< the threshold used
    int mostCores = 0;          ///< the most cores any year has
    int coresLo = 0, coresHi = 0;  ///< the fewest and most measured in a year of the run
    int used = 0;               ///< cores with a ring in the run
    int siteFirst = 0, siteLast = 0;  ///< the years any core covers
};

Chronology chronologyOf(const std::vector<const RingCore*>& cores, int minCores) {
    Chronology m;
    if (cores.empty()) return m;
    struct Span {
        const RingCore* core;
        int first, last;  ///< measured years
    };
    std::vector<Span> spans;
    for (const RingCore* c : cores) {
        const auto [a, b] = measuredSpan(c->widthsMm);
        if (a < b) spans.push_back({c, c->firstYear + static_cast<int>(a), c->firstYear + static_cast<int>(b) - 1});
    }
    if (spans.empty()) return m;
    int lo = spans[0].first, hi = spans[0].last;
    for (const Span& sp : spans) lo = std::min(lo, sp.first), hi = std::max(hi, sp.last);
    m.siteFirst = lo;
    m.siteLast = hi;
    // Cores covering each year (a difference array over the site's span).
    std::vector<int> depth(static_cast<size_t>(hi - lo) + 2, 0);
    for (const Span& sp : spans) ++depth[static_cast<size_t>(sp.first - lo)], --depth[static_cast<size_t>(sp.last - lo) + 1];
    for (size_t i = 1; i < depth.size(); ++i) depth[i] += depth[i - 1];
    depth.pop_back();
    m.mostCores = *std::max_element(depth.begin(), depth.end());
    m.minCores = minCores > 0 ? minCores : (m.mostCores + 1) / 2;
    if (m.minCores > m.mostCores) return m;  // no year has that many
    // The longest run at or above the threshold (the latest of equal runs: the better measured end).
    size_t bestA = 0, bestB = 0;
    for (size_t i = 0; i < depth.size();) {
        if (depth[i] < m.minCores) {
            ++i;
            continue;
        }
        size_t j = i;
        while (j < depth.size() && depth[j] >= m.minCores) ++j;
        if (j - i >= bestB - bestA) bestA = i, bestB = j;
        i = j;
    }
    m.years.first = lo + static_cast<int>(bestA);
    m.coresLo = std::numeric_limits<int>::max();
    std::vector<bool> contributes(spans.size(), false);
    for (size_t i = bestA; i < bestB; ++i) {
        const int y = lo + static_cast<int>(i);
        double sum = 0;
        int n = 0;
        for (size_t k = 0; k < spans.size(); ++k) {  // read in place (a Years of the core would copy it)
            const double w = widthIn(spans[k].core->firstYear, spans[k].core->widthsMm, y);
            if (std::isfinite(w)) sum += w, ++n, contributes[k] = true;
        }
        m.years.v.push_back(n ? sum / n : kNaN);
        m.coresLo = std::min(m.coresLo, n);
        m.coresHi = std::max(m.coresHi, n);
    }
    m.used = static_cast<int>(std::count(contributes.begin(), contributes.end(), true));
    return m;
}

/// The mean of the cores year by year over the longest run of years some core covers (the
/// earlywood and latewood parts, looked up by year within the total's run).
Years meanOf(const std::vector<const RingCore*>& cores) { return chronologyOf(cores, 1).years; }

/// "1 core", "3 cores".
std::string plural(int n, const char* noun) { return std::to_string(n) + " " + noun + (n == 1 ? "" : "s"); }

std::string yearRanges(const std::vector<int>& years) {
    std::string s;
    for (size_t i = 0; i < years.size();) {
        size_t j = i;
        while (j + 1 < years.size() && years[j + 1] == years[j] + 1) ++j;
        s += (s.empty() ? "" : ", ") + std::to_string(years[i]) + (j > i ? "–" + std::to_string(years[j]) : "");
        i = j + 1;
        if (s.size() > 200 && i < years.size()) {
            s += ", …";
            break;
        }
    }
    return s;
}

}  // namespace

RingWidthFile readRingWidths(const std::string& path) {
    const std::vector<std::string> lines = readLines(path);
    std::string ext = lower(path.size() >= 4 ? path.substr(path.size() - 4) : "");
    return ext == ".csv" ? readCsv(path, lines) : readTucson(path, lines);
}

bool isMeanSeriesId(const std::string& id) { return lower(id) == "mean"; }

namespace {

/// Earlywood or latewood widths (suffix "ew" or "lw"): a file of their own (its core of the
/// series' name, or every core for the mean), else the series' suffixed cores of `total`.
std::optional<Years> partYears(const RingWidthFile& total, const RingWidthFile* file, const char* suffix, bool mean,
                               const std::string& name) {
    if (mean) {
        std::vector<const RingCore*> cores;
        const RingWidthFile& f = file ? *file : total;
        for (const RingCore& c : f.cores)  // a file of its own: every core; else the suffixed ones
            if (file || (isPart(c.id) && lower(c.id).substr(c.id.size() - 2) == suffix)) cores.push_back(&c);
        if (cores.empty()) return std::nullopt;
        return meanOf(cores);
    }
    const RingCore* c = file ? findCore(*file, name) : findCore(total, name + suffix);
    if (!c && file) c = findCore(*file, name + suffix);
    if (!c) {
        if (file)
            throw InputError(file->path + ": no core " + name + " (the " + (std::string(suffix) == "ew" ? "earlywood" : "latewood") +
                             " of the series); it has " + coreList(*file));
        return std::nullopt;
    }
    return yearsOf(*c);
}

/// The total widths year by year: the mean of the cores (the chronology, which it sets), the
/// named core, or earlywood + latewood.
Years totalWidths(const RingWidthFile& total, const std::string& id, const std::string& name, bool mean, int minCores,
                  const std::optional<Years>& ew, const std::optional<Years>& lw, Chronology& chronology) {
    Years widths;
    std::vector<RingCore> sums;  // a file of earlywood and latewood cores alone: each ID's total
    if (mean) {
        std::vector<const RingCore*> cores;
        for (const RingCore& c : total.cores)
            if (!isPart(c.id)) cores.push_back(&c);
        if (cores.empty()) {
            for (const RingCore& e : total.cores) {
                if (!isPart(e.id) || lower(e.id).substr(e.id.size() - 2) != "ew") continue;
                const std::string base = e.id.substr(0, e.id.size() - 2);
                const RingCore* l = nullptr;
                for (const RingCore& c : total.cores)
                    if (isPart(c.id) && lower(c.id) == lower(base) + "lw") l = &c;
                if (!l) continue;
                RingCore t;
                t.id = base;
                t.firstYear = std::min(e.firstYear, l->firstYear);
                const int last = std::max(e.firstYear + static_cast<int>(e.widthsMm.size()),
                                          l->firstYear + static_cast<int>(l->widthsMm.size())) - 1;
                for (int y = t.firstYear; y <= last; ++y)
                    t.widthsMm.push_back(widthIn(e.firstYear, e.widthsMm, y) + widthIn(l->firstYear, l->widthsMm, y));
                sums.push_back(std::move(t));
            }
            for (const RingCore& t : sums) cores.push_back(&t);
        }
        if (!cores.empty()) {
            chronology = chronologyOf(cores, minCores);
            if (chronology.mostCores == 0)
                throw InputError(total.path + ": the mean of " + std::to_string(cores.size()) + " cores has no measured ring");
            if (chronology.minCores > chronology.mostCores && chronology.mostCores > 0)
                throw InputError(total.path + ": rings.series_min_cores = " + std::to_string(minCores) +
                                 ": no year has that many cores measured (at most " +
                                 std::to_string(chronology.mostCores) + " of the " + std::to_string(cores.size()) + ")");
            widths = chronology.years;
        }
    } else if (const RingCore* c = findCore(total, name)) {
        widths = yearsOf(*c);
    }
    if (widths.v.empty()) {
        if (ew && lw) {  // the total as earlywood + latewood
            widths.first = std::min(ew->first, lw->first);
            for (int y = widths.first; y <= std::max(ew->last(), lw->last()); ++y) widths.v.push_back(ew->at(y) + lw->at(y));
        } else {
            throw InputError(total.path + ": no core " + (name.empty() ? id : name) + "; it has " + coreList(total) +
                             (mean ? "" : " (or series_id = \"mean\" for the mean of them all)"));
        }
    }
    return widths;
}

/// Missing rings (width 0) grown at the file's unit, gaps (not measured) interpolated linearly;
/// a warning for each kind.
void fillMissing(RingSeries& s, const RingWidthFile& total, const std::string& coreName) {
    std::vector<int> missing, gaps;
    const double floorMm = total.unitMm < 1 ? total.unitMm : 0.001;
    for (size_t i = 0; i < s.widthsMm.size(); ++i) {
        double& w = s.widthsMm[i];
        if (std::isfinite(w) && w <= 0) {
            w = floorMm;
            missing.push_back(s.firstYear + static_cast<int>(i));
        } else if (!std::isfinite(w)) {
            size_t j = i;
            while (!std::isfinite(s.widthsMm[j])) ++j;  // the last is measured
            const double w0 = s.widthsMm[i - 1], w1 = s.widthsMm[j] > 0 ? s.widthsMm[j] : floorMm;
            for (size_t k = i; k < j; ++k) {
                s.widthsMm[k] = w0 + (w1 - w0) * static_cast<double>(k - i + 1) / static_cast<double>(j - i + 1);
                gaps.push_back(s.firstYear + static_cast<int>(k));
            }
        }
    }
    if (!missing.empty())
        s.warnings.push_back(total.path + ": " + coreName + ": missing ring" + (missing.size() > 1 ? "s" : "") + " (width 0) in " +
                             yearRanges(missing) + ": grown " + formatNumber(floorMm) +
                             " mm wide (the file's unit; the ring is absent on the measured radius, narrow elsewhere)");
    if (!gaps.empty())
        s.warnings.push_back(total.path + ": " + coreName + ": not measured in " + yearRanges(gaps) +
                             ": widths interpolated linearly from the years either side");
}

/// Latewood fractions, year by year, where earlywood and latewood are both measured.
void latewoodFractions(RingSeries& s, const RingWidthFile& total, const std::string& coreName,
                       const std::optional<Years>& ew, const std::optional<Years>& lw) {
    if (ew && lw) {
        std::vector<int> unknown;
        double sum = 0;
        int n = 0;
        s.latewoodFractions.resize(s.widthsMm.size(), kNaN);
        for (size_t i = 0; i < s.widthsMm.size(); ++i) {
            const int y = s.firstYear + static_cast<int>(i);
            const double e = ew->at(y), l = lw->at(y);
            if (std::isfinite(e) && std::isfinite(l) && e + l > 0) {
                s.latewoodFractions[i] = l / (e + l);
                sum += s.latewoodFractions[i];
                ++n;
            } else {
                unknown.push_back(y);
            }
        }
        if (n == 0) throw InputError(total.path + ": " + coreName + ": no year with both earlywood and latewood measured");
        for (double& f : s.latewoodFractions)
            if (!std::isfinite(f)) f = sum / n;
        if (!unknown.empty())
            s.warnings.push_back(total.path + ": " + coreName + ": earlywood or latewood not measured in " +
                                 yearRanges(unknown) + ": their latewood fraction is the series' mean, " +
                                 formatDecimals(sum / n, 3));
    } else if (ew || lw) {
        s.warnings.push_back(total.path + ": " + coreName + ": " + (ew ? "earlywood" : "latewood") + " widths without " +
                             (ew ? "latewood" : "earlywood") + " ones: the latewood fraction stays rings.latewood_fraction");
    }
}

/// The series' radius and description (file, core, years, rings; the mean's cores and years).
void describe(RingSeries& s, const RingWidthFile& total, const std::string& coreName, bool mean,
              const Chronology& chronology, int minCores) {
    const int last = s.firstYear + static_cast<int>(s.widthsMm.size()) - 1;
    std::string file = total.path;
    if (const size_t slash = file.find_last_of('/'); slash != std::string::npos) file = file.substr(slash + 1);
    double radius = 0;
    for (double w : s.widthsMm) radius += w;
    s.radiusMm = radius;
    s.description = file + ", " + coreName + (total.site.empty() ? "" : " (" + total.site + ")") + ", " +
                    std::to_string(s.firstYear) + "–" + std::to_string(last) + " (" + std::to_string(s.widthsMm.size()) +
                    " rings" + (total.format == "tucson" ? ", " + formatNumber(total.unitMm) + " mm units" : "") +
                    (s.latewoodFractions.empty() ? "" : ", earlywood and latewood") + ", radius " +
                    formatDecimals(radius, 1) + " mm)";
    if (mean) {
        // What the mean is of: the years kept, the cores in each, and what was left out.
        const Chronology& c = chronology;
        const int years = static_cast<int>(s.widthsMm.size());
        s.coresPerYearLo = c.coresLo;
        s.coresPerYearHi = c.coresHi;
        s.description += ": the site's chronology, the mean width of the cores measured each year, " +
                         (c.coresHi > c.coresLo ? std::to_string(c.coresLo) + "–" + plural(c.coresHi, "core")
                                                : plural(c.coresHi, "core")) +
                         " a year, over the " + plural(years, "year") + " at least " + plural(c.minCores, "core") +
                         " cover" + (c.minCores == 1 ? "s" : "") + " (" +
                         (minCores > 0 ? "rings.series_min_cores" : "half the most any year has, " + std::to_string(c.mostCores)) +
                         ")";
        if (c.siteFirst < s.firstYear || c.siteLast > last)
            s.description += "; the site's cores span " + std::to_string(c.siteFirst) + "–" + std::to_string(c.siteLast) +
                             ", the years outside left out";
    }
}

}  // namespace

RingSeries selectRingSeries(const RingWidthFile& total, const std::string& id, const RingWidthFile* earlywood,
                            const RingWidthFile* latewood, int minCores) {
    RingSeries s;
    const bool mean = isMeanSeriesId(id);
    std::string name = id;
    if (name.empty())
        for (const RingCore& c : total.cores)
            if (!isPart(c.id)) {
                name = c.id;
                break;
            }
    if (name.empty() && !total.cores.empty()) name = total.cores[0].id.substr(0, total.cores[0].id.size() - 2);

    // Earlywood and latewood: the pair of files, or the ID's EW/LW cores.
    const std::optional<Years> ew = partYears(total, earlywood, "ew", mean, name),
                               lw = partYears(total, latewood, "lw", mean, name);
    Chronology chronology;
    const Years widths = totalWidths(total, id, name, mean, minCores, ew, lw, chronology);
    // The measured span: from the first to the last measured year.
    const auto [a, b] = measuredSpan(widths.v);
    const std::string coreName = mean ? "the mean of " + plural(chronology.used, "core") : "core " + name;
    if (a == b) throw InputError(total.path + ": " + coreName + " has no measured ring");
    s.firstYear = widths.first + static_cast<int>(a);
    s.widthsMm.assign(widths.v.begin() + static_cast<long>(a), widths.v.begin() + static_cast<long>(b));

    fillMissing(s, total, coreName);
    latewoodFractions(s, total, coreName, ew, lw);
    describe(s, total, coreName, mean, chronology, minCores);
    return s;
}

}  // namespace xylo
