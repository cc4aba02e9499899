// Bounds, volume and area of a triangle mesh; binary STL out.
#include "xylo/mesh/mesh.h"

#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include "xylo/core/error.h"

namespace xylo {

BoxMm bounds(const TriangleMesh& m) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    BoxMm b{Vec3d{inf, inf, inf}, Vec3d{-inf, -inf, -inf}};
    for (const Vec3d& p : m.points)
        for (int k = 0; k < 3; ++k) {
            b.lo[k] = std::min(b.lo[k], p[k]);
            b.hi[k] = std::max(b.hi[k], p[k]);
        }
    return b;
}

double signedVolume(const TriangleMesh& m) {
    // Σ over triangles of the signed tetrahedron (origin, a, b, c); relative to the first point,
    // so that a part far from the origin keeps its digits.
    if (m.points.empty()) return 0;
    const Vec3d o = m.points[0];
    double v = 0;
    for (const auto& t : m.triangles)
        v += dot(m.points[t[0]] - o, cross(m.points[t[1]] - o, m.points[t[2]] - o));
    return v / 6.0;
}

double surfaceArea(const TriangleMesh& m) {
    double a = 0;
    for (const auto& t : m.triangles)
        a += length(cross(m.points[t[1]] - m.points[t[0]], m.points[t[2]] - m.points[t[0]]));
    return a / 2.0;
}

void writeStl(const std::string& path, const TriangleMesh& m) {
    std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "wb"), std::fclose);
    if (!f) throw RuntimeError(path + ": cannot open for writing: " + std::strerror(errno));
    char header[80] = "binary STL written by xylo";
    const uint32_t n = static_cast<uint32_t>(m.triangles.size());
    bool ok = std::fwrite(header, 1, 80, f.get()) == 80 && std::fwrite(&n, 4, 1, f.get()) == 1;
    for (const auto& t : m.triangles) {
        const Vec3d& a = m.points[t[0]];
        const Vec3d& b = m.points[t[1]];
        const Vec3d& c = m.points[t[2]];
        const Vec3d nrm = normalize(cross(b - a, c - a));
        float rec[12] = {float(nrm.x), float(nrm.y), float(nrm.z), float(a.x), float(a.y), float(a.z),
                         float(b.x),   float(b.y),   float(b.z),   float(c.x), float(c.y), float(c.z)};
        const uint16_t attr = 0;
        ok = ok && std::fwrite(rec, 4, 12, f.get()) == 12 && std::fwrite(&attr, 2, 1, f.get()) == 1;
    }
    if (!ok) throw RuntimeError(path + ": write failed: " + std::strerror(errno));
}

}  // namespace xylo
