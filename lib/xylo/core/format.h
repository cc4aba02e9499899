// Numbers in messages and resolved configs: the shortest text that reads back exactly.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace xylo {

/// "1.23 GB", "4.5 MB", "12.0 kB", "512 B".
inline std::string formatBytes(double b) {
    char buf[64];
    if (b >= 1e9) std::snprintf(buf, sizeof buf, "%.2f GB", b / 1e9);
    else if (b >= 1e6) std::snprintf(buf, sizeof buf, "%.1f MB", b / 1e6);
    else if (b >= 1e3) std::snprintf(buf, sizeof buf, "%.1f kB", b / 1e3);
    else std::snprintf(buf, sizeof buf, "%.0f B", b);
    return buf;
}

/// Shortest text that reads back as the same double ("0.2", "1e-05", "300").
inline std::string formatNumber(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    char buf[64];
    if (std::fabs(value) < 1e15 && std::floor(value) == value) {  // whole numbers without an exponent
        std::snprintf(buf, sizeof buf, "%.0f", value);
        return buf;
    }
    for (int precision = 1; precision <= 17; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, value);
        if (std::strtod(buf, nullptr) == value) break;
    }
    return buf;
}

/// A number rounded to `decimals` places (0 to 6) for messages, then as formatNumber ("12.5",
/// "3"); −0 reads "0".
inline std::string formatDecimals(double value, int decimals) {
    static constexpr double kScale[] = {1, 10, 100, 1000, 1e4, 1e5, 1e6};
    const double s = kScale[decimals < 0 ? 0 : decimals > 6 ? 6 : decimals];
    return formatNumber(std::round(value * s) / s + 0.0);
}

/// A number to `digits` significant digits, for messages ("0.00415"; formatNumber keeps every digit).
inline std::string formatSignificant(double value, int digits) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", digits, value);
    return buf;
}

/// The texts with `separator` between them ("a, b, c"; lines: "\n").
inline std::string joined(const std::vector<std::string>& texts, const std::string& separator) {
    std::string out;
    for (size_t i = 0; i < texts.size(); ++i) out += (i ? separator : "") + texts[i];
    return out;
}

}  // namespace xylo
