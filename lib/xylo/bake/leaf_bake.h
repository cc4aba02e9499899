// The leaf bake: the field evaluated over a list of leaf nodes into OpenVDB grids, in parallel,
// with a progress bar and interruption. A bake of the log frame and a part's grid rotated in the
// log (or masked by a mesh) are both a plan of leaves: where the grid's index space lies in the
// log, which leaves to visit, and which of their voxels.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "xylo/config/attributes.h"
#include "xylo/core/progress.h"
#include "xylo/field/wood_field.h"

namespace xylo {

/// Where a grid's index space lies in the log frame: voxel (i, j, k)'s centre is at
/// originMm + i·axisMm[0] + j·axisMm[1] + k·axisMm[2] (mm, log frame), and its footprint the
/// parallelepiped of the three axes about it. An ordinary bake's frame is aligned(voxel); a
/// part's grid placed in the log has the part's rotation (axes orthogonal, of one length, for
/// OpenVDB's linear transforms; any three independent axes work here).
struct VoxelFrame {
    Vec3d originMm;
    Vec3d axisMm[3];

    /// The log frame's own axes, `voxelMm` apart, voxel (0, 0, 0) centred on the origin.
    static VoxelFrame aligned(double voxelMm);
    /// A voxel's footprint: its three edges.
    Footprint footprint() const { return Footprint::voxel(axisMm[0], axisMm[1], axisMm[2]); }
    /// The lattice of the voxels of the box [first, first + count): its origin is first's
    /// centre and its steps the axes, so voxel ijk is evaluated at
    /// centre(first) + Σ axisMm[k]·(ijk − first)[k] (Lattice::point). bakeLeaves() evaluates a
    /// leaf from its first voxel within the clip: with axes that are not multiples of a power
    /// of two (0.1 mm), a voxel's centre can round differently, in the last bit, in plans whose
    /// clips start at other voxels of its leaf.
    Lattice lattice(const openvdb::Coord& first, const openvdb::Coord& count) const;
};

/// The leaves to visit and the voxels of each to keep: those inside `clip` and, if `mask` is
/// given, active in it (its active tiles count as wholly active), and inside the log. Each leaf
/// is evaluated within the clip, whatever the mask (see VoxelFrame::lattice): a masked plan
/// holds the unmasked one's values at the voxels it keeps.
struct LeafPlan {
    VoxelFrame frame;
    std::vector<openvdb::Coord> leaves;  ///< leaf origins: multiples of 8, each once (bakeLeaves checks)
    openvdb::CoordBBox clip = openvdb::CoordBBox::inf();
    openvdb::MaskTree::ConstPtr mask;

    /// The leaves of every active voxel of `mask` (clip left infinite). Throws InputError when its
    /// active tiles would make more than 2^24 leaves (a part of 1024³ voxels).
    static LeafPlan fromMask(const VoxelFrame& frame, openvdb::MaskTree::ConstPtr mask);
};

struct LeafBakeOptions {
    bool half = false;  ///< save float grids as half where the attribute allows it
    int threads = 0;    ///< 0: all cores
    Reporter* reporter = nullptr;  ///< told of each leaf done, asked whether to stop (Interrupted is thrown)
    std::string label = "bake";    ///< the stage's name for the reporter
};

struct LeafBakeResult {
    openvdb::GridPtrVec grids;  ///< one per attribute, in their order; transforms are the caller's
    uint64_t activeVoxels = 0;  ///< evaluated voxels inside the log
};

/// An empty grid for an attribute: its name, type (float or Vec3s), class, vector type,
/// xylo:unit metadata and half flag.
openvdb::GridBase::Ptr makeAttributeGrid(const Attribute& attribute, bool half);

/// Evaluates `attributes` over the plan's voxels into one grid each. Dense attributes get a leaf
/// wherever some voxel of it is inside the log, active where inside; sparse ones (occupancies)
/// only where some value is above zero, active there. Inactive voxels hold the background, 0.
/// Each voxel is a pure function of its centre and footprint, so the grids do not depend on
/// threads or on the order of the leaves. Throws Interrupted if options.reporter asks to stop;
/// std::invalid_argument for a plan whose leaves are not multiples of 8 or repeat one.
LeafBakeResult bakeLeaves(const WoodField& field, const LeafPlan& plan, const std::vector<const Attribute*>& attributes,
                          const LeafBakeOptions& options);

}  // namespace xylo
