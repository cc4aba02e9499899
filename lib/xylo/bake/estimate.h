// What a bake will make and need, computed before anything is allocated: voxel and leaf
// counts, the grids' memory (OpenVDB's own leaf sizes) and the field's tables.
#pragma once

#include <cstdint>
#include <vector>

#include "xylo/bake/bake.h"
#include "xylo/core/format.h"  // formatBytes

namespace xylo {

struct BakeEstimate {
    uint64_t activeVoxels = 0;  ///< voxels inside the log and the region
    uint64_t leaves = 0;        ///< leaf nodes per full grid
    bool exact = true;          ///< false when columns were subsampled (huge bakes)
    double gridBytes = 0;       ///< the grids in memory
    double tableBytes = 0;      ///< the field's tables (vessels, noise)
    double totalBytes = 0;      ///< peak: grids + tables + bookkeeping
};

BakeEstimate estimateBake(const LogConfig& config, const BakeOptions& options);

/// The estimate of a bake by leaf layers along the tree's axis (layer L: index rows 8L … 8L+7),
/// so that slabs of it are estimated without counting again (xylo plan).
struct LayerProfile {
    openvdb::CoordBBox box;       ///< the bake's index box (bakeIndexBox)
    bool exact = true;
    int32_t firstLayer = 0;       ///< the layer of box.min().y()
    std::vector<double> voxels;   ///< active voxels per layer
    std::vector<double> leaves;   ///< leaves per layer
    std::vector<double> nodes1;   ///< level-1 internal nodes per 128-row layer (from box.min().y() >> 7)
    std::vector<double> nodes2;   ///< level-2 internal nodes per 4096-row layer
};
LayerProfile estimateLayers(const LogConfig& config, const BakeOptions& options);
/// The estimate of the rows j0 … j1 (clipped to the box; leaf-aligned for exact leaf counts).
/// Over the whole box it is estimateBake's.
BakeEstimate estimateSlab(const LayerProfile& profile, const LogConfig& config, const BakeOptions& options,
                          int32_t j0, int32_t j1);

/// Throws InputError when the estimate is over `availableBytes` (0: unknown, never refused),
/// saying how much it needs and how to shrink it.
void requireMemory(const BakeEstimate& estimate, const BakeOptions& options, double availableBytes);

/// Memory the machine can give now (MemAvailable), bytes; 0 if unknown.
double availableMemoryBytes();


}  // namespace xylo
