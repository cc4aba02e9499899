// A part's bounding box, oriented to the part (CGAL's optimal bounding box behind this interface).
#pragma once

#include "xylo/mesh/mesh.h"

namespace xylo {

/// A part's bounding box in its own frame: centre, unit axes from longest to shortest
/// (right-handed: axis[2] = axis[0] × axis[1]) and half-extents. The mesh's own axes when its
/// axis-aligned box is within 2 % of the volume of the oriented one (a part modelled along its
/// axes, as designers do; the placement's rotation then maps them exactly), else the oriented
/// box (CGAL's optimal bounding box, seeded: the same every run).
struct PartBox {
    Vec3d centre;
    Vec3d axis[3];
    double halfMm[3] = {0, 0, 0};
};
PartBox partBox(const TriangleMesh& mesh);

}  // namespace xylo
