// Ring lines found in a face's photo itself (`xylo fit --block … --rings detect`, the default
// for a face without a ring map): a user has photos, not a U-Net. docs/model.md "Rings found in
// the photos" gives the method and why the lines it finds need not be the boundaries (the fit's
// colour stage finds where in the ring they lie).
#pragma once

#include <vector>

#include "xylo/block/block_faces.h"

namespace xylo {

/// The lines found in one photo.
struct RingLines {
    /// A map like a ring map: 1 on the lines' centre pixels, fading over a pixel and a half
    /// (what ringRidges reads), 0 elsewhere.
    std::vector<float> map;
    double scalePx = 0;   ///< the Gaussian scale the lines were found at
    int lines = 0;        ///< connected lines kept
    int pixels = 0;       ///< their centre pixels
};

/// Dark bands (latewood, or a ring-porous wood's earlywood pores) of the photo's lightness,
/// illumination and colour drift taken out: ridges of the Hessian (Gaussian derivatives) at the
/// scale where the longest lines appear, thinned to their centres, lines shorter than a tenth
/// of the face dropped; a knot map's pixels are left out.
RingLines findRingLines(const BlockFace& face);

/// The faces with the ring lines the fit reads (BlockRings): Maps keeps each face's map, Detect
/// replaces every face's by the lines its photo shows, Auto finds them for the faces without a
/// map. A face whose rings came from its photo has `ringsFound` set.
std::vector<BlockFace> withRingLines(const std::vector<BlockFace>& faces, BlockRings mode);

}  // namespace xylo
