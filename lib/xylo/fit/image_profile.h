// A face image (PNG, or an EXR from `xylo slice`) turned into a grain-slope profile along the
// tree axis, for fitting: in-plane streak orientation by a structure tensor, or the dive angle.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "xylo/core/progress.h"
#include "xylo/fit/face_survey.h"
#include "xylo/fit/profile.h"

namespace xylo {

struct FaceImageOptions {
    /// --pixel-mm: the pixel size in mm (square pixels). Required for a PNG and for an EXR
    /// without xylo's header; an EXR from `xylo slice` has it (if given, it must agree).
    std::optional<double> pixelMm;
    /// --axis up|right|DEG: the direction of the tree axis (pointing up the tree) in the image,
    /// DEG in degrees counter-clockwise from image right (so up = 90, right = 0). Default: the
    /// EXR header's tree axis, else "up". With xylo's header it must agree with it (to 0.5°).
    std::optional<std::string> axis;
    /// --face: the kind of face of an image without xylo's header (tangential, radial, rift,
    /// custom; default tangential). A radial face needs the dive.V channel, so a radial PNG is an
    /// InputError. With xylo's header it must agree with the header's face.
    std::optional<std::string> face;
    /// --channel: the EXR channel the structure tensor reads (any channel name, or luminance
    /// for R, G, B); default (or "auto"): vessel.V when the face has vessels (at least 100
    /// pixels and 0.1 % of the face half inside a pore), else reflectance.V, else luminance.
    /// The pores' streaks follow the fibres; the ring figure of a flat-sawn face (lines along
    /// the tree axis) does not and, where it is strong, pulls the measured slope toward zero.
    /// A PNG has its luminance only.
    std::optional<std::string> channel;
    /// Structure-tensor window: the Gaussian σ, in pixels, that smooths the tensor components
    /// (>= 0; 0 = no smoothing). Gradients are Gaussian derivatives of σ = 1 px.
    double smoothingPx = 3;
    /// Pixels along the tree axis averaged into one profile point (>= 1).
    int rowBandPx = 1;
    /// Told how far the measurement is (may be null).
    Reporter* reporter = nullptr;
};

struct FaceProfile {
    Profile profile;     ///< kind Slope, source = the path, one point per band, line = 0
    std::string face;    ///< "tangential", "radial", "rift", "custom" (the header's, or --face)
    std::string method;  ///< "structure tensor of <texture>" | "dive.V"
    std::string texture; ///< the structure tensor's grey image: a channel name or "luminance"
    /// Structure tensor: the share (by coherence²) of pixels whose streaks lean more than 45°
    /// from the tree axis (|G| > 1). Over a half says the axis is probably given wrong.
    double steepFraction = 0;
    /// What the caller should tell the user (a steep fraction over a half: "is the tree axis
    /// (--axis) right?"), each naming the file.
    std::vector<std::string> warnings;
    /// Structure tensor: what the face shows (fibre streaks, ring bands, end grain, a knot).
    FaceSurvey survey;
};

/// The slope of grain G along the tree axis from a face image; `path` ends in .png or .exr
/// (any case).
///
/// Bands: pixels are grouped into bands perpendicular to the tree axis, `rowBandPx` pixels
/// thick along it, counted from the image's lowest pixel along the axis (for --axis up: image
/// rows, from the bottom row). Each band gives one point (bands with no usable pixel none), in
/// increasing y.
///
/// y (ProfilePoint::yMm, mm), the mean y of the band's pixel centres:
///  - EXR from `xylo slice` (header xylo:plane:*): the log-frame height of each pixel centre,
///    plane.at(col + ½, row + ½).y, exact for any plane, with the tree axis tilted in the image
///    or not.
///  - PNG, or EXR without the header: the distance along the axis from the image's lowest edge
///    along the axis, in mm: y = 0 at that edge (the bottom edge for --axis up, so the bottom
///    row's centres are at y = pixelMm / 2; the left edge for --axis right; the lowest corner
///    for a tilted axis).
///
/// Non-radial faces (method "structure tensor of T"): the grey image T (EXR: see `channel`;
/// PNG: the Rec. 709 luminance of the stored sRGB values) gives Gaussian-derivative gradients
/// (σ = 1 px), whose tensor is smoothed with σ = smoothingPx. Gradients whose window reaches
/// outside the image or the log (EXR: A < 0.999) are left out, and the smoothing averages the
/// remaining ones only (normalised convolution), so a margin of 4 pixels along every edge gives
/// no data. At each pixel the streak direction E is perpendicular to the smoothed tensor's
/// dominant gradient, and the pixel's slope solves E ∥ Y + G·Θ, Y and Θ being ŷ and θ̂ seen in
/// the image:
///  - EXR from xylo: Y = the tree axis projected into the face, Θ = the pixel's own
///    θ̂ = (−sin θ, 0, cos θ), θ = atan2(z, x), projected into the face — docs/model.md's sign:
///    G > 0 where the fibre leans toward +θ as it rises. (The pixel's θ̂ rather than the face
///    centre's keeps fibres away from the centre line, foreshortened by cos θ, exact.)
///  - PNG (no θ̂ to be had): Θ = the axis turned 90° counter-clockwise, so G > 0 where the
///    streaks lean toward image LEFT as they rise along the axis (for --axis up). This is
///    docs/model.md's sign for a face seen from outside the log (the bark side) with the tree
///    axis up: there +θ̂ points to image left (xylo's tangential slices are drawn so; their PNG
///    previews give the EXR's sign). A face seen from the pith side gives −G.
///  A band's slope is Tukey's biweight location of its pixels' slopes, each weighted by its
///  coherence ((λ1 − λ2) / (λ1 + λ2))², started from their weighted median: texture of another
///  orientation (ring lines, a knot) is outvoted rather than averaged in. Weight of the point:
///  Σ coherence² over the band, so textureless bands count little. Flat pixels (rms gradient
///  < 1e-6 per pixel) and pixels whose streaks run across the axis (|E × Θ| < 1e-6) have no
///  slope; bands without a pixel with a slope give no point.
///
/// Radial faces (method "dive.V": an EXR whose header says "radial" or whose plane contains the
/// pith line): the grain tilt shows only as the dive angle α (docs/model.md eq. 40). Each pixel
/// inside the log (A > 0 when present) at least 3 pixels from the pith solves −d·n = sin α for
/// d = cos β ŷ + sin β θ̂, G = tan β, with the pixel's own θ̂ (through the pith, θ̂·n = ±1 and
/// ŷ·n = 0, so G = −tan α / (θ̂·n)); pixels where that is ill-conditioned or ambiguous are
/// skipped. G is averaged over the band; weight = the number of pixels used.
///
/// ProfilePoint::tYears is left unset (a band spans many growth times on either face).
///
/// Throws InputError (naming the file and the option) for: an extension other than .png or
/// .exr; an unreadable image; a PNG or header-less EXR without pixelMm ("--pixel-mm"); a
/// non-positive pixelMm, a bad axis or face, smoothingPx < 0 or rowBandPx < 1; options that
/// contradict xylo's header; an incomplete xylo header; an end face (the tree axis is
/// perpendicular to the image); a radial face without a dive.V channel (a PNG: "needs xylo's
/// dive.V channel (or a light sweep, not implemented yet)"); an image with no usable band.
FaceProfile profileFromImage(const std::string& path, const FaceImageOptions& options);

}  // namespace xylo
