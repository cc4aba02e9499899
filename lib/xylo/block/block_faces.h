// The photographs of a block's faces as users have them (a folder of A_col.png … F_col.png with
// optional ring maps and knot maps, the Mokume dataset's layout), and what the fit reads in them:
// the ring-boundary pixels as points of the block's frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "xylo/core/vec.h"
#include "xylo/image/plane.h"

namespace xylo {

/// Where a face's ring lines come from: its ring map (Maps; a face without one gives colour
/// only), its photo (Detect), or its map where it has one and its photo where not (Auto).
enum class BlockRings { Auto, Maps, Detect };

/// One photographed face (docs/model.md "Blocks": A–F, each seen from outside).
struct BlockFace {
    char name = 'A';
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;   ///< the photo: 8-bit sRGB, interleaved, row 0 at the top
    std::vector<float> rings;   ///< the ring-boundary map in [0, 1] (white on boundaries), or empty
    std::vector<float> knot;    ///< the knot mask in [0, 1], or empty
    std::string photoPath, ringsPath, knotPath;
    bool ringsFound = false;    ///< `rings` are the lines found in the photo (ring_detect.h), not a map
    bool hasRings() const { return !rings.empty(); }
};

/// The faces found in `dir`, in the order A … F, of those named in `faces` (a subset of
/// "ABCDEF"): X_col.png (required for a face to count), X_arl-unet.png or X_rings.png (a
/// ring-boundary map, optional), X_knot.png (optional). Throws InputError naming the file for an
/// unreadable PNG or a map whose size is not its photo's, and for a folder with fewer than two
/// photographed faces among `faces` (naming the files it looked for).
std::vector<BlockFace> readBlockFaces(const std::string& dir, const std::string& faces = "ABCDEF");

/// Throws InputError when a face's photo is not the shape the block's size gives that face
/// (its width / height within 2 %), naming the file and the sizes.
void checkFaceShapes(const std::vector<BlockFace>& faces, const Vec3d& sizeMm);

/// The plane of the face's pixels in the block's frame: blockFacePlane at the photo's width.
SlicePlane facePlane(const BlockFace& face, const Vec3d& sizeMm);

/// A ring-boundary pixel: its place in the block's frame (mm) and its pixel.
struct RingPixel {
    Vec3d pBlock;
    Vec3d normalBlock;   ///< the face's outward normal
    Vec3d acrossBlock;   ///< unit, in the face, across the boundary line
    int col = 0, row = 0;
    /// The line it lies on: ridge pixels 8-connected in the face share one number (a line drawn
    /// without a break is one ring's boundary), distinct between faces (face letter · 2^20 + k).
    int line = -1;
};
/// The centre lines of a ring map's boundaries: pixels over 0.5 that are the largest of their
/// neighbours across the line (the direction of the map's strongest negative curvature, from its
/// Hessian), so a boundary drawn several pixels wide gives one line of pixels; each labelled
/// with its 8-connected line.
std::vector<RingPixel> ringRidges(const BlockFace& face, const std::vector<float>& map, const Vec3d& sizeMm);

/// The photo's linear RGB (sRGB decoded) of pixel i.
Vec3d linearRgb(const BlockFace& face, size_t i);

}  // namespace xylo
