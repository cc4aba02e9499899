// Slicing and its shading: eq. 4 and its 3D form, the dive angle, presets, config against bake,
// and the EXR a slice writes.
#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>

#include "test_util.h"
#include "xylo/bake/bake.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/core/error.h"
#include "xylo/image/exr.h"
#include "xylo/shade/shading.h"
#include "xylo/slice/slice.h"

namespace xylo {
namespace {

constexpr double kDeg = kPi / 180.0;

TEST(Shading, Eq4PeaksWhereTheLightMeetsTheDiveAngle) {
    // The specular lobe cos^n(δ − α) peaks at δ = α; scanning δ in 0.01° steps finds it there.
    for (double alphaDeg : {-8.53, -3.0, 0.0, 4.0, 7.2}) {
        double best = -1, bestDelta = 0;
        for (double d = -30.0; d <= 30.0; d += 0.01) {
            const double v = kawaiEq4(0.0, 0.3, 20, d * kDeg, alphaDeg * kDeg);
            if (v > best) { best = v; bestDelta = d; }
        }
        EXPECT_NEAR(bestDelta, alphaDeg, 0.0051) << "α = " << alphaDeg << "°";
        EXPECT_NEAR(best, 0.3, 1e-9);
    }
}

TEST(Shading, ThreeDModelReducesToEq4InThePapersSetUp) {
    // View along the normal, light in the plane of n and u at δ, fibre in the same plane diving
    // by α (d = cos α·u − sin α·n): k_d·diffuse + k_s·specular equals eq. 4 (1e-12, rounding).
    const Vec3d n{0, 0, 1}, u{0, 1, 0};
    test::PointSampler ps(51);
    for (int i = 0; i < 2000; ++i) {
        const double alpha = ps.uniform(-0.5, 0.5), delta = ps.uniform(-1.2, 1.2);
        const Vec3d d = u * std::cos(alpha) - n * std::sin(alpha);
        ASSERT_NEAR(diveAngle(d, n), alpha, 1e-12);
        const Vec3d l = lightAtIncidence(n, u, delta);
        const PhongTerms t = tiltedPhong(n, u, d, l, n, 20);
        EXPECT_NEAR(0.7 * t.diffuse + 0.3 * t.specular, kawaiEq4(0.7, 0.3, 20, delta, alpha), 1e-12)
            << "α " << alpha << " δ " << delta;
    }
}

TEST(Shading, TiltedPhongIsSymmetricAndNeverNegative) {
    test::PointSampler ps(52);
    const Vec3d n{0, 0, 1}, u{0, 1, 0};
    for (int i = 0; i < 2000; ++i) {
        const Vec3d d = normalize(Vec3d{ps.uniform(-1, 1), ps.uniform(0.1, 1), ps.uniform(-1, 1)});
        const Vec3d l = normalize(Vec3d{ps.uniform(-1, 1), ps.uniform(-1, 1), ps.uniform(-0.2, 1)});
        const Vec3d v = normalize(Vec3d{ps.uniform(-1, 1), ps.uniform(-1, 1), ps.uniform(-0.2, 1)});
        const PhongTerms a = tiltedPhong(n, u, d, l, v, 20), b = tiltedPhong(n, u, d, v, l, 20);
        EXPECT_GE(a.specular, 0.0);
        EXPECT_LE(a.specular, 1.0 + 1e-12);
        EXPECT_NEAR(a.specular, b.specular, 1e-12) << "mirror reflection is reciprocal";
        if (dot(n, l) <= 0) {
            EXPECT_EQ(a.specular, 0.0);
        }
    }
}

TEST(Plane, PresetsFollowTheConventions) {
    const BoxMm log{{-100, 0, -100}, {100, 1000, 100}};
    PlaneRequest end;
    end.preset = "end";
    end.height = 200;
    const SlicePlane e = makePlane(end, log);
    EXPECT_EQ(e.normal, (Vec3d{0, 1, 0}));
    EXPECT_EQ(e.up, (Vec3d{0, 0, -1}));
    EXPECT_NEAR(e.right.x, 1.0, 1e-15) << "+x to the right on an end face";
    EXPECT_NEAR(e.origin.y, 200, 1e-12);
    PlaneRequest radial;
    radial.preset = "radial";
    radial.azimuthDeg = 90;
    const SlicePlane r = makePlane(radial, log);
    EXPECT_NEAR(r.up.y, 1.0, 1e-15) << "the tree axis up";
    EXPECT_NEAR(r.right.z, 1.0, 1e-12) << "r̂(90°) = +z to the right";
    EXPECT_NEAR(dot(r.normal, r.origin), 0.0, 1e-9) << "through the pith";
    PlaneRequest tangential;
    tangential.preset = "tangential";
    tangential.distanceMm = 40;
    const SlicePlane t = makePlane(tangential, log);
    EXPECT_NEAR(t.normal.x, 1.0, 1e-12);
    EXPECT_NEAR(dot(t.normal, t.origin), 40.0, 1e-9);
    PlaneRequest rift = tangential;
    rift.preset = "rift";
    rift.angleDeg = 30;
    const SlicePlane f = makePlane(rift, log);
    EXPECT_NEAR(std::acos(dot(f.normal, Vec3d{0, 0, 1})), 30 * kDeg, 1e-12) << "turned 30° from the radial face";
    // Pixel geometry: square pixels, row 0 at the +up side, the centre at the origin.
    PlaneRequest custom;
    custom.origin = Vec3d{1, 2, 3};
    custom.normal = Vec3d{0, 0, 5};
    custom.widthMm = 10;
    custom.heightMm = 4;
    custom.widthPx = 100;
    const SlicePlane c = makePlane(custom, log);
    EXPECT_EQ(c.heightPx, 40);
    EXPECT_NEAR(c.pixelMm, 0.1, 1e-15);
    EXPECT_NEAR(length(c.at(50, 20) - Vec3d{1, 2, 3}), 0.0, 1e-12);
    EXPECT_GT(c.at(0.5, 0.5).y, c.at(0.5, 39.5).y);
}

TEST(Plane, BadPlanesAreRefused) {
    const BoxMm log{{-100, 0, -100}, {100, 1000, 100}};
    PlaneRequest q;
    q.origin = Vec3d{0, 10, 0};
    q.normal = Vec3d{0, 0, 0};
    EXPECT_THROW(makePlane(q, log), InputError);
    q.normal = Vec3d{0, 0, 1};
    q.up = Vec3d{0, 0, -3};
    try {
        makePlane(q, log);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("parallel"), std::string::npos) << e.what();
    }
    q.up.reset();
    q.origin = Vec3d{0, -50, 0};  // below the log's bottom, facing +z: misses it
    q.widthMm = 10;
    q.heightMm = 10;
    EXPECT_FALSE(intersects(makePlane(q, log), log));
    q.origin = Vec3d{0, 500, 0};
    EXPECT_TRUE(intersects(makePlane(q, log), log));
}

TEST(Slice, RadialFaceOfWavyGrainShowsTheAnalyticDiveAngle) {
    // On a radial face the wavy grain's tilt is all dive: d = normalize(ŷ + G θ̂) with
    // G = A sin(2πy/L + φ), so α = asin(−d·n). One sample per pixel at its centre: the float
    // channel agrees to 1e-6 rad.
    const LogConfig c = test::config(test::kWavyLog);
    const auto source = configSource(c, "wavy", WoodField::logBounds(Rings(c.rings, c.seed), c), 0.1);
    SliceOptions o;
    PlaneRequest q;
    q.preset = "radial";
    q.widthMm = 120;
    q.heightMm = 60;
    q.widthPx = 240;
    o.plane = makePlane(q, source->bounds());
    o.spp = 1;
    o.channels = {SliceChannel::dive()};
    const SliceResult r = slice(*source, o);
    const float* dive = r.image.find("dive.V");
    ASSERT_NE(dive, nullptr);
    int checked = 0;
    for (int row = 0; row < r.image.height(); ++row)
        for (int col = 0; col < r.image.width(); ++col) {
            const Vec3d p = o.plane.at(col + 0.5, row + 0.5);
            if (std::hypot(p.x, p.z) < 1 || std::hypot(p.x, p.z) > 70) continue;
            const double G = 0.15 * std::sin(kTwoPi * p.y / 20 + 0.4);
            const Vec3d d = normalize(Vec3d{0, 1, 0} + test::thetaHat(p) * G);
            EXPECT_NEAR(dive[row * r.image.width() + col], std::asin(-dot(d, o.plane.normal)), 1e-6);
            ++checked;
        }
    EXPECT_GT(checked, 20000);
}

TEST(Slice, AConfigAndItsBakeAgreeWhereTheGridsResolveTheField) {
    // A smooth log (no vessels, shift or rays; a wide earlywood/latewood step), baked at 0.2 mm
    // and sliced both ways on a rift face inside the log with 0.2 mm pixels. Trilinear
    // interpolation errs by at most h²/8 · |f''| per axis: for the growth time (nearly linear in
    // r) far below 1e-3 years; for the fibre (slope changing over 20 mm) below 1e-3 rad; for the
    // reflectance (a smoothstep 0.3 years = 0.75 mm wide, f'' up to 6·0.3/0.75² ≈ 3.2 /mm²)
    // up to 3·0.04/8·3.2 ≈ 0.05 at the steepest, so its RMS difference is held to 0.01 — away
    // from the ring boundaries, where the latewood ends abruptly (docs/model.md eq. 24): a step
    // no grid resolves, so pixels within 0.1 year of one are left out of that comparison.
    LogConfig c = test::config(std::string(test::kWavyLog) + "[bake]\nvoxel_mm = 0.2\n");
    c.rings.transition = 0.6;
    c.rings.latewoodFraction = 0.4;
    PlaneRequest q;
    q.preset = "rift";
    q.distanceMm = 30;
    q.angleDeg = 60;
    q.height = 100;
    q.widthMm = 20;
    q.heightMm = 20;
    q.widthPx = 100;
    const auto cfg = configSource(c, "smooth", WoodField::logBounds(Rings(c.rings, c.seed), c), 0.1);
    SliceOptions o;
    o.plane = makePlane(q, cfg->bounds());
    o.spp = 1;
    o.channels = {SliceChannel::of(attribute("age")), SliceChannel::of(attribute("fiber")),
                  SliceChannel::of(attribute("reflectance"))};
    // Bake the plane's neighbourhood.
    BakeOptions b = bakeOptionsFrom(c);
    b.units = WorldUnits::Millimetres;
    b.grids = {&attribute("age"), &attribute("fiber"), &attribute("reflectance")};
    b.regionMm = BoxMm{o.plane.origin - Vec3d{16, 16, 16}, o.plane.origin + Vec3d{16, 16, 16}};
    const BakeResult baked = bake(c, b);
    const auto dir = std::filesystem::temp_directory_path() / "xylo_test_slice";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "smooth.vdb").string();
    writeVdbAtomic(path, baked.grids, baked.metadata);
    const auto vdb = vdbSource(path);
    const SliceResult a = slice(*cfg, o), v = slice(*vdb, o);
    const size_t n = a.image.pixels();
    double rms = 0, maxAge = 0, maxFiber = 0;
    size_t smooth = 0;
    for (size_t i = 0; i < n; ++i) {
        maxAge = std::max(maxAge, std::fabs(double(a.image.find("age.V")[i]) - v.image.find("age.V")[i]));
        const Vec3d fa{a.image.find("fiber.X")[i], a.image.find("fiber.Y")[i], a.image.find("fiber.Z")[i]};
        const Vec3d fv{v.image.find("fiber.X")[i], v.image.find("fiber.Y")[i], v.image.find("fiber.Z")[i]};
        maxFiber = std::max(maxFiber, std::acos(std::clamp(dot(fa, fv), -1.0, 1.0)));
        const double f = a.image.find("age.V")[i] - std::floor(a.image.find("age.V")[i]);
        if (f < 0.1 || f > 0.9) continue;
        const double dr = a.image.find("reflectance.V")[i] - v.image.find("reflectance.V")[i];
        rms += dr * dr;
        ++smooth;
    }
    ASSERT_GT(smooth, n / 2);
    rms = std::sqrt(rms / smooth);
    EXPECT_LT(maxAge, 1e-3);
    EXPECT_LT(maxFiber, 1e-3);
    EXPECT_LT(rms, 0.01);
    EXPECT_EQ(a.insidePixels, n);
    EXPECT_EQ(v.insidePixels, n);
    std::filesystem::remove_all(dir);
}

TEST(Slice, AZUpBakeSlicesAsItsYUpTwin) {
    // The same bake with the tree's axis along world y and along world z (xylo bake --up z:
    // the transform turned, the fibre with it): a plane of the log frame gives the same pixels
    // from both files, the fibre in the log frame. The two differ only by the rounding of the
    // turned transform's inverse (index coordinates within ~1e-12 voxel): 1e-5 holds it.
    LogConfig c = test::config(std::string(test::kWavyLog) + "[bake]\nvoxel_mm = 0.5\n");
    BakeOptions b = bakeOptionsFrom(c);
    b.grids = {&attribute("density"), &attribute("age"), &attribute("fiber")};
    b.regionMm = BoxMm{Vec3d{-20, 80, -20}, Vec3d{20, 120, 20}};
    const test::TempPath yPath("up_y.vdb"), zPath("up_z.vdb");
    writeVdbAtomic(yPath.path(), bake(c, b).grids, bakeMetadata(c, b));
    b.up = WorldUp::Z;
    const BakeResult z = bake(c, b);
    writeVdbAtomic(zPath.path(), z.grids, z.metadata);
    const auto ySource = vdbSource(yPath.path()), zSource = vdbSource(zPath.path());
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(ySource->bounds().lo[k], zSource->bounds().lo[k], 1e-9);
        EXPECT_NEAR(ySource->bounds().hi[k], zSource->bounds().hi[k], 1e-9);
    }
    for (const char* preset : {"end", "radial", "tangential"}) {
        PlaneRequest q;
        q.preset = preset;
        q.height = 100;
        q.distanceMm = 8;
        q.widthMm = q.heightMm = 30;
        q.widthPx = 60;
        SliceOptions o;
        o.plane = makePlane(q, ySource->bounds());
        o.spp = 4;
        o.channels = {SliceChannel::of(attribute("age")), SliceChannel::of(attribute("fiber"))};
        const SliceResult sy = slice(*ySource, o), sz = slice(*zSource, o);
        EXPECT_EQ(sy.insidePixels, sz.insidePixels) << preset;
        EXPECT_GT(sy.insidePixels, sy.image.pixels() / 2) << preset;
        double worst = 0;
        for (const char* plane : {"age.V", "fiber.X", "fiber.Y", "fiber.Z"})
            for (size_t i = 0; i < sy.image.pixels(); ++i)
                worst = std::max(worst, std::fabs(double(sy.image.find(plane)[i]) - sz.image.find(plane)[i]));
        EXPECT_LT(worst, 1e-5) << preset;
    }
}

TEST(Slice, TheExrReadsBackWithItsChannelsAndPlane) {
    const LogConfig c = test::config(std::string(test::kWavyLog) +
                                     "[vessels]\nkind = \"diffuse\"\ndensity_per_mm2 = 10\nradius_mm = 0.05\n");
    const auto source = configSource(c, "wavy", WoodField::logBounds(Rings(c.rings, c.seed), c), 0.1);
    SliceOptions o;
    PlaneRequest q;
    q.preset = "tangential";
    q.distanceMm = 20;
    q.widthMm = 8;
    q.heightMm = 8;
    q.widthPx = 32;
    o.plane = makePlane(q, source->bounds());
    o.lights = {lightAtIncidenceDeg(o.plane, 7.2)};
    const SliceResult r = slice(*source, o);
    const auto dir = std::filesystem::temp_directory_path() / "xylo_test_exr";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "face.exr").string();
    writeExr(path, r.image, sliceAttributes(*source, o));
    ImageAttributes attrs;
    const ImageF back = readExr(path, &attrs);
    for (const char* name : {"R", "G", "B", "A", "reflectance.V", "color.R", "color.G", "color.B", "density.V",
                             "vessel.V", "age.V", "fiber.X", "fiber.Y", "fiber.Z", "dive.V", "flow.U", "flow.V"}) {
        const float* a = r.image.find(name);
        const float* b = back.find(name);
        ASSERT_NE(a, nullptr) << name;
        ASSERT_NE(b, nullptr) << name;
        for (size_t i = 0; i < r.image.pixels(); ++i) ASSERT_EQ(a[i], b[i]) << name;
    }
    EXPECT_EQ(back.find("ray.V"), nullptr) << "no rays in this log: no ray channel";
    bool pixel = false, face = false;
    for (const auto& [k, v] : attrs.numbers) pixel |= k == "xylo:plane:pixel_mm" && std::fabs(v - 0.25) < 1e-12;
    for (const auto& [k, v] : attrs.strings) face |= k == "xylo:plane:face" && v == "tangential";
    EXPECT_TRUE(pixel);
    EXPECT_TRUE(face);
    std::filesystem::remove_all(dir);
}

TEST(Plane, TheHeaderRoundTripsThroughAnExr) {
    // A rift face turned about every axis, written into an EXR's header and read back: the
    // same plane, bit for bit; the tree axis in image axes agrees with the plane's axes.
    PlaneRequest q;
    q.preset = "rift";
    q.angleDeg = 33;
    q.azimuthDeg = 71;
    q.distanceMm = 17.3;
    q.height = 123.4;
    q.widthMm = 31;
    q.heightMm = 19;
    q.widthPx = 62;
    q.up = Vec3d{0.2, 1, -0.3};
    const SlicePlane p = makePlane(q, BoxMm{{-60, 0, -60}, {60, 300, 60}});
    ImageAttributes attrs;
    addPlaneAttributes(p, attrs);
    ImageF image(p.widthPx, p.heightPx);
    image.add("V");
    test::TempPath exr("plane.exr");
    writeExr(exr.path(), image, attrs);
    ImageAttributes back;
    readExr(exr.path(), &back);
    const std::optional<SlicePlane> r = planeFromAttributes(back, p.widthPx, p.heightPx, exr.path());
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->origin, p.origin);
    EXPECT_EQ(r->normal, p.normal);
    EXPECT_EQ(r->up, p.up);
    EXPECT_EQ(r->right, p.right);
    EXPECT_EQ(r->widthPx, p.widthPx);
    EXPECT_EQ(r->heightPx, p.heightPx);
    EXPECT_EQ(r->pixelMm, p.pixelMm);
    EXPECT_EQ(r->face, "rift");
    bool axis = false;
    for (const auto& [k, v] : back.vectors)
        if (k == "xylo:plane:tree_axis") axis = v[0] == p.right.y && v[1] == p.up.y && v[2] == p.normal.y;
    EXPECT_TRUE(axis);
    // No xylo:plane:* at all: no plane. Part of it, or a size the pixels do not have: refused,
    // naming the file and the key.
    EXPECT_FALSE(planeFromAttributes(ImageAttributes{}, 4, 4, "none.exr").has_value());
    ImageAttributes partial = attrs;
    partial.numbers.clear();
    try {
        planeFromAttributes(partial, p.widthPx, p.heightPx, "partial.exr");
        ADD_FAILURE() << "an incomplete header was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("partial.exr: incomplete xylo header: no xylo:plane:pixel_mm"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW(planeFromAttributes(attrs, p.widthPx + 1, p.heightPx, "wrong.exr"), InputError);
}

// A row of the test's own: the grain slope G(t, y), which the field knows at every point but
// the table does not list. Nothing else is edited: the bake makes its grid, a slice its channel,
// and a .vdb source reads the grid back.
const Attribute kSlope{"grain_slope", AttributeKind::Scalar, "grain slope G", false, false, true, false,
                       nullptr, "", offsetof(WoodSample, grainSlope), false};

TEST(Attributes, ARowOfItsOwnFlowsToAGridAndASliceChannel) {
    const LogConfig c = test::config(test::kWavyLog);  // G = 0.15 sin(2πy/20 + 0.4)
    BakeOptions b = bakeOptionsFrom(c);
    b.units = WorldUnits::Millimetres;
    b.voxelMm = 0.5;
    b.grids = {&attribute("age"), &kSlope};
    b.regionMm = BoxMm{{10, 40, -6}, {16, 60, 6}};
    const BakeResult baked = bake(c, b);
    ASSERT_EQ(baked.grids.size(), 2u);
    const auto slope = openvdb::gridConstPtrCast<openvdb::FloatGrid>(baked.grids[1]);
    ASSERT_NE(slope, nullptr);
    EXPECT_EQ(slope->getName(), "grain_slope");
    EXPECT_EQ(slope->metaValue<std::string>("xylo:unit"), "grain slope G");
    EXPECT_EQ(slope->activeVoxelCount(), baked.grids[0]->activeVoxelCount());
    const WoodField field(c);
    uint64_t n = 0;
    for (auto it = slope->cbeginValueOn(); it; ++it, ++n) {
        const Vec3d p = Vec3d(it.getCoord().x(), it.getCoord().y(), it.getCoord().z()) * 0.5;
        ASSERT_EQ(*it, static_cast<float>(field.sample(p, Footprint::voxel(0.5)).grainSlope));
        ASSERT_NEAR(*it, 0.15 * std::sin(2 * kPi * p.y / 20 + 0.4), 1e-6);  // the analytic wavy grain
    }
    EXPECT_GT(n, 1000u);

    // A slice of the config and one of the bake: a grain_slope.V channel each.
    const auto config = configSource(c, "wavy", WoodField::logBounds(Rings(c.rings, c.seed), c), 0.5);
    SliceOptions o;
    PlaneRequest q;
    q.origin = Vec3d{13, 50, 0};
    q.normal = Vec3d{1, 0, 0};
    q.widthMm = 8;
    q.heightMm = 16;
    q.widthPx = 16;
    o.plane = makePlane(q, config->bounds());
    o.spp = 1;
    o.channels = {SliceChannel::of(kSlope)};
    const SliceResult fromConfig = slice(*config, o);
    const float* v = fromConfig.image.find("grain_slope.V");
    ASSERT_NE(v, nullptr);
    for (int row = 0; row < o.plane.heightPx; ++row)
        for (int col = 0; col < o.plane.widthPx; ++col)
            ASSERT_EQ(v[row * o.plane.widthPx + col],
                      static_cast<float>(field.sample(o.plane.at(col + 0.5, row + 0.5)).grainSlope));
    test::TempPath vdb("own_row.vdb");
    writeVdbAtomic(vdb.path(), baked.grids, baked.metadata);
    const auto fromVdb = vdbSource(vdb.path());
    EXPECT_TRUE(fromVdb->has(kSlope));
    const SliceResult sampled = slice(*fromVdb, o);
    const float* w = sampled.image.find("grain_slope.V");
    ASSERT_NE(w, nullptr);
    // Trilinear in 0.5 mm voxels of a sinusoid of period 20 mm: within its curvature's bound,
    // A·(2π/L)²·h²/8 = 0.15 · 0.099 · 0.031 ≈ 4.6e-4.
    for (size_t i = 0; i < sampled.image.pixels(); ++i) ASSERT_NEAR(w[i], v[i], 5e-4);
}

}  // namespace
}  // namespace xylo
