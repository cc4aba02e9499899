// The cut plane of a slice: where the image lies in the log frame, its axes and its pixels,
// given directly (origin, normal, up, size) or by the woodworker's faces (end, radial,
// tangential, rift).
#pragma once

#include <optional>
#include <string>

#include "xylo/core/vec.h"
#include "xylo/image/image.h"

namespace xylo {

/// A rectangle of the log frame cut into square pixels. Image right is up × normal, row 0 is
/// the +up side; pixel (col, row) covers [col, col+1) × [row, row+1) in pixel units.
struct SlicePlane {
    Vec3d origin;             ///< the image's centre, mm, log frame
    Vec3d normal;             ///< unit, toward the viewer
    Vec3d up;                 ///< unit, in the plane
    Vec3d right;              ///< unit, up × normal
    int widthPx = 0, heightPx = 0;
    double pixelMm = 0;       ///< square pixels: widthMm / widthPx
    std::string face = "custom";  ///< end | radial | tangential | rift | custom

    double widthMm() const { return widthPx * pixelMm; }
    double heightMm() const { return heightPx * pixelMm; }
    /// The point at continuous pixel coordinates (0, 0 is the top-left corner).
    Vec3d at(double col, double row) const {
        return origin + right * ((col - 0.5 * widthPx) * pixelMm) + up * ((0.5 * heightPx - row) * pixelMm);
    }
};

/// What the user asked for; unset fields take the preset's or the log's defaults.
struct PlaneRequest {
    std::string preset;  ///< "" (custom: origin and normal required), end, radial, tangential, rift
    std::optional<Vec3d> origin, normal, up;
    std::optional<double> widthMm, heightMm;
    int widthPx = 1024;
    std::optional<double> height;     ///< y of end faces and of the centre of the others, mm
    std::optional<double> azimuthDeg; ///< radial, tangential, rift: the direction from the pith
    std::optional<double> distanceMm; ///< tangential, rift: the face's distance from the pith
    std::optional<double> angleDeg;   ///< rift: 0 = radial, 90 = tangential
};

/// Whether the plane's rectangle meets the box (separating-axis test).
bool intersects(const SlicePlane& plane, const BoxMm& box);

/// The box of the plane's rectangle (its four corners), mm, log frame.
BoxMm planeBounds(const SlicePlane& plane);

/// The plane in an image's header, added to `out`: xylo:plane:origin, normal, up, right (log
/// frame), tree_axis (the tree axis +y in image axes: right, up, normal), width_mm, height_mm,
/// pixel_mm and face. Other tools read where the face lies from it; planeFromAttributes() reads
/// it back.
void addPlaneAttributes(const SlicePlane& plane, ImageAttributes& out);

/// The plane an image's header records (addPlaneAttributes), for an image of widthPx × heightPx,
/// or nullopt when the header has none of xylo:plane:*. Throws InputError naming `path` for an
/// incomplete set, non-finite vectors, normal, up and right that are not unit vectors with
/// right = up × normal, a pixel size not > 0, or a width or height in mm that disagrees with
/// the pixels.
std::optional<SlicePlane> planeFromAttributes(const ImageAttributes& attributes, int widthPx, int heightPx,
                                              const std::string& path);

/// Builds the plane; `log` is the log's bounding box (mm) for the defaults. Throws InputError
/// for a zero normal or up, an up parallel to the normal, a bad size or pixel count.
SlicePlane makePlane(const PlaneRequest& request, const BoxMm& log);

}  // namespace xylo
