// The cut plane of a slice: where the image lies in the log frame, its axes and its pixels,
// given directly (origin, normal, up, size) or by the woodworker's faces (end, radial,
// tangential, rift).
#pragma once

#include <optional>
#include <string>

#include "xylo/core/part_placement.h"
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
    /// The frame origin, normal and up are given in: unset, the log's; set, a block's (size in mm,
    /// placement into the log): the presets are then the block's faces A–F (blockFacePlane), the
    /// default origin its centre and size its width, and the plane is carried into the log frame.
    struct Block {
        Vec3d sizeMm;
        Placement toLog;
    };
    std::optional<Block> block;
    /// What a front end asks: the log's frame, or the block of the source's config (the source's
    /// opener fills `block` from it, or refuses a source without one).
    enum class Frame { Log, Block };
    Frame frame = Frame::Log;
};

/// A face of a block (a cube photographed on its six sides), A to F, in the block's frame (mm,
/// centred, y along the grain), each seen from outside, unmirrored (docs/model.md "Blocks"):
///   A z = +D/2, image right +x, up +y;   B y = +H/2, right +x, up −z;   C x = −W/2, right +z, up +y;
///   D y = −H/2, right +x, up +z;         E x = +W/2, right −z, up +y;   F z = −D/2, right −x, up +y.
/// `sizeMm` is the block's W, H, D; the face's width (across, in mm) takes `widthPx` pixels.
/// Throws InputError::forParameter("PlaneRequest::preset") for a face other than A–F.
SlicePlane blockFacePlane(char face, const Vec3d& sizeMm, int widthPx);
/// Whether `name` is a block face, "A" to "F".
bool isBlockFace(const std::string& name);

/// The plane `p`, given in a frame `toLog` maps into the log frame, in the log frame.
SlicePlane planeToLog(const SlicePlane& p, const Placement& toLog);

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
