// How a log with a [block] matches a photographed face: its ring boundaries against the face's
// ring map (a distance transform each way), its colour against the photo (ΔE); and the picture
// of a fit, face by face.
#pragma once

#include <string>
#include <vector>

#include "xylo/block/block_fit.h"

namespace xylo {

/// What the config's field gives on a face's pixels (block frame, through config.block).
struct FaceRender {
    int width = 0, height = 0;
    std::vector<double> age;        ///< growth time per pixel (NaN outside the log)
    std::vector<Vec3d> color;       ///< linear RGB albedo
};
FaceRender renderFace(const LogConfig& config, const BlockFace& face, int threads = 0);

/// The face's score for the config (its block). `ringWidthMm` converts mm to rings. A face
/// without a ring map gets the colour's score only.
FaceScore scoreFace(const LogConfig& config, const BlockFace& face, double ringWidthMm, int threads = 0);
FaceScore scoreFace(const FaceRender& render, const BlockFace& face, double pixelMm, double ringWidthMm);

/// Squared Euclidean distance transform of a binary image: each pixel's squared distance in
/// pixels to the nearest set pixel (infinite when none is).
std::vector<double> distanceSquared(const std::vector<uint8_t>& set, int width, int height);

/// The RMS distance, in rings, of the config's growth time at points of the block's frame to
/// the nearest whole year (at ring-boundary points: how far the config's boundaries are from
/// them); a point outside the log counts half a ring.
double ringAgeRms(const LogConfig& config, const std::vector<Vec3d>& blockPoints);

/// The pixels where the render's growth time crosses a whole year (a ring boundary).
std::vector<uint8_t> modelBoundaries(const FaceRender& render);

/// The picture of a fit: per face a column of the photo, the fit's colour, and the photo with the
/// map's boundaries (cyan; lines found in the photo yellow) and the model's (magenta) drawn over
/// it; written as PNG.
void writeBlockFitPicture(const std::string& path, const LogConfig& config, const std::vector<BlockFace>& faces,
                          int threads = 0);

/// The report as JSON: the pith, rings, errors and each face's score.
std::string blockFitJson(const BlockFit& fit, const std::vector<BlockFace>& faces);

}  // namespace xylo
