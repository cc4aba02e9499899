// The finished-wood BRDF of Marschner, Westin, Arbree and Moon 2005: a subsurface fibre highlight
// driven by the 3D fibre axis, plus the finish's specular reflection and a diffuse term.
//
// Source: S. R. Marschner, S. H. Westin, A. Arbree, J. T. Moon, "Measuring and modeling the
// appearance of finished wood", ACM TOG 24(3) (SIGGRAPH 2005), 727–734, §4 ("shading model").
// The paper's own text was not available while this was written; the model below is the one
// the paper describes in its abstract (a subsurface highlight on a cone around the fibre axis,
// combined with the usual diffuse and specular components) and that its authors' RenderMan
// shader (S. H. Westin, woodreflectance.sl, 2005) evaluates. Parts that are xylo's reading, not
// the paper's letter, are marked [xylo].
//
// Notation. All directions are unit vectors in one frame, pointing AWAY from the surface point:
// l toward the light, v toward the eye, n the macroscopic surface normal on the viewer's side, u
// the fibre axis (either sign). The finish is a smooth dielectric of index η over the wood.
//
//   Refraction. l and v refract into the finish by Snell's law (the tangential component
//   shrinks by 1/η): l', v', still pointing away from the surface, inside the finish.
//   The fibre axis is NOT refracted [xylo]: refraction bends rays, not the wood. u is the
//   fibres' direction in the wood below the finish, which is what the model of docs/model.md
//   gives and what the paper fits (its axis is a property of the sample, found from the
//   refracted directions).
//
//   Fibre angles. ψ_i = asin(l'·u), ψ_r = asin(v'·u): the angles of the refracted directions
//   with the normal plane of the fibre. A smooth cylinder along u mirrors a ray at ψ_i into
//   the cone ψ_r = −ψ_i, all around the axis.
//     ψ_h = (ψ_i + ψ_r) / 2     ψ_d = ψ_r − ψ_i
//   ψ_h is the tilt of the fibre wall that would reflect l' into v'; the highlight is a
//   Gaussian in it.
//
//   Terms (each is π·f_r, the scale of Kawai's eq. 4 and of RenderMan's diffuse(): a white
//   Lambertian surface without finish has diffuseFactor 1; none includes a cosine):
//     diffuseFactor = k_d · T(θ_i) · T(θ_r)
//     fiber         = k_f · T(θ_i) · T(θ_r) · g(β, ψ_h) / cos²(ψ_d / 2)
//     surface       = k_s · F(θ_hd) · (e + 8)/8 · (n·h)^e          h = normalize(l + v)
//   g(β, x) = exp(−x²/2β²) / (β√(2π)), a normalized Gaussian of standard deviation β (its
//   integral over ψ_h is 1). 1/cos²(ψ_d/2) is the cone's geometry factor (as in Marschner et
//   al. 2003 for hair). F is the exact unpolarized Fresnel reflectance of the air→finish
//   interface and T = 1 − F the transmittance (power, not radiance), θ_i and θ_r the angles
//   of l and v with n outside, θ_hd the angle between l (or v) and h. The surface term is a
//   Blinn–Phong lobe with Fresnel, as in the authors' shader, with the usual (e + 8)/8π
//   energy normalization [xylo] so that k_s = 1 makes the finish reflect what Fresnel says.
//
//   Radiance, for a light of radiance-like intensity L_I (Kawai's eq. 4 scale):
//     L_O = L_I · max(0, n·l) · (albedo · diffuseFactor + fiberColour · fiber + surface)
//   The cosine is the OUTSIDE one, n·l, and it multiplies all three terms; the caller applies
//   it, not marschner(). The three terms already contain their weights k_d, k_f, k_s.
//
// [xylo] readings that differ from the authors' shader, and why:
//   - ψ_h is the half sum. The shader's Gaussian argument is the full sum ψ_i + ψ_r; since
//     g(β, s/2) = 2·g(2β, s), its (k_f, β) equal xylo's (2·k_f, 2·β). Only the parameter
//     scale differs, not the model.
//   - The shader weights the subsurface terms with the refracted cosine cos θ_i' instead of
//     n·l, which breaks Helmholtz reciprocity; xylo uses the physical outside cosine (the
//     irradiance n·l·L_I crosses the finish scaled by T(θ_i)).
//   - Radiance leaving a medium of index η is compressed by 1/η²; the shader omits it and so
//     does xylo: it is a constant for a given finish and the weights k_d, k_f absorb it
//     (for the diffuse term it is roughly cancelled by the light the finish reflects back
//     into the wood, which a single-bounce model leaves out).
//
// Edge cases: l or v at or below the surface (n·l ≤ 0, n·v ≤ 0), or a zero or non-finite n, l
// or v, give all terms 0; a zero or non-finite fibre axis gives fiber = 0 and leaves the other
// two terms as they are. A fibre axis along n (end grain) is valid:
// the cone then opens around n and the highlight sits at grazing angles. Inputs need not be
// normalized. No input gives NaN or infinity: β is clamped to ≥ kMinFiberWidthRad, η to ≥ 1,
// and cos²(ψ_d/2) to ≥ kMinFiberCos2 (reachable only without a finish, η = 1, with l and v
// both grazing along the fibre; for η > 1 the refracted angles keep cos²(ψ_d/2) ≥ 1 − 1/η²).
#pragma once

#include <string>

#include "xylo/core/vec.h"

namespace xylo {

/// Parameters of the finished-wood BRDF. Defaults describe a clear gloss finish on figured
/// wood; see marschner.cpp for why each value.
struct MarschnerParams {
    double eta = 1.5;              ///< η: refractive index of the finish (≥ 1; 1 = no finish)
    double fiberWeight = 0.15;     ///< k_f: strength of the subsurface fibre highlight (≥ 0)
    double fiberWidthRad = 0.0872664626; ///< β: std. dev. of the highlight in ψ_h, radians (5°; > 0)
    double diffuseWeight = 1.0;    ///< k_d: multiplies the wood's albedo (≥ 0)
    double surfaceWeight = 1.0;    ///< k_s: multiplies the Fresnel reflection of the finish (≥ 0)
    double surfaceShininess = 100; ///< e: Blinn–Phong exponent of the finish highlight, [0, 1e6]
};

/// The three parts of π·f_r, weights included, cosine excluded (see the file comment):
/// L_O = L_I · max(0, n·l) · (albedo · diffuseFactor + fiberColour · fiber + surface).
struct MarschnerTerms {
    double surface = 0;       ///< specular reflection of the finish (colourless)
    double fiber = 0;         ///< subsurface fibre highlight, to be coloured by a highlight colour
    double diffuseFactor = 0; ///< diffuse subsurface term, to be multiplied by the wood's albedo
};

/// The fibre angles of one configuration, radians (see the file comment).
struct FiberAngles {
    double psiI = 0;  ///< ψ_i: refracted light direction vs. the fibre's normal plane, [−π/2, π/2]
    double psiR = 0;  ///< ψ_r: refracted view direction vs. the fibre's normal plane
    double psiH = 0;  ///< ψ_h = (ψ_i + ψ_r)/2
    double psiD = 0;  ///< ψ_d = ψ_r − ψ_i
};

inline constexpr double kMinFiberWidthRad = 1e-6;  ///< floor of β (a narrower lobe is a delta)
inline constexpr double kMinFiberCos2 = 1e-4;      ///< floor of cos²(ψ_d/2), caps the cone factor at 10⁴

/// Evaluates the finished-wood BRDF.
/// @param p          parameters (not validated here; out-of-range values are clamped)
/// @param n          surface normal, toward the viewer's side
/// @param fiberAxis  the wood's fibre direction at the point, either sign, in the same frame
/// @param l          direction from the point toward the light
/// @param v          direction from the point toward the eye
/// @return the three terms; all 0 when l or v is at or below the surface, or n, l or v is
///         zero or not finite; fiber = 0 when fiberAxis is. Symmetric in l and v (Helmholtz
///         reciprocity).
MarschnerTerms marschner(const MarschnerParams& p, const Vec3d& n, const Vec3d& fiberAxis,
                         const Vec3d& l, const Vec3d& v);

/// ψ_i, ψ_r, ψ_h, ψ_d for these directions and this finish (η clamped to ≥ 1). Returns false
/// (and zero angles) where marschner() gives fiber = 0 for geometric reasons.
bool fiberAngles(double eta, const Vec3d& n, const Vec3d& fiberAxis, const Vec3d& l,
                 const Vec3d& v, FiberAngles* out);

/// g(β, x): the normalized Gaussian of the fibre highlight, β clamped to ≥ kMinFiberWidthRad.
double fiberGaussian(double betaRad, double xRad);

/// Unpolarized Fresnel reflectance of light arriving from air at a smooth dielectric of index
/// eta (≥ 1), with cosThetaI the cosine of the incidence angle, in [0, 1]. 0 for eta = 1;
/// 1 at grazing (cosThetaI = 0) for eta > 1.
double fresnelDielectric(double cosThetaI, double eta);

/// Throws InputError naming `where` and the field when a parameter is out of range or not
/// finite (eta < 1, a negative weight, β ≤ 0, a negative shininess).
void validateMarschnerParams(const MarschnerParams& p, const std::string& where);

}  // namespace xylo
