// A measured grain profile: the slope of grain (or a traced fibre's tangential offset) along the
// tree axis, from a CSV file or from a face image, ready to be fitted.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace xylo {

/// What the values of a profile are.
enum class ProfileKind {
    Slope,   ///< tan(grain angle): G, positive where the fibre leans toward +θ as it rises
    Offset,  ///< tangential offset of a traced fibre or scribe line, mm (∫G dy + a constant)
};

struct ProfilePoint {
    double yMm;                    ///< height along the tree axis, log frame, mm
    double value;                  ///< G (Slope) or the offset in mm (Offset)
    double weight = 1;             ///< relative weight (1 / σ² up to a common factor)
    std::optional<double> tYears = std::nullopt;  ///< growth time of the point, for interlocked/trend fits
    int line = 0;                  ///< the CSV line it came from (0: not from a file)
};

struct Profile {
    ProfileKind kind = ProfileKind::Slope;
    std::vector<ProfilePoint> points;
    std::string source;  ///< the file (for messages and the fit's report)
};

/// Reads a profile CSV: a header row naming the columns (y_mm and one of angle_deg or
/// offset_mm; optional t_years or r_mm, and weight), '#' comments and blank lines allowed.
/// angle_deg becomes the slope tan(angle); r_mm becomes growth time r / ringWidthMm, which
/// must then be given. Throws InputError naming the file, the line and the column for missing
/// or unknown columns, non-numeric or NaN values, non-positive weights.
Profile readProfileCsv(const std::string& path, std::optional<double> ringWidthMm = std::nullopt);

/// Writes a profile as CSV that readProfileCsv reads back: `# comment`, then y_mm, angle_deg
/// (slopes) or offset_mm, t_years when any point has one, and weight; full precision (17
/// significant digits), atomically (a temporary file renamed into place). Slopes of 89° or
/// more, which readProfileCsv refuses, are left out (a closing comment counts them).
void writeProfileCsv(const std::string& path, const Profile& profile, const std::string& comment);

}  // namespace xylo
