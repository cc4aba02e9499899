// Shards (issue 18): a plan's shards together are the single bake, voxel for voxel and by
// content hash; plans keep within their memory limit; manifests refuse edits; the merge refuses
// missing and foreign shards.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "test_util.h"
#include "xylo/bake/bake.h"
#include "xylo/bake/estimate.h"
#include "xylo/shard/shard.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"

namespace xylo {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

LogConfig defaultLog() { return parseConfig(std::string(defaultConfigText()), "default.toml").config; }

/// Bakes every shard of the plan into the files its manifest names.
void bakeShards(const std::string& manifest, const ShardPlan& plan) {
    for (size_t k = 0; k < plan.shards.size(); ++k) {
        const std::string path = shardPath(manifest, plan, static_cast<int>(k));
        fs::create_directories(fs::path(path).parent_path());
        bakeToFile(plan.config, shardOptions(plan, static_cast<int>(k)), path);
    }
}

/// Every grid of `a` equals `b`'s: the same active voxels, and at each the same value, bit for bit.
template <typename GridT>
void expectSameVoxels(const GridT& a, const GridT& b) {
    ASSERT_EQ(a.activeVoxelCount(), b.activeVoxelCount()) << a.getName();
    auto acc = b.getConstAccessor();
    uint64_t differ = 0;
    for (auto it = a.cbeginValueOn(); it; ++it) {
        typename GridT::ValueType v;
        if (!acc.probeValue(it.getCoord(), v) || std::memcmp(&v, &*it, sizeof v) != 0) ++differ;
    }
    EXPECT_EQ(differ, 0u) << a.getName();
}

void expectSameGrids(const openvdb::GridPtrVec& a, const openvdb::GridPtrVec& b) {
    ASSERT_EQ(a.size(), b.size());
    for (const auto& ga : a) {
        openvdb::GridBase::Ptr gb;
        for (const auto& g : b)
            if (g->getName() == ga->getName()) gb = g;
        ASSERT_TRUE(gb) << ga->getName();
        EXPECT_EQ(ga->transform(), gb->transform()) << ga->getName();
        if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(ga))
            expectSameVoxels(*f, *openvdb::gridPtrCast<openvdb::FloatGrid>(gb));
        else
            expectSameVoxels(*openvdb::gridPtrCast<openvdb::Vec3SGrid>(ga), *openvdb::gridPtrCast<openvdb::Vec3SGrid>(gb));
    }
}

struct Case {
    std::string name;
    int shards;
    int bricksX = 0, bricksZ = 0;
    std::optional<BoxMm> region;
    bool half = false;
    WorldUp up = WorldUp::Y;
    WorldUnits units = WorldUnits::Metres;
};

// The union of the shards is the single bake: by content hash (the merge's file against the
// single bake's) and by values (every voxel of every grid, bit for bit), for 1, 3 and 7 slabs of
// the whole log, 7 slabs of a region whose bounds are no multiple of the voxel or of a leaf, and
// 2 × 3 bricks (with half floats, the log upright and millimetres, so that the metadata and
// transforms of those bakes are merged too). Each shard, read alone, holds only its own box.
TEST(Shards, TogetherAreTheSingleBake) {
    const LogConfig config = defaultLog();
    const std::vector<Case> cases = {
        {"1 slab", 1, 0, 0, std::nullopt, false, WorldUp::Y, WorldUnits::Metres},
        {"3 slabs", 3, 0, 0, std::nullopt, false, WorldUp::Y, WorldUnits::Metres},
        {"7 slabs", 7, 0, 0, std::nullopt, false, WorldUp::Y, WorldUnits::Metres},
        {"7 slabs of an uneven region", 7, 0, 0, BoxMm{{-41.3, 13.37, -52.9}, {47.1, 170.05, 33.3}}, false,
         WorldUp::Y, WorldUnits::Metres},
        {"2 x 3 bricks, half, up z, mm", 4, 2, 3, std::nullopt, true, WorldUp::Z, WorldUnits::Millimetres},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const TempDir dir("shards");
        BakeOptions o = bakeOptionsFrom(config);
        o.voxelMm = 3;
        o.regionMm = c.region;
        o.half = c.half;
        o.up = c.up;
        o.units = c.units;
        const BakeFile single = bakeToFile(config, o, dir / "single.vdb");

        PlanRequest r;
        r.shards = c.shards;
        r.bricksX = c.bricksX;
        r.bricksZ = c.bricksZ;
        r.calibrate = false;
        r.shardFolder = "parts";
        const ShardPlan plan = planShards(config, o, r);
        if (c.bricksX > 0) {
            EXPECT_EQ(plan.layout, "bricks");
            EXPECT_EQ(plan.bricksX * plan.bricksZ, 6);
            EXPECT_GE(plan.shards.size(), 6u);
        } else {
            EXPECT_EQ(plan.shards.size(), static_cast<size_t>(c.shards));
        }
        const std::string manifest = dir / "plan.json";
        writeManifest(manifest, plan);
        const ShardPlan read = readManifest(manifest);
        ASSERT_EQ(read.id, plan.id);
        bakeShards(manifest, read);

        uint64_t estimated = 0;
        for (size_t k = 0; k < plan.shards.size(); ++k) {
            estimated += plan.shards[k].estimate.activeVoxels;
            const VdbContents shard = readVdb(shardPath(manifest, plan, static_cast<int>(k)));
            for (const auto& g : shard.grids) {
                if (g->activeVoxelCount() == 0) continue;
                EXPECT_TRUE(plan.shards[k].box.isInside(g->evalActiveVoxelBoundingBox())) << "shard " << k << " " << g->getName();
            }
            EXPECT_EQ(checkShard(manifest, read, static_cast<int>(k)).status, ShardCheck::Complete);
        }
        // The layers' estimate adds up to the whole bake's (exact at this size).
        EXPECT_EQ(estimated, plan.total.activeVoxels);
        EXPECT_EQ(plan.total.activeVoxels, single.stats.activeVoxels);

        const MergeStats m = mergeShards(manifest, read, dir / "merged.vdb");
        EXPECT_EQ(m.contentHash, single.contentHash);
        EXPECT_EQ(m.activeVoxels, single.stats.activeVoxels);
        const VdbContents a = readVdb(dir / "single.vdb"), b = readVdb(dir / "merged.vdb");
        EXPECT_EQ(a.trust, VdbCheck::Verified);
        EXPECT_EQ(b.trust, VdbCheck::Verified);
        EXPECT_EQ(a.contentHash, b.contentHash);
        expectSameGrids(a.grids, b.grids);
    }
}

// A memory limit is kept by every shard (from the bake's own estimate), and more shards are made
// for a smaller one; where not even one leaf-thick slab fits, the plan goes to bricks; where not
// even a brick of one leaf fits, it is refused, naming --max-memory.
TEST(Shards, PlansKeepTheMemoryLimit) {
    const LogConfig config = defaultLog();
    BakeOptions o = bakeOptionsFrom(config);
    o.voxelMm = 1;
    PlanRequest r;
    r.calibrate = false;
    const double whole = estimateBake(config, o).totalBytes;
    for (const double fraction : {0.6, 0.3, 0.15}) {
        r.maxMemoryBytes = whole * fraction;
        const ShardPlan plan = planShards(config, o, r);
        SCOPED_TRACE(fraction);
        EXPECT_EQ(plan.layout, "slabs");
        EXPECT_GE(plan.shards.size(), static_cast<size_t>(std::ceil(1 / fraction)));
        for (const Shard& s : plan.shards) EXPECT_LE(s.estimate.totalBytes, r.maxMemoryBytes);
    }
    // Below what the first leaf layer of the log needs (its grids and the field's tables), bricks.
    BakeOptions layer = o;
    layer.regionMm = BoxMm{{-1e3, 0, -1e3}, {1e3, 7.5, 1e3}};
    r.maxMemoryBytes = 0.9 * estimateBake(config, layer).totalBytes;
    const ShardPlan bricks = planShards(config, o, r);
    EXPECT_EQ(bricks.layout, "bricks");
    for (const Shard& s : bricks.shards) EXPECT_LE(s.estimate.totalBytes, r.maxMemoryBytes);
    r.maxMemoryBytes = 1000;
    try {
        planShards(config, o, r);
        ADD_FAILURE() << "a 1 kB limit was planned";
    } catch (const InputError& e) {
        // Named as the library's API names it; the command line says --max-memory for it.
        EXPECT_EQ(e.parameter(), "PlanRequest::maxMemoryBytes") << e.what();
        EXPECT_EQ(std::string(e.what()).rfind("PlanRequest::maxMemoryBytes: ", 0), 0u) << e.what();
    }
}

// A manifest whose boxes were edited is refused (its plan id no longer matches); a missing
// shard, a damaged one and another plan's are named by the merge, which writes nothing.
// fuzz_manifest's seeds and findings, replayed by the normal suite: each reads into a plan or is
// refused with an InputError (a manifest whose "format" was false threw json's type_error, which
// nothing caught: terminate).
TEST(Shards, EveryManifestSeedGivesAPlanOrARefusal) {
    int refused = 0, read = 0;
    for (const auto& entry : std::filesystem::directory_iterator(XYLO_MANIFEST_CORPUS_DIR)) {
        try {
            const ShardPlan p = readManifest(entry.path().string());
            EXPECT_FALSE(p.shards.empty()) << entry.path();
            ++read;
        } catch (const InputError&) {
            ++refused;
        }
    }
    EXPECT_GE(read, 2);  // the two seeds
    EXPECT_GE(refused, 1);
    const TempDir dir("manifest-types");
    for (const char* text : {R"({"format": false, "version": 1})", R"({"format": "xylo-shard-manifest", "version": "1"})",
                             R"({"format": "xylo-shard-manifest", "version": 1.5})", R"([1, 2])"}) {
        const std::string path = dir / "m.json";
        std::ofstream(path) << text;
        try {
            (void)readManifest(path);
            ADD_FAILURE() << text << ": read";
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_TRUE(m.find("not a manifest of xylo plan") != std::string::npos ||
                        m.find("manifest key version: expected 1") != std::string::npos)
                << text << ": " << m;
        }
    }
}

TEST(Shards, ManifestAndShardsAreChecked) {
    setVdbCheckExecutable(XYLO_BIN);  // damaged files are read by xylo's child reader
    const LogConfig config = defaultLog();
    BakeOptions o = bakeOptionsFrom(config);
    o.voxelMm = 4;
    o.grids = {&attribute("density"), &attribute("age")};
    PlanRequest r;
    r.shards = 3;
    r.calibrate = false;
    const TempDir dir("manifest");
    const ShardPlan plan = planShards(config, o, r);
    const std::string manifest = dir / "plan.json";
    writeManifest(manifest, plan);

    nlohmann::json j;
    std::ifstream(manifest) >> j;
    j["shards"][1]["index_box"][1] = j["shards"][1]["index_box"][1].get<int>() + 8;
    j["shards"][0]["index_box"][4] = j["shards"][0]["index_box"][4].get<int>() + 8;
    std::ofstream(dir / "edited.json") << j.dump(2);
    try {
        readManifest(dir / "edited.json");
        ADD_FAILURE() << "an edited manifest was read";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("plan"), std::string::npos) << e.what();
    }

    bakeShards(manifest, plan);
    const std::string one = shardPath(manifest, plan, 1), two = shardPath(manifest, plan, 2);
    fs::remove(one);
    fs::copy_file(shardPath(manifest, plan, 0), two, fs::copy_options::overwrite_existing);
    EXPECT_EQ(checkShard(manifest, plan, 1).status, ShardCheck::Missing);
    EXPECT_EQ(checkShard(manifest, plan, 2).status, ShardCheck::Foreign);
    try {
        mergeShards(manifest, plan, dir / "merged.vdb");
        ADD_FAILURE() << "merged without shard 1";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("2 of 3 shards are not complete"), std::string::npos) << m;
        EXPECT_NE(m.find("shard 1"), std::string::npos) << m;
        EXPECT_NE(m.find("shard 2"), std::string::npos) << m;
        EXPECT_NE(m.find("is shard 0/3"), std::string::npos) << m;
    }
    EXPECT_FALSE(fs::exists(dir / "merged.vdb"));
    // A damaged shard: one byte changed.
    bakeToFile(plan.config, shardOptions(plan, 1), one);
    bakeToFile(plan.config, shardOptions(plan, 2), two);
    {
        std::fstream f(one, std::ios::in | std::ios::out | std::ios::binary);
        const auto at = static_cast<std::streamoff>(fs::file_size(one) / 2);
        f.seekg(at);
        const char was = static_cast<char>(f.get());
        f.seekp(at);
        f.put(static_cast<char>(~was));
    }
    EXPECT_EQ(checkShard(manifest, plan, 1).status, ShardCheck::Damaged);
    EXPECT_THROW(mergeShards(manifest, plan, dir / "merged.vdb"), InputError);
    EXPECT_FALSE(fs::exists(dir / "merged.vdb"));
}

}  // namespace
}  // namespace xylo
