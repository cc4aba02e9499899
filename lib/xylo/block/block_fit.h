// A log fitted to photographs of a block (`xylo fit --block`): the pith axis (a point and a
// direction in the block's frame, anywhere, usually outside the block) and the ring boundaries'
// radii fitted with Ceres to the faces' ring-boundary pixels (each pixel's residual its radial
// distance to the nearest ring of the model: Larsson et al. 2025's iso-contour idea), from a
// start found by a search over pith positions; then the colours by ring phase; written as a
// complete config whose [block] says where the block lies in the log.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "xylo/block/block_faces.h"
#include "xylo/config/config.h"
#include "xylo/core/progress.h"

namespace xylo {

struct BlockFitOptions {
    Vec3d sizeMm;                       ///< the block's W, H, D along its x, y, z (mm)
    /// Where the ring boundaries come from: the faces' ring maps (Maps; a face without one is
    /// then used for colour only), found in the photos (Detect), or maps where there are (Auto).
    BlockRings rings = BlockRings::Auto;
    /// The faces the fit uses (of those given); the others are only scored: a face left out of
    /// the fit is predicted.
    std::string fitFaces = "ABCDEF";
    std::string species;                ///< the preset beneath the fitted keys ("" : the default config's wood)
    /// Fit the growth layers' deformation (rings.deformation_*) on top of the rings, kept where
    /// it brings the faces' rings nearer; off: concentric layers about the fitted pith.
    bool deformLayers = true;
    uint64_t seed = 1;
    int threads = 0;
    Reporter* reporter = nullptr;
};

/// The fitted rings in the block's frame.
struct BlockRingModel {
    Vec3d pithPoint;                 ///< where the pith crosses the block's y = 0 plane (mm)
    Vec3d pithDir{0, 1, 0};          ///< unit, toward +y
    std::vector<double> boundaryMm;  ///< radii of the ring boundaries seen, increasing
    double meanWidthMm() const {
        return boundaryMm.size() < 2 ? 0 : (boundaryMm.back() - boundaryMm.front()) / (boundaryMm.size() - 1);
    }
};

/// How a config's block matches one face.
struct FaceScore {
    char face = 'A';
    bool fitted = false;          ///< among the faces the fit used
    int dataPixels = 0, modelPixels = 0;  ///< ring-boundary pixels of the map and of the model
    /// The ring boundaries' RMS distance (symmetric: each map pixel to the model's nearest
    /// boundary and each model boundary pixel to the map's), mm and in mean ring widths.
    double rmsMm = std::numeric_limits<double>::quiet_NaN();
    double rmsRings = std::numeric_limits<double>::quiet_NaN();
    double deltaE = std::numeric_limits<double>::quiet_NaN();  ///< mean CIE76 ΔE of the colour against the photo
};

struct BlockFit {
    LogConfig config;             ///< complete, with [block]
    std::string toml;             ///< the config as FIT.toml holds it
    BlockRingModel rings;
    double pithSeMm[2] = {0, 0};  ///< standard errors of the pith point's x and z
    double tiltSeDeg[2] = {0, 0}; ///< of the pith direction's tilt toward x and toward z
    double residualRmsMm = 0;     ///< of the fit's boundary pixels (radial)
    int boundaryPixels = 0, starts = 0, iterations = 0;
    std::vector<FaceScore> scores;  ///< every face given, fitted or not
    std::vector<std::string> notes;
    double seconds = 0;
};

/// Fits a log to the faces (those with ring maps give rings; every face gives colour). Throws
/// InputError for a bad size, faces whose shapes disagree with it, fewer than two faces with
/// ring boundaries, or boundaries no pith position explains.
BlockFit fitBlock(const std::vector<BlockFace>& faces, const BlockFitOptions& options);

/// The null model of a block: concentric rings of one width about a pith parallel to the block's
/// y axis, fitted the same way (what straight-pith, even rings alone explain).
BlockFit fitBlockNull(const std::vector<BlockFace>& faces, const BlockFitOptions& options);

}  // namespace xylo
