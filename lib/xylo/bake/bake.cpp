// The bake: candidate leaves, parallel evaluation straight into leaf buffers, grid assembly.
#include "xylo/bake/bake.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>

#include <openvdb/tools/Count.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/progress.h"
#include "xylo/field/wood_field.h"

namespace xylo {

namespace {

using FloatLeaf = openvdb::FloatTree::LeafNodeType;
using Vec3Leaf = openvdb::Vec3STree::LeafNodeType;
constexpr int kLeafDim = 8;
constexpr int kLeafVoxels = kLeafDim * kLeafDim * kLeafDim;

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

bool isVectorGrid(GridKind k) { return k == GridKind::Color || k == GridKind::Fiber; }

const char* gridUnit(GridKind k) {
    switch (k) {
        case GridKind::Density: return "g/cm3";
        case GridKind::Color: return "linear RGB albedo";
        case GridKind::Reflectance: return "reflectance in [0, 1]";
        case GridKind::Vessel: return "vessel occupancy in [0, 1]";
        case GridKind::Fiber: return "unit fibre direction (world frame)";
        case GridKind::Age: return "growth time in years";
        case GridKind::Ray: return "ray occupancy in [0, 1]";
    }
    return "";
}

}  // namespace

const char* unitsName(WorldUnits units) { return units == WorldUnits::Metres ? "m" : "mm"; }
double mmPerUnit(WorldUnits units) { return units == WorldUnits::Metres ? 1000.0 : 1.0; }

BakeOptions bakeOptionsFrom(const LogConfig& c) {
    BakeOptions o;
    o.voxelMm = c.bake.voxelMm;
    if (c.bake.regionMm) {
        const auto& r = *c.bake.regionMm;
        o.regionMm = BoxMm{Vec3d{r[0], r[1], r[2]}, Vec3d{r[3], r[4], r[5]}};
    }
    o.grids = c.bake.grids.empty() ? c.defaultGrids() : c.bake.grids;
    o.half = c.bake.half;
    return o;
}

openvdb::math::Transform::Ptr bakeTransform(double voxelMm, WorldUnits units) {
    const double size = voxelMm / mmPerUnit(units);
    // OpenVDB's ScaleMap refuses a scale whose determinant is under 3e-15 (NOTES.md).
    const std::string hint = std::string("bake.voxel_mm: ") + formatNumber(voxelMm) + " mm is " +
                             formatNumber(size) + " " + unitsName(units) +
                             ", below what OpenVDB's transform can represent (about 14.4 µm in metres)";
    if (size * size * size < 3e-15)
        throw InputError(hint + (units == WorldUnits::Metres ? "; use --units mm for vessel-resolution voxels" : ""));
    try {
        return openvdb::math::Transform::createLinearTransform(size);
    } catch (const openvdb::Exception& e) {
        throw InputError(hint + ": " + e.what());
    }
}

openvdb::CoordBBox bakeIndexBox(const LogConfig& config, const BakeOptions& o) {
    const Rings rings(config.rings, config.seed);
    BoxMm box = WoodField::logBounds(rings, config);
    if (o.regionMm) {
        const BoxMm& r = *o.regionMm;
        box.lo = {std::max(box.lo.x, r.lo.x), std::max(box.lo.y, r.lo.y), std::max(box.lo.z, r.lo.z)};
        box.hi = {std::min(box.hi.x, r.hi.x), std::min(box.hi.y, r.hi.y), std::min(box.hi.z, r.hi.z)};
    }
    // Voxels whose centre i·s lies in [lo, hi], bounds included (a relative 1e-9 absorbs the
    // rounding of lo/s for bounds that are exact multiples of the voxel size).
    const double s = o.voxelMm;
    auto lower = [&](double v) { return static_cast<int32_t>(std::ceil(v / s - 1e-9)); };
    auto upper = [&](double v) { return static_cast<int32_t>(std::floor(v / s + 1e-9)); };
    for (double v : {box.lo.x, box.lo.y, box.lo.z, box.hi.x, box.hi.y, box.hi.z})
        if (std::fabs(v / s) > 1e9)
            throw InputError("bake.voxel_mm: " + formatNumber(s) + " mm makes over 1e9 voxels along an axis");
    return openvdb::CoordBBox(openvdb::Coord(lower(box.lo.x), lower(box.lo.y), lower(box.lo.z)),
                              openvdb::Coord(upper(box.hi.x), upper(box.hi.y), upper(box.hi.z)));
}

BakeResult bake(const LogConfig& config, const BakeOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    if (o.grids.empty()) throw InputError("bake: no grids to make");
    const openvdb::math::Transform::Ptr xform = bakeTransform(o.voxelMm, o.units);
    const openvdb::CoordBBox box = bakeIndexBox(config, o);
    const double s = o.voxelMm;

    BakeResult result;
    std::vector<openvdb::GridBase::Ptr> gridOf(kGridKindCount);
    for (GridKind k : o.grids) {
        openvdb::GridBase::Ptr g;
        if (isVectorGrid(k)) {
            auto v = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
            v->setVectorType(k == GridKind::Fiber ? openvdb::VEC_CONTRAVARIANT_RELATIVE : openvdb::VEC_INVARIANT);
            g = v;
        } else {
            g = openvdb::FloatGrid::create(0.0f);
        }
        g->setName(gridName(k));
        g->setTransform(xform->copy());
        const bool fog = k == GridKind::Density || k == GridKind::Vessel || k == GridKind::Ray;
        g->setGridClass(fog ? openvdb::GRID_FOG_VOLUME : openvdb::GRID_UNKNOWN);
        g->setSaveFloatAsHalf(o.half && k != GridKind::Age);
        g->insertMeta("xylo:unit", openvdb::StringMetadata(gridUnit(k)));
        gridOf[static_cast<int>(k)] = g;
        result.grids.push_back(g);
    }

    result.metadata.insertMeta("xylo:version", openvdb::StringMetadata(XYLO_VERSION));
    result.metadata.insertMeta("xylo:schema", openvdb::Int32Metadata(kSchemaVersion));
    result.metadata.insertMeta("xylo:seed", openvdb::Int64Metadata(static_cast<int64_t>(config.seed)));
    result.metadata.insertMeta("xylo:units", openvdb::StringMetadata(unitsName(o.units)));
    result.metadata.insertMeta("xylo:voxel_mm", openvdb::DoubleMetadata(s));
    // The config as baked: the [bake] section says what these options were.
    LogConfig recorded = config;
    recorded.bake.voxelMm = o.voxelMm;
    recorded.bake.regionMm.reset();
    if (o.regionMm)
        recorded.bake.regionMm = std::array<double, 6>{o.regionMm->lo.x, o.regionMm->lo.y, o.regionMm->lo.z,
                                                       o.regionMm->hi.x, o.regionMm->hi.y, o.regionMm->hi.z};
    recorded.bake.grids = o.grids;
    recorded.bake.half = o.half;
    result.metadata.insertMeta("xylo:config", openvdb::StringMetadata(toToml(recorded)));

    if (box.empty()) {
        result.stats.setupSeconds = seconds(start);
        return result;
    }

    // The field, with vessel tables for the region only (padded by two voxels).
    const BoxMm domain{Vec3d(box.min().x(), box.min().y(), box.min().z()) * s - Vec3d{2 * s, 2 * s, 2 * s},
                       Vec3d(box.max().x(), box.max().y(), box.max().z()) * s + Vec3d{2 * s, 2 * s, 2 * s}};
    const WoodField field(config, domain, s);
    const double maxR = field.maxRadius();

    // Candidate leaves: leaf-aligned blocks over the box whose xz square comes within the bark.
    std::vector<openvdb::Coord> origins;
    auto leafFloor = [](int32_t v) { return v & ~(kLeafDim - 1); };
    for (int32_t lx = leafFloor(box.min().x()); lx <= box.max().x(); lx += kLeafDim) {
        for (int32_t lz = leafFloor(box.min().z()); lz <= box.max().z(); lz += kLeafDim) {
            const double nx = std::clamp(0.0, lx * s, (lx + kLeafDim - 1) * s);
            const double nz = std::clamp(0.0, lz * s, (lz + kLeafDim - 1) * s);
            if (std::hypot(nx, nz) > maxR) continue;
            for (int32_t ly = leafFloor(box.min().y()); ly <= box.max().y(); ly += kLeafDim)
                origins.emplace_back(lx, ly, lz);
        }
    }
    result.stats.setupSeconds = seconds(start);

    const auto computeStart = std::chrono::steady_clock::now();
    const size_t n = origins.size();
    std::vector<std::vector<std::unique_ptr<FloatLeaf>>> floatLeaves(kGridKindCount);
    std::vector<std::vector<std::unique_ptr<Vec3Leaf>>> vecLeaves(kGridKindCount);
    for (GridKind k : o.grids) {
        if (isVectorGrid(k)) vecLeaves[static_cast<int>(k)].resize(n);
        else floatLeaves[static_cast<int>(k)].resize(n);
    }
    auto wants = [&](GridKind k) { return gridOf[static_cast<int>(k)] != nullptr; };
    const bool wantAge = wants(GridKind::Age), wantRefl = wants(GridKind::Reflectance),
               wantDensity = wants(GridKind::Density), wantVessel = wants(GridKind::Vessel),
               wantRay = wants(GridKind::Ray), wantColor = wants(GridKind::Color), wantFiber = wants(GridKind::Fiber);
    const Footprint footprint = Footprint::voxel(s);
    std::atomic<uint64_t> activeTotal{0};
    Progress progress("bake", n, o.progress);

    // Dense float grids get their leaves up front; the sparse ones (vessel, ray) are evaluated
    // into scratch and get a leaf only when some voxel is above zero (no allocate-then-free).
    const bool denseFloat[kGridKindCount] = {wantDensity, false, wantRefl, false, false, wantAge, false};
    auto body = [&](const tbb::blocked_range<size_t>& range) {
        uint8_t inside[kLeafVoxels];
        float sparse[2][kLeafVoxels];
        uint64_t active = 0;
        for (size_t li = range.begin(); li != range.end(); ++li) {
            if (o.interrupt && o.interrupt->load(std::memory_order_relaxed)) break;
            const openvdb::Coord origin = origins[li];
            // The field writes straight into the leaves' buffers (OpenVDB's leaf offset is
            // (x << 6) + (y << 3) + z); voxels outside the log get the background, 0.
            std::unique_ptr<FloatLeaf> fl[kGridKindCount];
            std::unique_ptr<Vec3Leaf> vl[kGridKindCount];
            for (int k = 0; k < kGridKindCount; ++k) {
                if (denseFloat[k]) fl[k] = std::make_unique<FloatLeaf>(origin, 0.0f, false);
            }
            if (wantColor) vl[int(GridKind::Color)] = std::make_unique<Vec3Leaf>(origin, openvdb::Vec3s(0.0f), false);
            if (wantFiber) vl[int(GridKind::Fiber)] = std::make_unique<Vec3Leaf>(origin, openvdb::Vec3s(0.0f), false);
            auto floats = [&](GridKind k) { return fl[int(k)] ? fl[int(k)]->buffer().data() : nullptr; };  // dense
            auto vecs = [&](GridKind k) {
                return vl[int(k)] ? reinterpret_cast<float*>(vl[int(k)]->buffer().data()) : nullptr;
            };
            // Only the leaf's voxels inside the box are evaluated (a lattice over their sub-box,
            // writing at its offset in the leaf); the others stay outside, at the background.
            const openvdb::CoordBBox leafBox(origin, origin.offsetBy(kLeafDim - 1));
            openvdb::CoordBBox sub = leafBox;
            sub.intersect(box);
            const openvdb::Coord d = sub.min() - origin;
            const int base = (d.x() << 6) | (d.y() << 3) | d.z();
            if (sub != leafBox) std::memset(inside, 0, sizeof inside);
            auto at = [&](float* data, int perVoxel) { return data ? data + perVoxel * base : nullptr; };
            FieldOutputs out;
            out.inside = inside + base;
            out.age = at(floats(GridKind::Age), 1);
            out.reflectance = at(floats(GridKind::Reflectance), 1);
            out.density = at(floats(GridKind::Density), 1);
            out.vessel = wantVessel ? sparse[0] + base : nullptr;
            out.ray = wantRay ? sparse[1] + base : nullptr;
            out.color = at(vecs(GridKind::Color), 3);
            out.fiber = at(vecs(GridKind::Fiber), 3);
            Lattice lat;
            lat.origin = Vec3d(sub.min().x(), sub.min().y(), sub.min().z()) * s;
            lat.step[0] = {s, 0, 0};
            lat.step[1] = {0, s, 0};
            lat.step[2] = {0, 0, s};
            const openvdb::Coord extent = sub.dim();
            for (int k = 0; k < 3; ++k) lat.count[k] = extent[k];
            lat.stride[0] = kLeafDim * kLeafDim;
            lat.stride[1] = kLeafDim;
            lat.stride[2] = 1;
            field.sample(lat, footprint, out);
            // The active mask: evaluated and inside the log.
            openvdb::util::NodeMask<3> mask;
            for (int off = 0; off < kLeafVoxels; ++off)
                if (inside[off]) mask.setOn(off);
            const uint64_t count = mask.countOn();
            progress.add();
            if (count == 0) continue;
            active += count;
            // Inactive voxels hold the background, 0, as in any OpenVDB tree: those outside the
            // box were never written, and the field gives zeros outside the log.
            for (int k = 0; k < kGridKindCount; ++k) {
                if (!fl[k]) continue;
                fl[k]->setValueMask(mask);
                floatLeaves[k][li] = std::move(fl[k]);
            }
            for (int i = 0; i < 2; ++i) {
                const GridKind k = i == 0 ? GridKind::Vessel : GridKind::Ray;
                if (!(i == 0 ? wantVessel : wantRay)) continue;
                // Sparse: active only where the occupancy is above zero.
                openvdb::util::NodeMask<3> some;
                for (auto it = mask.beginOn(); it; ++it)
                    if (sparse[i][it.pos()] > 0) some.setOn(it.pos());
                if (some.isOff()) continue;
                auto leaf = std::make_unique<FloatLeaf>(origin, 0.0f, false);
                float* data = leaf->buffer().data();
                for (auto it = some.beginOn(); it; ++it) data[it.pos()] = sparse[i][it.pos()];
                leaf->setValueMask(some);
                floatLeaves[int(k)][li] = std::move(leaf);
            }
            for (int k = 0; k < kGridKindCount; ++k) {
                if (!vl[k]) continue;
                vl[k]->setValueMask(mask);
                vecLeaves[k][li] = std::move(vl[k]);
            }
        }
        activeTotal += active;
    };

    tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4), body); });
    progress.finish();
    if (o.interrupt && o.interrupt->load()) throw Interrupted();

    // Assemble the trees in leaf order (addLeaf is not thread-safe, and cheap).
    for (GridKind k : o.grids) {
        const int ki = static_cast<int>(k);
        if (isVectorGrid(k)) {
            auto& tree = openvdb::gridPtrCast<openvdb::Vec3SGrid>(gridOf[ki])->tree();
            for (auto& leaf : vecLeaves[ki])
                if (leaf) tree.addLeaf(leaf.release());
        } else {
            auto& tree = openvdb::gridPtrCast<openvdb::FloatGrid>(gridOf[ki])->tree();
            for (auto& leaf : floatLeaves[ki])
                if (leaf) tree.addLeaf(leaf.release());
        }
    }
    result.stats.computeSeconds = seconds(computeStart);
    result.stats.activeVoxels = activeTotal.load();
    for (const auto& g : result.grids) {
        result.stats.gridBytes += g->memUsage();
        result.stats.leaves = std::max<uint64_t>(result.stats.leaves, g->baseTree().leafCount());
    }
    return result;
}

}  // namespace xylo
