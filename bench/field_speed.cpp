// Field throughput: evaluates leaf-sized lattices of a config (all bake outputs) and reports
// ns per point. No allocation, no I/O: the pure compute.
//
//   field_speed [CONFIG [VOXEL_MM [REPEATS [HEIGHT_MM [THREADS]]]]]
//   field_speed CONFIG VOXEL_MM REPEATS list
//
// Without HEIGHT_MM: a ring of 400 leaves around the log at mid-height, 60 % of the radius out,
// the best of REPEATS, on one core. With it: once over every leaf a bake of the slab
// 0 <= y <= HEIGHT_MM evaluates (bench_bake.py's sizes are 50 and 200), per point and per point
// inside the log, on THREADS threads (default 1) as the bake shares them out (TBB, four leaves
// a task), each thread into its own scratch: the bake's compute without its leaf memory.
// With `list`: the point-list query against the lattice query on the same points, in the same
// run (each repeat times both, alternating which goes first): the ring's leaves as lattices
// and as lists of their points in the lattice's order (each point with its own footprint),
// then the same leaves turned by a rotation that keeps no axis along the tree's (no column
// shared: the texels of a surface). Reports ns per point of each, the medians of the
// per-repeat ratios list / lattice, and whether the two gave the same values bit for bit
// (exit 1 if not).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "xylo/config/load.h"
#include "xylo/field/wood_field.h"

namespace {

using namespace xylo;

/// One leaf's outputs: every attribute of the table, as a bake of every grid asks for them.
struct Buffers {
    std::vector<std::vector<float>> values;
    uint8_t inside[512];
    Buffers() {
        for (const Attribute& a : attributeTable()) values.emplace_back(512 * a.components(), 0.0f);
    }
    FieldOutputs out() {
        FieldOutputs o;
        o.inside = inside;
        for (size_t k = 0; k < values.size(); ++k) o.add(attributeTable()[k], values[k].data());
        return o;
    }
    const float* of(const char* name) const {
        return values[static_cast<size_t>(&attribute(name) - attributeTable().data())].data();
    }
};

Lattice leafAt(const Vec3d& origin, double voxel) {
    Lattice lat;
    lat.origin = origin;
    lat.step[0] = {voxel, 0, 0};
    lat.step[1] = {0, voxel, 0};
    lat.step[2] = {0, 0, voxel};
    lat.count[0] = lat.count[1] = lat.count[2] = 8;
    lat.stride[0] = 64;
    lat.stride[1] = 8;
    lat.stride[2] = 1;
    return lat;
}

/// A rotation with no axis along y: about (1, 2, 3) by 0.7 rad (Rodrigues).
void rotate(Vec3d step[3]) {
    const Vec3d k = normalize(Vec3d{1, 2, 3});
    const double c = std::cos(0.7), sn = std::sin(0.7);
    for (int i = 0; i < 3; ++i) step[i] = step[i] * c + cross(k, step[i]) * sn + k * (dot(k, step[i]) * (1 - c));
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

double since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
    ConfigSources src;
    if (argc > 1) src.path = argv[1];
    const double voxel = argc > 2 ? std::atof(argv[2]) : 0.5;
    const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
    const bool list = argc > 4 && std::string(argv[4]) == "list";
    const double height = argc > 4 && !list ? std::atof(argv[4]) : 0;
    const int threads = std::max(1, argc > 5 ? std::atoi(argv[5]) : 1);
    const LogConfig cfg = loadConfig(src).config;

    if (height > 0) {
        // The leaves of the bake's index box whose xz square comes within the bark (as bake()).
        const WoodField field(cfg, BoxMm{Vec3d{-1e4, 0, -1e4}, Vec3d{1e4, height, 1e4}}, voxel);
        const int32_t r = static_cast<int32_t>(std::floor(field.maxRadius() / voxel));
        const int32_t top = static_cast<int32_t>(std::floor(std::min(height, cfg.log.lengthMm) / voxel + 1e-9));
        std::vector<std::pair<Vec3d, int>> origins;  // a leaf's origin and its rows in the slab
        for (int32_t lx = -r & ~7; lx <= r; lx += 8)
            for (int32_t lz = -r & ~7; lz <= r; lz += 8) {
                const double nx = std::clamp(0.0, lx * voxel, (lx + 7) * voxel);
                const double nz = std::clamp(0.0, lz * voxel, (lz + 7) * voxel);
                if (std::hypot(nx, nz) > field.maxRadius()) continue;
                for (int32_t ly = 0; ly <= top; ly += 8)
                    origins.emplace_back(Vec3d(lx, ly, lz) * voxel, std::min(8, top - ly + 1));
            }
        const auto start = std::chrono::steady_clock::now();
        tbb::enumerable_thread_specific<Buffers> scratch;
        tbb::combinable<uint64_t> insideSum, pointSum;
        tbb::task_arena arena(threads);
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, origins.size(), 4), [&](const tbb::blocked_range<size_t>& range) {
                Buffers& b = scratch.local();
                uint64_t in = 0, pts = 0;
                for (size_t i = range.begin(); i != range.end(); ++i) {
                    const auto& [o, rows] = origins[i];
                    Lattice lat = leafAt(o, voxel);
                    lat.count[1] = rows;
                    field.sample(lat, Footprint::voxel(voxel), b.out());
                    for (int x = 0; x < 8; ++x)
                        for (int y = 0; y < rows; ++y)
                            for (int z = 0; z < 8; ++z) in += b.inside[x * 64 + y * 8 + z];
                    pts += 64 * rows;
                }
                insideSum.local() += in;
                pointSum.local() += pts;
            });
        });
        const double s = since(start);
        const uint64_t inside = insideSum.combine(std::plus<>()), points = pointSum.combine(std::plus<>());
        std::printf("%.1f ns/point, %.1f ns/point inside (%zu leaves, %llu points inside, %.2f s on %d thread%s)\n",
                    s * 1e9 / static_cast<double>(points), s * 1e9 / static_cast<double>(inside), origins.size(),
                    static_cast<unsigned long long>(inside), s, threads, threads == 1 ? "" : "s");
        return 0;
    }

    if (list) {
        const WoodField field(cfg, std::nullopt, voxel);
        const double r = 0.6 * field.maxRadius(), y = 0.5 * cfg.log.lengthMm;
        const int leaves = 400;
        Buffers lat, lst;
        const FieldOutputs latOut = lat.out(), listOut = lst.out();
        for (int rotated = 0; rotated < 2; ++rotated) {
            // The leaves and, for the list, their points and footprints (in the lattice's order).
            std::vector<Lattice> lattices;
            std::vector<Vec3d> points;
            Vec3d step[3] = {{voxel, 0, 0}, {0, voxel, 0}, {0, 0, voxel}};
            if (rotated) rotate(step);
            const Footprint fp = Footprint::voxel(step[0], step[1], step[2]);
            for (int i = 0; i < leaves; ++i) {
                const double a = 6.283185307179586 * i / leaves;
                Lattice l = leafAt({r * std::cos(a), y, r * std::sin(a)}, voxel);
                for (int k = 0; k < 3; ++k) l.step[k] = step[k];
                lattices.push_back(l);
                // Columns along the tree axis innermost, as the lattice goes (list index x·64 + z·8 + y).
                for (int x = 0; x < 8; ++x)
                    for (int z = 0; z < 8; ++z)
                        for (int yy = 0; yy < 8; ++yy) points.push_back(l.point(x, yy, z));
            }
            const std::vector<Footprint> footprints(points.size(), fp);
            std::vector<double> tLat, tList, ratio;
            bool same = true;
            for (int rep = 0; rep < repeats; ++rep) {
                double t[2];
                for (int pass = 0; pass < 2; ++pass) {
                    const bool doList = (pass + rep) % 2 == 1;
                    const auto start = std::chrono::steady_clock::now();
                    for (int i = 0; i < leaves; ++i) {
                        if (doList) field.sample(&points[512 * i], footprints.data() + 512 * i, 512, listOut);
                        else field.sample(lattices[i], fp, latOut);
                    }
                    t[doList] = since(start);
                }
                tLat.push_back(t[0]), tList.push_back(t[1]), ratio.push_back(t[1] / t[0]);
                // The last leaf of each: the same values, bit for bit.
                for (int x = 0; x < 8; ++x)
                    for (int yy = 0; yy < 8; ++yy)
                        for (int z = 0; z < 8; ++z) {
                            const int a = x * 64 + yy * 8 + z, b = x * 64 + z * 8 + yy;
                            for (size_t q = 0; q < lat.values.size(); ++q) {
                                const int n = attributeTable()[q].components();
                                same = same && std::memcmp(&lat.values[q][n * a], &lst.values[q][n * b],
                                                           n * sizeof(float)) == 0;
                            }
                        }
            }
            const double n = leaves * 512.0;
            std::printf("%s: lattice %.1f ns/point, list %.1f ns/point (best of %d); list / lattice %.3f (median of "
                        "%d); values %s\n",
                        rotated ? "rotated leaves (no shared column)" : "leaves of the log frame", 
                        *std::min_element(tLat.begin(), tLat.end()) * 1e9 / n,
                        *std::min_element(tList.begin(), tList.end()) * 1e9 / n, repeats, median(ratio), repeats,
                        same ? "identical" : "DIFFERENT");
            if (!same) return 1;
        }
        return 0;
    }

    const WoodField field(cfg, std::nullopt, voxel);
    Buffers buf;
    const FieldOutputs out = buf.out();
    // A ring of leaves around the log at mid-height, 60 % of the radius out.
    const double r = 0.6 * field.maxRadius(), y = 0.5 * cfg.log.lengthMm;
    const int leaves = 400;
    double best = 1e300;
    double checksum = 0;
    for (int rep = 0; rep < repeats; ++rep) {
        const auto start = std::chrono::steady_clock::now();
        for (int i = 0; i < leaves; ++i) {
            const double a = 6.283185307179586 * i / leaves;
            field.sample(leafAt({r * std::cos(a), y, r * std::sin(a)}, voxel), Footprint::voxel(voxel), out);
            checksum += buf.of("reflectance")[17] + buf.of("vessel")[300] + buf.of("ray")[5];
        }
        best = std::min(best, since(start));
    }
    std::printf("%.1f ns/point (best of %d, %d points each; checksum %.6f)\n", best * 1e9 / (leaves * 512.0), repeats,
                leaves * 512, checksum);
    return 0;
}
