// Counting the voxels a bake will make, column by column, without evaluating the field.
#include "xylo/bake/estimate.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "xylo/core/error.h"
#include "xylo/core/option_name.h"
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
                         " is available; shrink it with a larger " + option("BakeOptions::voxelMm") +
                         " (doubling it divides memory by 8), a "
                         "smaller " +
                         option("BakeOptions::regionMm") + ", or fewer " + option("BakeOptions::grids"));
}

namespace {

/// OpenVDB's own node sizes: a leaf and the two internal levels above it, float or Vec3s.
struct NodeBytes {
    double leaf, node1, node2;
};
const NodeBytes& nodeBytes(bool vec) {
    using Float1 = openvdb::FloatTree::RootNodeType::ChildNodeType::ChildNodeType;
    using Vec1 = openvdb::Vec3STree::RootNodeType::ChildNodeType::ChildNodeType;
    static const NodeBytes floats{
        static_cast<double>(openvdb::FloatTree::LeafNodeType(openvdb::Coord(0)).memUsage()),
        static_cast<double>(Float1(openvdb::Coord(0), 0.0f).memUsage()),
        static_cast<double>(
            std::make_unique<openvdb::FloatTree::RootNodeType::ChildNodeType>(openvdb::Coord(0), 0.0f)->memUsage())};
    static const NodeBytes vecs{
        static_cast<double>(openvdb::Vec3STree::LeafNodeType(openvdb::Coord(0)).memUsage()),
        static_cast<double>(Vec1(openvdb::Coord(0), openvdb::Vec3s(0.0f)).memUsage()),
        static_cast<double>(std::make_unique<openvdb::Vec3STree::RootNodeType::ChildNodeType>(
                                openvdb::Coord(0), openvdb::Vec3s(0.0f))
                                ->memUsage())};
    return vec ? vecs : floats;
}

}  // namespace

LayerProfile estimateLayers(const LogConfig& config, const BakeOptions& o) {
    LayerProfile p;
    p.box = bakeIndexBox(config, o);
    if (p.box.empty()) return p;
    const openvdb::CoordBBox& box = p.box;
    const Rings rings(config.rings, config.seed);
    const double s = o.voxelMm, tau = rings.taper();
    const int64_t nx = box.dim().x(), nz = box.dim().z();
    // Every column for up to 4 M columns; beyond, a regular subsample of them.
    const double columns = static_cast<double>(nx) * static_cast<double>(nz);
    const int64_t stride = columns > 4e6 ? static_cast<int64_t>(std::ceil(std::sqrt(columns / 4e6))) : 1;
    p.exact = stride == 1;
    const double weight = static_cast<double>(stride) * static_cast<double>(stride);
    const double cap = config.log.radiusMm.value_or(1e300);
    const int32_t jLo = box.min().y(), jHi = box.max().y();
    p.firstLayer = jLo >> 3;
    const size_t layers = static_cast<size_t>((jHi >> 3) - (jLo >> 3) + 1);
    // Differences along y (added at a range's start, taken off after its end), summed at the end.
    std::vector<double> rows(static_cast<size_t>(jHi - jLo) + 2, 0.0), leafDiff(layers + 1, 0.0);
    std::vector<double> diff1(static_cast<size_t>((jHi >> 7) - (jLo >> 7)) + 2, 0.0);
    std::vector<double> diff2(static_cast<size_t>((jHi >> 12) - (jLo >> 12)) + 2, 0.0);
    // Internal nodes: per 128² (level 1) and 4096² (level 2) block of xz columns, the highest leaf.
    std::map<std::pair<int64_t, int64_t>, int64_t> topOf1, topOf2;
    // Leaves: per 8×8 block of columns, the blocks along y from the first voxel to the highest.
    for (int64_t bx = box.min().x() & ~7; bx <= box.max().x(); bx += 8) {
        for (int64_t bz = box.min().z() & ~7; bz <= box.max().z(); bz += 8) {
            int64_t topJ = INT64_MIN;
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
                    rows[0] += weight;
                    rows[static_cast<size_t>(top - jLo + 1)] -= weight;
                    topJ = std::max(topJ, top);
                }
            }
            if (topJ == INT64_MIN) continue;
            leafDiff[0] += 1;
            leafDiff[static_cast<size_t>((topJ >> 3) - (jLo >> 3) + 1)] -= 1;
            auto& t1 = topOf1[{bx >> 7, bz >> 7}];
            t1 = std::max(t1, topJ);
            auto& t2 = topOf2[{bx >> 12, bz >> 12}];
            t2 = std::max(t2, topJ);
        }
    }
    for (const auto& [key, top] : topOf1) diff1[0] += 1, diff1[static_cast<size_t>((top >> 7) - (jLo >> 7) + 1)] -= 1;
    for (const auto& [key, top] : topOf2) diff2[0] += 1, diff2[static_cast<size_t>((top >> 12) - (jLo >> 12) + 1)] -= 1;
    p.voxels.assign(layers, 0.0);
    double run = 0;
    for (int32_t j = jLo; j <= jHi; ++j) {
        run += rows[static_cast<size_t>(j - jLo)];
        p.voxels[static_cast<size_t>((j >> 3) - (jLo >> 3))] += run;
    }
    auto accumulate = [](const std::vector<double>& d) {
        std::vector<double> out(d.size() - 1);
        double r = 0;
        for (size_t i = 0; i + 1 < d.size(); ++i) out[i] = r += d[i];
        return out;
    };
    p.leaves = accumulate(leafDiff);
    p.nodes1 = accumulate(diff1);
    p.nodes2 = accumulate(diff2);
    return p;
}

BakeEstimate estimateSlab(const LayerProfile& p, const LogConfig& config, const BakeOptions& o, int32_t j0, int32_t j1) {
    BakeEstimate e;
    e.exact = p.exact;
    if (p.box.empty()) return e;
    j0 = std::max(j0, p.box.min().y());
    j1 = std::min(j1, p.box.max().y());
    if (j0 > j1) return e;
    double voxels = 0, leaves = 0, internal1 = 0, internal2 = 0;
    for (int32_t l = j0 >> 3; l <= j1 >> 3; ++l) {
        voxels += p.voxels[static_cast<size_t>(l - p.firstLayer)];
        leaves += p.leaves[static_cast<size_t>(l - p.firstLayer)];
    }
    const int32_t jLo = p.box.min().y();
    for (int32_t l = j0 >> 7; l <= j1 >> 7; ++l) internal1 += p.nodes1[static_cast<size_t>(l - (jLo >> 7))];
    for (int32_t l = j0 >> 12; l <= j1 >> 12; ++l) internal2 += p.nodes2[static_cast<size_t>(l - (jLo >> 12))];
    e.activeVoxels = static_cast<uint64_t>(voxels);
    e.leaves = static_cast<uint64_t>(leaves);
    for (const Attribute* a : o.grids) {
        const NodeBytes& b = nodeBytes(a->components() == 3);
        e.gridBytes += leaves * b.leaf + internal1 * b.node1 + internal2 * b.node2;
    }
    const double s = o.voxelMm;
    const openvdb::CoordBBox& box = p.box;
    BoxMm domain{Vec3d(box.min().x(), j0, box.min().z()) * s, Vec3d(box.max().x(), j1, box.max().z()) * s};
    e.tableBytes = WoodField::estimateBytes(config, domain);
    // Leaf pointers per candidate block and grid while the bake runs.
    e.totalBytes = e.gridBytes + e.tableBytes + leaves * o.grids.size() * 16.0;
    return e;
}

BakeEstimate estimateBake(const LogConfig& config, const BakeOptions& o) {
    const LayerProfile p = estimateLayers(config, o);
    if (p.box.empty()) return {};
    return estimateSlab(p, config, o, p.box.min().y(), p.box.max().y());
}

}  // namespace xylo
