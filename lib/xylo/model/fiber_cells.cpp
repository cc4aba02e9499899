// Fibre cells: row, cell and segment look-up and the hashed shift.
#include "xylo/model/fiber_cells.h"

#include <algorithm>
#include <cmath>

#include "xylo/core/hash.h"
#include "xylo/core/vec.h"

namespace xylo {

FiberCells::FiberCells(const FiberParams& p, uint64_t seed)
    : mShift(p.shift),
      mLengthMm(p.lengthMm),
      mInvCellMm(p.cellMm > 0 ? 1.0 / p.cellMm : 0.0),
      mInvLengthMm(p.lengthMm > 0 ? 1.0 / p.lengthMm : 0.0),
      mStreamHash(hashStream(seed, Stream::FiberCell)) {}

int64_t FiberCells::rowOf(double meanRadiusMm) const { return floorToInt(std::max(0.0, meanRadiusMm) * mInvCellMm); }

int64_t FiberCells::cellsInRow(int64_t row) {
    // n_i = round(2π ρ_i / cell) with ρ_i = (i + ½)·cell: round(2π(i + ½)), at least 1.
    return std::max<int64_t>(1, floorToInt(kTwoPi * (static_cast<double>(row) + 0.5) + 0.5));
}

int64_t FiberCells::indexOf(double theta0Rad, int64_t cells) {
    // Quantise the angle, not the arc length, so that the rows do not depend on θ0
    // (docs/model.md eq. 27).
    const double theta = (theta0Rad >= 0 && theta0Rad < kTwoPi) ? theta0Rad : wrapTwoPi(theta0Rad);
    const int64_t index = floorToInt(theta * kInvTwoPi * static_cast<double>(cells));
    return index >= cells ? cells - 1 : index;
}

FiberCells::Cell FiberCells::cell(double meanRadiusMm, double theta0Rad, double yMm) const {
    Cell c{0, 0, 0, 0};
    c.row = rowOf(meanRadiusMm);
    c.index = indexOf(theta0Rad, cellsInRow(c.row));
    c.hash = hashCombine(hashPrefix(mStreamHash, c.row), c.index);
    if (mLengthMm > 0) {
        // Staggered ends: each cell's segments start at its own hashed offset.
        const double offset = toUnit(hashNext(c.hash, 0)) * mLengthMm;
        c.segment = floorToInt((yMm + offset) * mInvLengthMm);
    }
    return c;
}

double FiberCells::shift(double meanRadiusMm, double theta0Rad, double yMm, Cache& cache) const {
    if (mShift <= 0) return 0.0;
    // cell() in steps, each redone only when its key changed.
    const int64_t row = rowOf(meanRadiusMm);
    if (row != cache.row) {
        cache.row = row;
        cache.cells = cellsInRow(row);
        cache.index = -1;
    }
    const int64_t index = indexOf(theta0Rad, cache.cells);
    if (index != cache.index) {
        cache.index = index;
        cache.hash = hashCombine(hashPrefix(mStreamHash, row), index);
        cache.offset = mLengthMm > 0 ? toUnit(hashNext(cache.hash, 0)) * mLengthMm : 0.0;
        cache.hasShift = false;
    }
    if (mLengthMm > 0) {
        const int64_t segment = floorToInt((yMm + cache.offset) * mInvLengthMm);
        if (!cache.hasShift || segment != cache.segment) {
            cache.segment = segment;
            cache.shift = mShift * toSigned(hashCombine(cache.hash, segment));
            cache.hasShift = true;
        }
    } else if (!cache.hasShift) {
        cache.shift = mShift * toSigned(hashNext(cache.hash, 1));
        cache.hasShift = true;
    }
    return cache.shift;
}

}  // namespace xylo
