// Names of vessel kinds and knot placements.
#include "xylo/config/config.h"

namespace xylo {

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
