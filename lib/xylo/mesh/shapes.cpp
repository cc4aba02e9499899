// Simple closed solids as triangle meshes, outward.
#include "xylo/mesh/shapes.h"

#include <cmath>

namespace xylo::shapes {

TriangleMesh box(const Vec3d& lo, const Vec3d& hi) {
    TriangleMesh m;
    for (int c = 0; c < 8; ++c) m.points.push_back({c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z});
    // Each face as two triangles, counter-clockwise seen from outside.
    const uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto& q : quads) {
        m.triangles.push_back({q[0], q[1], q[2]});
        m.triangles.push_back({q[0], q[2], q[3]});
    }
    return m;
}

TriangleMesh cylinder(const Vec3d& base, double r, double h, int n) {
    TriangleMesh m;
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < n; ++i) {
            const double a = kTwoPi * i / n;
            m.points.push_back({base.x + r * std::cos(a), base.y + k * h, base.z + r * std::sin(a)});
        }
    const uint32_t bottom = static_cast<uint32_t>(m.points.size());
    m.points.push_back(base);
    m.points.push_back(base + Vec3d{0, h, 0});
    const uint32_t un = static_cast<uint32_t>(n);
    for (uint32_t i = 0; i < un; ++i) {
        const uint32_t j = (i + 1) % un;
        // θ grows from +x toward +z, clockwise seen from +y: outward is i, top j, j on the side.
        m.triangles.push_back({i, un + j, j});
        m.triangles.push_back({i, un + i, un + j});
        m.triangles.push_back({bottom, i, j});
        m.triangles.push_back({bottom + 1, un + j, un + i});
    }
    return m;
}

TriangleMesh torus(const Vec3d& c, double R, double r, int around, int tube) {
    TriangleMesh m;
    for (int i = 0; i < around; ++i)
        for (int j = 0; j < tube; ++j) {
            const double a = kTwoPi * i / around, b = kTwoPi * j / tube;
            const double rho = R + r * std::cos(b);
            m.points.push_back({c.x + rho * std::cos(a), c.y + r * std::sin(b), c.z + rho * std::sin(a)});
        }
    auto id = [&](int i, int j) { return static_cast<uint32_t>(((i + around) % around) * tube + (j + tube) % tube); };
    for (int i = 0; i < around; ++i)
        for (int j = 0; j < tube; ++j) {
            m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
        }
    return m;
}

void append(TriangleMesh& a, const TriangleMesh& b) {
    const uint32_t off = static_cast<uint32_t>(a.points.size());
    a.points.insert(a.points.end(), b.points.begin(), b.points.end());
    for (const auto& t : b.triangles) a.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
}

}  // namespace xylo::shapes
