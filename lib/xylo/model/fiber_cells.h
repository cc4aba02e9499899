// The brightness shift of the fibre cells (docs/model.md eqs. 27–28, paper §6.1–6.3):
// radial files of roughly square cells on the end face, each with a hashed shift in
// [−shift, +shift], optionally ending every length_mm along y at a hashed offset.
#pragma once

#include <cstdint>

#include "xylo/config/config.h"

namespace xylo {

class FiberCells {
public:
    FiberCells(const FiberParams& params, uint64_t seed);

    bool enabled() const { return mShift > 0; }

    /// The shift of the cell holding the end-face point (R̄(t), θ0) at height y.
    /// @param meanRadiusMm R̄(t), mm (it picks the row); @param theta0Rad any angle (wrapped here)
    /// @param yMm height, used only for finite fibres
    double shift(double meanRadiusMm, double theta0Rad, double yMm) const {
        Cache c;
        return shift(meanRadiusMm, theta0Rad, yMm, c);
    }

    /// The last row, cell and segment a caller met, with what was drawn for them: neighbouring
    /// voxels mostly share a cell, and its hashes are the costly part. The cache only holds
    /// values that are a pure function of its keys, so results never depend on what it held.
    struct Cache {
        int64_t row = -1;   ///< rows are >= 0: −1 is empty
        int64_t cells = 0;  ///< cells in that row
        int64_t index = -1; ///< the cell whose hash and offset follow
        uint64_t hash = 0;
        double offset = 0;  ///< its staggered end, mm
        bool hasShift = false;
        int64_t segment = 0;  ///< the segment whose shift follows (finite fibres)
        double shift = 0;
    };
    /// The same with a cache (one per thread, reused along a row of voxels).
    double shift(double meanRadiusMm, double theta0Rad, double yMm, Cache& cache) const;

    /// The cell's integer address (row, index in row, segment along y), for tests.
    struct Cell {
        int64_t row, index, segment;
        uint64_t hash;  ///< the cell's (row, index) hash
    };
    Cell cell(double meanRadiusMm, double theta0Rad, double yMm) const;

private:
    /// The row of R̄ and its number of cells: round(2π(row + ½)), at least 1.
    int64_t rowOf(double meanRadiusMm) const;
    static int64_t cellsInRow(int64_t row);
    /// The cell of angle θ0 in a row of `cells`.
    static int64_t indexOf(double theta0Rad, int64_t cells);

    double mShift, mLengthMm, mInvCellMm, mInvLengthMm;
    uint64_t mStreamHash;  ///< the (seed, stream) part of every cell's hash
};

}  // namespace xylo
