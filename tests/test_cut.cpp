// Cutting parts: part grids of solids with known volumes, the part frame, sawing patterns
// measured from the growth-time gradient, packing without overlap, refusals.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <sys/stat.h>

#include <openvdb/tools/Interpolation.h>

#include "cut_test_util.h"
#include "test_util.h"
#include "vdb_test_util.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/core/error.h"
#include "xylo/cut/cut.h"
#include "xylo/cut/part_bake.h"
#include "xylo/cut/placement.h"
#include "xylo/mesh/shapes.h"
#include "xylo/field/wood_field.h"

namespace xylo {
namespace {

using ::testing::HasSubstr;

const std::string& kLog = test::kCutLog;

using test::partOf;

PartBakeOptions options(double voxelMm, std::vector<const Attribute*> grids) {
    PartBakeOptions o;
    o.voxelMm = voxelMm;
    o.grids = std::move(grids);
    o.units = WorldUnits::Millimetres;
    return o;
}

struct Baked {
    PlacedPart placed;
    PartBakeResult result;
    openvdb::FloatGrid::Ptr surface() const {
        return openvdb::gridPtrCast<openvdb::FloatGrid>(result.grids.back());
    }
    template <typename G>
    typename G::Ptr grid(const std::string& name) const {
        for (const auto& g : result.grids)
            if (g->getName() == name) return openvdb::gridPtrCast<G>(g);
        return nullptr;
    }
};

Baked cutOne(const LogConfig& config, const MeshPart& part, const PlacementRequest& request, double voxelMm,
             std::vector<const Attribute*> grids) {
    const WoodField field(config);
    Baked b;
    b.placed = placeParts(field, {part}, {request}, PackOptions{}).at(0);
    b.result = bakePart(field, part, b.placed, options(voxelMm, std::move(grids)));
    return b;
}

/// Active volume against the solid's: voxels are counted by their centres, so the difference is at
/// most the shell within half a voxel diagonal of the surface, area × (√3/2)·voxel. (The meshes'
/// own volumes are exact for their polygons.)
void expectVolume(const Baked& b, const MeshPart& part, double voxelMm) {
    const double v = b.result.voxelVolumeMm3, exact = part.volumeMm3;
    const double bound = surfaceArea(part.mesh) * std::sqrt(3.0) / 2 * voxelMm;
    EXPECT_NEAR(v, exact, bound) << part.name;
    // And much closer than that in fact (errors of both signs cancel over a face): a quarter of it.
    EXPECT_NEAR(v, exact, bound / 4) << part.name;
}

TEST(Cut, SolidsOfKnownVolumeGiveTheirVolumeInActiveVoxels) {
    const LogConfig config = test::config(kLog);
    const double s = 1.0;
    PlacementRequest q;
    q.sawing = Sawing::Flat;
    const MeshPart box = partOf("box", shapes::box({10.3, 20.6, 30.2}, {50.3, 130.6, 55.2}));
    const MeshPart cyl = partOf("cylinder", shapes::cylinder({0.25, 0.4, 0.1}, 20, 150, 96));
    const MeshPart tor = partOf("torus", shapes::torus({0, 0, 0}, 30, 10, 96, 48));
    for (const MeshPart* p : {&box, &cyl, &tor}) {
        ASSERT_GT(p->volumeMm3, 0) << p->name << ": outward triangles";
        const Baked b = cutOne(config, *p, q, s, {&attribute("density")});
        EXPECT_EQ(b.result.activeVoxels, b.result.partVoxels) << p->name;
        expectVolume(b, *p, s);
    }
    // The analytic volumes, to the meshes' own accuracy (inscribed polygons: cos terms).
    EXPECT_NEAR(box.volumeMm3, 40.0 * 110 * 25, 1e-6);
    EXPECT_NEAR(cyl.volumeMm3, kPi * 400 * 150, kPi * 400 * 150 * 0.001);
    // The torus: Pappus with the inscribed polygons' factors, sin(2π/n) / (2π/n) for each of the
    // 96 steps around and 48 about the tube (the cross-section's area, the path's length).
    auto sinc = [](int n) { return std::sin(kTwoPi / n) / (kTwoPi / n); };
    EXPECT_NEAR(tor.volumeMm3, 2 * kPi * kPi * 30 * 100 * sinc(96) * sinc(48), 2 * kPi * kPi * 30 * 100 * 0.001);
}

/// Checks a part grid against a solid's signed distance (negative inside, mm): voxel centres more
/// than half a voxel inside are active, those more than half a voxel outside are not (between:
/// either, by where the level set's zero falls between voxel centres); the level set is negative
/// at the first and positive at the second. `slackMm` widens the half voxel by how far the mesh
/// lies from the analytic solid (an inscribed polygon's sagitta).
template <typename Distance>
void expectInsideOutside(const Baked& b, const BoxMm& bounds, double s, double slackMm, Distance distance, int minInside) {
    const auto age = b.grid<openvdb::FloatGrid>("age");
    ASSERT_TRUE(age);
    const auto acc = age->getConstAccessor();
    const auto sdf = b.surface()->getConstAccessor();
    int inside = 0, outside = 0;
    const double m = s / 2 + slackMm;
    for (int i = static_cast<int>(std::floor(bounds.lo.x / s)) - 3; i <= static_cast<int>(std::ceil(bounds.hi.x / s)) + 3; ++i)
        for (int j = static_cast<int>(std::floor(bounds.lo.y / s)) - 3; j <= static_cast<int>(std::ceil(bounds.hi.y / s)) + 3; ++j)
            for (int k = static_cast<int>(std::floor(bounds.lo.z / s)) - 3; k <= static_cast<int>(std::ceil(bounds.hi.z / s)) + 3;
                 ++k) {
                const double d = distance(Vec3d{i * s, j * s, k * s});
                const openvdb::Coord ijk(i, j, k);
                if (d < -m) {
                    ++inside;
                    ASSERT_TRUE(acc.isValueOn(ijk)) << i << "," << j << "," << k;
                    ASSERT_LT(sdf.getValue(ijk), 0.0f);
                } else if (d > m) {
                    ++outside;
                    ASSERT_FALSE(acc.isValueOn(ijk)) << i << "," << j << "," << k;
                    ASSERT_GT(sdf.getValue(ijk), 0.0f);
                }
            }
    EXPECT_GT(inside, minInside);
    EXPECT_GT(outside, minInside / 10);
}

TEST(Cut, VoxelsWellInsideAreActiveAndNoneOutside) {
    // A box, a cylinder and a torus, whose inside and outside are known exactly.
    const LogConfig config = test::config(kLog);
    const double s = 0.7;
    PlacementRequest q;
    q.sawing = Sawing::Quarter;
    const Vec3d lo{-12.3, 5.1, 2.2}, hi{31.9, 95.4, 20.6};
    const MeshPart box = partOf("box", shapes::box(lo, hi));
    expectInsideOutside(cutOne(config, box, q, s, {&attribute("age")}), bounds(box.mesh), s, 0.0,
                        [&](const Vec3d& c) {  // the L∞ distance: the sign and |d| >= m are what matter
                            double d = -1e300;
                            for (int a = 0; a < 3; ++a) d = std::max({d, lo[a] - c[a], c[a] - hi[a]});
                            return d;
                        },
                        50000);
    // The 64-gon inscribed in a 15 mm circle lies within 15·(1 − cos(π/64)) = 0.018 mm of it.
    const MeshPart cyl = partOf("cylinder", shapes::cylinder({1.1, 2.3, -0.4}, 15, 80, 64));
    expectInsideOutside(cutOne(config, cyl, q, s, {&attribute("age")}), bounds(cyl.mesh), s, 0.02,
                        [](const Vec3d& c) {
                            const double radial = std::hypot(c.x - 1.1, c.z + 0.4) - 15;
                            return std::max({radial, 2.3 - c.y, c.y - 82.3});
                        },
                        50000);
    // The torus's 96 × 48 polygons lie within 30·(1 − cos(π/96)) + 8·(1 − cos(π/48)) = 0.03 mm of it.
    const MeshPart tor = partOf("torus", shapes::torus({0.3, 0.2, 0.1}, 30, 8, 96, 48));
    expectInsideOutside(cutOne(config, tor, q, s, {&attribute("age")}), bounds(tor.mesh), s, 0.03,
                        [](const Vec3d& c) {
                            const double rho = std::hypot(c.x - 0.3, c.z - 0.1) - 30;
                            return std::hypot(rho, c.y - 0.2) - 8;
                        },
                        20000);
}

TEST(Cut, ThePartFrameLinesUpWithTheMesh) {
    // Every vertex of the mesh lies on the part grid's surface: the level set at the voxel nearest
    // to it is within half a voxel diagonal of zero (plus 5 % of a voxel: OpenVDB's band distances
    // came within 0.023 mm of the exact ones at 0.5 mm here); the grid's transform maps index to
    // the mesh's mm.
    const LogConfig config = test::config(kLog);
    const double s = 0.5;
    const MeshPart tor = partOf("torus", shapes::torus({7, 3, -4}, 25, 8, 48, 24));
    PlacementRequest q;
    q.place = std::array<double, 6>{40, 300, -30, 20, 35, -10};
    const Baked b = cutOne(config, tor, q, s, {&attribute("density")});
    const auto surface = b.surface();
    const auto& xform = surface->transform();
    const auto acc = surface->getConstAccessor();
    for (const Vec3d& p : tor.mesh.points) {
        const openvdb::Coord ijk = openvdb::Coord::round(xform.worldToIndex(openvdb::Vec3d(p.x, p.y, p.z)));
        EXPECT_LE(std::fabs(acc.getValue(ijk)), (std::sqrt(3.0) / 2 + 0.05) * s) << p.x << "," << p.y << "," << p.z;
    }
    // The metadata's placement is the one used: the box centre goes where --place said.
    const Vec3d centre = b.placed.placement.toLog(b.placed.box.centre);
    EXPECT_NEAR(centre.x, 40, 1e-9);
    EXPECT_NEAR(centre.y, 300, 1e-9);
    EXPECT_NEAR(centre.z, -30, 1e-9);
    // The metadata's matrix is OpenVDB's convention: mat.transform(pPart) is the point in the log.
    const auto m = b.result.metadata.metaValue<openvdb::Mat4d>("xylo:placement");
    for (const Vec3d& p : tor.mesh.points) {
        const openvdb::Vec3d q = m.transform(openvdb::Vec3d(p.x, p.y, p.z));
        const Vec3d want = b.placed.placement.toLog(p);
        ASSERT_NEAR(q.x(), want.x, 1e-9);
        ASSERT_NEAR(q.y(), want.y, 1e-9);
        ASSERT_NEAR(q.z(), want.z, 1e-9);
    }
}

TEST(Cut, FibresAreTurnedIntoThePartsFrame) {
    // Straight grain: the fibre is the tree axis, (0, 1, 0) in the log; in the part's frame it is
    // Rᵀ·ŷ, whatever the placement.
    const LogConfig config = test::config(kLog);
    const MeshPart box = partOf("box", shapes::box({0, 0, 0}, {30, 20, 10}));
    PlacementRequest q;
    q.place = std::array<double, 6>{60, 300, 0, 90, 0, 30};
    const Baked b = cutOne(config, box, q, 1.0, {&attribute("fiber")});
    const auto fiber = b.grid<openvdb::Vec3SGrid>("fiber");
    ASSERT_TRUE(fiber);
    const Vec3d want = b.placed.placement.dirToPart(Vec3d{0, 1, 0});
    int n = 0;
    for (auto it = fiber->cbeginValueOn(); it; ++it, ++n) {
        ASSERT_NEAR(it->x(), want.x, 1e-6);
        ASSERT_NEAR(it->y(), want.y, 1e-6);
        ASSERT_NEAR(it->z(), want.z, 1e-6);
    }
    EXPECT_GT(n, 5000);
}

/// The angle (degrees) between the rings and a board's widest face, from the growth-time gradient:
/// the rings' normal is ∇t (central differences over the part grid's active voxels), the face's
/// normal the box's shortest axis; 0° is parallel (flat-sawn), 90° perpendicular (quarter-sawn).
double ringAngleToFace(const Baked& b) {
    const auto age = b.grid<openvdb::FloatGrid>("age");
    const auto acc = age->getConstAccessor();
    const Vec3d n = b.placed.box.axis[2];
    double sum = 0;
    int count = 0;
    for (auto it = age->cbeginValueOn(); it; ++it) {
        const openvdb::Coord c = it.getCoord();
        Vec3d g;
        bool ok = true;
        for (int k = 0; k < 3; ++k) {
            openvdb::Coord a = c, bb = c;
            a[k] += 1;
            bb[k] -= 1;
            if (!acc.isValueOn(a) || !acc.isValueOn(bb)) ok = false;
            else g[k] = acc.getValue(a) - acc.getValue(bb);
        }
        if (!ok || length(g) == 0) continue;
        sum += std::acos(std::min(1.0, std::fabs(dot(normalize(g), n)))) * 180 / kPi;
        ++count;
    }
    return sum / count;
}

TEST(Cut, FlatSawnRingsRunAlongTheWidestFaceAndQuarterSawnAcrossIt) {
    const LogConfig config = test::config(kLog);
    const MeshPart board = partOf("board", shapes::box({0, 0, 0}, {90, 300, 22}));  // modelled lying along y
    for (Sawing s : {Sawing::Flat, Sawing::Quarter, Sawing::Rift}) {
        PlacementRequest q;
        q.sawing = s;
        const Baked b = cutOne(config, board, q, 1.0, {&attribute("age")});
        EXPECT_EQ(b.placed.sawing, s);
        // Longest axis along the tree axis.
        EXPECT_NEAR(std::fabs(b.placed.placement.dirToLog(b.placed.box.axis[0]).y), 1.0, 1e-12);
        const double angle = ringAngleToFace(b);
        if (s == Sawing::Flat) {
            EXPECT_LT(angle, 30) << "flat";
        } else if (s == Sawing::Quarter) {
            EXPECT_GT(angle, 60) << "quarter";
        } else {
            EXPECT_NEAR(angle, 45, 15) << "rift";
        }
        // Clear of the pith, inside the bark.
        EXPECT_EQ(b.result.activeVoxels, b.result.partVoxels);
    }
}

TEST(Cut, PackedPartsNeverOverlapVoxelByVoxel) {
    // Six legs and four rails in one log: no voxel centre of one part lies inside another.
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    std::vector<MeshPart> parts;
    for (int i = 0; i < 6; ++i)
        parts.push_back(partOf("leg-" + std::to_string(i), shapes::box({0, 0, 0}, {40, 250, 40})));
    for (int i = 0; i < 4; ++i)
        parts.push_back(partOf("rail-" + std::to_string(i), shapes::cylinder({0, 0, 0}, 12, 180, 24)));
    const std::vector<PlacementRequest> requests(parts.size());
    const std::vector<PlacedPart> placed = placeParts(field, parts, requests, PackOptions{});
    std::vector<PartBakeResult> baked;
    for (size_t i = 0; i < parts.size(); ++i) baked.push_back(bakePart(field, parts[i], placed[i], options(1.0, {&attribute("density")})));
    for (size_t i = 0; i < parts.size(); ++i) {
        const auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(baked[i].grids[0]);
        EXPECT_EQ(baked[i].activeVoxels, baked[i].partVoxels) << parts[i].name << " inside the log";
        for (size_t j = 0; j < parts.size(); ++j) {
            if (i == j) continue;
            const auto other = openvdb::gridPtrCast<openvdb::FloatGrid>(baked[j].grids.back());
            openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*other);
            for (auto it = grid->cbeginValueOn(); it; ++it) {
                const openvdb::Coord c = it.getCoord();
                const Vec3d pLog = placed[i].placement.toLog(Vec3d{c.x() * 1.0, c.y() * 1.0, c.z() * 1.0});
                const Vec3d pOther = placed[j].placement.toPart(pLog);
                ASSERT_GT(sampler.wsSample(openvdb::Vec3d(pOther.x, pOther.y, pOther.z)), 0.0f)
                    << parts[i].name << " voxel " << c << " inside " << parts[j].name;
            }
        }
    }
    for (size_t i = 0; i < placed.size(); ++i)
        for (size_t j = i + 1; j < placed.size(); ++j) EXPECT_FALSE(boxesOverlap(placed[i], placed[j], 2.9));
}

TEST(Cut, PackedFromTheBottomAPartsPlaceDoesNotDependOnTheLogsLength) {
    // --grow-log grows a log above the parts placed and trims it to where they end: that holds
    // only if a part packed from the bottom goes where it would in any longer log. A tapered log
    // (20 mm of radius lost a metre) is narrower at the top of a longer one: the place must not
    // follow the top.
    std::vector<MeshPart> parts;
    for (int i = 0; i < 5; ++i) parts.push_back(partOf("leg-" + std::to_string(i), shapes::box({0, 0, 0}, {50, 250, 50})));
    const std::vector<PlacementRequest> requests(parts.size());
    PackOptions pack;
    pack.fromBottom = true;
    std::vector<std::vector<PlacedPart>> runs;
    for (const char* length : {"600", "1800"}) {
        std::string text = kLog;
        text.replace(text.find("length_mm = 600"), 15, std::string("length_mm = ") + length);
        text.insert(text.find("width_mm = 3") + 12, "\ntaper_mm_per_m = 20");
        const WoodField field(test::config(text));
        runs.push_back(placeParts(field, parts, requests, pack));
    }
    for (size_t i = 0; i < parts.size(); ++i) {
        EXPECT_DOUBLE_EQ(runs[0][i].heightMm, runs[1][i].heightMm) << parts[i].name;
        EXPECT_DOUBLE_EQ(runs[0][i].pithDistanceMm, runs[1][i].pithDistanceMm) << parts[i].name;
        EXPECT_DOUBLE_EQ(runs[0][i].azimuthDeg, runs[1][i].azimuthDeg) << parts[i].name;
    }
}

TEST(Cut, APartTooBigForTheLogIsRefusedByName) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    {
        const MeshPart longLeg = partOf("long-leg", shapes::box({0, 0, 0}, {40, 700, 40}));
        try {
            placeParts(field, {longLeg}, {PlacementRequest{}}, PackOptions{});
            FAIL() << "a 700 mm leg fit a 600 mm log";
        } catch (const InputError& e) {
            EXPECT_THAT(e.what(), HasSubstr("part long-leg does not fit"));
            EXPECT_THAT(e.what(), HasSubstr("700 mm long, the log 600 mm"));
        }
    }
    {
        const MeshPart slab = partOf("slab", shapes::box({0, 0, 0}, {260, 300, 30}));
        try {
            placeParts(field, {slab}, {PlacementRequest{}}, PackOptions{});
            FAIL() << "a 260 mm wide slab fit a log of 240 mm";
        } catch (const InputError& e) {
            EXPECT_THAT(e.what(), HasSubstr("part slab does not fit"));
            EXPECT_THAT(e.what(), HasSubstr("mm of the log's radius"));
        }
    }
    {
        // Room for some legs, not for twenty.
        std::vector<MeshPart> parts;
        for (int i = 0; i < 20; ++i) parts.push_back(partOf("leg-" + std::to_string(i), shapes::box({0, 0, 0}, {50, 500, 50})));
        try {
            placeParts(field, parts, std::vector<PlacementRequest>(parts.size()), PackOptions{});
            FAIL() << "twenty 50 mm legs fit a log of 240 mm";
        } catch (const InputError& e) {
            EXPECT_THAT(e.what(), HasSubstr("does not fit in the log beside the parts placed before it"));
        }
    }
}

TEST(Cut, PartsAskedForTheSamePlaceAreRefusedNamingTheOneInTheWay) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const MeshPart a = partOf("leg", shapes::box({0, 0, 0}, {40, 300, 40}));
    MeshPart b = a;
    b.name = "leg-2";
    PlacementRequest q;
    q.pithDistanceMm = 60;
    q.heightMm = 300;
    q.azimuthDeg = 90;
    try {
        placeParts(field, {a, b}, {q, q}, PackOptions{});
        FAIL();
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("every place inside the bark where asked comes within the kerf (3 mm) of one of "
                                        "them (the first: leg)"));
    }
}

TEST(Cut, AnExplicitPlacementThatLeavesTheLogIsRefusedWithTheDistance) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const MeshPart box = partOf("rail", shapes::box({0, 0, 0}, {40, 100, 20}));
    PlacementRequest q;
    q.place = std::array<double, 6>{110, 300, 0, 0, 0, 0};  // a corner at (130, y, ±10): radius 130.4, the bark at 120
    try {
        placeParts(field, {box}, {q}, PackOptions{});
        FAIL();
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("part rail leaves the log"));
        EXPECT_THAT(e.what(), HasSubstr("10.4 mm outside the bark (at radius 130.4 mm, the bark at 120 mm"));
    }
    q.place = std::array<double, 6>{30, 580, 0, 0, 0, 0};  // reaches y = 630
    try {
        placeParts(field, {box}, {q}, PackOptions{});
        FAIL();
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("30 mm above the log's top end"));
    }
}

TEST(Cut, APartBakesTheSameOnOneThreadAndTwo) {
    const LogConfig config = test::config(std::string(kLog) + "[grain]\nspiral = 0.05\n[fiber]\nshift = 0.2\ncell_mm = 0.4\n");
    const WoodField field(config);
    const MeshPart tor = partOf("torus", shapes::torus({0, 0, 0}, 25, 9, 48, 24));
    PlacementRequest q;
    q.place = std::array<double, 6>{50, 200, 20, 10, 20, 30};
    const PlacedPart placed = placeParts(field, {tor}, {q}, PackOptions{}).at(0);
    PartBakeOptions o = options(0.6, {&attribute("reflectance"), &attribute("fiber")});
    o.threads = 1;
    const PartBakeResult a = bakePart(field, tor, placed, o);
    o.threads = 2;
    const PartBakeResult b = bakePart(field, tor, placed, o);
    ASSERT_EQ(a.grids.size(), b.grids.size());
    const auto ra = openvdb::gridPtrCast<openvdb::FloatGrid>(a.grids[0]);
    const auto rb = openvdb::gridPtrCast<openvdb::FloatGrid>(b.grids[0]);
    EXPECT_EQ(ra->activeVoxelCount(), rb->activeVoxelCount());
    const auto accB = rb->getConstAccessor();
    for (auto it = ra->cbeginValueOn(); it; ++it) ASSERT_EQ(*it, accB.getValue(it.getCoord()));
    EXPECT_EQ(a.massKg, b.massKg);
}

// --up z: the part's voxels are its Y-up twin's, index by index, under a transform that turns the
// part frame as Blender turns a Y-up glTF (world = (x, -z, y)); the fibre turned with it, the
// surface's distances unchanged, the metadata saying so.
TEST(Cut, UpZTurnsThePartsGridsAsBlenderTurnsItsGltf) {
    const LogConfig config = test::config(std::string(kLog) + "[grain]\nspiral = 0.05\n");
    const WoodField field(config);
    const MeshPart box = partOf("box", shapes::box({0, 0, 0}, {30, 20, 10}));
    PlacementRequest q;
    q.place = std::array<double, 6>{60, 300, 0, 90, 0, 30};
    const PlacedPart placed = placeParts(field, {box}, {q}, PackOptions{}).at(0);
    PartBakeOptions o = options(1.0, {&attribute("age"), &attribute("fiber")});
    const PartBakeResult y = bakePart(field, box, placed, o);
    o.up = WorldUp::Z;
    const PartBakeResult z = bakePart(field, box, placed, o);
    ASSERT_EQ(y.grids.size(), 3u);
    ASSERT_EQ(z.grids.size(), 3u);
    EXPECT_EQ(z.metadata.metaValue<std::string>("xylo:up"), "z");
    EXPECT_EQ(y.metadata.metaValue<std::string>("xylo:up"), "y");
    for (size_t g = 0; g < 3; ++g) {
        // Index (i, j, k) is at part point (i, j, k) mm; in the world, at (i, -k, j) mm.
        const openvdb::Vec3d w = z.grids[g]->indexToWorld(openvdb::Coord(2, 3, 5));
        EXPECT_NEAR(w.x(), 2, 1e-12);
        EXPECT_NEAR(w.y(), -5, 1e-12);
        EXPECT_NEAR(w.z(), 3, 1e-12);
        EXPECT_EQ(y.grids[g]->indexToWorld(openvdb::Coord(2, 3, 5)), openvdb::Vec3d(2, 3, 5));
    }
    for (size_t g : {size_t(0), size_t(2)}) {  // age and surface: the same values, voxel by voxel
        const auto a = openvdb::gridPtrCast<openvdb::FloatGrid>(y.grids[g]);
        const auto b = openvdb::gridPtrCast<openvdb::FloatGrid>(z.grids[g]);
        ASSERT_EQ(a->activeVoxelCount(), b->activeVoxelCount());
        const auto acc = b->getConstAccessor();
        for (auto it = a->cbeginValueOn(); it; ++it) ASSERT_EQ(*it, acc.getValue(it.getCoord())) << it.getCoord();
    }
    const auto fy = openvdb::gridPtrCast<openvdb::Vec3SGrid>(y.grids[1]);
    const auto fz = openvdb::gridPtrCast<openvdb::Vec3SGrid>(z.grids[1]);
    ASSERT_EQ(fy->activeVoxelCount(), fz->activeVoxelCount());
    const auto acc = fz->getConstAccessor();
    uint64_t n = 0;
    for (auto it = fy->cbeginValueOn(); it; ++it, ++n) {
        const openvdb::Vec3s f = *it;
        ASSERT_EQ(acc.getValue(it.getCoord()), openvdb::Vec3s(f.x(), -f.z(), f.y())) << it.getCoord();
    }
    EXPECT_GT(n, 5000u);
}

/// A cut whose TetGen fails on a part: tried again without the quality bound, and beside the
/// part's other files, without its FE mesh and a warning; asked for the FE mesh alone, refused.
TEST(Cut, ATetgenThatFailsOnAPartLeavesItsOtherFilesAndSaysWhy) {
    test::TempDir dir;
    std::ofstream(dir.file("rail.obj")) << "v 0 0 0\nv 30 0 0\nv 0 200 0\nv 30 200 0\nv 0 0 20\nv 30 0 20\nv 0 200 20\n"
                                           "v 30 200 20\nf 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    const auto script = [&](const std::string& name, const std::string& body) {
        const std::string path = dir.file(name);
        std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
        chmod(path.c_str(), 0755);
        return path;
    };
    const LogConfig config = test::config(kLog);
    CutOptions o;
    o.meshes = {dir.file("rail.obj")};
    o.bake.voxelMm = 4;
    o.bake.grids = {&attribute("density")};
    o.glb = o.obj = o.exr = false;
    const auto quiet = [](const std::string&) {};
    // Crashes with the quality switch (as TetGen's fillcavity assertion), meshes without it.
    o.fe.tet.program = script("q-aborts.sh", "case \"$1\" in *q*) kill -ABRT $$ ;; esac\nexec tetgen \"$@\"");
    o.outDir = dir.file("a");
    const CutResult a = cutParts(config, o, quiet);
    ASSERT_EQ(a.parts.size(), 1u);
    EXPECT_EQ(a.parts[0].vtu, "rail.vtu");
    EXPECT_GT(a.parts[0].fe.elements, 10u);
    ASSERT_EQ(a.warnings.size(), 1u);
    EXPECT_THAT(a.warnings[0], HasSubstr("its FE mesh has no quality bound (tetgen: crashed"));
    // Crashes whatever the switches: the part's grids are written, its FE mesh not, and why.
    o.fe.tet.program = script("aborts.sh", "kill -ABRT $$");
    o.outDir = dir.file("b");
    const CutResult b = cutParts(config, o, quiet);
    ASSERT_EQ(b.parts.size(), 1u);
    EXPECT_TRUE(b.parts[0].vtu.empty());
    EXPECT_THAT(b.parts[0].feSkipped, HasSubstr("tetgen: crashed on the surface (signal 6"));
    EXPECT_TRUE(std::filesystem::exists(dir.file("b/rail.vdb")));
    EXPECT_FALSE(std::filesystem::exists(dir.file("b/rail.vtu")));
    ASSERT_FALSE(b.warnings.empty());
    EXPECT_THAT(b.warnings.back(), HasSubstr("part rail: no FE mesh: tetgen: crashed"));
    // The FE mesh alone asked for: nothing else to keep, so the cut is refused, and leaves nothing.
    o.vdb = false;
    o.outDir = dir.file("c");
    EXPECT_THROW(cutParts(config, o, quiet), InputError);
    EXPECT_FALSE(std::filesystem::exists(dir.file("c")));
}

}  // namespace
}  // namespace xylo
