// Face images to grain profiles: synthetic stripes of known tilt, the sign of xylo's tangential
// faces (and their 180° turn and PNG preview), a radial face's dive angle, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>


#include "test_util.h"
#include "xylo/core/error.h"
#include "xylo/field/wood_field.h"
#include "xylo/fit/fit.h"
#include "xylo/fit/image_profile.h"
#include "xylo/image/exr.h"
#include "xylo/image/png.h"
#include "xylo/slice/slice.h"

namespace xylo {
namespace {

constexpr double kDeg = kPi / 180.0;

/// Grey stripes whose streaks run at φ from the axis (axisDeg counter-clockwise from image
/// right), leaning to the axis's left (counter-clockwise) as they rise: a sinusoid of the given
/// period across them, contrast ±0.35 about 0.5, plus uniform noise of ± noise, as an 8-bit PNG.
void writeStripes(const std::string& path, int w, int h, double axisDeg, double phiRad, double periodPx,
                  double noise, uint64_t seed) {
    const double a = axisDeg * kDeg;
    const double au = std::cos(a), av = std::sin(a), lu = -av, lv = au;
    const double eu = std::cos(phiRad) * au + std::sin(phiRad) * lu, ev = std::cos(phiRad) * av + std::sin(phiRad) * lv;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-noise, noise);
    std::vector<uint8_t> rgb(3 * static_cast<size_t>(w) * h);
    for (int row = 0; row < h; ++row)
        for (int col = 0; col < w; ++col) {
            const double x = col + 0.5, y = h - row - 0.5;      // v up
            const double s = ev * x - eu * y;                  // across the streaks
            const double value = 0.5 + 0.35 * std::sin(kTwoPi * s / periodPx + 0.3) + u(rng);
            const auto byte = static_cast<uint8_t>(std::lround(255 * std::clamp(value, 0.0, 1.0)));
            for (int q = 0; q < 3; ++q) rgb[3 * (static_cast<size_t>(row) * w + col) + q] = byte;
        }
    writePng(path, w, h, rgb.data());
}

TEST(ImageProfile, StraightStripesGiveTheirTiltInEveryRow) {
    // Error budget per 1-px band of a 256-px image (W = 224 px used after the 16-px margin):
    // the Gaussian-derivative gradients are isotropic to ~1e-8 at an 8-px period, so only noise
    // turns the summed tensor. Uniform noise ±0.03 (σn = 0.017, plus 8-bit rounding 0.0011)
    // through the σ = 1 derivative (gain ‖∂G‖ = 1/√(8π) = 0.2) is σg = 0.0035 per pixel against
    // a signal gradient A·k = 0.35 · 2π/8 = 0.27; the angle of Σ over N pixels errs by
    // σg / (A·k·√(N/2)) — N ≥ 224 even before the tensor smoothing adds rows, so σθ ≤ 1.2e-3 rad
    // and σG = σθ·(1 + tan²φ) ≤ 1.5e-3 for |φ| ≤ 25°. The worst of ~224 rows stays below 4σ:
    // tolerance 0.006 on G = tan φ.
    const int w = 256, h = 256;
    struct Case {
        double axisDeg;
        const char* axis;
        double phiDeg;
    };
    for (const Case& c : {Case{90, "up", 12.0}, Case{90, nullptr, -25.0}, Case{90, "up", 0.0}, Case{0, "right", 8.0},
                          Case{30, "30", -15.0}, Case{-120, "-120", 20.0}}) {
        test::TempPath file("stripes.png");
        writeStripes(file.path(), w, h, c.axisDeg, c.phiDeg * kDeg, 8.0, 0.03, 17);
        FaceImageOptions o;
        o.pixelMm = 0.1;
        if (c.axis) o.axis = c.axis;
        const FaceProfile f = profileFromImage(file.path(), o);
        EXPECT_EQ(f.method, "structure tensor of luminance");
        EXPECT_EQ(f.face, "tangential");
        EXPECT_EQ(f.profile.kind, ProfileKind::Slope);
        EXPECT_EQ(f.profile.source, file.path());
        const double want = std::tan(c.phiDeg * kDeg);
        double worst = 0;
        for (const ProfilePoint& p : f.profile.points) {
            worst = std::max(worst, std::fabs(p.value - want));
            EXPECT_GT(p.weight, 0);
            EXPECT_EQ(p.line, 0);
        }
        EXPECT_LT(worst, 0.006) << "axis " << c.axisDeg << "°, φ " << c.phiDeg << "°";
        if (c.axisDeg == 90 || c.axisDeg == 0) {
            // One point per image row (column) but the 16-px margins; y from the bottom (left)
            // edge, the pixel centres at (k + ½)·pixelMm.
            ASSERT_EQ(f.profile.points.size(), size_t(h - 8));
            EXPECT_NEAR(f.profile.points.front().yMm, 4.5 * 0.1, 1e-9);
            EXPECT_NEAR(f.profile.points.back().yMm, (h - 4.5) * 0.1, 1e-9);
        } else {
            // A tilted axis: bands 1 px apart along it, increasing y.
            ASSERT_GT(f.profile.points.size(), size_t(150));
            for (size_t i = 1; i < f.profile.points.size(); ++i)
                EXPECT_NEAR(f.profile.points[i].yMm - f.profile.points[i - 1].yMm, 0.1, 0.03);
        }
    }
}

TEST(ImageProfile, SaysHowMuchOfTheFaceRunsAcrossTheAxis) {
    // Streaks 10° from vertical: given the right axis (up) almost no pixel leans past 45°; given
    // the wrong one (right) almost all do — what the CLI's warning about --axis reads.
    test::TempPath file("across.png");
    writeStripes(file.path(), 96, 96, 90, 10 * kDeg, 8.0, 0.02, 5);
    FaceImageOptions o;
    o.pixelMm = 0.1;
    EXPECT_LT(profileFromImage(file.path(), o).steepFraction, 0.05);
    o.axis = "right";
    EXPECT_GT(profileFromImage(file.path(), o).steepFraction, 0.95);
}

TEST(ImageProfile, RowBandsAverageRowsAndWeighTexture) {
    // 4-row bands: a quarter of the points, 0.4 mm apart; a band's weight is Σ coherence² over
    // its pixels, near 1 per pixel for clean stripes, and far less where the image is flat.
    const int w = 128, h = 128;
    test::TempPath file("bands.png");
    writeStripes(file.path(), w, h, 90, 10 * kDeg, 8.0, 0.0, 3);
    FaceImageOptions o;
    o.pixelMm = 0.1;
    o.rowBandPx = 4;
    const FaceProfile f = profileFromImage(file.path(), o);
    ASSERT_EQ(f.profile.points.size(), size_t((h - 8) / 4));
    for (size_t i = 1; i < f.profile.points.size(); ++i)
        EXPECT_NEAR(f.profile.points[i].yMm - f.profile.points[i - 1].yMm, 0.4, 1e-9);
    for (const ProfilePoint& p : f.profile.points) {
        EXPECT_NEAR(p.value, std::tan(10 * kDeg), 0.006);
        EXPECT_GT(p.weight, 0.9 * 4 * (w - 8));
        EXPECT_LE(p.weight, 4 * (w - 8) + 1e-9);
    }
}

// The brief's log: pure spiral grain g1 = 0.1, diffuse vessels and fibre cells for streaks.
constexpr const char* kSpiral = R"(xylo = 1
[rings]
years = 20
[grain]
spiral = 0.1
[vessels]
kind = "diffuse"
density_per_mm2 = 20
radius_mm = 0.05
[fiber]
shift = 0.3
cell_mm = 0.2
)";

/// A slice of `config` on `request` written to `path` as xylo writes it (channels, header).
SlicePlane writeSlice(const std::string& configText, const PlaneRequest& request, const std::string& path,
                      ImageF* image = nullptr) {
    const LogConfig c = test::config(configText);
    const auto source = configSource(c, "test", WoodField::logBounds(Rings(c.rings, c.seed), c), 0.05);
    SliceOptions o;
    o.plane = makePlane(request, source->bounds());
    o.lights = {lightAtIncidenceDeg(o.plane, 0)};
    const SliceResult r = slice(*source, o);
    writeExr(path, r.image, sliceAttributes(*source, o));
    if (image) *image = r.image;
    return o.plane;
}

TEST(ImageProfile, TangentialFaceOfSpiralGrainHasModelSign) {
    // A flat-sawn face 15.5 mm from the pith, low in the log (y in [1, 11] mm). The EXR is read
    // through its vessel.V channel: the pores' streaks follow the fibre's projection, Y + G·Θ
    // with each pixel's θ̂. The PNG preview (reflectance) adds the fibre cells, whose boundaries
    // (surfaces of constant θ0) cut the face at slope g1 / (cos θ − sin θ · g1 y / r): off g1
    // by at most ±1.1 % here (the face spans |z| <= 1.6 mm, inside one radial row of cells, so
    // no row boundary crosses it), odd in θ, so it cancels across a band to first order. What
    // remains is the texture's own scatter: a face this size holds about a dozen vessel streaks,
    // each a tube crossing the face obliquely (an elongated ellipse whose ends are not along
    // the fibre); they dominate every band they cross, so the bands' errors are correlated and
    // do not average away. Measured over seeds 1–4 the face means are 0.098 to 0.1000 (EXR) and
    // within 3 % (PNG): each face's mean must lie within 0.005 (5 %) of +0.1 and every band
    // within 0.025, and the mean over the four seeds within 0.0025. The sign is what this test
    // is about: a wrong sign would be off by 0.2.
    PlaneRequest q;
    q.preset = "tangential";
    q.distanceMm = 15.5;
    q.height = 6;
    q.widthMm = 3.2;
    q.heightMm = 10;
    q.widthPx = 64;  // 0.05 mm pixels
    test::TempPath file("tangential.exr");
    ImageF image;
    const SlicePlane plane = writeSlice(kSpiral, q, file.path(), &image);
    ASSERT_NEAR(plane.pixelMm, 0.05, 1e-12);
    ASSERT_NEAR(plane.right.z, -1, 1e-12) << "seen from the bark side, +θ̂ = +z is image left";

    auto check = [&](const std::string& path, const FaceImageOptions& o, const char* what) -> FaceProfile {
        const FaceProfile f = profileFromImage(path, o);
        EXPECT_EQ(f.method.rfind("structure tensor of ", 0), 0u) << what;
        EXPECT_EQ(f.profile.points.size(), size_t(200 - 8)) << what;
        if (f.profile.points.empty()) return f;
        double mean = 0, worst = 0;
        for (const ProfilePoint& p : f.profile.points) {
            mean += p.value;
            worst = std::max(worst, std::fabs(p.value - 0.1));
        }
        mean /= f.profile.points.size();
        EXPECT_NEAR(mean, 0.1, 0.005) << what;
        EXPECT_LT(worst, 0.025) << what;
        return f;
    };
    const FaceProfile f = check(file.path(), {}, "EXR");
    EXPECT_EQ(f.face, "tangential");
    // y is the log frame's: the rows' centres from 11 − 16.5·0.05 down to 1 + 16.5·0.05.
    EXPECT_NEAR(f.profile.points.front().yMm, 1 + 4.5 * 0.05, 1e-9);
    EXPECT_NEAR(f.profile.points.back().yMm, 11 - 4.5 * 0.05, 1e-9);

    // The same face turned by 180° about its normal (up = −ŷ): the streaks lean the other way
    // in the image, the header says so, the slope keeps its sign.
    PlaneRequest turned = q;
    turned.up = Vec3d{0, -1, 0};
    test::TempPath turnedFile("tangential_turned.exr");
    writeSlice(kSpiral, turned, turnedFile.path());
    check(turnedFile.path(), {}, "EXR turned by 180°");

    // Its PNG preview, seen from the bark side with the tree axis up: the PNG convention
    // (positive = leaning left as it rises) gives docs/model.md's sign too.
    test::TempPath png("tangential.png");
    const float* refl = image.find("reflectance.V");
    ASSERT_NE(refl, nullptr);
    const std::vector<uint8_t> rgb = toSrgb8(refl, refl, refl, image.width(), image.height());
    writePng(png.path(), image.width(), image.height(), rgb.data());
    FaceImageOptions o;
    o.pixelMm = 0.05;
    const FaceProfile p = check(png.path(), o, "PNG");
    EXPECT_NEAR(p.profile.points.front().yMm, 4.5 * 0.05, 1e-9) << "y from the PNG's bottom edge";

    // Three more logs of the same grain (other vessel and cell draws): the mean over the four.
    auto meanOf = [](const FaceProfile& face) {
        double sum = 0;
        for (const ProfilePoint& point : face.profile.points) sum += point.value;
        return face.profile.points.empty() ? 0.0 : sum / face.profile.points.size();
    };
    double seedsMean = meanOf(f) / 4;
    for (int seed = 2; seed <= 4; ++seed) {
        std::string text = kSpiral;
        text.replace(text.find("xylo = 1\n"), 9, "xylo = 1\nseed = " + std::to_string(seed) + "\n");
        test::TempPath seeded("tangential_seed.exr");
        writeSlice(text, q, seeded.path());
        seedsMean += meanOf(check(seeded.path(), {}, ("EXR, seed " + std::to_string(seed)).c_str())) / 4;
    }
    EXPECT_NEAR(seedsMean, 0.1, 0.0025);

    // Options that contradict the header are refused.
    FaceImageOptions bad;
    bad.axis = "right";
    EXPECT_THROW(profileFromImage(file.path(), bad), InputError);
    bad = {};
    bad.pixelMm = 0.1;
    EXPECT_THROW(profileFromImage(file.path(), bad), InputError);
    bad = {};
    bad.face = "radial";
    EXPECT_THROW(profileFromImage(file.path(), bad), InputError);
    bad = {};
    bad.axis = "up";
    bad.pixelMm = 0.05;
    bad.face = "tangential";
    EXPECT_NO_THROW(profileFromImage(file.path(), bad)) << "agreeing options are fine";
}

// The paper's figure 5c log (configs/kawai2000/fig5-wavy.toml) without its fractal noise, so
// that the truth is exact: wavy grain A = 0.20, L = 40 mm, rings 2.5 mm wide in strong contrast
// (earlywood 0.72, latewood 0.42), fine diffuse-porous vessels.
constexpr const char* kFig5 = R"(xylo = 1
[log]
length_mm = 1000
[rings]
years = 60
width_mm = 2.5
[grain.wavy]
amplitude = 0.20
wavelength_mm = 40.0
[vessels]
kind = "diffuse"
radius_mm = 0.04
radius_sd_mm = 0.01
density_per_mm2 = 12
)";

TEST(ImageProfile, TheRingFigureDoesNotPullTheSlopeFromThePores) {
    // The figure's face: tangential, 26.25 mm from the pith, 40 × 60 mm at 0.1 mm. Across it
    // the rings show as lines along the tree axis (slope 0), ~0.1 mm of latewood step every
    // few mm, the strongest gradients of the face. Read from vessel.V (the default), the fit
    // gives A = 0.194 and L = 40.02 (measured: the 0.1-mm pixels blur 0.08-mm pores, and the
    // pores near the face's sides cross it steeply, as short blobs): within 5 %. Read from
    // reflectance.V the same face gives A = 0.137 (measured): the ring lines, the face's most
    // coherent structure, outvote the pores in many bands even under the biweight; the bound
    // 0.85·A shows the pull the default avoids.
    PlaneRequest q;
    q.preset = "tangential";
    q.distanceMm = 26.25;
    q.height = 130;
    q.widthMm = 40;
    q.heightMm = 60;
    q.widthPx = 400;
    test::TempPath file("fig5.exr");
    writeSlice(kFig5, q, file.path());
    FitOptions fo;
    fo.model = FitModel::Wavy;
    const FaceProfile pores = profileFromImage(file.path(), {});
    EXPECT_EQ(pores.texture, "vessel.V");
    const FitReport r = fitProfile(pores.profile, fo);
    EXPECT_NEAR(r.a, 0.20, 0.05 * 0.20);
    EXPECT_NEAR(r.l, 40.0, 0.05 * 40.0);
    FaceImageOptions o;
    o.channel = "reflectance.V";
    const FaceProfile rings = profileFromImage(file.path(), o);
    EXPECT_EQ(rings.method, "structure tensor of reflectance.V");
    EXPECT_LT(fitProfile(rings.profile, fo).a, 0.85 * 0.20);
    o.channel = "no.such";
    EXPECT_THROW(profileFromImage(file.path(), o), InputError);
}

TEST(ImageProfile, RadialFaceOfWavyGrainGivesTheSlopeFromTheDiveAngle) {
    // Through the pith θ̂·n = ±1 and ŷ·n = 0, so G = −tan α / (θ̂·n) exactly; α is the mean of 4
    // samples ±¼ px (±0.125 mm) about the row centre, which shrinks the sinusoid by
    // 1 − cos(2π·0.125/20) = 7.7e-4 of A = 1.2e-4, and dive.V is stored as a float (1e-7): every
    // row within 1e-3 (the brief's bound) with a wide margin.
    PlaneRequest q;
    q.preset = "radial";
    q.azimuthDeg = 30;
    q.widthMm = 60;
    q.heightMm = 40;
    q.widthPx = 120;  // 0.5 mm pixels
    test::TempPath file("radial.exr");
    const SlicePlane plane = writeSlice(test::kWavyLog, q, file.path());
    const FaceProfile f = profileFromImage(file.path(), {});
    EXPECT_EQ(f.method, "dive.V");
    EXPECT_EQ(f.face, "radial");
    ASSERT_EQ(f.profile.points.size(), size_t(plane.heightPx));
    for (const ProfilePoint& p : f.profile.points) {
        EXPECT_NEAR(p.value, 0.15 * std::sin(kTwoPi * p.yMm / 20 + 0.4), 1e-3) << "y " << p.yMm;
        EXPECT_EQ(p.weight, plane.widthPx - 6) << "every pixel but the 6 within 3 px of the pith";
    }
    // The rows' y: the log frame's (the face centred at the log's mid-height, 100 mm).
    EXPECT_NEAR(f.profile.points.front().yMm, 80.25, 1e-9);
    EXPECT_NEAR(f.profile.points.back().yMm, 119.75, 1e-9);

    // A custom plane through the pith is radial too, whatever its name; bands of 2 rows.
    PlaneRequest custom;
    custom.origin = Vec3d{0, 60, 0};
    custom.normal = Vec3d{0, 0, -1};
    custom.widthMm = 40;
    custom.heightMm = 20;
    custom.widthPx = 80;
    test::TempPath customFile("custom.exr");
    writeSlice(test::kWavyLog, custom, customFile.path());
    FaceImageOptions o;
    o.rowBandPx = 2;
    const FaceProfile c = profileFromImage(customFile.path(), o);
    EXPECT_EQ(c.method, "dive.V");
    EXPECT_EQ(c.face, "custom");
    ASSERT_EQ(c.profile.points.size(), size_t(20));
    for (const ProfilePoint& p : c.profile.points) {
        // The band's mean of G over rows ±0.125 mm about its y: within 2e-4 of G(y).
        EXPECT_NEAR(p.value, 0.15 * std::sin(kTwoPi * p.yMm / 20 + 0.4), 1e-3) << "y " << p.yMm;
    }
}

TEST(ImageProfile, BadInputIsAnInputError) {
    test::TempPath png("plain.png");
    writeStripes(png.path(), 64, 64, 90, 0.1, 8, 0, 1);
    auto message = [](const std::string& path, const FaceImageOptions& o) -> std::string {
        try {
            profileFromImage(path, o);
        } catch (const InputError& e) {
            return e.what();
        }
        return "no error";
    };
    EXPECT_NE(message(png.path(), {}).find("FaceImageOptions::pixelMm"), std::string::npos)
        << "a PNG needs its pixel size";
    FaceImageOptions radial;
    radial.pixelMm = 0.1;
    radial.face = "radial";
    EXPECT_NE(message(png.path(), radial).find("dive.V"), std::string::npos) << "a radial PNG cannot be measured";
    FaceImageOptions o;
    o.pixelMm = 0.1;
    EXPECT_NE(message("/tmp/face.tif", o).find(".png or .exr"), std::string::npos);
    EXPECT_NE(message("/tmp/no_such_face.png", o), "no error");
    o.axis = "sideways";
    EXPECT_NE(message(png.path(), o).find("FaceImageOptions::axis"), std::string::npos);
    o.axis.reset();
    o.face = "bark";
    EXPECT_NE(message(png.path(), o).find("FaceImageOptions::face"), std::string::npos);
    o.face.reset();
    o.pixelMm = -1;
    EXPECT_NE(message(png.path(), o).find("FaceImageOptions::pixelMm"), std::string::npos);
    o.pixelMm = 0.1;
    o.rowBandPx = 0;
    EXPECT_NE(message(png.path(), o), "no error");
    o.rowBandPx = 1;
    o.smoothingPx = 1000.5;
    EXPECT_NE(message(png.path(), o).find("smoothing"), std::string::npos);
    o.smoothingPx = 3;
    // A flat image has no streaks to measure; one narrower than the 4-px margins has no pixel.
    test::TempPath flat("flat.png");
    const std::vector<uint8_t> grey(3 * 64 * 64, 128);
    writePng(flat.path(), 64, 64, grey.data());
    EXPECT_NE(message(flat.path(), o).find("no usable band"), std::string::npos);
    test::TempPath narrow("narrow.png");
    writeStripes(narrow.path(), 8, 64, 90, 0.1, 8, 0, 1);
    EXPECT_NE(message(narrow.path(), o).find("no usable band"), std::string::npos);

    // A radial EXR without dive.V, and an end face.
    const LogConfig c = test::config(test::kWavyLog);
    const auto source = configSource(c, "test", WoodField::logBounds(Rings(c.rings, c.seed), c), 0.5);
    SliceOptions s;
    PlaneRequest q;
    q.preset = "radial";
    q.widthMm = 20;
    q.heightMm = 10;
    q.widthPx = 40;
    s.plane = makePlane(q, source->bounds());
    s.channels = {SliceChannel::of(attribute("reflectance"))};
    test::TempPath exr("radial_no_dive.exr");
    writeExr(exr.path(), slice(*source, s).image, sliceAttributes(*source, s));
    EXPECT_NE(message(exr.path(), {}).find("dive.V"), std::string::npos);
    q.preset = "end";
    s.plane = makePlane(q, source->bounds());
    test::TempPath end("end.exr");
    writeExr(end.path(), slice(*source, s).image, sliceAttributes(*source, s));
    EXPECT_NE(message(end.path(), {}).find("end face"), std::string::npos);
}

}  // namespace
}  // namespace xylo
