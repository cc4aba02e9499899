// Where a part sits in the log: the rigid map of a part's own frame (its mesh's, mm) into the log
// frame (docs/model.md's: mm, y the tree axis, the pith at x = z = 0), pLog = R · pPart + t with R
// a proper rotation. Made by cut/ (cut/placement.h), used by whatever samples the field over a part
// (its grids, textures, FE axes).
#pragma once

#include <array>

#include "xylo/core/vec.h"

namespace xylo {

/// pLog = R · pPart + t.
struct Placement {
    double r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    Vec3d tMm;

    Vec3d toLog(const Vec3d& pPart) const { return dirToLog(pPart) + tMm; }
    Vec3d dirToLog(const Vec3d& d) const {
        return {r[0][0] * d.x + r[0][1] * d.y + r[0][2] * d.z, r[1][0] * d.x + r[1][1] * d.y + r[1][2] * d.z,
                r[2][0] * d.x + r[2][1] * d.y + r[2][2] * d.z};
    }
    Vec3d dirToPart(const Vec3d& d) const {
        return {r[0][0] * d.x + r[1][0] * d.y + r[2][0] * d.z, r[0][1] * d.x + r[1][1] * d.y + r[2][1] * d.z,
                r[0][2] * d.x + r[1][2] * d.y + r[2][2] * d.z};
    }
    Vec3d toPart(const Vec3d& pLog) const { return dirToPart(pLog - tMm); }
    /// The 4×4 matrix, row-major, of the map from the part's frame to the log's (mm).
    std::array<double, 16> matrix() const {
        return {r[0][0], r[0][1], r[0][2], tMm.x, r[1][0], r[1][1], r[1][2], tMm.y,
                r[2][0], r[2][1], r[2][2], tMm.z, 0, 0, 0, 1};
    }
};

}  // namespace xylo
