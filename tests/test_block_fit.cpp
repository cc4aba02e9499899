// The block fit on synthetic blocks: faces rendered from a known log with a [block], ring maps
// drawn where the growth time crosses a year, the fit asked to recover the pith and the rings,
// and cuts through the block that no face shows compared with the truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "xylo/block/block_fit.h"
#include "xylo/block/block_score.h"
#include "xylo/config/load.h"
#include "xylo/field/wood_field.h"
#include "xylo/config/attributes.h"
#include "xylo/block/ring_detect.h"
#include "xylo/image/filter.h"
#include "xylo/image/png.h"

using namespace xylo;

namespace {

/// A log of even 3 mm rings holding a 40 mm cube whose centre lies `distanceMm` from the pith,
/// its axes turned about the pith by `turnDeg` and its y axis tilted by `tiltDeg` toward its x.
LogConfig truthLog(double distanceMm, double tiltDeg, double jitter) {
    std::string text = "xylo = 1\nseed = 7\n[log]\nlength_mm = 400\n[rings]\nyears = 80\nwidth_mm = 3\n"
                       "width_jitter = " + std::to_string(jitter) + "\nlatewood_fraction = 0.3\n"
                       "[color]\nearlywood_rgb = [0.6, 0.45, 0.3]\nlatewood_rgb = [0.35, 0.22, 0.12]\nheartwood_rgb = [1, 1, 1]\n";
    LogConfig c = parseConfig(text, "truth").config;
    const double t = tiltDeg * kPi / 180;
    Placement p;  // block → log: the block's y tilted toward its x by t, its centre at (d, 200, 0)
    p.r[0][0] = std::cos(t), p.r[0][1] = -std::sin(t), p.r[0][2] = 0;
    p.r[1][0] = std::sin(t), p.r[1][1] = std::cos(t), p.r[1][2] = 0;
    p.r[2][0] = 0, p.r[2][1] = 0, p.r[2][2] = 1;
    p.tMm = {distanceMm, 200, 0};
    c.block.sizeMm = std::array<double, 3>{40, 40, 40};
    c.block.placement = p.matrix();
    return c;
}

/// A photo's imperfections: a Gaussian blur of `blurPx` and Gaussian noise of `noise` (of the
/// 8-bit range) on each channel, seeded.
struct Camera {
    double blurPx = 0, noise = 0;
    uint32_t seed = 1;
};

/// The faces of the truth's block: the colour as the photo (through the camera), the ring
/// boundaries as a map (white within a pixel and a half of a year's crossing, fading over two
/// more), or no map.
std::vector<BlockFace> facesOf(const LogConfig& truth, int px, const Camera& camera = {}, bool maps = true) {
    std::vector<BlockFace> faces;
    for (char name : std::string("ABCDEF")) {
        BlockFace f;
        f.name = name;
        f.width = f.height = px;
        const FaceRender r = renderFace(truth, f);
        const std::vector<uint8_t> edge = modelBoundaries(r);
        const std::vector<double> d2 = distanceSquared(edge, px, px);
        f.rgb.resize(static_cast<size_t>(px) * px * 3);
        f.rings.resize(static_cast<size_t>(px) * px);
        std::vector<float> cr(f.rings.size()), cg(f.rings.size()), cb(f.rings.size());
        for (size_t i = 0; i < f.rings.size(); ++i) {
            f.rings[i] = static_cast<float>(std::exp(-d2[i] / (2 * 1.5 * 1.5)));
            cr[i] = static_cast<float>(r.color[i].x), cg[i] = static_cast<float>(r.color[i].y), cb[i] = static_cast<float>(r.color[i].z);
        }
        f.rgb = toSrgb8(cr.data(), cg.data(), cb.data(), px, px);
        if (camera.blurPx > 0 || camera.noise > 0) {
            std::mt19937 rng(camera.seed + static_cast<uint32_t>(name));
            std::normal_distribution<double> noise(0, camera.noise);
            for (int ch = 0; ch < 3; ++ch) {
                std::vector<float> plane(static_cast<size_t>(px) * px);
                for (size_t i = 0; i < plane.size(); ++i) plane[i] = f.rgb[3 * i + ch];
                plane = gaussianBlur(plane, px, px, camera.blurPx);
                for (size_t i = 0; i < plane.size(); ++i)
                    f.rgb[3 * i + ch] = static_cast<uint8_t>(std::clamp(std::lround(plane[i] + noise(rng)), 0L, 255L));
            }
        }
        if (!maps) f.rings.clear();
        f.photoPath = std::string("synthetic ") + name;
        faces.push_back(std::move(f));
    }
    return faces;
}

}  // namespace

namespace {

/// The truth's pith in the block's frame: where it crosses y = 0, and its direction.
void truthPith(const LogConfig& truth, Vec3d& point, Vec3d& dir) {
    const Placement p = *blockPlacement(truth);
    dir = p.dirToPart({0, 1, 0});
    const Vec3d a = p.toPart({0, 0, 0});
    point = a - dir * (a.y / dir.y);
}

/// Growth time at block points of a config.
std::vector<double> agesAt(const LogConfig& c, const std::vector<Vec3d>& block) {
    const Placement p = *blockPlacement(c);
    std::vector<Vec3d> log(block.size());
    for (size_t i = 0; i < block.size(); ++i) log[i] = p.toLog(block[i]);
    const WoodField field(c);
    std::vector<float> age(block.size());
    std::vector<uint8_t> inside(block.size());
    FieldOutputs o;
    o.inside = inside.data();
    o.add(*findAttribute("age"), age.data());
    field.sample(log.data(), nullptr, log.size(), o);
    return {age.begin(), age.end()};
}

/// The RMS, in rings, of the growth-time difference on planes through the block that are none
/// of its faces (the whole-year offset between the logs' ring counts removed).
double interiorRingRms(const LogConfig& truth, const LogConfig& fit) {
    std::vector<Vec3d> pts;
    const Vec3d normals[3] = {normalize(Vec3d{1, 1, 1}), normalize(Vec3d{0.3, 1, -0.2}), normalize(Vec3d{1, 0.1, 0.4})};
    for (const Vec3d& n : normals) {
        const Vec3d u = normalize(cross(n, std::fabs(n.y) < 0.9 ? Vec3d{0, 1, 0} : Vec3d{1, 0, 0})), v = cross(n, u);
        for (int i = -40; i <= 40; ++i)
            for (int j = -40; j <= 40; ++j) {
                const Vec3d q = n * 3.0 + u * (0.45 * i) + v * (0.45 * j);
                if (std::fabs(q.x) < 19 && std::fabs(q.y) < 19 && std::fabs(q.z) < 19) pts.push_back(q);
            }
    }
    const std::vector<double> a = agesAt(truth, pts), b = agesAt(fit, pts);
    std::vector<double> d(a.size());
    for (size_t i = 0; i < a.size(); ++i) d[i] = b[i] - a[i];
    std::vector<double> sorted = d;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double offset = std::round(sorted[sorted.size() / 2]);
    double ss = 0;
    for (double x : d) ss += (x - offset) * (x - offset);
    return std::sqrt(ss / d.size());
}

}  // namespace

// Tolerances: the pith's place within 3 % of its distance from the block (a 40 mm block sees
// an arc of 30° of rings 80 mm out: the curvature fixes the distance to a few per cent when
// the boundaries are placed to a pixel, 0.16 mm; measured 2.4 %); its direction within 1°; the
// rings on planes inside the block no face shows within 0.05 ring RMS (the criterion;
// measured 0.025); each face's ring boundaries within 0.15 ring RMS (measured 0.01–0.13: face E,
// which the rings meet at a glancing angle, the worst).
TEST(BlockFit, AnOffPithBlockGivesBackItsPithAndRings) {
    const LogConfig truth = truthLog(80, 0, 0.2);
    const std::vector<BlockFace> faces = facesOf(truth, 256);
    BlockFitOptions o;
    o.sizeMm = {40, 40, 40};
    const BlockFit fit = fitBlock(faces, o);
    Vec3d point, dir;
    truthPith(truth, point, dir);
    EXPECT_NEAR(fit.rings.pithPoint.x, point.x, 0.03 * 80) << "pith x";
    EXPECT_NEAR(fit.rings.pithPoint.z, point.z, 0.03 * 80) << "pith z";
    EXPECT_LT(std::acos(std::min(1.0, dot(fit.rings.pithDir, dir))) * 180 / kPi, 1.0) << "pith direction";
    for (const FaceScore& s : fit.scores) EXPECT_LT(s.rmsRings, 0.15) << s.face;
    EXPECT_LT(interiorRingRms(truth, fit.config), 0.05);
}

// A pith tilted 6° in the block: found from the two end faces' meeting points, then solved.
TEST(BlockFit, ATiltedPithIsFoundTilted) {
    const LogConfig truth = truthLog(60, 6, 0.1);
    const std::vector<BlockFace> faces = facesOf(truth, 192);
    BlockFitOptions o;
    o.sizeMm = {40, 40, 40};
    const BlockFit fit = fitBlock(faces, o);
    Vec3d point, dir;
    truthPith(truth, point, dir);
    EXPECT_NEAR(fit.rings.pithPoint.x, point.x, 0.03 * 60);
    EXPECT_NEAR(fit.rings.pithPoint.z, point.z, 0.03 * 60);
    EXPECT_LT(std::acos(std::min(1.0, dot(fit.rings.pithDir, dir))) * 180 / kPi, 1.0);
    EXPECT_LT(interiorRingRms(truth, fit.config), 0.05);
}

TEST(BlockFit, LeftOutFaceIsPredicted) {
    // Fit five faces; the sixth (A, long grain) is scored as a prediction.
    const LogConfig truth = truthLog(70, 0, 0.15);
    const std::vector<BlockFace> faces = facesOf(truth, 192);
    BlockFitOptions o;
    o.sizeMm = {40, 40, 40};
    o.fitFaces = "BCDEF";
    const BlockFit fit = fitBlock(faces, o);
    const auto a = std::find_if(fit.scores.begin(), fit.scores.end(), [](const FaceScore& s) { return s.face == 'A'; });
    ASSERT_NE(a, fit.scores.end());
    EXPECT_FALSE(a->fitted);
    EXPECT_LT(a->rmsRings, 0.15);
    // The null model (even rings, pith along y) predicts the jittered rings worse.
    const BlockFit null = fitBlockNull(faces, o);
    const auto na = std::find_if(null.scores.begin(), null.scores.end(), [](const FaceScore& s) { return s.face == 'A'; });
    EXPECT_GT(na->rmsRings, a->rmsRings);
}

// Without ring maps (a user's photos), blurred and noisy: the rings found in the photos give
// the pith and the rings. Tolerances as for the maps' test above (pith 3 %, direction 1°, the
// block's inside 0.05 ring RMS; measured 0.5 %, 0.02°, 0.032): the lines found are the latewood
// bands' middles, about 0.15 of a ring inside the boundaries, and the colours' phase must bring
// them back to within a few hundredths of a ring for the inside to hold.
TEST(BlockFit, RingsFoundInBlurredNoisyPhotosGiveThePithAndRings) {
    const LogConfig truth = truthLog(80, 0, 0.2);
    Camera camera;
    camera.blurPx = 1.2;
    camera.noise = 6;
    const std::vector<BlockFace> faces = facesOf(truth, 256, camera, false);
    BlockFitOptions o;
    o.sizeMm = {40, 40, 40};
    const BlockFit fit = fitBlock(faces, o);  // Auto: no maps, so the photos' lines
    Vec3d point, dir;
    truthPith(truth, point, dir);
    EXPECT_NEAR(fit.rings.pithPoint.x, point.x, 0.03 * 80) << "pith x";
    EXPECT_NEAR(fit.rings.pithPoint.z, point.z, 0.03 * 80) << "pith z";
    EXPECT_LT(std::acos(std::min(1.0, dot(fit.rings.pithDir, dir))) * 180 / kPi, 1.0) << "pith direction";
    EXPECT_NEAR(fit.rings.meanWidthMm(), 3.0, 0.15) << "mean ring width";
    const double inside = interiorRingRms(truth, fit.config);
    EXPECT_LT(inside, 0.05);
    // The colours: the truth's within 0.06 (linear RGB; measured 0.037 at most): the blur of
    // 1.2 px over latewood bands 6 px wide mixes earlywood into their edges, which the
    // regression takes partly as a paler latewood and partly as a wider one (0.35 for 0.3).
    for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(fit.config.color.earlywoodRgb[ch], truth.color.earlywoodRgb[ch], 0.06) << ch;
        EXPECT_NEAR(fit.config.color.latewoodRgb[ch], truth.color.latewoodRgb[ch], 0.06) << ch;
    }
}

// The lines found on one face lie in the truth's latewood bands: each found pixel's growth time
// within 0.1 of a ring of the band's middle (phase 0.85: latewood from 0.7 to the boundary; a
// face cut nearly along the rings stretches a band over tens of pixels, so the tolerance is in
// rings, not pixels), and most of the bands' middle lines have a line found within 8 pixels.
TEST(RingLines, TheLinesFoundAreTheLatewoodBands) {
    const LogConfig truth = truthLog(80, 0, 0.2);
    Camera camera;
    camera.blurPx = 1.2;
    camera.noise = 6;
    for (const BlockFace& face : facesOf(truth, 256, camera, false)) {
        const RingLines lines = findRingLines(face);
        FaceRender r = renderFace(truth, face);
        for (double& a : r.age) a += 0.15;  // whole where the truth's bands have their middle
        const std::vector<uint8_t> middles = modelBoundaries(r);
        std::vector<uint8_t> found(lines.map.size());
        for (size_t i = 0; i < found.size(); ++i) found[i] = lines.map[i] > 0.99f;
        const std::vector<double> toFound = distanceSquared(found, face.width, face.height);
        double off = 0, missed = 0, n = 0, m = 0;
        for (size_t i = 0; i < found.size(); ++i) {
            if (found[i]) off += std::fabs(r.age[i] - std::round(r.age[i])) > 0.1, ++n;
            if (middles[i]) missed += toFound[i] > 8 * 8, ++m;
        }
        ASSERT_GT(n, 0) << face.name;
        EXPECT_LT(off / n, 0.05) << face.name << ": found pixels off the bands";
        EXPECT_LT(missed / m, 0.15) << face.name << ": band pixels with no line found";
    }
}

// Deformed layers (rings.deformation_*: every ring waved alike across θ, by up to 1.2 mm, the
// wave weaker up the block's height): the fit's own deformation brings the block's inside within
// 0.05 ring RMS of the truth (measured 0.033), where concentric layers about the best pith cannot
// (0.061: the pith goes 19 % too far to mimic the wave's mean curvature). The pith is then held:
// what the faces say of the wave it keeps.
TEST(BlockFit, DeformedLayersAreFitted) {
    LogConfig truth = truthLog(80, 0, 0.1);
    truth.rings.deformationColumns = 7;
    truth.rings.deformationMm = {0.0, 1.2, -0.9, 1.0, -0.8, 0.9, 0.0,  //
                                 0.0, 0.6, -0.4, 0.5, -0.4, 0.4, 0.0};
    truth.rings.deformationThetaDeg = {-20, 20};
    truth.rings.deformationYMm = {180, 220};
    const std::vector<BlockFace> faces = facesOf(truth, 256);
    BlockFitOptions o;
    o.sizeMm = {40, 40, 40};
    o.deformLayers = false;
    const BlockFit plain = fitBlock(faces, o);
    o.deformLayers = true;
    const BlockFit fit = fitBlock(faces, o);
    const double plainInside = interiorRingRms(truth, plain.config), inside = interiorRingRms(truth, fit.config);
    Vec3d point, dir;
    truthPith(truth, point, dir);
    // The rings' mean width within 3 % (measured 0.1 %) and the pith's direction within 1°; its
    // distance only within 25 % (measured 19 %): over the block's 28° of arc the wave's mean
    // curvature and the pith's distance are one thing to the faces, and the pith is held
    // where the concentric fit put it.
    EXPECT_NEAR(fit.rings.meanWidthMm(), 3.0, 0.03 * 3.0);
    EXPECT_LT(std::acos(std::min(1.0, dot(fit.rings.pithDir, dir))) * 180 / kPi, 1.0);
    EXPECT_NEAR(std::hypot(fit.rings.pithPoint.x, fit.rings.pithPoint.z), std::hypot(point.x, point.z), 0.25 * 80);
    EXPECT_TRUE(fit.config.rings.deformed());
    EXPECT_LT(inside, 0.05);
    EXPECT_LT(inside, 0.7 * plainInside);
}

TEST(BlockFit, BadInputIsRefusedWithTheReason) {
    const LogConfig truth = truthLog(80, 0, 0);
    std::vector<BlockFace> faces = facesOf(truth, 64);
    BlockFitOptions o;
    o.sizeMm = {40, 80, 40};  // A's photo is square; the size makes it 1:2
    EXPECT_THROW(fitBlock(faces, o), InputError);
    o.sizeMm = {40, 40, 40};
    for (BlockFace& f : faces) f.rings.clear();
    o.rings = BlockRings::Maps;  // maps only, and none given
    try {
        fitBlock(faces, o);
        ADD_FAILURE() << "no ring maps: expected a refusal";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("ring lines"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("faces with ring maps: none"), std::string::npos) << e.what();
    }
    // Photos that show no rings at all (one flat colour): nothing to find, refused the same way.
    o.rings = BlockRings::Detect;
    for (BlockFace& f : faces) std::fill(f.rgb.begin(), f.rgb.end(), uint8_t(128));
    EXPECT_THROW(fitBlock(faces, o), InputError);
}

TEST(BlockFaces, TheFacesAreSeenFromOutsideAsTheDatasetDrawsThem) {
    // The image's top-left corner is the block corner the face's table gives.
    const Vec3d size{40, 60, 20};
    struct Case {
        char face;
        Vec3d topLeft;
    };
    for (const Case& c : {Case{'A', {-20, 30, 10}}, Case{'B', {-20, 30, -10}}, Case{'C', {-20, 30, -10}},
                          Case{'D', {-20, -30, 10}}, Case{'E', {20, 30, 10}}, Case{'F', {20, 30, -10}}}) {
        const SlicePlane p = blockFacePlane(c.face, size, 100);
        const Vec3d q = p.at(0, 0);
        EXPECT_NEAR(q.x, c.topLeft.x, 1e-9) << c.face;
        EXPECT_NEAR(q.y, c.topLeft.y, 1e-9) << c.face;
        EXPECT_NEAR(q.z, c.topLeft.z, 1e-9) << c.face;
    }
    EXPECT_THROW(blockFacePlane('G', size, 100), InputError);
}

