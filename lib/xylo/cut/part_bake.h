// A part's grids: the field over the voxels inside the part, in the part's own frame (its mesh's
// coordinates), with a narrow-band level set of its surface.
//
// Voxel (i, j, k) of a part grid has its centre at (i, j, k)·voxel in the part's frame (as a bake's
// in the log frame) and is evaluated at placement.toLog of that point, with the voxel's footprint
// turned likewise; it is active when its centre lies inside the part's mesh (the level set below
// zero) and inside the log. Directions (the fibre) are turned into the part's frame. The grids
// are those of `xylo bake` (names, classes, units, metadata), plus `surface`: OpenVDB's signed
// distance to the mesh (GRID_LEVEL_SET, negative inside, world units, a band of 3 voxels each side).
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include <openvdb/openvdb.h>

#include "xylo/bake/bake.h"
#include "xylo/cut/placement.h"

namespace xylo {

struct PartBakeOptions {
    double voxelMm = 0.5;
    std::vector<const Attribute*> grids;  ///< as BakeOptions::grids
    bool half = false;
    WorldUnits units = WorldUnits::Metres;
    /// Y: the grids' world is the part's frame. Z: that frame turned as Blender's glTF and OBJ
    /// importers turn a Y-up file — world (x, −z, y) — fibre vectors included (metadata xylo:up).
    WorldUp up = WorldUp::Y;
    int threads = 0;
    Reporter* reporter = nullptr;  ///< told how far the bake is, asked whether to stop (may be null)
    float surfaceHalfWidthVoxels = 3.0f;  ///< the level set's band, each side of the surface
};

struct PartBakeResult {
    openvdb::GridPtrVec grids;   ///< the attributes' grids in their order, then `surface`
    openvdb::MetaMap metadata;   ///< as a bake's, and xylo:part, xylo:placement, xylo:sawing, ...
    uint64_t activeVoxels = 0;   ///< inside the part and the log
    uint64_t partVoxels = 0;     ///< inside the part (the level set's interior)
    double massKg = 0;           ///< Σ density × voxel volume over the active voxels
    double voxelVolumeMm3 = 0;   ///< activeVoxels × voxel³
    double maskSeconds = 0;      ///< the level set and its interior
    double computeSeconds = 0;   ///< the field over the part's leaves
};

/// What bakePart throws for a part no voxel centre lies inside (thinner than the voxel, or a
/// piece of a file in the wrong units): the cut skips it with --skip-unrepairable.
class PartHasNoVoxels : public InputError {
public:
    using InputError::InputError;
};

/// Bakes one placed part. `field` must cover the part's place in the log (its domain, if any,
/// holding the part's box). Throws InputError when some of the part's voxels lie outside the log
/// (naming how many, and the first one's place), PartHasNoVoxels, Interrupted.
PartBakeResult bakePart(const WoodField& field, const MeshPart& part, const PlacedPart& placed,
                        const PartBakeOptions& options);

/// The part's box in the log frame (an axis-aligned box holding it), mm.
BoxMm logBoxOf(const PlacedPart& placed);

}  // namespace xylo
