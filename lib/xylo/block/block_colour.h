// The block fit's colour stage (internal to block/): the earlywood and latewood colours and the
// latewood fraction by ring phase, and, for rings found in the photos, where in the ring the
// lines found lie.
#pragma once

#include <string>
#include <vector>

#include "xylo/block/block_faces.h"
#include "xylo/config/config.h"

namespace xylo::block {

/// Sets c's earlywood and latewood colours and latewood fraction to those that match the faces'
/// photos best (least squares on linear RGB against the latewood weight of each pixel's growth
/// time), knot pixels left out. With `findPhase` the growth time is also shifted by a phase φ
/// in [0, 1) (the ring lines found in photos are dark bands, not boundaries): the best φ is
/// returned (0 without). Leaves c's colours and adds a note when the photos do not vary with the
/// ring phase.
double fitColours(LogConfig& c, const std::vector<BlockFace>& faces, bool findPhase, std::vector<std::string>& notes);

/// The boundaries' radii `rho` (increasing) moved to growth time a − φ of the rings they bound
/// (a boundary's radius interpolated between its neighbours, the first extrapolated inward): the
/// true boundaries when the model's growth time a, shifted by φ, matched the photos.
std::vector<double> shiftBoundaries(const std::vector<double>& rho, double phase);

}  // namespace xylo::block
