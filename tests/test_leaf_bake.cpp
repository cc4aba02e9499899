// The leaf bake any caller can drive: the log frame's own plan gives the bake, voxel for voxel;
// a plan turned in the log gives the field's point samples at its voxels' centres; a mask keeps
// only its voxels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "test_util.h"
#include "vdb_test_util.h"
#include "xylo/bake/bake.h"
#include "xylo/bake/leaf_bake.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/field/wood_field.h"

namespace xylo {
namespace {

// Every effect on, small: a 30 mm section of a 10-year log at 0.5 mm, with rays.
LogConfig smallLog() {
    return test::everyEffect({"seed=4", "log.length_mm=30", "rings.years=10", "fiber.length_mm=2",
                              "rays.density_per_mm2=0.3", "rays.width_mm=0.25", "rays.height_mm=3", "rays.length_years=5",
                              "bake.voxel_mm=0.5"});
}

/// The leaves of every voxel of an index box.
std::vector<openvdb::Coord> leavesOf(const openvdb::CoordBBox& box) {
    std::vector<openvdb::Coord> out;
    for (int x = box.min().x() & ~7; x <= box.max().x(); x += 8)
        for (int y = box.min().y() & ~7; y <= box.max().y(); y += 8)
            for (int z = box.min().z() & ~7; z <= box.max().z(); z += 8) out.emplace_back(x, y, z);
    return out;
}

/// The same active voxels with the same values, bit for bit; returns how many.
template <typename GridT>
uint64_t expectIdentical(const GridT& a, const GridT& b) {
    EXPECT_EQ(a.activeVoxelCount(), b.activeVoxelCount()) << a.getName();
    EXPECT_EQ(a.tree().leafCount(), b.tree().leafCount()) << a.getName();
    auto acc = b.getConstAccessor();
    uint64_t n = 0;
    for (auto it = a.cbeginValueOn(); it; ++it, ++n) {
        typename GridT::ValueType v;
        if (!acc.probeValue(it.getCoord(), v) || std::memcmp(&v, &*it, sizeof v) != 0) {
            ADD_FAILURE() << a.getName() << " differs at " << it.getCoord();
            return n;
        }
    }
    return n;
}

void expectIdenticalGrids(const openvdb::GridPtrVec& a, const openvdb::GridPtrVec& b) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a[i]->getName(), b[i]->getName());
        EXPECT_EQ(a[i]->getGridClass(), b[i]->getGridClass());
        EXPECT_EQ(a[i]->getVectorType(), b[i]->getVectorType());
        uint64_t n;
        if (auto f = openvdb::gridConstPtrCast<openvdb::FloatGrid>(a[i]))
            n = expectIdentical(*f, *openvdb::gridConstPtrCast<openvdb::FloatGrid>(b[i]));
        else
            n = expectIdentical(*openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(a[i]),
                                *openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(b[i]));
        EXPECT_GT(n, 0u) << a[i]->getName();
    }
}

TEST(LeafBake, TheLogFramesPlanIsTheBake) {
    // A plan of every leaf over a region (the bake leaves out those beyond the bark), in the
    // log frame's axes, written as an identity rotation applied to the voxel's edges: the bake's
    // grids, voxel for voxel.
    const LogConfig c = smallLog();
    BakeOptions o = bakeOptionsFrom(c);
    o.regionMm = BoxMm{{-26, 2.2, -9.6}, {11.3, 27, 27}};
    const BakeResult baked = bake(c, o);
    const openvdb::CoordBBox box = bakeIndexBox(c, o);
    const double s = o.voxelMm;
    const double identity[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    LeafPlan plan;
    for (int k = 0; k < 3; ++k) {
        const Vec3d edge{s * (k == 0), s * (k == 1), s * (k == 2)};
        plan.frame.axisMm[k] = {identity[0][0] * edge.x + identity[0][1] * edge.y + identity[0][2] * edge.z,
                                identity[1][0] * edge.x + identity[1][1] * edge.y + identity[1][2] * edge.z,
                                identity[2][0] * edge.x + identity[2][1] * edge.y + identity[2][2] * edge.z};
    }
    plan.leaves = leavesOf(box);
    plan.clip = box;
    const WoodField field(c, std::nullopt, s);
    LeafBakeOptions lo;
    lo.threads = 2;
    const LeafBakeResult mine = bakeLeaves(field, plan, o.grids, lo);
    EXPECT_EQ(mine.activeVoxels, baked.stats.activeVoxels);
    expectIdenticalGrids(mine.grids, baked.grids);
    // VoxelFrame::aligned is that frame, bit for bit.
    const VoxelFrame aligned = VoxelFrame::aligned(s);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(aligned.axisMm[k], plan.frame.axisMm[k]);
}

/// A frame turned about (1, 2, 3) by 0.6 rad, so that no axis lies along the tree's.
VoxelFrame turnedFrame(double voxelMm, const Vec3d& originMm) {
    const Vec3d k = normalize(Vec3d{1, 2, 3});
    const double c = std::cos(0.6), sn = std::sin(0.6);
    VoxelFrame f;
    f.originMm = originMm;
    for (int i = 0; i < 3; ++i) {
        const Vec3d e{voxelMm * (i == 0), voxelMm * (i == 1), voxelMm * (i == 2)};
        f.axisMm[i] = e * c + cross(k, e) * sn + k * (dot(k, e) * (1 - c));
    }
    return f;
}

TEST(LeafBake, ATurnedPlanHoldsThePointSamplesAtItsVoxels) {
    const LogConfig c = smallLog();
    const double s = 0.4;
    const VoxelFrame frame = turnedFrame(s, Vec3d{8, 15, -3});  // its box holds the pith
    LeafPlan plan;
    plan.frame = frame;
    plan.clip = openvdb::CoordBBox(openvdb::Coord(-13, -21, -9), openvdb::Coord(45, 20, 11));  // not leaf-aligned
    plan.leaves = leavesOf(plan.clip);
    const WoodField field(c, std::nullopt, s);
    const std::vector<const Attribute*> attrs = defaultAttributes(c);
    const LeafBakeResult r = bakeLeaves(field, plan, attrs, LeafBakeOptions{});
    // Every voxel of the clip: active where its centre is inside the log (sparse grids: and
    // above zero), holding the field's point sample with the voxel's turned footprint.
    uint64_t inside = 0, checked = 0, partial = 0;
    for (const openvdb::Coord& origin : plan.leaves) {
        openvdb::CoordBBox sub(origin, origin.offsetBy(7));
        sub.intersect(plan.clip);
        const Lattice lat = frame.lattice(sub.min(), sub.dim());
        for (auto it = sub.begin(); it; ++it) {
            const openvdb::Coord d = *it - sub.min();
            const WoodSample sample = field.sample(lat.point(d.x(), d.y(), d.z()), frame.footprint());
            inside += sample.inside;
            for (size_t j = 0; j < attrs.size(); ++j) {
                float expected[3] = {0, 0, 0};
                if (sample.inside) attrs[j]->value(sample, expected);
                const bool active = sample.inside && (!attrs[j]->sparse || expected[0] > 0);
                if (attrs[j]->components() == 1) {
                    const auto acc = openvdb::gridConstPtrCast<openvdb::FloatGrid>(r.grids[j])->getConstAccessor();
                    ASSERT_EQ(acc.isValueOn(*it), active) << attrs[j]->name << " at " << *it;
                    ASSERT_EQ(acc.getValue(*it), active ? expected[0] : 0.0f) << attrs[j]->name << " at " << *it;
                } else {
                    const auto acc = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(r.grids[j])->getConstAccessor();
                    ASSERT_EQ(acc.isValueOn(*it), active) << attrs[j]->name << " at " << *it;
                    const openvdb::Vec3s v = acc.getValue(*it);
                    for (int q = 0; q < 3; ++q)
                        ASSERT_EQ(v[q], active ? expected[q] : 0.0f) << attrs[j]->name << " at " << *it << " from " << sub.min();
                }
            }
            partial += sample.vessel > 0 && sample.vessel < 1;
            ++checked;
        }
    }
    EXPECT_EQ(r.activeVoxels, inside);
    EXPECT_GT(inside, 10000u);
    EXPECT_LT(inside, checked) << "the region reaches past the log";
    EXPECT_GT(partial, 0u) << "turned footprints straddle vessel edges";
}

TEST(LeafBake, AMaskKeepsOnlyItsVoxels) {
    // A ball of voxels and an active tile of 128³ voxels (a quarter of the log): only their
    // voxels inside the log are baked, with the values of an unmasked bake.
    const LogConfig c = smallLog();
    const double s = 0.5;
    auto mask = openvdb::MaskTree::Ptr(new openvdb::MaskTree(false));
    const openvdb::Coord centre(3, 30, -5);
    for (int x = -12; x <= 12; ++x)
        for (int y = -12; y <= 12; ++y)
            for (int z = -12; z <= 12; ++z)
                if (x * x + y * y + z * z <= 121) mask->setValueOn(centre.offsetBy(x, y, z));
    mask->addTile(2, openvdb::Coord(-128, 0, -128), true, true);  // a 128³ tile: x, z in [-128, 0), y in [0, 128)
    const LeafPlan plan = LeafPlan::fromMask(VoxelFrame::aligned(s), mask);
    EXPECT_GT(plan.leaves.size(), 4096u) << "the tile's leaves are listed";
    const WoodField field(c, std::nullopt, s);
    const std::vector<const Attribute*> attrs = {&attribute("age"), &attribute("fiber"), &attribute("vessel")};
    const LeafBakeResult r = bakeLeaves(field, plan, attrs, LeafBakeOptions{});
    // The same voxels of an unmasked bake of the log frame.
    BakeOptions o = bakeOptionsFrom(c);
    o.grids = attrs;
    const BakeResult whole = bake(c, o);
    const auto age = openvdb::gridConstPtrCast<openvdb::FloatGrid>(r.grids[0]);
    const auto wholeAge = openvdb::gridConstPtrCast<openvdb::FloatGrid>(whole.grids[0])->getConstAccessor();
    const openvdb::MaskTree& m = *mask;
    uint64_t n = 0;
    for (auto it = age->cbeginValueOn(); it; ++it, ++n) {
        ASSERT_TRUE(m.isValueOn(it.getCoord())) << it.getCoord();
        ASSERT_TRUE(wholeAge.isValueOn(it.getCoord()));
        ASSERT_EQ(*it, wholeAge.getValue(it.getCoord()));
    }
    // Every voxel of the mask inside the log is there; inactive voxels hold 0.
    uint64_t expected = 0;
    for (auto it = openvdb::gridConstPtrCast<openvdb::FloatGrid>(whole.grids[0])->cbeginValueOn(); it; ++it)
        expected += m.isValueOn(it.getCoord());
    EXPECT_EQ(n, expected);
    EXPECT_EQ(r.activeVoxels, expected);
    EXPECT_GT(expected, 3000u);
    for (const auto& g : r.grids) {
        if (auto f = openvdb::gridConstPtrCast<openvdb::FloatGrid>(g)) {
            for (auto leaf = f->tree().cbeginLeaf(); leaf; ++leaf)
                for (auto it = leaf->cbeginValueOff(); it; ++it) ASSERT_EQ(*it, 0.0f) << g->getName();
        } else {
            auto v = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(g);
            for (auto leaf = v->tree().cbeginLeaf(); leaf; ++leaf)
                for (auto it = leaf->cbeginValueOff(); it; ++it) ASSERT_EQ(*it, openvdb::Vec3s(0.0f));
        }
    }
}

TEST(LeafBake, AMaskedPlanHoldsTheUnmaskedValues) {
    // At 0.1 mm, where i·0.1 + j·0.1 and (i + j)·0.1 round differently, so that a leaf must be
    // computed from the same first voxel with the mask as without.
    const LogConfig c = smallLog();
    const double s = 0.1;
    auto mask = openvdb::MaskTree::Ptr(new openvdb::MaskTree(false));
    const openvdb::Coord centre(37, 150, -41);
    for (int x = -9; x <= 9; ++x)
        for (int y = -9; y <= 9; ++y)
            for (int z = -9; z <= 9; ++z)
                if (x * x + y * y + z * z <= 81 && (x + y + z) % 3 != 0) mask->setValueOn(centre.offsetBy(x, y, z));
    LeafPlan masked = LeafPlan::fromMask(VoxelFrame::aligned(s), mask);
    LeafPlan whole = masked;
    whole.mask.reset();
    const WoodField field(c, std::nullopt, s);
    // (Every kind of output: a leaf the ball keeps less than three quarters of is evaluated as a
    // list of its kept voxels, the others as lattices.)
    const std::vector<const Attribute*> attrs = {&attribute("reflectance"), &attribute("color"), &attribute("fiber"),
                                                 &attribute("vessel"), &attribute("ray")};
    const LeafBakeResult a = bakeLeaves(field, masked, attrs, LeafBakeOptions{});
    const LeafBakeResult b = bakeLeaves(field, whole, attrs, LeafBakeOptions{});
    for (size_t j = 0; j < attrs.size(); ++j) {
        uint64_t n = 0;
        if (auto f = openvdb::gridConstPtrCast<openvdb::FloatGrid>(a.grids[j])) {
            const auto acc = openvdb::gridConstPtrCast<openvdb::FloatGrid>(b.grids[j])->getConstAccessor();
            for (auto it = f->cbeginValueOn(); it; ++it, ++n) {
                ASSERT_TRUE(mask->isValueOn(it.getCoord()));
                ASSERT_EQ(*it, acc.getValue(it.getCoord()));
            }
        } else {
            const auto v = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(a.grids[j]);
            const auto acc = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(b.grids[j])->getConstAccessor();
            for (auto it = v->cbeginValueOn(); it; ++it, ++n) ASSERT_EQ(*it, acc.getValue(it.getCoord()));
        }
        if (!attrs[j]->sparse) {
            EXPECT_EQ(n, mask->activeVoxelCount()) << "the ball lies inside the log";
        } else if (attrs[j]->name == std::string("vessel")) {
            EXPECT_GT(n, 0u) << "some pores in the ball";
        }
    }
}

TEST(LeafBake, APlanOfBadLeavesIsRefused) {
    const LogConfig c = smallLog();
    const WoodField field(c, std::nullopt, 0.5);
    LeafPlan plan;
    plan.frame = VoxelFrame::aligned(0.5);
    plan.leaves = {openvdb::Coord(0, 0, 0), openvdb::Coord(8, 3, 0)};
    EXPECT_THROW(bakeLeaves(field, plan, {&attribute("age")}, LeafBakeOptions{}), std::invalid_argument);
    plan.leaves = {openvdb::Coord(0, 0, 0), openvdb::Coord(-8, 0, 0), openvdb::Coord(0, 0, 0)};
    EXPECT_THROW(bakeLeaves(field, plan, {&attribute("age")}, LeafBakeOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace xylo
