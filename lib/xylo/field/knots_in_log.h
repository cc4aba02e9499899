// Which of a config's branches leave a knot in the log (or a box of it), and where along each
// branch its knot is live and dead: what `xylo knots` lists, and what tells a bake that its knot
// grid would hold nothing.
#pragma once

#include <optional>
#include <vector>

#include "xylo/core/vec.h"
#include "xylo/field/wood_field.h"

namespace xylo {

struct KnotInLog {
    int index = 0;                 ///< the branch's index in field.knots()->index().branches()
    double liveToMm = 0;           ///< distance from the pith along the axis where it dies (+inf: the bark)
    double deadToMm = 0;           ///< where it is overgrown (+inf: the bark)
    Vec3d deathPointMm;            ///< the axis' point where it dies (or where it is overgrown, or leaves the log)
};

/// The branches of `field` whose knot — from the pith to where it is overgrown or leaves the log —
/// comes within the branch's largest radius of the log's length (or of `box`'s heights), in
/// index order. The stem's growth time along a branch's axis (the rings alone: a knot does not
/// move the stem's layers) tells where the knot dies and is overgrown; each by bisection to
/// 2^-50 of the axis' length in the log. Empty when the field has no knots.
std::vector<KnotInLog> knotsInLog(const WoodField& field, const std::optional<BoxMm>& box = std::nullopt);

}  // namespace xylo
