// Integrity of .vdb files (issue 17): content hashes equal between thread counts, after a
// round trip and for half floats; a changed voxel, tile, transform or metadata item changes
// them; damaged files are refused naming the grid; files of other tools read as unverifiable;
// stale temporaries of dead writers are removed, a live writer's never.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include <sys/wait.h>
#include <unistd.h>

#include "test_util.h"
#include "vdb_test_util.h"
#include "xylo/bake/bake.h"
#include "xylo/vdb/vdb_hash.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"

namespace xylo {
namespace {

namespace fs = std::filesystem;

// The child reader of unvouched files is xylo itself (built before the tests).
const bool kExecutableSet = [] {
    setVdbCheckExecutable(XYLO_BIN);
    return true;
}();

const char* kLog = R"(xylo = 1
seed = 11
[log]
length_mm = 20
[rings]
years = 6
width_mm = 2
fluctuation = 0.1
fluctuation_years = 2
[grain]
spiral = 0.05
[vessels]
kind = "diffuse"
radius_mm = 0.05
density_per_mm2 = 20
)";

BakeResult smallBake(int threads, bool half = false) {
    const LogConfig c = test::config(kLog);
    BakeOptions o = bakeOptionsFrom(c);
    o.voxelMm = 0.25;
    o.threads = threads;
    o.half = half;
    o.regionMm = BoxMm{{-6, 0, -6}, {6, 4, 6}};
    return bake(c, o);
}

std::vector<std::string> hashes(const openvdb::GridPtrVec& grids) {
    std::vector<std::string> out;
    for (const auto& g : grids) {
        const auto h = gridContentHash(*g);
        out.push_back(h ? h->hex() : "none");
    }
    return out;
}

std::string bytesOf(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(ContentHash, EqualForOneAndTwoThreadsAndAfterTheRoundTrip) {
    const BakeResult one = smallBake(1), two = smallBake(2);
    ASSERT_EQ(one.grids.size(), 6u);  // no rays in this log
    EXPECT_EQ(hashes(one.grids), hashes(two.grids));
    const test::TempPath path("hash.vdb");
    writeVdbAtomic(path.path(), two.grids, two.metadata);
    const VdbContents back = readVdb(path.path());
    EXPECT_EQ(back.trust, VdbCheck::Verified);
    ASSERT_EQ(back.grids.size(), one.grids.size());
    for (const auto& g : back.grids) {  // each grid reads back to its hash (the reader's order is its own)
        const auto stored = g->getMetadata<openvdb::StringMetadata>(kContentHashKey);
        ASSERT_TRUE(stored) << g->getName();
        EXPECT_EQ(gridContentHash(*g)->hex(), stored->value()) << g->getName();
    }
    // The file's hash is independent of the writer's UUID: a second write has other bytes, the
    // same content hash.
    const test::TempPath again("hash2.vdb");
    writeVdbAtomic(again.path(), one.grids, one.metadata);
    EXPECT_NE(bytesOf(path.path()), bytesOf(again.path()));
    EXPECT_EQ(readVdb(again.path()).contentHash, back.contentHash);
    EXPECT_EQ(verifyVdb(again.path()).verdict, VdbCheck::Verified);
}

TEST(ContentHash, HalfFloatsHashAsTheyAreSaved) {
    const BakeResult r = smallBake(2, /*half=*/true);
    const BakeResult full = smallBake(2);
    const test::TempPath path("half.vdb");
    writeVdbAtomic(path.path(), r.grids, r.metadata);
    const VdbCheck c = verifyVdb(path.path());
    EXPECT_EQ(c.verdict, VdbCheck::Verified) << c.message;
    // Rounded to half, a float grid's hash is not the full-precision one's.
    for (size_t i = 0; i < r.grids.size(); ++i)
        if (r.grids[i]->saveFloatAsHalf()) {
            EXPECT_NE(gridContentHash(*r.grids[i]), gridContentHash(*full.grids[i]));
        }
}

TEST(ContentHash, AVoxelATileTheTransformOrMetadataChangeIt) {
    const BakeResult r = smallBake(2);
    auto age = openvdb::gridPtrCast<openvdb::FloatGrid>(r.grids[0]->deepCopyGrid());
    ASSERT_TRUE(age);
    const Hash128 base = *gridContentHash(*age);
    auto changed = [&](const std::function<void(openvdb::FloatGrid&)>& f) {
        auto copy = age->deepCopy();
        f(*copy);
        return *gridContentHash(*copy) != base;
    };
    const openvdb::Coord ijk = age->cbeginValueOn().getCoord();
    EXPECT_TRUE(changed([&](openvdb::FloatGrid& g) { g.tree().setValue(ijk, g.tree().getValue(ijk) + 1e-6f); }));
    EXPECT_TRUE(changed([&](openvdb::FloatGrid& g) { g.tree().setValueOff(ijk); }));  // topology alone
    EXPECT_TRUE(changed([&](openvdb::FloatGrid& g) { g.tree().addTile(2, openvdb::Coord(4096, 0, 0), 1.0f, true); }));
    EXPECT_TRUE(changed([&](openvdb::FloatGrid& g) { g.transform().postTranslate(openvdb::Vec3d(1e-9, 0, 0)); }));
    EXPECT_TRUE(changed([&](openvdb::FloatGrid& g) { g.insertMeta("note", openvdb::StringMetadata("x")); }));
    EXPECT_TRUE(changed([&](openvdb::FloatGrid& g) { g.setName("age2"); }));
    EXPECT_FALSE(changed([&](openvdb::FloatGrid& g) { g.insertMeta("file_voxel_count", openvdb::Int64Metadata(1)); }));
    // The file's: one more metadata item, or a grid less.
    std::vector<Hash128> all;
    for (const auto& g : r.grids) all.push_back(*gridContentHash(*g));
    openvdb::MetaMap meta(r.metadata);
    const Hash128 file = fileContentHash(all, meta);
    meta.insertMeta("xylo:extra", openvdb::Int32Metadata(1));
    EXPECT_NE(fileContentHash(all, meta), file);
    EXPECT_NE(fileContentHash({all.begin() + 1, all.end()}, r.metadata), file);
    std::reverse(all.begin(), all.end());  // the order the reader lists grids in does not matter
    EXPECT_EQ(fileContentHash(all, r.metadata), file);
}

TEST(VerifyVdb, DamageAnywhereIsRefusedAndNamed) {
    const BakeResult r = smallBake(2);
    const test::TempPath path("good.vdb"), bad("bad.vdb");
    writeVdbAtomic(path.path(), r.grids, r.metadata);
    const std::string good = bytesOf(path.path());
    // A flipped bit at 40 places spread over the file, and the file cut at 10: never verified,
    // never unverifiable, always a message.
    for (int k = 0; k < 50; ++k) {
        std::string b = good;
        if (k < 40) {
            const size_t at = (b.size() - 1) * static_cast<size_t>(k) / 39;
            b[at] = static_cast<char>(b[at] ^ (1 << (k % 8)));
        } else {
            b.resize(b.size() * static_cast<size_t>(k - 40) / 10);
        }
        writeBytes(bad.path(), b);
        const VdbCheck c = verifyVdb(bad.path());
        SCOPED_TRACE("damage " + std::to_string(k));
        EXPECT_TRUE(c.verdict == VdbCheck::Damaged || c.verdict == VdbCheck::Unreadable) << verdictName(c.verdict);
        EXPECT_FALSE(c.message.empty());
        EXPECT_THROW(readVdb(bad.path()), InputError);
    }
    // A flip inside a grid's values names that grid: the last grid's data end the file.
    std::string b = good;
    b[b.size() - 100] = static_cast<char>(b[b.size() - 100] ^ 0x10);
    writeBytes(bad.path(), b);
    try {
        readVdb(bad.path());
        ADD_FAILURE() << "read a damaged file";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(bad.path()), std::string::npos) << what;
        EXPECT_NE(what.find("damaged"), std::string::npos) << what;
        EXPECT_NE(what.find("grid '"), std::string::npos) << what;
    }
}

// Found by fuzz_vdb_read (in CI): an 11.5-kB bake damaged so that OpenVDB keeps reading past the
// file's end for 26 s before it fails (the release build; longer under ASan, where the fuzzer's
// own SIGALRM handler kept the reader's alarm from ending it). The reader now ends by its CPU time
// too, with SIGALRM and SIGXCPU at their default actions: at a 2-s limit it is stopped (not left
// to fail on its own after 26 s), and the verdict says why.
TEST(VerifyVdb, AReaderThatSpinsIsStoppedByItsTimeLimit) {
    setVdbCheckBaseSeconds(2);
    const VdbCheck c = verifyVdb(XYLO_TEST_DATA_DIR "/vdb/reads-past-its-end.vdb");
    setVdbCheckBaseSeconds(10);
    EXPECT_EQ(c.verdict, VdbCheck::Damaged) << c.message;
    EXPECT_NE(c.message.find("the reader did not finish in 2 s"), std::string::npos) << c.message;
}

TEST(VerifyVdb, AnotherToolsFileIsUnverifiableAndReadsSafely) {
    auto g = openvdb::FloatGrid::create(0.0f);
    g->setName("density");
    g->tree().setValue(openvdb::Coord(1, 2, 3), 0.5f);
    const test::TempPath path("other.vdb");
    openvdb::io::File(path.path()).write({g});  // no xylo metadata: as another tool writes
    const VdbCheck c = verifyVdb(path.path());
    EXPECT_EQ(c.verdict, VdbCheck::Unverifiable) << c.message;
    const VdbContents in = readVdb(path.path());
    EXPECT_EQ(in.trust, VdbCheck::Unverifiable);
    EXPECT_FALSE(in.note.empty());
    ASSERT_EQ(in.grids.size(), 1u);
    EXPECT_EQ(openvdb::gridPtrCast<openvdb::FloatGrid>(in.grids[0])->tree().getValue(openvdb::Coord(1, 2, 3)), 0.5f);
    // Not a .vdb at all, a folder, a missing file: unreadable, said.
    const test::TempPath text("text.vdb");
    writeBytes(text.path(), "not a vdb\n");
    EXPECT_EQ(verifyVdb(text.path()).verdict, VdbCheck::Unreadable);
    EXPECT_EQ(verifyVdb(fs::temp_directory_path().string()).verdict, VdbCheck::Unreadable);
    EXPECT_EQ(verifyVdb("/nonexistent/x.vdb").message, "no such file");
}

TEST(Temporaries, ADeadWritersAreRemovedALiveOnesAndAnotherHostsKept) {
    const fs::path dir = fs::temp_directory_path() / ("xylo_test_tmp_" + std::to_string(getpid()));
    fs::create_directories(dir);
    // A pid that surely ended: a child that exited and was reaped.
    const pid_t dead = fork();
    if (dead == 0) _exit(0);
    waitpid(dead, nullptr, 0);
    const std::string tag = temporaryTag();
    const std::string host = tag.substr(0, tag.rfind('-'));
    const std::string deadFile = ".out.vdb.xylo-tmp-" + host + "-" + std::to_string(dead) + "-0";
    const std::string liveFile = ".out.vdb.xylo-tmp-" + host + "-" + std::to_string(getppid()) + "-0";
    const std::string otherHost = ".out.vdb.xylo-tmp-elsewhere-" + std::to_string(dead) + "-0";
    const std::string oldStyle = ".out.vdb.xylo-tmp-" + std::to_string(dead) + "-3";  // xylo 0.1's names
    const std::string deadCut = ".xylo-cut-" + host + "-" + std::to_string(dead) + "-Ab12Cd";
    const std::string unrelated = ".hidden-1-2";
    for (const auto& n : {deadFile, liveFile, otherHost, oldStyle, unrelated}) writeBytes((dir / n).string(), "x");
    fs::create_directories(dir / deadCut);
    writeBytes((dir / deadCut / "part.vdb").string(), "x");

    writeFileAtomic((dir / "report.json").string(), "{}\n");  // any write in the folder cleans it
    EXPECT_FALSE(fs::exists(dir / deadFile));
    EXPECT_FALSE(fs::exists(dir / oldStyle));
    EXPECT_FALSE(fs::exists(dir / deadCut));
    EXPECT_TRUE(fs::exists(dir / liveFile));
    EXPECT_TRUE(fs::exists(dir / otherHost));
    EXPECT_TRUE(fs::exists(dir / unrelated));
    EXPECT_TRUE(fs::exists(dir / "report.json"));
    fs::remove_all(dir);
}

TEST(Temporaries, NoDiskSpaceIsRefusedWithTheEstimate) {
    // /dev/shm or the temporary folder: far less than an exabyte free.
    const std::string path = (fs::temp_directory_path() / "xylo_huge.vdb").string();
    try {
        requireDiskSpace(path, 1e18);
        ADD_FAILURE() << "an exabyte fits";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("not enough disk space"), std::string::npos) << what;
        EXPECT_NE(what.find("1000000000.00 GB"), std::string::npos) << what;
    }
    EXPECT_NO_THROW(requireDiskSpace(path, 1000));
}

}  // namespace
}  // namespace xylo
