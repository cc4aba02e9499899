// The cutting list as a woodworker checks it: the log's end face with its rings and every part's
// footprint, and a side view with the parts' heights, labelled by part name (cairo, PNG or SVG).
#pragma once

#include <string>
#include <vector>

#include "xylo/cut/placement.h"

namespace xylo {

class WoodField;

struct LayoutPart {
    std::string name;
    PlacedPart placed;
};

/// InputError unless `path` ends in .png or .svg (case-insensitive). Does not touch the file system.
void checkLayoutPath(const std::string& path);

/// Draws the layout and writes it to `path` whole or not at all. Left: the end face at mid-height
/// (every ring's outline, the bark, the pith) with each part's box projected on it; right: the log
/// seen from the side (x across, the tree axis up) with each part's box projected on that plane.
/// Each part in its own colour, with its name and sawing pattern. The format is `formatOf`'s
/// extension (default: the path's own; a temporary's path may have none). RuntimeError on I/O.
void writeLayout(const std::string& path, const WoodField& field, const std::vector<LayoutPart>& parts,
                 const std::string& formatOf = "");

}  // namespace xylo
