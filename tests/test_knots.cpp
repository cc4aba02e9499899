// Knots, the branch geometry (issue 19, docs/knots.md): the axis follows its formula, a
// tangential cut through a rising branch is an ellipse of the cut's aspect, the life's states,
// and the index never misses a branch that holds a point.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "xylo/model/knots.h"

namespace xylo {
namespace {

BranchParams rising(double phiDeg) {
    BranchParams p;
    p.y0 = 100;
    p.e = std::tan(phiDeg * kPi / 180);
    p.radiusRate = 0.5;
    p.t0 = 0;
    p.tDeath = 20;
    p.tOver = 30;
    p.rEnd = 200;
    return p;
}

// y(r) = y0 + D √r + E r and θ(r) = θ0 + G ln(1 + r / 1 mm), point for point; the direction is
// the axis' derivative (central differences of 1e-4 mm: error ~1e-8, tolerance 1e-6).
TEST(Knots, AxisFollowsItsFormula) {
    BranchParams p = rising(20);
    p.d = 1.5;
    p.g = 0.3;
    p.theta0 = 1.1;
    const Branch b(p);
    for (const double r : {0.0, 0.5, 3.0, 17.0, 80.0, 200.0}) {
        const double th = p.theta0 + p.g * std::log(1 + r);
        const Vec3d a = b.axisPoint(r);
        EXPECT_NEAR(a.x, r * std::cos(th), 1e-12);
        EXPECT_NEAR(a.z, r * std::sin(th), 1e-12);
        EXPECT_NEAR(a.y, p.y0 + p.d * std::sqrt(r) + p.e * r, 1e-12);
        if (r < 1) continue;
        const double h = 1e-4;
        const Vec3d fd = normalize(b.axisPoint(r + h) - b.axisPoint(r - h));
        const Vec3d dir = b.axisDirection(r);
        EXPECT_NEAR(length(dir - fd), 0.0, 1e-6) << "r " << r;
    }
}

// A straight branch rising at φ, cut by the tangential plane x = 100 mm: the knot there is an
// ellipse with the horizontal semi-axis ρ and the vertical ρ / cos φ. Measured on a 0.02 mm grid
// of the plane (extent error ≤ 0.02 mm of 5–7 mm: 0.4 %); the plane is not the cylinder r = 100
// (r grows by z²/200 ≤ 0.125 mm across the knot, moving the axis by E·0.125 ≤ 0.125 mm at 45°,
// 1.8 % of the vertical semi-axis), so the aspect ratio is held to 3 %.
TEST(Knots, ATangentialCutIsAnEllipseOfTheCutsAspect) {
    for (const double phi : {0.0, 30.0, 45.0}) {
        SCOPED_TRACE(phi);
        const Branch b(rising(phi));
        const double t = 10, rho = b.radiusAt(t);  // 5 mm
        const double yc = b.axisY(100);
        double yLo = 1e9, yHi = -1e9, zLo = 1e9, zHi = -1e9;
        for (double dy = -10; dy <= 10; dy += 0.02)
            for (double z = -8; z <= 8; z += 0.02)
                if (b.at({100, yc + dy, z}, t) == KnotState::Live)
                    yLo = std::min(yLo, dy), yHi = std::max(yHi, dy), zLo = std::min(zLo, z), zHi = std::max(zHi, z);
        const double vertical = (yHi - yLo) / 2, horizontal = (zHi - zLo) / 2;
        EXPECT_NEAR(horizontal, rho, 0.01 * rho);
        EXPECT_NEAR(vertical / horizontal, 1 / std::cos(phi * kPi / 180), 0.03 / std::cos(phi * kPi / 180));
    }
}

// Live from its birth to its death (radius growing at its rate), dead to its overgrowth (the
// radius it died with), clear before and after.
TEST(Knots, LifeAndRadius) {
    const Branch b(rising(10));
    EXPECT_EQ(b.stateAt(-1), KnotState::Clear);
    EXPECT_EQ(b.stateAt(5), KnotState::Live);
    EXPECT_EQ(b.stateAt(25), KnotState::Dead);
    EXPECT_EQ(b.stateAt(31), KnotState::Clear);
    EXPECT_DOUBLE_EQ(b.radiusAt(5), 2.5);
    EXPECT_DOUBLE_EQ(b.radiusAt(20), 10);
    EXPECT_DOUBLE_EQ(b.radiusAt(25), 10);
    EXPECT_DOUBLE_EQ(b.radiusAt(31), 0);
    const Vec3d onAxis = b.axisPoint(50);
    EXPECT_EQ(b.at(onAxis, 25), KnotState::Dead);
    EXPECT_EQ(b.at(onAxis + Vec3d{0, 0, 0.6}, 1), KnotState::Clear);  // ρ(1) = 0.5 mm
    EXPECT_EQ(b.at(onAxis + Vec3d{0, 0, 0.4}, 1), KnotState::Live);
    EXPECT_EQ(b.at(b.axisPoint(200) + Vec3d{30, 0, 0}, 10), KnotState::Clear);  // beyond its end
    EXPECT_THROW(Branch(BranchParams{0, 0, 0, 0, 0, 1, 5, 4, 6, 10}), std::invalid_argument);
    EXPECT_THROW(Branch(BranchParams{0, NAN, 0, 0, 0, 1, 0, 4, 6, 10}), std::invalid_argument);
}

// 300 random branches along a 2 m log (rising, falling, twisting, steep near the pith); 50000
// points in or near their knots at their largest radius: every branch holding a point is among
// the index's candidates for its height, and the candidates are a small part of all branches.
TEST(Knots, TheIndexNeverMissesABranch) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Branch> all;
    for (int i = 0; i < 300; ++i) {
        BranchParams p;
        p.y0 = 2000 * u(rng);
        p.theta0 = 2 * kPi * u(rng);
        p.d = 4 * u(rng) - 1;
        p.e = 1.2 * u(rng) - 0.4;
        p.g = 0.6 * u(rng) - 0.3;
        p.radiusRate = 0.2 + 0.6 * u(rng);
        p.t0 = 5 * u(rng);
        p.tDeath = p.t0 + 5 + 20 * u(rng);
        p.tOver = p.tDeath + 5 * u(rng);
        p.rEnd = 50 + 150 * u(rng);
        all.emplace_back(p);
    }
    const KnotIndex index(all, 20);
    std::vector<int> found;
    size_t members = 0, candidates = 0;
    for (int q = 0; q < 50000; ++q) {
        const int k = static_cast<int>(u(rng) * all.size());
        const Branch& b = all[static_cast<size_t>(k)];
        const double r = b.params().rEnd * u(rng), rho = b.maxRadius();
        const Vec3d p = b.axisPoint(r) + Vec3d{(2 * u(rng) - 1) * rho, (2 * u(rng) - 1) * 3 * rho, (2 * u(rng) - 1) * rho};
        index.candidates(p.y, p.y, found);
        candidates += found.size();
        for (size_t i = 0; i < all.size(); ++i) {
            if (all[i].at(p, all[i].params().tDeath) == KnotState::Clear) continue;
            ++members;
            EXPECT_TRUE(std::binary_search(found.begin(), found.end(), static_cast<int>(i)))
                << "branch " << i << " holds (" << p.x << ", " << p.y << ", " << p.z << ") but is not a candidate";
        }
    }
    EXPECT_GT(members, 20000u);  // the points do fall in knots
    EXPECT_LT(static_cast<double>(candidates) / 50000, 0.1 * all.size());
}

}  // namespace
}  // namespace xylo
