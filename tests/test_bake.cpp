// The bake: determinism across threads and regions, region bounds, the estimate, metadata,
// and vessel statistics counted from the baked grids.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <queue>
#include <sstream>

#include <nanovdb/util/IO.h>

#include "test_util.h"
#include "vdb_test_util.h"
#include "xylo/config/load.h"
#include "xylo/bake/bake.h"
#include "xylo/bake/estimate.h"
#include "xylo/vdb/nanovdb_io.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/core/error.h"
#include "xylo/field/wood_field.h"
#include "xylo/model/rings.h"

namespace xylo {
namespace {

// Every effect on, small: a 40 mm section of a 12-year log at 0.5 mm, with rays.
LogConfig smallLog() {
    return test::everyEffect({"seed=9", "log.length_mm=40", "rings.years=12", "fiber.length_mm=2",
                              "rays.density_per_mm2=0.3", "rays.width_mm=0.25", "rays.height_mm=3", "rays.length_years=5",
                              "bake.voxel_mm=0.5"});
}

template <typename GridT>
typename GridT::ConstPtr gridOf(const BakeResult& r, const std::string& name) {
    for (const auto& g : r.grids)
        if (g->getName() == name) return openvdb::gridConstPtrCast<GridT>(g);
    return nullptr;
}

/// Every active voxel of `b` is active in `a` with the identical value; returns how many.
template <typename GridT>
uint64_t expectSubset(const GridT& a, const GridT& b) {
    auto acc = a.getConstAccessor();
    uint64_t n = 0;
    for (auto it = b.cbeginValueOn(); it; ++it, ++n) {
        typename GridT::ValueType v;
        const bool on = acc.probeValue(it.getCoord(), v);
        EXPECT_TRUE(on) << it.getCoord();
        EXPECT_EQ(v, *it) << it.getCoord();
        if (!on || v != *it) return n;
    }
    return n;
}

void expectSameGrids(const BakeResult& a, const BakeResult& b) {
    ASSERT_EQ(a.grids.size(), b.grids.size());
    for (size_t i = 0; i < a.grids.size(); ++i) {
        ASSERT_EQ(a.grids[i]->getName(), b.grids[i]->getName());
        ASSERT_EQ(a.grids[i]->activeVoxelCount(), b.grids[i]->activeVoxelCount()) << a.grids[i]->getName();
        if (auto fa = openvdb::gridConstPtrCast<openvdb::FloatGrid>(a.grids[i]))
            expectSubset(*fa, *openvdb::gridConstPtrCast<openvdb::FloatGrid>(b.grids[i]));
        else
            expectSubset(*openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(a.grids[i]),
                         *openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(b.grids[i]));
    }
}

TEST(Bake, ThreadCountDoesNotChangeAVoxel) {
    const LogConfig c = smallLog();
    BakeOptions o = bakeOptionsFrom(c);
    o.threads = 1;
    const BakeResult one = bake(c, o);
    o.threads = 2;
    const BakeResult two = bake(c, o);
    o.threads = 7;  // more threads than cores: a different split of the work
    const BakeResult seven = bake(c, o);
    ASSERT_GT(one.stats.activeVoxels, 100000u);
    expectSameGrids(one, two);
    expectSameGrids(one, seven);
}

TEST(Bake, ASubRegionEqualsThatRegionOfALargerBake) {
    const LogConfig c = smallLog();
    BakeOptions big = bakeOptionsFrom(c);
    big.regionMm = BoxMm{{-20, 3, -25}, {25, 37, 4}};
    const BakeResult large = bake(c, big);
    BakeOptions small = big;
    // Not leaf-aligned, bounds between voxel centres and exactly on them.
    small.regionMm = BoxMm{{-7.3, 11.0, -13.7}, {9.25, 23.5, 1.0}};
    const BakeResult part = bake(c, small);
    ASSERT_EQ(large.grids.size(), part.grids.size());
    for (size_t i = 0; i < part.grids.size(); ++i) {
        const auto& name = part.grids[i]->getName();
        uint64_t n = 0;
        if (auto f = openvdb::gridConstPtrCast<openvdb::FloatGrid>(part.grids[i]))
            n = expectSubset(*gridOf<openvdb::FloatGrid>(large, name), *f);
        else
            n = expectSubset(*gridOf<openvdb::Vec3SGrid>(large, name), *openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(part.grids[i]));
        if (name != "vessel" && name != "ray") {
            // Dense grids: exactly the voxels of the larger bake whose centres lie in the region.
            const auto g = large.grids[i];
            const openvdb::CoordBBox box(openvdb::Coord(-14, 22, -27), openvdb::Coord(18, 47, 2));
            uint64_t inRegion = 0;
            if (auto f = openvdb::gridConstPtrCast<openvdb::FloatGrid>(g)) {
                for (auto it = f->cbeginValueOn(); it; ++it) inRegion += box.isInside(it.getCoord());
            } else {
                auto v = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(g);
                for (auto it = v->cbeginValueOn(); it; ++it) inRegion += box.isInside(it.getCoord());
            }
            EXPECT_EQ(n, inRegion) << name;
        }
        EXPECT_GT(n, 0u) << name;
    }
}

/// Inactive voxels of every leaf hold the background (0), as in any OpenVDB tree; returns how
/// many inactive voxels the leaves hold.
template <typename GridT>
uint64_t expectBackgroundWhereInactive(const GridT& g) {
    const typename GridT::ValueType zero(0);
    EXPECT_EQ(g.background(), zero) << g.getName();
    uint64_t n = 0;
    for (auto leaf = g.tree().cbeginLeaf(); leaf; ++leaf)
        for (auto it = leaf->cbeginValueOff(); it; ++it, ++n)
            if (*it != zero) {
                ADD_FAILURE() << g.getName() << " at " << it.getCoord() << ": inactive but not 0";
                return n;
            }
    return n;
}

TEST(Bake, InactiveVoxelsHoldTheBackground) {
    // The log's edge and a region that cuts leaves on every side: voxels outside either are
    // inactive and 0 (never a computed value under an off bit).
    const LogConfig c = smallLog();
    for (const std::optional<BoxMm>& region : {std::optional<BoxMm>{}, std::optional<BoxMm>{BoxMm{{-7.3, 11.0, -13.7}, {9.25, 23.5, 1.0}}}}) {
        BakeOptions o = bakeOptionsFrom(c);
        o.regionMm = region;
        const BakeResult r = bake(c, o);
        uint64_t inactive = 0;
        for (const auto& g : r.grids) {
            if (auto f = openvdb::gridConstPtrCast<openvdb::FloatGrid>(g)) inactive += expectBackgroundWhereInactive(*f);
            else inactive += expectBackgroundWhereInactive(*openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(g));
        }
        EXPECT_GT(inactive, 10000u);  // the check saw partial leaves
    }
}

TEST(Bake, RegionIncludesVoxelsWhoseCentresLieOnItsBounds) {
    const LogConfig c = smallLog();
    BakeOptions o = bakeOptionsFrom(c);
    o.grids = {&attribute("age")};
    o.regionMm = BoxMm{{1.0, 2.0, 3.0}, {2.0, 3.0, 4.0}};  // centres at multiples of 0.5 mm
    const BakeResult r = bake(c, o);
    const auto age = gridOf<openvdb::FloatGrid>(r, "age");
    EXPECT_EQ(age->activeVoxelCount(), 27u);  // 3 × 3 × 3 centres, bounds included
    const openvdb::CoordBBox bb = age->evalActiveVoxelBoundingBox();
    EXPECT_EQ(bb.min(), openvdb::Coord(2, 4, 6));
    EXPECT_EQ(bb.max(), openvdb::Coord(4, 6, 8));
    // indexToWorld(ijk) is a plain scale: voxel centres at multiples of the voxel size (metres).
    EXPECT_NEAR(age->indexToWorld(openvdb::Coord(2, 4, 6)).x(), 0.001, 1e-15);
}

TEST(Bake, EstimateCountsTheVoxelsTheBakeMakes) {
    const LogConfig c = smallLog();
    const BakeOptions o = bakeOptionsFrom(c);
    const BakeEstimate e = estimateBake(c, o);
    const BakeResult r = bake(c, o);
    EXPECT_TRUE(e.exact);
    EXPECT_EQ(e.activeVoxels, r.stats.activeVoxels);
    EXPECT_EQ(e.leaves, r.stats.leaves);
    // The grids' memory within 5 % (internal nodes are estimated as 2 % of the leaves).
    EXPECT_NEAR(e.gridBytes, static_cast<double>(r.stats.gridBytes), 0.05 * r.stats.gridBytes);
}

TEST(Bake, GridsCarryTheirTypesClassesAndMetadata) {
    const LogConfig c = smallLog();
    BakeOptions o = bakeOptionsFrom(c);
    o.units = WorldUnits::Millimetres;
    o.half = true;
    const BakeResult r = bake(c, o);
    std::vector<std::string> names;
    for (const auto& g : r.grids) names.push_back(g->getName());
    EXPECT_EQ(names, (std::vector<std::string>{"density", "color", "reflectance", "vessel", "fiber", "age", "ray"}));
    EXPECT_EQ(gridOf<openvdb::FloatGrid>(r, "density")->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(gridOf<openvdb::Vec3SGrid>(r, "fiber")->getVectorType(), openvdb::VEC_CONTRAVARIANT_RELATIVE);
    EXPECT_EQ(gridOf<openvdb::Vec3SGrid>(r, "color")->getVectorType(), openvdb::VEC_INVARIANT);
    EXPECT_TRUE(gridOf<openvdb::FloatGrid>(r, "density")->saveFloatAsHalf());
    EXPECT_FALSE(gridOf<openvdb::FloatGrid>(r, "age")->saveFloatAsHalf()) << "age is never half";
    EXPECT_DOUBLE_EQ(gridOf<openvdb::FloatGrid>(r, "age")->voxelSize().x(), 0.5);  // mm units
    EXPECT_EQ(r.metadata.metaValue<std::string>("xylo:units"), "mm");
    EXPECT_EQ(r.metadata.metaValue<int64_t>("xylo:seed"), 9);
    EXPECT_EQ(r.metadata.metaValue<int32_t>("xylo:schema"), 1);
    EXPECT_EQ(r.metadata.metaValue<std::string>("xylo:version"), XYLO_VERSION);
    // The recorded config is the resolved one, including the options that made this bake.
    const LogConfig back = parseConfig(r.metadata.metaValue<std::string>("xylo:config"), "meta").config;
    EXPECT_EQ(back.bake.half, std::optional<bool>(true));
    EXPECT_EQ(back.rings.years, 12);
    // Vessel occupancy is sparse: only voxels with some vessel are active.
    const auto vessel = gridOf<openvdb::FloatGrid>(r, "vessel");
    for (auto it = vessel->cbeginValueOn(); it; ++it) ASSERT_GT(*it, 0.0f);
    EXPECT_LT(vessel->activeVoxelCount(), gridOf<openvdb::FloatGrid>(r, "age")->activeVoxelCount());
    // Fibres are unit vectors (float precision).
    const auto fiber = gridOf<openvdb::Vec3SGrid>(r, "fiber");
    for (auto it = fiber->cbeginValueOn(); it; ++it) ASSERT_NEAR(it->length(), 1.0f, 1e-5f);
}

TEST(Bake, MetresCannotHoldVesselSizedVoxels) {
    try {
        bakeTransform(0.01, WorldUnits::Metres);
        FAIL() << "10 µm voxels in metres should be refused";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("BakeOptions::units mm"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(bakeTransform(0.01, WorldUnits::Millimetres));
    EXPECT_NO_THROW(bakeTransform(0.015, WorldUnits::Metres));
}

/// Connected components (4-neighbour) of the active voxels of a one-voxel-thick xz slab.
std::vector<std::vector<openvdb::Coord>> components(const openvdb::FloatGrid& g) {
    std::map<std::pair<int, int>, bool> seen;
    std::vector<openvdb::Coord> cells;
    int y = 0;
    for (auto it = g.cbeginValueOn(); it; ++it) {
        seen[{it.getCoord().x(), it.getCoord().z()}] = false;
        y = it.getCoord().y();
    }
    std::vector<std::vector<openvdb::Coord>> out;
    for (auto& [key, visited] : seen) {
        if (visited) continue;
        std::vector<openvdb::Coord> comp;
        std::queue<std::pair<int, int>> q;
        q.push(key);
        visited = true;
        while (!q.empty()) {
            const auto [x, z] = q.front();
            q.pop();
            comp.emplace_back(x, y, z);
            for (auto [dx, dz] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                auto it = seen.find({x + dx, z + dz});
                if (it != seen.end() && !it->second) {
                    it->second = true;
                    q.push(it->first);
                }
            }
        }
        out.push_back(std::move(comp));
    }
    return out;
}

TEST(Bake, RingPorousVesselCountsPerRingFromTheGrid) {
    // Rows of round(P·2πR̄(j)) vessels along each ring boundary, counted as connected components
    // of the baked vessel grid on an end face (straight grain: every face is the end face).
    const LogConfig c = test::config(R"(xylo = 1
[log]
length_mm = 5
[rings]
years = 6
width_mm = 2.5
width_jitter = 0.2
[vessels]
kind = "ring"
per_mm = 1.5
radius_mm = 0.08
radius_sd_mm = 0.01
band = 0.1
jitter = 0.1
[bake]
voxel_mm = 0.02
grids = ["vessel", "age"]
region_mm = [-16, 2, -16, 16, 2, 16]
)");
    const BakeResult r = bake(c, bakeOptionsFrom(c));
    const auto vessel = gridOf<openvdb::FloatGrid>(r, "vessel");
    const auto age = gridOf<openvdb::FloatGrid>(r, "age");
    auto ageAcc = age->getConstAccessor();
    std::map<int, int> counted;
    // A row's vessels sit at t in [j, j + band]; a vessel spans ±r/w = ±0.03 years, so its
    // oldest voxel lies in [j, j + 0.13]: it names the ring.
    for (const auto& comp : components(*vessel)) {
        double oldest = 0;
        for (const auto& ijk : comp) oldest = std::max(oldest, static_cast<double>(ageAcc.getValue(ijk)));
        ++counted[static_cast<int>(std::floor(oldest))];
    }
    const Rings rings(c.rings, c.seed);
    for (int j = 1; j < 6; ++j)
        EXPECT_EQ(counted[j], Vessels::ringCount(1.5, rings.meanRadius(j))) << "ring " << j;
    EXPECT_EQ(counted[0], 0);
}

TEST(Bake, DiffuseOccupancyAveragesToTheAreaFraction) {
    // The anti-aliased occupancy of 0.05 mm voxels, averaged over a slab, estimates the area
    // fraction 1 − exp(−ρπE[r²]) (sd 0 here: E[r²] = r²). ~6 000 vessels: σ ≈ 0.004; tolerance
    // 0.02 covers 4σ and the bias of 8 subsamples at the vessels' edges.
    const LogConfig c = test::config(R"(xylo = 1
[log]
length_mm = 5
[rings]
years = 20
width_mm = 2.5
[vessels]
kind = "diffuse"
density_per_mm2 = 40
radius_mm = 0.05
[bake]
voxel_mm = 0.05
grids = ["vessel", "age"]
region_mm = [15, 1, -6, 27, 1, 6]
)");
    const BakeResult r = bake(c, bakeOptionsFrom(c));
    double sum = 0;
    for (auto it = gridOf<openvdb::FloatGrid>(r, "vessel")->cbeginValueOn(); it; ++it) sum += *it;
    const double n = static_cast<double>(gridOf<openvdb::FloatGrid>(r, "age")->activeVoxelCount());
    const double expected = 1 - std::exp(-40 * kPi * 0.05 * 0.05);
    EXPECT_NEAR(sum / n, expected, 0.02);
}

TEST(Bake, WriteIsAtomic) {
    const LogConfig c = smallLog();
    BakeOptions o = bakeOptionsFrom(c);
    o.grids = {&attribute("age")};
    o.regionMm = BoxMm{{0, 0, 0}, {5, 5, 5}};
    const BakeResult r = bake(c, o);
    const auto dir = std::filesystem::temp_directory_path() / "xylo_test_atomic";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "out.vdb").string();
    const uint64_t bytes = writeVdbAtomic(path, r.grids, r.metadata);
    EXPECT_EQ(bytes, std::filesystem::file_size(path));
    // Nothing else in the folder: the temporary was renamed, not left behind.
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
    const VdbContents back = readVdb(path);
    EXPECT_EQ(back.grids.size(), 1u);
    EXPECT_THROW(writeVdbAtomic("/proc/xylo-cannot-write.vdb", r.grids, r.metadata), std::exception);
    EXPECT_THROW(checkWritable((dir / "missing" / "x.vdb").string()), InputError);
    std::filesystem::remove_all(dir);
}

/// Every active voxel of the OpenVDB grid has its value in the NanoVDB grid at the same index
/// coordinate (and maps to the same world point); returns how many were compared.
template <typename OpenGridT, typename NanoValueT>
uint64_t expectSameValues(const OpenGridT& open, const nanovdb::GridHandle<>& handle) {
    const auto* nano = handle.grid<NanoValueT>();
    EXPECT_NE(nano, nullptr) << open.getName() << ": not a NanoVDB grid of the same type";
    if (!nano) return 0;
    EXPECT_EQ(nano->activeVoxelCount(), open.activeVoxelCount()) << open.getName();
    EXPECT_DOUBLE_EQ(nano->voxelSize()[0], open.voxelSize()[0]) << open.getName();
    auto acc = nano->getAccessor();
    uint64_t n = 0;
    for (auto it = open.cbeginValueOn(); it; ++it, ++n) {
        const openvdb::Coord ijk = it.getCoord();
        const auto v = acc.getValue(nanovdb::Coord(ijk.x(), ijk.y(), ijk.z()));
        if constexpr (std::is_same_v<NanoValueT, float>) {
            if (v != *it) {
                ADD_FAILURE() << open.getName() << " at " << ijk << ": " << v << " against " << *it;
                return n;
            }
        } else {
            if (v[0] != (*it)[0] || v[1] != (*it)[1] || v[2] != (*it)[2]) {
                ADD_FAILURE() << open.getName() << " at " << ijk;
                return n;
            }
        }
        if (n % 4099 == 0) {  // the index-to-world map, at a sample of voxels
            const openvdb::Vec3d w = open.indexToWorld(ijk);
            const nanovdb::Vec3d m = nano->indexToWorld(nanovdb::Vec3d(ijk.x(), ijk.y(), ijk.z()));
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(m[k], w[k], 1e-12 * (1 + std::fabs(w[k]))) << open.getName();
        }
    }
    return n;
}

TEST(Bake, UpZStandsTheLogUprightWithItsFibre) {
    const LogConfig c = smallLog();
    BakeOptions o = bakeOptionsFrom(c);
    o.grids = {&attribute("density"), &attribute("color"), &attribute("fiber")};
    const BakeResult y = bake(c, o);
    o.up = WorldUp::Z;
    const BakeResult z = bake(c, o);
    EXPECT_EQ(z.metadata.metaValue<std::string>("xylo:up"), "z");
    EXPECT_EQ(y.metadata.metaValue<std::string>("xylo:up"), "y");
    const double v = o.voxelMm / 1000;  // metres
    const openvdb::Vec3d along = z.grids[0]->indexToWorld(openvdb::Coord(0, 1, 0));
    EXPECT_NEAR(along.z(), v, 1e-15);  // the tree's axis is world +z
    EXPECT_NEAR(along.x(), 0, 1e-15);
    EXPECT_NEAR(along.y(), 0, 1e-15);
    EXPECT_NEAR(z.grids[0]->indexToWorld(openvdb::Coord(0, 0, 1)).y(), -v, 1e-15);  // right-handed
    // The voxels are the same, index by index; the fibre turned as the frame is, the colour not.
    expectSameGrids(BakeResult{{y.grids[0], y.grids[1]}, {}, {}}, BakeResult{{z.grids[0], z.grids[1]}, {}, {}});
    const auto fy = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(y.grids[2]);
    const auto fz = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(z.grids[2]);
    ASSERT_EQ(fy->activeVoxelCount(), fz->activeVoxelCount());
    auto acc = fz->getConstAccessor();
    uint64_t n = 0;
    for (auto it = fy->cbeginValueOn(); it; ++it, ++n) {
        const openvdb::Vec3s f = *it, g = acc.getValue(it.getCoord());
        ASSERT_EQ(g, openvdb::Vec3s(f.x(), -f.z(), f.y())) << it.getCoord();
    }
    EXPECT_GT(n, 100000u);
}

TEST(NanoVdb, TheGridsReadBackByNanoVdbWithEveryValue) {
    const LogConfig c = smallLog();
    const BakeOptions o = bakeOptionsFrom(c);
    const BakeResult r = bake(c, o);
    const test::TempPath path("bake.nvdb");
    const NanoVdbFile written = writeNanoVdb(path.path(), r.grids);
    ASSERT_EQ(written.written.size(), r.grids.size());
    EXPECT_TRUE(written.skipped.empty());
    EXPECT_GT(written.bytes, 0u);

    // Read by NanoVDB's own reader: every grid, in order, by name, every active value.
    const auto handles = nanovdb::io::readGrids(path.path());
    ASSERT_EQ(handles.size(), r.grids.size());
    uint64_t compared = 0;
    for (size_t i = 0; i < r.grids.size(); ++i) {
        ASSERT_EQ(std::string(handles[i].gridMetaData()->shortGridName()), r.grids[i]->getName());
        if (auto f = openvdb::gridConstPtrCast<openvdb::FloatGrid>(r.grids[i])) {
            compared += expectSameValues<openvdb::FloatGrid, float>(*f, handles[i]);
            EXPECT_EQ(handles[i].gridMetaData()->gridClass(),
                      f->getGridClass() == openvdb::GRID_FOG_VOLUME ? nanovdb::GridClass::FogVolume
                                                                     : nanovdb::GridClass::Unknown);
        } else {
            auto v = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(r.grids[i]);
            ASSERT_TRUE(v) << r.grids[i]->getName();
            compared += expectSameValues<openvdb::Vec3SGrid, nanovdb::Vec3f>(*v, handles[i]);
        }
    }
    uint64_t active = 0;
    for (const auto& g : r.grids) active += g->activeVoxelCount();
    EXPECT_EQ(compared, active);  // every grid compared whole (vessel and ray are sparser)
    EXPECT_GT(compared, 4 * r.stats.activeVoxels);
}

TEST(NanoVdb, GridsNanoVdbDoesNotTakeAreSkippedAndNamed) {
    openvdb::GridPtrVec grids;
    auto strings = openvdb::Grid<openvdb::tree::Tree4<std::string, 5, 4, 3>::Type>::create(std::string());
    strings->setName("labels");
    grids.push_back(strings);
    const test::TempPath path("none.nvdb");
    try {
        writeNanoVdb(path.path(), grids);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no grid NanoVDB takes"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("labels (string)"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(path.path()));
    auto density = openvdb::FloatGrid::create(0.0f);
    density->setName("density");
    density->tree().setValue(openvdb::Coord(1, 2, 3), 0.5f);
    grids.push_back(density);
    const NanoVdbFile out = writeNanoVdb(path.path(), grids);
    EXPECT_EQ(out.written, std::vector<std::string>{"density"});
    ASSERT_EQ(out.skipped.size(), 1u);
    EXPECT_EQ(out.skipped[0], "labels (string)");
    EXPECT_EQ(nanovdb::io::readGrids(path.path()).size(), 1u);
}

// The grids share one block of memory sized before any is converted (the largest grid's
// NanoVDB layout): every type taken, a root tile, a grid spread over many upper nodes, a name
// too long for NanoVDB's header (kept as blind data) — each converted whole and read back.
TEST(NanoVdb, EveryTypeTakenFitsTheMemorySizedBeforeConversion) {
    openvdb::GridPtrVec grids;
    auto doubles = openvdb::DoubleGrid::create(0.0);
    doubles->setName(std::string(300, 'd'));
    for (int i = 0; i < 40; ++i) doubles->tree().setValue(openvdb::Coord(i * 4096, -i * 4096, 7 * i), 0.25 * i);
    doubles->tree().addTile(3, openvdb::Coord(-8192, 0, 0), 2.0, true);  // a root tile: 4096³ voxels
    grids.push_back(doubles);
    auto ints = openvdb::Int32Grid::create(0);
    ints->setName("ints");
    ints->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(99, 99, 9)), 5, true);
    grids.push_back(ints);
    auto bools = openvdb::BoolGrid::create(false);
    bools->setName("bools");
    bools->tree().setValue(openvdb::Coord(3, 1, 4), true);
    grids.push_back(bools);
    auto vectors = openvdb::Vec3SGrid::create(openvdb::Vec3s(0));
    vectors->setName("vectors");
    for (int i = 0; i < 200; ++i) vectors->tree().setValue(openvdb::Coord(i * 9, i, -i), openvdb::Vec3s(i, 1, -i));
    grids.push_back(vectors);
    auto doubleVectors = openvdb::Vec3DGrid::create(openvdb::Vec3d(0));  // NanoVDB 10.0 has no Vec3d converter
    doubleVectors->setName("double vectors");
    doubleVectors->tree().setValue(openvdb::Coord(1), openvdb::Vec3d(1, 2, 3));
    grids.push_back(doubleVectors);
    const test::TempPath path("types.nvdb");
    const NanoVdbFile out = writeNanoVdb(path.path(), grids);
    ASSERT_EQ(out.written.size(), 4u);
    EXPECT_EQ(out.skipped, std::vector<std::string>{"double vectors (vec3d)"});
    const auto handles = nanovdb::io::readGrids(path.path());
    ASSERT_EQ(handles.size(), 4u);
    EXPECT_EQ(std::string(handles[0].grid<double>()->gridName()), doubles->getName());
    auto* d = handles[0].grid<double>();
    ASSERT_TRUE(d);
    auto da = d->getAccessor();
    for (int i = 1; i < 40; ++i) EXPECT_EQ(da.getValue(nanovdb::Coord(i * 4096, -i * 4096, 7 * i)), 0.25 * i);
    EXPECT_EQ(da.getValue(nanovdb::Coord(-8192 + 17, 4000, 5)), 2.0);  // inside the tile
    EXPECT_EQ(d->activeVoxelCount(), doubles->activeVoxelCount());
    auto* n = handles[1].grid<int32_t>();
    ASSERT_TRUE(n);
    EXPECT_EQ(n->activeVoxelCount(), 100u * 100u * 10u);
    EXPECT_EQ(n->getAccessor().getValue(nanovdb::Coord(99, 0, 9)), 5);
    auto* b = handles[2].grid<bool>();
    ASSERT_TRUE(b);
    EXPECT_TRUE(b->getAccessor().getValue(nanovdb::Coord(3, 1, 4)));
    EXPECT_FALSE(b->getAccessor().getValue(nanovdb::Coord(3, 1, 5)));
    auto* v = handles[3].grid<nanovdb::Vec3f>();
    ASSERT_TRUE(v);
    for (int i = 0; i < 200; i += 13)
        EXPECT_EQ(v->getAccessor().getValue(nanovdb::Coord(i * 9, i, -i)), nanovdb::Vec3f(i, 1, -i));
}

// Minimum and maximum by default (renderers' majorants); the average and standard deviation
// only when asked for.
TEST(NanoVdb, StatisticsAreMinMaxUnlessAllAreAskedFor) {
    auto g = openvdb::FloatGrid::create(0.0f);
    g->setName("density");
    for (int i = 0; i < 1000; ++i) g->tree().setValue(openvdb::Coord(i % 10, (i / 10) % 10, i / 100), 0.001f * i + 0.5f);
    const test::TempPath minMax("minmax.nvdb"), all("all.nvdb");
    writeNanoVdb(minMax.path(), {g});
    writeNanoVdb(all.path(), {g}, nullptr, true);
    const auto a = nanovdb::io::readGrid(minMax.path()), b = nanovdb::io::readGrid(all.path());
    for (const auto* grid : {a.grid<float>(), b.grid<float>()}) {
        ASSERT_TRUE(grid);
        EXPECT_EQ(grid->tree().root().minimum(), 0.5f);
        EXPECT_EQ(grid->tree().root().maximum(), 0.5f + 0.001f * 999);
    }
    EXPECT_EQ(a.grid<float>()->tree().root().stdDeviation(), 0.0f);  // not computed
    // The standard deviation of 0.5 + 0.001 i, i = 0..999: 0.001 * sqrt((1000² - 1) / 12).
    EXPECT_NEAR(b.grid<float>()->tree().root().stdDeviation(), 0.001 * std::sqrt((1e6 - 1) / 12), 1e-5);
    EXPECT_NEAR(b.grid<float>()->tree().root().average(), 0.5 + 0.001 * 999 / 2, 1e-5);
}

// What each species preset says is what its bake has (issue 16). Ring widths: along four radii
// of a baked end strip, the distance between the 15- and 27-year crossings of
// `age` over 12 is the preset's width_mm times its juvenile factor there, within 10 % (the
// hashed ±20 % year-to-year jitter over 12 rings, 1σ ≈ 3.3 %, and the direction-dependent
// growth, ±8 % at most in one direction and averaging out over four; linear between 0.5 mm
// voxels, the crossings are within 0.01 mm). Vessels per mm² of a
// diffuse-porous preset: from a baked end slab's `vessel` grid (0.01 mm voxels, 4 × 4 mm) by
// the Boolean-model estimator λ = −ln(1 − φ) / (π(μ² + σ²)), exact in expectation for a Poisson
// process of discs whose radii have mean μ and deviation σ (overlapping vessels included),
// within 12 % (1600 mm⁻² … 16 mm² of face hold 100–2000 vessels: 2.5–10 % Poisson noise);
// a softwood's vessel grid is empty there.
TEST(Species, EveryPresetsRingsAndPoresAreWhatItSays) {
    int diffuse = 0, softwood = 0;
    for (const SpeciesInfo& s : speciesList()) {
        SCOPED_TRACE(s.name);
        const LogConfig c = test::config("xylo = 1\nspecies = \"" + s.name + "\"\n[log]\nlength_mm = 100\n[rings]\nyears = 30\n");
        ASSERT_EQ(c.species, s.name);
        const double w = c.rings.widthMm;
        const double juvenile = 1 + c.rings.juvenile * std::exp(-21.0 / std::max(1e-9, c.rings.juvenileYears));
        BakeOptions o = bakeOptionsFrom(c);
        o.voxelMm = 0.5;
        o.grids = {&attribute("age")};
        const double reach = 32 * w * 1.2;
        double sum = 0;
        for (int d = 0; d < 4; ++d) {
            const double cx = d == 0 ? 1 : d == 1 ? -1 : 0, cz = d == 2 ? 1 : d == 3 ? -1 : 0;
            o.regionMm = BoxMm{{std::min(0.0, cx * reach) - 0.1, 50, std::min(0.0, cz * reach) - 0.1},
                               {std::max(0.0, cx * reach) + 0.1, 50.1, std::max(0.0, cz * reach) + 0.1}};
            const BakeResult r = bake(c, o);
            const auto age = openvdb::gridConstPtrCast<openvdb::FloatGrid>(r.grids[0]);
            auto acc = age->getConstAccessor();
            auto crossing = [&](double level) {  // along the strip from the pith, linear between voxels
                for (int k = 1; k * 0.5 < reach; ++k) {
                    const openvdb::Coord a(static_cast<int>(cx * (k - 1)), 100, static_cast<int>(cz * (k - 1)));
                    const openvdb::Coord b(static_cast<int>(cx * k), 100, static_cast<int>(cz * k));
                    const double ta = acc.getValue(a), tb = acc.getValue(b);
                    if (acc.isValueOn(a) && acc.isValueOn(b) && ta < level && tb >= level)
                        return 0.5 * ((k - 1) + (level - ta) / (tb - ta));
                }
                ADD_FAILURE() << "age " << level << " not reached";
                return 0.0;
            };
            sum += (crossing(27) - crossing(15)) / 12;
        }
        EXPECT_NEAR(sum / 4, w * juvenile, 0.10 * w * juvenile);
        std::cout << s.name << ": ring width " << sum / 4 << " mm, preset " << w * juvenile << "\n";

        if (c.vessels.kind != VesselKind::Diffuse && c.vessels.kind != VesselKind::None) continue;
        BakeOptions v = bakeOptionsFrom(c);
        v.voxelMm = 0.01;
        v.grids = {&attribute("vessel")};
        v.units = WorldUnits::Millimetres;  // 10 µm voxels: below what a transform in metres represents
        const double x0 = 15 * w;
        v.regionMm = BoxMm{{x0, 50, -2}, {x0 + 4, 50.005, 2}};
        const BakeResult r = bake(c, v);
        const auto vessel = openvdb::gridConstPtrCast<openvdb::FloatGrid>(r.grids[0]);
        double occupied = 0;
        for (auto it = vessel->cbeginValueOn(); it; ++it) occupied += *it;
        if (c.vessels.kind == VesselKind::None) {  // a softwood: not one pore on 16 mm² of end face
            EXPECT_EQ(occupied, 0.0);
            ++softwood;
            continue;
        }
        ++diffuse;
        const double phi = occupied / (400.0 * 400.0);
        const double mu = c.vessels.radiusMm, sd = c.vessels.radiusSdMm;
        const double lambda = -std::log(1 - phi) / (kPi * (mu * mu + sd * sd));
        EXPECT_NEAR(lambda, c.vessels.densityPerMm2, 0.12 * c.vessels.densityPerMm2) << "phi " << phi;
    }
    EXPECT_GE(diffuse, 5);
    EXPECT_GE(softwood, 4);
}


// Ring-porous rows (and semi-ring-porous wood's falling diffuse vessels) are what each preset
// says (issue 16). Rows overlap heavily at a preset's own radii (ash's band is half covered), so
// no per-disc count or Boolean estimator applies; the test keeps the preset's number, band and
// jitter and makes every radius a quarter (the rows' positions do not depend on it): the band is
// then 3 % covered at most and a vessel's area is its own. The whole end face inside t < 2.9
// (rows j = 1, 2; row 3 starts at t = 3, 0.1 year = 0.2 mm or more away, beyond any quarter
// radius) is baked at 0.01 mm with `age`; rows then hold P · 2√(π A(j)) vessels, A(j) the area of
// {age < j} (the ring's mean circumference, 2πR̄ √(1 + var R / R̄²), within 0.2 % of it for the
// ±8 % angular growth). Measured vessel area over expected area within 8 %: the radii's spread
// over 300–800 vessels (σ(r²)/E(r²) ≤ 0.5: 1.8–3 %), overlaps (≤ 3 %), rounding each ring's count.
// Semi-ring: the diffuse density and radius fall linearly across each year; the expected area
// in each part of the year is their integral over the baked `age`, in three parts (rows' band,
// the rest of the earlywood half, the latewood half) within 10 % each (600–1500 diffuse vessels
// each, 3–4 % noise, plus the rows' share in the first).
TEST(Species, RingPorousRowsAndSemiRingPoresAreWhatThePresetSays) {
    int checked = 0;
    for (const SpeciesInfo& s : speciesList()) {
        const LogConfig preset = test::config("xylo = 1\nspecies = \"" + s.name + "\"\n");
        const VesselParams& pv = preset.vessels;
        if (pv.kind != VesselKind::Ring && pv.kind != VesselKind::SemiRing) continue;
        const bool semi = pv.kind == VesselKind::SemiRing;
        for (const bool rowsOnly : semi ? std::vector<bool>{true, false} : std::vector<bool>{true}) {
            SCOPED_TRACE(s.name + (rowsOnly ? " rows" : " rows and diffuse"));
            std::ostringstream toml;
            toml << "xylo = 1\nspecies = \"" << s.name << "\"\n[log]\nlength_mm = 100\n[rings]\nyears = 30\n"
                 << "[vessels]\nradius_mm = " << 0.25 * pv.radiusMm << "\nradius_sd_mm = " << 0.25 * pv.radiusSdMm << "\n";
            if (semi && !rowsOnly) toml << "latewood_radius_mm = " << 0.25 * pv.latewoodRadiusMm << "\n";
            if (semi && rowsOnly) toml << "kind = \"ring\"\n";  // the same rows, alone
            const LogConfig c = test::config(toml.str());
            const VesselParams& v = c.vessels;
            ASSERT_EQ(v.perMm, pv.perMm);
            ASSERT_EQ(v.band, pv.band);

            BakeOptions o = bakeOptionsFrom(c);
            o.voxelMm = 0.01;
            o.units = WorldUnits::Millimetres;
            o.grids = {&attribute("age"), &attribute("vessel")};
            const double h = 1.15 * (1 + std::max(0.0, c.rings.eccentricity)) * Rings(c.rings, c.seed).meanRadius(2.9) + 0.2;
            o.regionMm = BoxMm{{-h, 50, -h}, {h, 50.005, h}};
            const BakeResult r = bake(c, o);
            const auto age = openvdb::gridConstPtrCast<openvdb::FloatGrid>(r.grids[0]);
            const auto vessel = openvdb::gridConstPtrCast<openvdb::FloatGrid>(r.grids[1]);
            auto vAcc = vessel->getConstAccessor();
            const double cell = 0.01 * 0.01;  // mm² of end face per voxel
            // The three parts of the year (semi-ring) or one (ring-porous rows).
            auto part = [&](double f) { return rowsOnly ? 0 : f < v.band + 0.03 ? 0 : f < 0.55 ? 1 : 2; };
            double measured[3] = {0, 0, 0}, expected[3] = {0, 0, 0}, below[3] = {0, 0, 0};
            const double pi = kPi;
            const openvdb::CoordBBox box = age->evalActiveVoxelBoundingBox();
            double edgeAge = 1e9;
            for (auto it = age->cbeginValueOn(); it; ++it) {
                const double t = *it;
                const openvdb::Coord ijk = it.getCoord();
                if (ijk.x() == box.min().x() || ijk.x() == box.max().x() || ijk.z() == box.min().z() || ijk.z() == box.max().z())
                    edgeAge = std::min(edgeAge, t);
                if (t >= 2.9) continue;
                for (int j = 1; j <= 2; ++j) below[j] += t < j ? cell : 0.0;
                const double f = t - std::floor(t);
                const int k = part(f);
                measured[k] += vAcc.getValue(it.getCoord()) * cell;
                if (!rowsOnly) {
                    const double density = v.densityPerMm2 + (v.latewoodDensityPerMm2 - v.densityPerMm2) * f;
                    const double mu = v.radiusMm + (v.latewoodRadiusMm - v.radiusMm) * f;
                    expected[k] += density * pi * (mu * mu + v.radiusSdMm * v.radiusSdMm) * cell;
                }
            }
            // The edge of the box is outside t = 2.9 everywhere: nothing of the face was cut off.
            EXPECT_GE(edgeAge, 2.9);
            const double disc = pi * (v.radiusMm * v.radiusMm + v.radiusSdMm * v.radiusSdMm);
            double rows = 0;
            for (int j = 1; j <= 2; ++j) rows += v.perMm * 2 * std::sqrt(pi * below[j]);
            expected[0] += rows * disc;
            const int parts = rowsOnly ? 1 : 3;
            for (int k = 0; k < parts; ++k) {
                EXPECT_NEAR(measured[k] / expected[k], 1.0, rowsOnly ? 0.08 : 0.10) << "part " << k;
                std::cout << s.name << (rowsOnly ? " rows" : " part " + std::to_string(k)) << ": vessel area "
                          << measured[k] << " mm², expected " << expected[k] << " (" << rows << " row vessels)\n";
            }
            ++checked;
        }
    }
    EXPECT_GE(checked, 7);  // 6 ring-porous presets, and walnut twice
}

}  // namespace
}  // namespace xylo
