// The field: end-face attributes are carried unchanged along the fibre (docs/model.md eq. 20),
// and the lattice evaluation agrees with the point evaluation.
#include <gtest/gtest.h>

#include "test_util.h"
#include "xylo/config/load.h"
#include "xylo/field/wood_field.h"
#include "xylo/model/layer_shift.h"

namespace xylo {
namespace {

/// Follows the fibre from p for `distance` mm (RK4, step h), returning the end point.
Vec3d traceFibre(const WoodField& f, Vec3d p, double distance, double h) {
    for (double s = 0; s < distance; s += h) {
        const Vec3d k1 = f.sample(p).fiber;
        const Vec3d k2 = f.sample(p + k1 * (h / 2)).fiber;
        const Vec3d k3 = f.sample(p + k2 * (h / 2)).fiber;
        const Vec3d k4 = f.sample(p + k3 * h).fiber;
        p += (k1 + k2 * 2 + k3 * 2 + k4) * (h / 6);
    }
    return p;
}

TEST(Field, EndFaceAttributesAreConstantAlongTheFibre) {
    const WoodField field(test::everyEffect());
    test::PointSampler ps(31);
    int checked = 0, vesselHits = 0, moved = 0;
    for (int i = 0; i < 300; ++i) {
        const Vec3d p = ps.inCylinder(3, 60, 10, 200);
        const WoodSample a = field.sample(p);
        ASSERT_TRUE(a.inside);
        // 40 mm up the fibre in 0.25 mm RK4 steps: the local truncation error is O(h⁵·κ⁴) per
        // step; t and θ0 must stay constant to 1e-7 (years, radians).
        const Vec3d q = traceFibre(field, p, 40.0, 0.25);
        const WoodSample b = field.sample(q);
        ASSERT_TRUE(b.inside);
        EXPECT_NEAR(b.ageYears, a.ageYears, 1e-7);
        EXPECT_NEAR(wrapPi(b.theta0Rad - a.theta0Rad), 0.0, 1e-7);
        // Every end-face attribute is a function of (t, θ0) alone: equal to float precision.
        EXPECT_NEAR(b.reflectance, a.reflectance, 1e-6) << "at " << p.x << "," << p.y << "," << p.z;
        EXPECT_NEAR(b.fiberShift, a.fiberShift, 1e-12);
        EXPECT_EQ(b.vessel, a.vessel);
        EXPECT_NEAR(b.densityGcm3, a.densityGcm3, 1e-6);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.color[k], a.color[k], 1e-6);
        // The point really moved, across the tree axis too: the test is not a no-op.
        EXPECT_GT(q.y - p.y, 35.0);  // slopes up to ~0.3: cos(atan 0.3) · 40 > 38
        moved += std::hypot(q.x - p.x, q.z - p.z) > 0.5;
        vesselHits += a.vessel > 0;
        ++checked;
    }
    EXPECT_EQ(checked, 300);
    EXPECT_GT(moved, 200) << "most fibres lean by more than 0.5 mm over 40 mm";
    EXPECT_GT(vesselHits, 0) << "some traced points lie in vessels";
}

TEST(Field, FiniteFibresAndRaysEndAlongTheTreeAxis) {
    // Beyond the paper: fibre cells end every length_mm (staggered), rays have a height. Both
    // are bounded along y, so over 10 cm of fibre some points must change.
    const std::string text = std::string(test::kEveryEffect) +
                             "[rays]\ndensity_per_mm2 = 2\nwidth_mm = 0.3\nheight_mm = 3\nlength_years = 10\n";
    LogConfig c = test::config(text);
    c.fiber.lengthMm = 2.0;
    const WoodField field(c);
    test::PointSampler ps(32);
    int shiftChanged = 0, rayChanged = 0;
    for (int i = 0; i < 200; ++i) {
        const Vec3d p = ps.inCylinder(5, 60, 10, 150);
        const WoodSample a = field.sample(p);
        const WoodSample b = field.sample(traceFibre(field, p, 100.0, 1.0));
        shiftChanged += a.fiberShift != b.fiberShift;
        rayChanged += a.ray != b.ray;
    }
    EXPECT_GT(shiftChanged, 150);
    EXPECT_GT(rayChanged, 0);
}

TEST(Field, LatticeAgreesWithPointSamples) {
    LogConfig c = test::config(std::string(test::kEveryEffect) +
                               "[rays]\ndensity_per_mm2 = 1\nwidth_mm = 0.3\nheight_mm = 3\nlength_years = 10\n");
    const double voxel = 0.4;
    const WoodField field(c, std::nullopt, voxel);
    Lattice lat;
    lat.origin = {20.2, 50.0, -7.6};
    lat.step[0] = {voxel, 0, 0};
    lat.step[1] = {0, voxel, 0};
    lat.step[2] = {0, 0, voxel};
    lat.count[0] = 11;  // not a multiple of the block size
    lat.count[1] = 9;
    lat.count[2] = 13;
    lat.stride[0] = 9 * 13;
    lat.stride[1] = 13;
    lat.stride[2] = 1;
    const size_t n = 11 * 9 * 13;
    std::vector<float> age(n), refl(n), dens(n), vess(n), ray(n), color(3 * n), fiber(3 * n);
    std::vector<uint8_t> inside(n);
    FieldOutputs out;
    out.inside = inside.data();
    out.add(attribute("age"), age.data()).add(attribute("reflectance"), refl.data());
    out.add(attribute("density"), dens.data()).add(attribute("vessel"), vess.data()).add(attribute("ray"), ray.data());
    out.add(attribute("color"), color.data()).add(attribute("fiber"), fiber.data());
    field.sample(lat, Footprint::voxel(voxel), out);
    int partial = 0;
    for (int i = 0; i < 11; ++i)
        for (int j = 0; j < 9; ++j)
            for (int k = 0; k < 13; ++k) {
                const size_t o = i * lat.stride[0] + j * lat.stride[1] + k * lat.stride[2];
                const Vec3d p = lat.origin + lat.step[0] * i + lat.step[1] * j + lat.step[2] * k;
                const WoodSample s = field.sample(p, Footprint::voxel(voxel));
                ASSERT_EQ(inside[o], s.inside ? 1 : 0);
                EXPECT_EQ(age[o], static_cast<float>(s.ageYears));
                EXPECT_EQ(refl[o], static_cast<float>(s.reflectance));
                EXPECT_EQ(vess[o], static_cast<float>(s.vessel));
                EXPECT_EQ(ray[o], static_cast<float>(s.ray));
                EXPECT_EQ(fiber[3 * o + 1], static_cast<float>(s.fiber.y));
                partial += vess[o] > 0 && vess[o] < 1;
            }
    EXPECT_GT(partial, 0) << "the footprint anti-aliases some vessel edges";
}

TEST(Field, ALatticeAroundThePithAgreesWithPointSamples) {
    // A block around the pith spans every θ0, so some of its points and rays lie on either side
    // of the angle half a turn from the block's reference: their difference is wrapped.
    LogConfig c = test::config(std::string(test::kEveryEffect) +
                               "[rays]\ndensity_per_mm2 = 3\nwidth_mm = 0.3\nheight_mm = 3\nlength_years = 10\n");
    const double voxel = 0.25;
    const WoodField field(c, std::nullopt, voxel);
    Lattice lat;
    lat.origin = {-1.9, 40.0, -2.1};
    for (int k = 0; k < 3; ++k) lat.step[k] = Vec3d{voxel * (k == 0), voxel * (k == 1), voxel * (k == 2)};
    lat.count[0] = lat.count[1] = lat.count[2] = 16;
    lat.stride[0] = 256, lat.stride[1] = 16, lat.stride[2] = 1;
    std::vector<float> ray(4096);
    FieldOutputs out;
    out.add(attribute("ray"), ray.data());
    field.sample(lat, Footprint::voxel(voxel), out);
    int some = 0;
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j)
            for (int k = 0; k < 16; ++k) {
                const WoodSample s = field.sample(lat.point(i, j, k), Footprint::voxel(voxel));
                ASSERT_EQ(ray[i * 256 + j * 16 + k], static_cast<float>(s.ray)) << i << " " << j << " " << k;
                some += s.ray > 0;
            }
    EXPECT_GT(some, 100);
}

/// Every attribute of the table into its own array of `n` points, and inside.
struct AllOutputs {
    std::vector<std::vector<float>> values;
    std::vector<uint8_t> inside;
    FieldOutputs out;
    explicit AllOutputs(size_t n) : inside(n) {
        out.inside = inside.data();
        for (const Attribute& a : attributeTable()) {
            values.emplace_back(n * a.components(), -1.0f);  // -1: not written
            out.add(a, values.back().data());
        }
    }
    /// The value at point i equals the field's point sample s, bit for bit (as store rounds it).
    void expectEqual(size_t i, const WoodSample& s) const {
        ASSERT_EQ(inside[i], s.inside ? 1 : 0) << "point " << i;
        size_t k = 0;
        for (const Attribute& a : attributeTable()) {
            float expected[3] = {0, 0, 0};
            if (s.inside) a.value(s, expected);
            for (int c = 0; c < a.components(); ++c)
                ASSERT_EQ(values[k][a.components() * i + c], expected[c]) << a.name << " at point " << i;
            ++k;
        }
    }
};

TEST(Field, PointListAgreesWithPointSamples) {
    // Points scattered through the log (and a few outside it), each with its own footprint: none,
    // a voxel of the log frame, a voxel turned in the log, a pixel of a tilted plane.
    LogConfig c = test::config(std::string(test::kEveryEffect) +
                               "[rays]\ndensity_per_mm2 = 1\nwidth_mm = 0.3\nheight_mm = 3\nlength_years = 10\n");
    const WoodField field(c, std::nullopt, 0.3);
    test::PointSampler ps(77);
    std::vector<Vec3d> points;
    std::vector<Footprint> footprints;
    const Vec3d turned[3] = {normalize(Vec3d{1, 1, 0}) * 0.3, normalize(Vec3d{-1, 1, 1}) * 0.3,
                             normalize(Vec3d{1, -1, 2}) * 0.3};
    for (int i = 0; i < 700; ++i) {
        Vec3d p = ps.inCylinder(0, 80, -5, 310);
        // Runs of points on one column along the tree axis (they share it), and some repeats.
        if (i % 7 == 3) p = Vec3d{points.back().x, points.back().y + 0.17, points.back().z};
        if (i % 50 == 10) p = points.back();
        points.push_back(p);
        switch (i % 4) {
            case 0: footprints.push_back(Footprint{}); break;
            case 1: footprints.push_back(Footprint::voxel(0.3)); break;
            case 2: footprints.push_back(Footprint::voxel(turned[0], turned[1], turned[2])); break;
            default: footprints.push_back(Footprint{{turned[0] * 0.5, turned[2] * 0.5, Vec3d{}}}); break;
        }
    }
    AllOutputs all(points.size());
    field.sample(points.data(), footprints.data(), points.size(), all.out);
    int insideCount = 0, partial = 0;
    for (size_t i = 0; i < points.size(); ++i) {
        const WoodSample s = field.sample(points[i], footprints[i]);
        all.expectEqual(i, s);
        insideCount += s.inside;
        partial += s.vessel > 0 && s.vessel < 1;
    }
    EXPECT_GT(insideCount, 500);
    EXPECT_LT(insideCount, 700) << "some points lie outside the log";
    EXPECT_GT(partial, 0) << "some footprints straddle a vessel's edge";
    // Without footprints every point is a point sample.
    AllOutputs bare(points.size());
    field.sample(points.data(), nullptr, points.size(), bare.out);
    for (size_t i = 0; i < points.size(); i += 5) bare.expectEqual(i, field.sample(points[i]));
}

TEST(Field, PointListOfALatticeGivesTheLattice) {
    // A lattice's points as a list, in the lattice's order (columns along the tree axis
    // innermost) and in another: the same values as the lattice, whatever the order.
    LogConfig c = test::config(std::string(test::kEveryEffect) +
                               "[rays]\ndensity_per_mm2 = 1\nwidth_mm = 0.3\nheight_mm = 3\nlength_years = 10\n");
    const double voxel = 0.4;
    const WoodField field(c, std::nullopt, voxel);
    Lattice lat;
    lat.origin = {20.2, 50.0, -7.6};
    lat.step[0] = {voxel, 0, 0};
    lat.step[1] = {0, voxel, 0};
    lat.step[2] = {0, 0, voxel};
    lat.count[0] = 13, lat.count[1] = 11, lat.count[2] = 9;
    lat.stride[0] = 11 * 9, lat.stride[1] = 9, lat.stride[2] = 1;
    const size_t n = 13 * 11 * 9;
    AllOutputs fromLattice(n);
    field.sample(lat, Footprint::voxel(voxel), fromLattice.out);
    for (int order = 0; order < 2; ++order) {
        std::vector<Vec3d> points(n);
        std::vector<size_t> index(n);
        size_t k = 0;
        for (int i = 0; i < 13; ++i)
            for (int a = 0; a < 11 * 9; ++a) {
                // order 0: y innermost (the lattice's columns); 1: z innermost.
                const int j = order == 0 ? a % 11 : a / 9, kk = order == 0 ? a / 11 : a % 9;
                index[k] = i * lat.stride[0] + j * lat.stride[1] + kk * lat.stride[2];
                points[k++] = lat.point(i, j, kk);
            }
        const std::vector<Footprint> fps(n, Footprint::voxel(voxel));
        AllOutputs fromList(n);
        field.sample(points.data(), fps.data(), n, fromList.out);
        for (size_t q = 0; q < n; ++q) {
            ASSERT_EQ(fromList.inside[q], fromLattice.inside[index[q]]);
            for (size_t a = 0; a < fromList.values.size(); ++a) {
                const int comps = attributeTable()[a].components();
                for (int cc = 0; cc < comps; ++cc)
                    ASSERT_EQ(fromList.values[a][comps * q + cc], fromLattice.values[a][comps * index[q] + cc])
                        << attributeTable()[a].name << " at " << q << ", order " << order;
            }
        }
    }
}

TEST(Field, TwoFieldsOnOneThreadKeepTheirOwnValues) {
    // The per-thread scratch remembers fibre cells, grain terms and columns by position; a field
    // must never see another's (two logs of one config but their seeds: the same cells and
    // heights, other shifts and grain noise).
    LogConfig ca = test::everyEffect(), cb = ca;
    cb.seed = ca.seed + 1;
    const WoodField a(ca), b(cb);
    const Vec3d p{21.3, 140.2, -9.7};
    const WoodSample fresh = b.sample(p);
    const WoodSample other = a.sample(p);
    ASSERT_NE(other.fiberShift, fresh.fiberShift) << "the seeds give other shifts";
    const WoodSample again = b.sample(p);
    EXPECT_EQ(again.fiberShift, fresh.fiberShift);
    EXPECT_EQ(again.reflectance, fresh.reflectance);
    EXPECT_EQ(again.theta0Rad, fresh.theta0Rad);
    // Lattices at the same heights, one field after the other: each its own point samples.
    Lattice lat;
    lat.origin = {20.0, 100.0, -8.0};
    for (int k = 0; k < 3; ++k) lat.step[k] = Vec3d{0.3 * (k == 0), 0.3 * (k == 1), 0.3 * (k == 2)};
    lat.count[0] = lat.count[1] = lat.count[2] = 8;
    lat.stride[0] = 64, lat.stride[1] = 8, lat.stride[2] = 1;
    std::vector<float> refl(512), fiber(3 * 512);
    FieldOutputs out;
    out.add(attribute("reflectance"), refl.data()).add(attribute("fiber"), fiber.data());
    for (const WoodField* f : {&a, &b, &a}) {
        f->sample(lat, Footprint{}, out);
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j)
                for (int k = 0; k < 8; ++k) {
                    const WoodSample s = f->sample(lat.point(i, j, k));
                    ASSERT_EQ(refl[i * 64 + j * 8 + k], static_cast<float>(s.reflectance));
                    ASSERT_EQ(fiber[3 * (i * 64 + j * 8 + k)], static_cast<float>(s.fiber.x));
                }
    }
}

TEST(Field, OutsideTheLogIsOutside) {
    const WoodField field(test::everyEffect());
    EXPECT_FALSE(field.sample({0, -0.01, 0}).inside);
    EXPECT_FALSE(field.sample({0, 300.01, 0}).inside);
    EXPECT_TRUE(field.sample({0, 300, 0}).inside);
    EXPECT_FALSE(field.sample({field.maxRadius() + 0.01, 10, 0}).inside);
}

}  // namespace
}  // namespace xylo

namespace xylo {
namespace {

// Deformed layers (docs/model.md "Deformed layers"): the layer of time t passes through
// r = R(t, θ) − τy + D(θ, y), exactly (to the search's 1e-10 mm), and ∇t is the derivative of
// the growth time (central differences of ±1e-4 mm agree to 1e-5 of |∇t|: the differences'
// truncation error, ~h²·|∂³t|, is far below it).
TEST(Field, DeformedLayersAreWhereTheShiftPutsThem) {
    LogConfig c = parseConfig("xylo = 1\n[log]\nlength_mm = 300\n[rings]\nyears = 40\nwidth_mm = 3\n"
                              "taper_mm_per_m = 4\nfluctuation = 0.1\nfluctuation_years = 5\n"
                              "deformation_mm = [0, 1.5, -1.5, 1.5, 0, 0, 1.2, -1.2, 1.2, 0, 0, 0.8, -0.8, 0.8, 0]\n"
                              "deformation_columns = 5\ndeformation_theta_deg = [-20, 20]\n"
                              "deformation_y_mm = [100, 200]\n[grain]\nspiral = 0.05\n",
                              "deformed")
                      .config;
    const WoodField f(c);
    const Rings& rings = f.rings();
    const LayerShift shift(c.rings);
    ASSERT_TRUE(shift.on());
    for (double thetaDeg : {-25.0, -12.0, 0.0, 7.5, 19.0}) {
        for (double y : {90.0, 130.0, 160.0, 210.0}) {
            for (double t : {8.3, 20.0, 31.7}) {
                const double th = thetaDeg * kPi / 180;
                const double r = rings.radius(t, rings.angle(th)) - rings.taper() * y + shift.at(th, y).dMm;
                const Vec3d p{r * std::cos(th), y, r * std::sin(th)};
                const WoodSample s = f.sample(p);
                EXPECT_NEAR(s.ageYears, t, 1e-7) << thetaDeg << "° y " << y;
                const double h = 1e-4;
                Vec3d g;
                for (int k = 0; k < 3; ++k) {
                    Vec3d d{};
                    d[k] = h;
                    g[k] = (f.sample(p + d).ageYears - f.sample(p - d).ageYears) / (2 * h);
                }
                EXPECT_LT(length(g - s.gradAge), 1e-5 * length(g) + 1e-9) << thetaDeg << "° y " << y << " t " << t;
            }
        }
    }
    // Off, nothing moves: the same config without the deformation gives the layers of R alone.
    LogConfig flat = c;
    flat.rings.deformationMm.clear();
    const WoodField g(flat);
    const double th = 0.1, y = 150, t = 12;
    const double r = rings.radius(t, rings.angle(th)) - rings.taper() * y;
    EXPECT_NEAR(g.sample({r * std::cos(th), y, r * std::sin(th)}).ageYears, t, 1e-7);
}

}  // namespace
}  // namespace xylo
