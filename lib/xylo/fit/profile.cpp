// Profile CSV files: a header naming the columns, comments, values checked line by line.
#include "xylo/fit/profile.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "xylo/config/toml_reader.h"  // editDistance
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/core/vec.h"

namespace xylo {

namespace {

std::string trim(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    for (std::string part; std::getline(ss, part, ',');) out.push_back(trim(part));
    if (!line.empty() && line.back() == ',') out.push_back("");
    return out;
}

}  // namespace

Profile readProfileCsv(const std::string& path, std::optional<double> ringWidthMm) {
    checkReadable(path);
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot read: " + std::strerror(errno));
    if (ringWidthMm && !(*ringWidthMm > 1e-6 && *ringWidthMm < 1e6))
        throw InputError::forParameter("readProfileCsv ringWidthMm", "expected a ring width in mm between 1e-6 and 1e6, got " +
                                                                   formatNumber(*ringWidthMm));
    Profile p;
    p.source = path;
    const std::vector<std::string> known = {"y_mm", "angle_deg", "offset_mm", "t_years", "r_mm", "weight"};
    int col[6] = {-1, -1, -1, -1, -1, -1};
    size_t columns = 0;
    bool header = false;
    int lineNo = 0;
    for (std::string raw; std::getline(in, raw);) {
        ++lineNo;
        std::string line = raw;
        if (lineNo == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
        if (const size_t hash = line.find('#'); hash != std::string::npos) line = line.substr(0, hash);
        if (trim(line).empty()) continue;
        const std::vector<std::string> fields = split(line);
        const std::string where = path + ":" + std::to_string(lineNo);
        if (!header) {
            header = true;
            columns = fields.size();
            for (size_t i = 0; i < fields.size(); ++i) {
                const auto it = std::find(known.begin(), known.end(), fields[i]);
                if (it == known.end()) {
                    std::string best;
                    int bestD = 1 << 30;
                    for (const std::string& k : known)
                        if (const int d = editDistance(fields[i], k); d < bestD) { bestD = d; best = k; }
                    throw InputError(where + ": unknown column \"" + fields[i] + "\"" +
                                     (bestD <= 3 ? " (did you mean " + best + "?)" : "") +
                                     "; expected y_mm, angle_deg or offset_mm, and optionally t_years or r_mm, weight");
                }
                const size_t k = static_cast<size_t>(it - known.begin());
                if (col[k] >= 0) throw InputError(where + ": column \"" + fields[i] + "\" named twice");
                col[k] = static_cast<int>(i);
            }
            if (col[0] < 0) throw InputError(where + ": missing column y_mm (the height along the tree axis)");
            if ((col[1] < 0) == (col[2] < 0))
                throw InputError(where + ": expected exactly one of the columns angle_deg (grain angle) or offset_mm "
                                         "(a traced fibre's tangential offset)");
            if (col[3] >= 0 && col[4] >= 0) throw InputError(where + ": give t_years or r_mm, not both");
            if (col[4] >= 0 && !ringWidthMm)
                throw InputError(where + ": column r_mm needs " + option("readProfileCsv ringWidthMm") +
                                 " MM to turn radii into growth times");
            p.kind = col[1] >= 0 ? ProfileKind::Slope : ProfileKind::Offset;
            continue;
        }
        if (fields.size() != columns)
            throw InputError(where + ": expected " + std::to_string(columns) + " values (as the header), got " +
                             std::to_string(fields.size()));
        auto number = [&](int k) {
            const std::string& text = fields[static_cast<size_t>(col[k])];
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (text.empty() || *end != 0)
                throw InputError(where + ": column " + known[static_cast<size_t>(k)] + ": expected a number, got \"" +
                                 text + "\"");
            if (!std::isfinite(v))
                throw InputError(where + ": column " + known[static_cast<size_t>(k)] + ": expected a finite number, got " +
                                 text);
            return v;
        };
        ProfilePoint q;
        q.line = lineNo;
        q.yMm = number(0);
        if (col[1] >= 0) {
            const double a = number(1);
            if (std::fabs(a) >= 89.0)
                throw InputError(where + ": column angle_deg: expected an angle in (−89, 89) degrees, got " +
                                 fields[static_cast<size_t>(col[1])]);
            q.value = std::tan(a * kPi / 180.0);
        } else {
            q.value = number(2);
        }
        if (col[3] >= 0) q.tYears = number(3);
        if (col[4] >= 0) q.tYears = number(4) / *ringWidthMm;
        if (q.tYears && *q.tYears < 0)
            throw InputError(where + ": column " + (col[3] >= 0 ? "t_years" : "r_mm") + ": expected a value >= 0, got " +
                             fields[static_cast<size_t>(col[3] >= 0 ? col[3] : col[4])]);
        if (col[5] >= 0) {
            q.weight = number(5);
            if (!(q.weight > 0)) throw InputError(where + ": column weight: expected a number > 0");
        }
        p.points.push_back(q);
    }
    if (!header) throw InputError(path + ": empty: expected a header row (y_mm, angle_deg or offset_mm, …) and data");
    if (p.points.empty()) throw InputError(path + ": no data rows after the header");
    return p;
}

void writeProfileCsv(const std::string& path, const Profile& profile, const std::string& comment) {
    bool anyT = false;
    for (const ProfilePoint& q : profile.points) anyT = anyT || q.tYears.has_value();
    const bool slope = profile.kind == ProfileKind::Slope;
    std::string out = "# " + comment + "\n";
    out += std::string("y_mm,") + (slope ? "angle_deg" : "offset_mm") + (anyT ? ",t_years" : "") + ",weight\n";
    char line[160];
    size_t steep = 0;
    for (const ProfilePoint& q : profile.points) {
        const double value = slope ? std::atan(q.value) * 180.0 / kPi : q.value;
        if (slope && std::fabs(value) >= 89.0) {  // what readProfileCsv refuses
            ++steep;
            continue;
        }
        int n = std::snprintf(line, sizeof line, "%.17g,%.17g", q.yMm, value);
        if (anyT) n += std::snprintf(line + n, sizeof line - n, ",%.17g", q.tYears.value_or(0.0));
        std::snprintf(line + n, sizeof line - n, ",%.17g\n", q.weight);
        out += line;
    }
    if (steep) out += "# " + std::to_string(steep) + " points steeper than 89 degrees left out\n";
    writeFileAtomic(path, out);
}

}  // namespace xylo
