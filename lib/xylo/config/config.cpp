// Names of vessel kinds.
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

}  // namespace xylo
