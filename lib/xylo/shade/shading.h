// The chatoyancy ("moku") shading of Kawai 2000 §7: the fibre's dive angle, eq. 4 in the paper's
// set-up, and its 3D form for any light and view (docs/model.md eqs. 40–42).
#pragma once

#include "xylo/core/vec.h"

namespace xylo {

/// α = asin(−d·n): positive where the fibre (d, y-positive) goes into the wood as it runs up
/// the tree; n is the face's unit normal toward the viewer. Radians.
double diveAngle(const Vec3d& fiber, const Vec3d& normal);

/// Eq. 4 with L_I = 1: k_d cos δ + k_s cos^n(δ − α), the view along the normal and the light
/// in the plane of the normal and the up direction at incidence δ (δ > 0 toward up). The cosine
/// powers are clamped at zero, as a light behind the face lights nothing.
double kawaiEq4(double kd, double ks, double shininess, double deltaRad, double alphaRad);

/// The light direction of incidence δ in the plane of n and u: cos δ·n + sin δ·u.
Vec3d lightAtIncidence(const Vec3d& normal, const Vec3d& up, double deltaRad);

/// The 3D form: diffuse max(0, n·l) about the geometric normal; specular
/// max(0, reflect(−l, n')·v)^shininess about the normal tilted by α/2 toward the in-face fibre
/// direction û (û = up where the fibre is along the normal). Multiply by k_d (and an albedo)
/// and k_s. l and v point from the surface toward the light and the eye.
struct PhongTerms {
    double diffuse, specular;
};
PhongTerms tiltedPhong(const Vec3d& normal, const Vec3d& up, const Vec3d& fiber, const Vec3d& light,
                       const Vec3d& view, double shininess);

}  // namespace xylo
