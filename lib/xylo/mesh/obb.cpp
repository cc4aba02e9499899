// A part's bounding box: its own axes when they fit it, else CGAL's optimal oriented box.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/optimal_bounding_box.h>

#include <algorithm>
#include <limits>

#include "xylo/core/error.h"
#include "xylo/mesh/obb.h"

namespace xylo {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// The box of `points` along three orthonormal axes (right-handed), sorted longest first.
PartBox boxAlong(const std::vector<Vec3d>& points, const Vec3d axes[3]) {
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) lo[k] = std::numeric_limits<double>::infinity(), hi[k] = -lo[k];
    for (const Vec3d& p : points)
        for (int k = 0; k < 3; ++k) {
            const double v = dot(p, axes[k]);
            lo[k] = std::min(lo[k], v);
            hi[k] = std::max(hi[k], v);
        }
    int order[3] = {0, 1, 2};
    // Longest first; ties keep the axes' order (x before y before z): a fixed choice.
    std::stable_sort(order, order + 3, [&](int a, int b) { return hi[a] - lo[a] > hi[b] - lo[b]; });
    PartBox box;
    for (int k = 0; k < 3; ++k) {
        const int a = order[k];
        box.axis[k] = axes[a];
        box.halfMm[k] = (hi[a] - lo[a]) / 2;
        box.centre += axes[a] * ((hi[a] + lo[a]) / 2);
    }
    // Right-handed: the third axis is the cross product of the first two (a reordering may have
    // turned the frame over; flipping an axis leaves the box as it is).
    if (dot(cross(box.axis[0], box.axis[1]), box.axis[2]) < 0) box.axis[2] = -box.axis[2];
    return box;
}

}  // namespace

PartBox partBox(const TriangleMesh& mesh) {
    if (mesh.points.empty()) throw InputError("part box: the mesh has no points");
    const Vec3d own[3] = {Vec3d{1, 0, 0}, Vec3d{0, 1, 0}, Vec3d{0, 0, 1}};
    const PartBox aligned = boxAlong(mesh.points, own);
    std::vector<Kernel::Point_3> pts;
    pts.reserve(mesh.points.size());
    for (const Vec3d& p : mesh.points) pts.emplace_back(p.x, p.y, p.z);
    // The affine map that takes the optimal box to an axis-aligned one: its rows are the box's
    // axes. CGAL's search is randomised: a fixed seed makes it the same every run.
    CGAL::Aff_transformation_3<Kernel> toAligned;
    CGAL::oriented_bounding_box(pts, toAligned, CGAL::parameters::random_seed(1));
    Vec3d axes[3];
    for (int k = 0; k < 3; ++k)
        axes[k] = normalize(Vec3d{toAligned.m(k, 0), toAligned.m(k, 1), toAligned.m(k, 2)});
    const PartBox oriented = boxAlong(mesh.points, axes);
    auto volume = [](const PartBox& b) { return b.halfMm[0] * b.halfMm[1] * b.halfMm[2]; };
    return volume(aligned) <= 1.02 * volume(oriented) ? aligned : oriented;
}

}  // namespace xylo
