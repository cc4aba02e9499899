// Closed triangle meshes of simple solids (outward triangles, mm): the tests' known volumes and
// the parts of the furniture the project generates itself.
#pragma once

#include "xylo/mesh/mesh.h"

namespace xylo::shapes {

/// The box [lo, hi]: 8 points, 12 triangles.
TriangleMesh box(const Vec3d& lo, const Vec3d& hi);
/// A cylinder about the axis through `base` along +y (height `heightMm`): a prism over a regular
/// `segments`-gon inscribed in the circle of `radiusMm` (its volume is the polygon's area × height).
TriangleMesh cylinder(const Vec3d& base, double radiusMm, double heightMm, int segments);
/// A torus about the y axis through `centre`: tube centre-line radius `ringMm`, tube radius `tubeMm`,
/// `around` × `tube` quads split in two, points on the surface (inscribed).
TriangleMesh torus(const Vec3d& centre, double ringMm, double tubeMm, int around, int tube);
/// Appends `b` to `a` (two components in one mesh).
void append(TriangleMesh& a, const TriangleMesh& b);

}  // namespace xylo::shapes
