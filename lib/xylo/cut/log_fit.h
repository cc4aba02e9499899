// The log a cutting list needs: for a part the log has no room for, the setting that would fit
// it; or the log grown just enough to hold every part (`xylo cut --grow-log`).
#pragma once

#include <string>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/cut/placement.h"

namespace xylo {

class Rings;
class WoodField;

/// The radius the rings reach at the most, before log.radius_mm caps it (the field's bound).
double ringsRadiusMm(const Rings& rings);

/// For a part too wide for the log (PartDoesNotFit, Radius): where the log's radius comes from
/// and the setting that would fit it, found in the logs that setting makes (the rings' own growth,
/// taper and waves): the cap log.radius_mm lifted, or the least rings.years whose bark, on every
/// side of the log, holds the part's end-face box all along its length (perhaps a ring or two more
/// than the least that places it). Text to append to the refusal ("; the log's radius is ...").
std::string logThatFits(const WoodField& logField, const PartDoesNotFit& e);

/// The parts placed in the log of `config`; with `grow`, packed from the bottom end and the log
/// grown just enough to hold them — more rings (log.radius_mm lifted) for a part too wide, more
/// length for one too long or crowded out (to the least that holds it above the parts before it,
/// in whole centimetres) — each step said in `grew` ("rings.years 80 -> 146"). Without it, a part
/// the log has no room for is refused (InputError) with the setting that would fit.
std::vector<PlacedPart> placeGrowing(LogConfig& config, bool grow, const std::vector<MeshPart>& parts,
                                     const std::vector<PlacementRequest>& requests, PackOptions pack, double voxelMm,
                                     std::vector<std::string>& grew);

}  // namespace xylo
