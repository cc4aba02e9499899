// Counting the voxels a bake will make, column by column, without evaluating the field.
#include "xylo/bake/estimate.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "xylo/core/error.h"
#include "xylo/field/wood_field.h"
#include "xylo/model/rings.h"

namespace xylo {

double availableMemoryBytes() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    double value;
    std::string unit;
    while (in >> key >> value >> unit)
        if (key == "MemAvailable:") return value * 1024.0;
    return 0;
}

void requireMemory(const BakeEstimate& est, const BakeOptions& o, double available) {
    if (available > 0 && est.totalBytes > available)
        throw InputError("bake needs about " + formatBytes(est.totalBytes) + " (" + std::to_string(est.activeVoxels) +
                         " voxels × " + std::to_string(o.grids.size()) + " grids) but " + formatBytes(available) +
                         " is available; shrink it with a larger --voxel (doubling it divides memory by 8), a "
                         "smaller --region, or fewer --grids");
}

BakeEstimate estimateBake(const LogConfig& config, const BakeOptions& o) {
    BakeEstimate e;
    const openvdb::CoordBBox box = bakeIndexBox(config, o);
    if (box.empty()) return e;
    const Rings rings(config.rings, config.seed);
    const double s = o.voxelMm, tau = rings.taper();
    const int64_t nx = box.dim().x(), nz = box.dim().z();
    // Every column for up to 4 M columns; beyond, a regular subsample of them.
    const double columns = static_cast<double>(nx) * static_cast<double>(nz);
    const int64_t stride = columns > 4e6 ? static_cast<int64_t>(std::ceil(std::sqrt(columns / 4e6))) : 1;
    e.exact = stride == 1;
    const double weight = static_cast<double>(stride) * static_cast<double>(stride);
    const double cap = config.log.radiusMm.value_or(1e300);
    const int32_t jLo = box.min().y(), jHi = box.max().y();
    double voxels = 0, leaves = 0;
    // Internal nodes: per 128³ (level 1) and 4096³ (level 2) block of xz columns, the highest leaf.
    std::map<std::pair<int64_t, int64_t>, int64_t> topOf1, topOf2;
    // Leaves: per 8×8 block of columns, the blocks along y from the first voxel to the highest.
    for (int64_t bx = box.min().x() & ~7; bx <= box.max().x(); bx += 8) {
        for (int64_t bz = box.min().z() & ~7; bz <= box.max().z(); bz += 8) {
            int64_t topJ = INT64_MIN;
            double blockVoxels = 0;
            for (int64_t i = std::max<int64_t>(bx, box.min().x()); i < std::min<int64_t>(bx + 8, box.max().x() + 1); ++i) {
                if ((i - box.min().x()) % stride) continue;
                for (int64_t k = std::max<int64_t>(bz, box.min().z()); k < std::min<int64_t>(bz + 8, box.max().z() + 1); ++k) {
                    if ((k - box.min().z()) % stride) continue;
                    const double x = i * s, z = k * s, r = std::hypot(x, z);
                    if (r > cap) continue;
                    const double theta = r > 0 ? wrapTwoPi(std::atan2(z, x)) : 0.0;
                    const double bark = rings.radius(rings.years(), rings.angle(theta));
                    if (r > bark) continue;
                    double yTop = config.log.lengthMm;
                    if (tau > 0) yTop = std::min(yTop, (bark - r) / tau);
                    const int64_t top = std::min<int64_t>(jHi, static_cast<int64_t>(std::floor(yTop / s + 1e-9)));
                    if (top < jLo) continue;
                    blockVoxels += static_cast<double>(top - jLo + 1);
                    topJ = std::max(topJ, top);
                }
            }
            if (topJ == INT64_MIN) continue;
            voxels += blockVoxels * weight;
            leaves += static_cast<double>(((topJ & ~int64_t(7)) - (jLo & ~int64_t(7))) / 8 + 1);
            auto& t1 = topOf1[{bx >> 7, bz >> 7}];
            t1 = std::max(t1, topJ);
            auto& t2 = topOf2[{bx >> 12, bz >> 12}];
            t2 = std::max(t2, topJ);
        }
    }
    e.activeVoxels = static_cast<uint64_t>(voxels);
    e.leaves = static_cast<uint64_t>(leaves);
    double internal1 = 0, internal2 = 0;
    for (const auto& [key, top] : topOf1) internal1 += static_cast<double>((top >> 7) - (jLo >> 7) + 1);
    for (const auto& [key, top] : topOf2) internal2 += static_cast<double>((top >> 12) - (jLo >> 12) + 1);
    // OpenVDB's own node sizes (leaf, and the two internal levels above it).
    using Float1 = openvdb::FloatTree::RootNodeType::ChildNodeType::ChildNodeType;
    using Vec1 = openvdb::Vec3STree::RootNodeType::ChildNodeType::ChildNodeType;
    static const double floatLeaf = static_cast<double>(openvdb::FloatTree::LeafNodeType(openvdb::Coord(0)).memUsage());
    static const double vecLeaf = static_cast<double>(openvdb::Vec3STree::LeafNodeType(openvdb::Coord(0)).memUsage());
    static const double floatNode1 = static_cast<double>(Float1(openvdb::Coord(0), 0.0f).memUsage());
    static const double vecNode1 = static_cast<double>(Vec1(openvdb::Coord(0), openvdb::Vec3s(0.0f)).memUsage());
    static const double floatNode2 = static_cast<double>(
        std::make_unique<openvdb::FloatTree::RootNodeType::ChildNodeType>(openvdb::Coord(0), 0.0f)->memUsage());
    static const double vecNode2 = static_cast<double>(
        std::make_unique<openvdb::Vec3STree::RootNodeType::ChildNodeType>(openvdb::Coord(0), openvdb::Vec3s(0.0f))
            ->memUsage());
    for (const Attribute* a : o.grids) {
        const bool vec = a->components() == 3;
        e.gridBytes += leaves * (vec ? vecLeaf : floatLeaf) + internal1 * (vec ? vecNode1 : floatNode1) +
                       internal2 * (vec ? vecNode2 : floatNode2);
    }
    BoxMm domain{Vec3d(box.min().x(), box.min().y(), box.min().z()) * s, Vec3d(box.max().x(), box.max().y(), box.max().z()) * s};
    e.tableBytes = WoodField::estimateBytes(config, domain);
    // Leaf pointers per candidate block and grid while the bake runs.
    e.totalBytes = e.gridBytes + e.tableBytes + leaves * o.grids.size() * 16.0;
    return e;
}

}  // namespace xylo
