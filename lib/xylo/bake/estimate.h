// What a bake will make and need, computed before anything is allocated: voxel and leaf
// counts, the grids' memory (OpenVDB's own leaf sizes) and the field's tables.
#pragma once

#include <cstdint>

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

/// Throws InputError when the estimate is over `availableBytes` (0: unknown, never refused),
/// saying how much it needs and how to shrink it.
void requireMemory(const BakeEstimate& estimate, const BakeOptions& options, double availableBytes);

/// Memory the machine can give now (MemAvailable), bytes; 0 if unknown.
double availableMemoryBytes();


}  // namespace xylo
