// Names of vessel kinds and knot placements; the block's placement.
#include "xylo/config/config.h"

namespace xylo {

std::optional<Placement> blockPlacement(const LogConfig& config) {
    if (!config.block.placement) return std::nullopt;
    const auto& m = *config.block.placement;
    Placement p;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) p.r[i][j] = m[4 * i + j];
    p.tMm = {m[3], m[7], m[11]};
    return p;
}

const char* vesselKindName(VesselKind kind) {
    switch (kind) {
        case VesselKind::None: return "none";
        case VesselKind::Diffuse: return "diffuse";
        case VesselKind::Ring: return "ring";
        case VesselKind::SemiRing: return "semi-ring";
    }
    return "?";
}

const char* knotPlacementName(KnotPlacement placement) {
    switch (placement) {
        case KnotPlacement::None: return "none";
        case KnotPlacement::Whorls: return "whorls";
        case KnotPlacement::Scattered: return "scattered";
    }
    return "?";
}

}  // namespace xylo
