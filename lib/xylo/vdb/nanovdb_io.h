// Grids as NanoVDB (.nvdb) for GPU renderers (pbrt-v4 and others that read NanoVDB): the grids
// of a bake, or of any .vdb, converted by NanoVDB's own openToNanoVDB and written in one file.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "xylo/core/progress.h"

namespace xylo {

struct NanoVdbFile {
    std::vector<std::string> written;  ///< the grids converted, in the order given
    /// Grids NanoVDB (or this converter) does not take, as "NAME (TYPE)": left out.
    std::vector<std::string> skipped;
    uint64_t bytes = 0;
    double convertSeconds = 0, writeSeconds = 0;
};

/// Converts every grid of a value type NanoVDB stores — float, double, int32, bool, Vec3f
/// (Debian's NanoVDB 10.0 converter has no Vec3d) — with nanovdb::openToNanoVDB (the same name, grid class, index-to-world transform
/// — a NanoVDB grid keeps only its affine part — active voxels and values; statistics as below,
/// checksums NanoVDB's default) and writes them to `path`, uncompressed (pbrt-v4 reads that), whole or
/// not at all (AtomicFile). Other grids are skipped (listed in the result). InputError when no
/// grid can be converted; RuntimeError when the file cannot be written; Interrupted when
/// `interrupt` is set between grids.
///
/// Statistics: every node's bounding box and minimum and maximum (what renderers use to skip
/// empty space and bound the density — pbrt-v4's majorant grid) by default; `allStatistics`
/// adds the average and standard deviation, which triple the conversion's cost.
NanoVdbFile writeNanoVdb(const std::string& path, const openvdb::GridPtrVec& grids,
                         const Reporter* reporter = nullptr, bool allStatistics = false);

/// The NanoVDB file beside a .vdb: OUT.vdb -> OUT.nvdb (another name gets .nvdb appended).
std::string nanoVdbPathFor(const std::string& vdbPath);

}  // namespace xylo
