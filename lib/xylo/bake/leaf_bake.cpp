// The leaf bake: leaves evaluated in parallel straight into leaf buffers, then assembled into trees.
#include "xylo/bake/leaf_bake.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "xylo/core/error.h"
#include "xylo/core/progress.h"

namespace xylo {

namespace {

using FloatLeaf = openvdb::FloatTree::LeafNodeType;
using Vec3Leaf = openvdb::Vec3STree::LeafNodeType;
using VoxelMask = openvdb::util::NodeMask<3>;
constexpr int kLeafDim = 8;
constexpr int kLeafVoxels = kLeafDim * kLeafDim * kLeafDim;
/// Leaves per task: enough to amortise TBB's scheduling, few enough to balance two cores.
constexpr size_t kLeavesPerTask = 4;

/// One attribute's leaves while the bake runs, by leaf index (null: no leaf there).
struct Leaves {
    std::vector<std::unique_ptr<FloatLeaf>> floats;
    std::vector<std::unique_ptr<Vec3Leaf>> vecs;
};

/// The voxels of the leaf at `origin` the plan evaluates (the leaf within the clip: the mask
/// does not narrow it, so that a voxel is computed alike with a mask or without) and, when the
/// mask keeps only some of them, which; whether there are any.
bool planned(const LeafPlan& plan, const openvdb::Coord& origin, openvdb::CoordBBox& box, VoxelMask& mask,
             bool& masked) {
    box = openvdb::CoordBBox(origin, origin.offsetBy(kLeafDim - 1));
    box.intersect(plan.clip);
    masked = false;
    if (box.empty()) return false;
    if (!plan.mask) return true;
    if (const auto* leaf = plan.mask->probeConstLeaf(origin)) {
        mask = leaf->getValueMask();
        masked = !mask.isOn();
        return !mask.isOff();
    }
    return plan.mask->isValueOn(origin);  // a tile: all or nothing
}

}  // namespace

VoxelFrame VoxelFrame::aligned(double voxelMm) {
    return {Vec3d{}, {Vec3d{voxelMm, 0, 0}, Vec3d{0, voxelMm, 0}, Vec3d{0, 0, voxelMm}}};
}

Lattice VoxelFrame::lattice(const openvdb::Coord& first, const openvdb::Coord& count) const {
    Lattice lat;
    lat.origin = originMm + axisMm[0] * first.x() + axisMm[1] * first.y() + axisMm[2] * first.z();
    for (int k = 0; k < 3; ++k) {
        lat.step[k] = axisMm[k];
        lat.count[k] = count[k];
    }
    return lat;
}

LeafPlan LeafPlan::fromMask(const VoxelFrame& frame, openvdb::MaskTree::ConstPtr mask) {
    LeafPlan plan;
    plan.frame = frame;
    plan.mask = mask;
    for (auto it = mask->cbeginLeaf(); it; ++it) plan.leaves.push_back(it->origin());
    // Active tiles: every leaf they cover.
    constexpr double kMaxLeaves = 16777216.0;
    double tileLeaves = 0;
    for (auto it = mask->cbeginValueOn(); it; ++it)
        if (!it.isVoxelValue()) tileLeaves += static_cast<double>(it.getBoundingBox().volume()) / kLeafVoxels;
    if (tileLeaves + static_cast<double>(plan.leaves.size()) > kMaxLeaves)
        throw InputError("mask: its active tiles cover " + std::to_string(static_cast<uint64_t>(tileLeaves)) +
                         " leaves of 8³ voxels, over the 2^24 a plan may have");
    for (auto it = mask->cbeginValueOn(); it; ++it) {
        if (it.isVoxelValue()) continue;
        const openvdb::CoordBBox tile = it.getBoundingBox();
        for (int x = tile.min().x(); x <= tile.max().x(); x += kLeafDim)
            for (int y = tile.min().y(); y <= tile.max().y(); y += kLeafDim)
                for (int z = tile.min().z(); z <= tile.max().z(); z += kLeafDim) plan.leaves.emplace_back(x, y, z);
    }
    return plan;
}

openvdb::GridBase::Ptr makeAttributeGrid(const Attribute& a, bool half) {
    openvdb::GridBase::Ptr g;
    if (a.components() == 3) {
        auto v = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        v->setVectorType(a.kind == AttributeKind::Direction ? openvdb::VEC_CONTRAVARIANT_RELATIVE
                                                            : openvdb::VEC_INVARIANT);
        g = v;
    } else {
        g = openvdb::FloatGrid::create(0.0f);
    }
    g->setName(a.name);
    g->setGridClass(a.fogVolume ? openvdb::GRID_FOG_VOLUME : openvdb::GRID_UNKNOWN);
    g->setSaveFloatAsHalf(half && a.halfAllowed);
    g->insertMeta("xylo:unit", openvdb::StringMetadata(a.unit));
    return g;
}

namespace {

/// One thread's leaves: each evaluated straight into its buffers and kept where some voxel is
/// active. Dense attributes get their leaves up front and the field writes straight into their
/// buffers (OpenVDB's leaf offset is (x << 6) + (y << 3) + z); the sparse ones (vessel, ray) are
/// evaluated into scratch and get a leaf only when some voxel is above zero (no
/// allocate-then-free).
class LeafBaker {
public:
    LeafBaker(const WoodField& field, const LeafPlan& plan, const std::vector<const Attribute*>& attrs,
              const Footprint& footprint, std::vector<Leaves>& leaves)
        : mField(field), mPlan(plan), mAttrs(attrs), mNa(attrs.size()), mFootprint(footprint), mLeaves(leaves) {
        for (size_t j = 0; j < mNa; ++j)
            if (attrs[j]->sparse) mSparse[j].resize(static_cast<size_t>(kLeafVoxels) * attrs[j]->components());
        if (plan.mask) {  // (only a masked plan takes the list path: a bake of the log allocates nothing)
            mFootprints.assign(kLeafVoxels, footprint);
            for (size_t j = 0; j < mNa; ++j)
                mCompact[j].resize(static_cast<size_t>(kLeafVoxels) * attrs[j]->components());
        }
    }

    /// Leaf li of the plan: its active voxels (0: no leaf kept).
    uint64_t bake(size_t li) {
        const openvdb::Coord origin = mPlan.leaves[li];
        openvdb::CoordBBox sub;
        VoxelMask wanted;
        bool masked = false;
        if (!planned(mPlan, origin, sub, wanted, masked)) return 0;
        VoxelMask mask = evaluate(origin, sub, wanted, masked);
        if (masked) {
            // Voxels of the sub-box the plan's mask leaves out: back to the background.
            for (auto it = mask.beginOn(); it; ++it) {
                if (wanted.isOn(it.pos())) continue;
                for (size_t j = 0; j < mNa; ++j) {
                    const int c = mAttrs[j]->components();
                    float* data = values(j);
                    for (int q = 0; q < c; ++q) data[c * it.pos() + q] = 0.0f;
                }
            }
            mask &= wanted;
        }
        const uint64_t count = mask.countOn();
        if (count == 0) {
            for (size_t j = 0; j < mNa; ++j) mFl[j].reset(), mVl[j].reset();
            return 0;
        }
        // Inactive voxels hold the background, 0, as in any OpenVDB tree: those outside the
        // sub-box were never written, and the field gives zeros outside the log.
        for (size_t j = 0; j < mNa; ++j) {
            if (mAttrs[j]->sparse) keepSparse(j, li, origin, mask);
            else keep(j, li, mask);
        }
        return count;
    }

private:
    /// Attribute j's values of the leaf being baked: its scratch (sparse) or its leaf's buffer.
    float* values(size_t j) {
        if (mAttrs[j]->sparse) return mSparse[j].data();
        return mAttrs[j]->components() == 3 ? reinterpret_cast<float*>(mVl[j]->buffer().data()) : mFl[j]->buffer().data();
    }

    float* newLeaf(size_t j, const openvdb::Coord& origin) {
        if (mAttrs[j]->components() == 3) {
            mVl[j] = std::make_unique<Vec3Leaf>(origin, openvdb::Vec3s(0.0f), false);
            return reinterpret_cast<float*>(mVl[j]->buffer().data());
        }
        mFl[j] = std::make_unique<FloatLeaf>(origin, 0.0f, false);
        return mFl[j]->buffer().data();
    }

    /// The field at the leaf's planned voxels; the voxels evaluated and inside the log. Only the
    /// leaf's voxels in the planned sub-box are evaluated (a lattice over it, writing at its
    /// offset in the leaf); the others stay outside, at the background. Clears `masked` where
    /// only the kept voxels were evaluated.
    VoxelMask evaluate(const openvdb::Coord& origin, const openvdb::CoordBBox& sub, const VoxelMask& wanted,
                       bool& masked) {
        const openvdb::Coord d = sub.min() - origin;
        const int base = (d.x() << 6) | (d.y() << 3) | d.z();
        const bool whole = sub == openvdb::CoordBBox(origin, origin.offsetBy(kLeafDim - 1));
        if (!whole || masked) std::memset(mInside, 0, sizeof mInside);
        FieldOutputs out;
        out.inside = mInside + base;
        for (size_t j = 0; j < mNa; ++j) {
            const int c = mAttrs[j]->components();
            float* data = mAttrs[j]->sparse ? mSparse[j].data() : newLeaf(j, origin);
            out.add(*mAttrs[j], data + c * base);
        }
        Lattice lat = mPlan.frame.lattice(sub.min(), sub.dim());
        lat.stride[0] = kLeafDim * kLeafDim;
        lat.stride[1] = kLeafDim;
        lat.stride[2] = 1;
        if (masked && 4 * wanted.countOn() < 3 * sub.volume()) {
            // A leaf the mask keeps less than three quarters of (a part's surface): only its
            // kept voxels, as a list of the lattice's own points (the list query gives the
            // lattice's values bit for bit), then put where the lattice would have put them.
            evaluateListed(lat, d, wanted, out);
            masked = false;  // every voxel evaluated is kept
        } else {
            mField.sample(lat, mFootprint, out);
        }
        // The active mask: evaluated, asked for and inside the log.
        VoxelMask mask;
        for (int off = 0; off < kLeafVoxels; ++off)
            if (mInside[off]) mask.setOn(off);
        return mask;
    }

    /// The lattice's points the mask keeps, as a list query, written where the lattice query
    /// would have written them.
    void evaluateListed(const Lattice& lat, const openvdb::Coord& d, const VoxelMask& wanted, const FieldOutputs& leafOut) {
        // The tree axis innermost when a step runs along it, as the lattice query goes, so that
        // runs of points share their column.
        int inner = 2;
        for (int k = 0; k < 3; ++k)
            if (lat.count[k] > 1 && lat.step[k].x == 0 && lat.step[k].z == 0) inner = k;
        const int a = (inner + 1) % 3, b = (inner + 2) % 3;
        mPoints.clear();
        mOffsets.clear();
        int ijk[3];
        for (ijk[a] = 0; ijk[a] < lat.count[a]; ++ijk[a])
            for (ijk[b] = 0; ijk[b] < lat.count[b]; ++ijk[b])
                for (ijk[inner] = 0; ijk[inner] < lat.count[inner]; ++ijk[inner]) {
                    const int off = ((d.x() + ijk[0]) << 6) | ((d.y() + ijk[1]) << 3) | (d.z() + ijk[2]);
                    if (!wanted.isOn(off)) continue;
                    mPoints.push_back(lat.point(ijk[0], ijk[1], ijk[2]));
                    mOffsets.push_back(off);
                }
        FieldOutputs listOut;
        listOut.inside = mListInside;
        for (size_t j = 0; j < mNa; ++j) listOut.add(*mAttrs[j], mCompact[j].data());
        mField.sample(mPoints.data(), mFootprints.data(), mPoints.size(), listOut);
        // Into the leaf: leafOut's arrays start at the sub-box's offset `base`.
        const int base = (d.x() << 6) | (d.y() << 3) | d.z();
        for (size_t k = 0; k < mPoints.size(); ++k) leafOut.inside[mOffsets[k] - base] = mListInside[k];
        for (size_t j = 0; j < mNa; ++j) {
            const int c = mAttrs[j]->components();
            float* dst = leafOut.find(*mAttrs[j]);
            for (size_t k = 0; k < mPoints.size(); ++k)
                for (int q = 0; q < c; ++q) dst[c * (mOffsets[k] - base) + q] = mCompact[j][c * k + q];
        }
    }

    /// A dense attribute's leaf, active where the mask is.
    void keep(size_t j, size_t li, const VoxelMask& mask) {
        if (mAttrs[j]->components() == 3) {
            mVl[j]->setValueMask(mask);
            mLeaves[j].vecs[li] = std::move(mVl[j]);
        } else {
            mFl[j]->setValueMask(mask);
            mLeaves[j].floats[li] = std::move(mFl[j]);
        }
    }

    /// A sparse attribute: a leaf only where some voxel's component is above zero, active there.
    void keepSparse(size_t j, size_t li, const openvdb::Coord& origin, const VoxelMask& mask) {
        const int c = mAttrs[j]->components();
        const float* values = mSparse[j].data();
        VoxelMask some;
        if (c == 1) {
            for (auto it = mask.beginOn(); it; ++it)
                if (values[it.pos()] > 0) some.setOn(it.pos());
        } else {
            for (auto it = mask.beginOn(); it; ++it)
                if (values[3 * it.pos()] > 0 || values[3 * it.pos() + 1] > 0 || values[3 * it.pos() + 2] > 0)
                    some.setOn(it.pos());
        }
        if (some.isOff()) return;
        float* data = newLeaf(j, origin);
        for (auto it = some.beginOn(); it; ++it)
            for (int q = 0; q < c; ++q) data[c * it.pos() + q] = values[c * it.pos() + q];
        keep(j, li, some);
    }

    const WoodField& mField;
    const LeafPlan& mPlan;
    const std::vector<const Attribute*>& mAttrs;
    const size_t mNa;
    const Footprint mFootprint;
    std::vector<Leaves>& mLeaves;
    uint8_t mInside[kLeafVoxels];
    std::vector<float> mSparse[FieldOutputs::kMaxAttributes];
    std::unique_ptr<FloatLeaf> mFl[FieldOutputs::kMaxAttributes];
    std::unique_ptr<Vec3Leaf> mVl[FieldOutputs::kMaxAttributes];
    // The list path's buffers: the kept voxels' points, their offsets in the leaf, and compact
    // outputs.
    std::vector<Vec3d> mPoints;
    std::vector<int> mOffsets;
    std::vector<Footprint> mFootprints;
    uint8_t mListInside[kLeafVoxels];
    std::vector<float> mCompact[FieldOutputs::kMaxAttributes];
};

/// The plan's leaves valid: origins multiples of 8, none twice.
void checkLeaves(const std::vector<openvdb::Coord>& leaves) {
    std::vector<openvdb::Coord> sorted = leaves;
    for (const openvdb::Coord& c : sorted)
        if ((c.x() | c.y() | c.z()) & (kLeafDim - 1))
            throw std::invalid_argument("bakeLeaves: leaf origin " + std::to_string(c.x()) + "," +
                                        std::to_string(c.y()) + "," + std::to_string(c.z()) +
                                        " is not a multiple of 8");
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
        throw std::invalid_argument("bakeLeaves: a leaf is listed twice");
}

}  // namespace

LeafBakeResult bakeLeaves(const WoodField& field, const LeafPlan& plan, const std::vector<const Attribute*>& attrs,
                          const LeafBakeOptions& o) {
    const size_t n = plan.leaves.size(), na = attrs.size();
    checkLeaves(plan.leaves);
    if (na > static_cast<size_t>(FieldOutputs::kMaxAttributes))
        throw InputError("bake: at most " + std::to_string(FieldOutputs::kMaxAttributes) + " grids at once");
    LeafBakeResult result;
    for (const Attribute* a : attrs) result.grids.push_back(makeAttributeGrid(*a, o.half));
    std::vector<Leaves> leaves(na);
    for (size_t j = 0; j < na; ++j) {
        if (attrs[j]->components() == 3) leaves[j].vecs.resize(n);
        else leaves[j].floats.resize(n);
    }
    const Footprint footprint = plan.frame.footprint();
    std::atomic<uint64_t> activeTotal{0};
    Stage progress(o.reporter, o.label, n);
    auto body = [&](const tbb::blocked_range<size_t>& range) {
        LeafBaker baker(field, plan, attrs, footprint, leaves);
        uint64_t active = 0;
        for (size_t li = range.begin(); li != range.end(); ++li) {
            if (interrupted(o.reporter)) break;
            active += baker.bake(li);
            progress.add();
        }
        activeTotal += active;
    };

    tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kLeavesPerTask), body); });
    progress.finish();
    throwIfInterrupted(o.reporter);

    // Assemble the trees in leaf order (addLeaf is not thread-safe, and cheap).
    for (size_t j = 0; j < na; ++j) {
        if (attrs[j]->components() == 3) {
            auto& tree = openvdb::gridPtrCast<openvdb::Vec3SGrid>(result.grids[j])->tree();
            for (auto& leaf : leaves[j].vecs)
                if (leaf) tree.addLeaf(leaf.release());
        } else {
            auto& tree = openvdb::gridPtrCast<openvdb::FloatGrid>(result.grids[j])->tree();
            for (auto& leaf : leaves[j].floats)
                if (leaf) tree.addLeaf(leaf.release());
        }
    }
    result.activeVoxels = activeTotal.load();
    return result;
}

}  // namespace xylo
