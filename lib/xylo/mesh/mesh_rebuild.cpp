// The last resort of --repair: a part's surface rebuilt as the zero level of a narrow-band distance field.
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include "xylo/mesh/mesh_soup.h"

namespace xylo::meshsoup {

TriangleMesh rebuildThroughLevelSet(const TriangleMesh& mesh, double voxelMm, bool closed) {
    openvdb::initialize();  // idempotent
    // OpenVDB takes float points: relative to the box's centre they keep their digits far from the origin.
    const BoxMm box = bounds(mesh);
    const Vec3d centre = (box.lo + box.hi) * 0.5;
    std::vector<openvdb::Vec3s> points;
    points.reserve(mesh.points.size());
    for (const Vec3d& p : mesh.points) {
        const Vec3d q = p - centre;
        points.emplace_back(float(q.x), float(q.y), float(q.z));
    }
    std::vector<openvdb::Vec3I> triangles;
    triangles.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);

    const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(voxelMm);
    constexpr float kHalfWidthVoxels = 3.0f;
    openvdb::FloatGrid::Ptr grid;
    double isoMm = 0;
    if (closed) {
        grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, points, triangles, kHalfWidthVoxels);
    } else {
        // No inside to flood: the surface half a voxel off the soup, so sheets meet where gaps are that narrow.
        grid = openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(*xform, points, triangles, {},
                                                                                kHalfWidthVoxels);
        isoMm = 0.5 * voxelMm;
    }
    std::vector<openvdb::Vec3s> outPoints;
    std::vector<openvdb::Vec3I> outTriangles;
    std::vector<openvdb::Vec4I> outQuads;
    openvdb::tools::volumeToMesh(*grid, outPoints, outTriangles, outQuads, isoMm, 0.0);

    TriangleMesh out;
    out.points.reserve(outPoints.size());
    for (const openvdb::Vec3s& p : outPoints) out.points.push_back(Vec3d{p.x(), p.y(), p.z()} + centre);
    for (const openvdb::Vec3I& t : outTriangles) out.triangles.push_back({t.x(), t.y(), t.z()});
    // Each quad split along its shorter diagonal: the longer one folds the pair at a sharp edge of
    // the level set, where the two triangles could cross their neighbours.
    for (const openvdb::Vec4I& q : outQuads) {
        const double d02 = (outPoints[q[0]] - outPoints[q[2]]).lengthSqr();
        const double d13 = (outPoints[q[1]] - outPoints[q[3]]).lengthSqr();
        if (d02 <= d13) {
            out.triangles.push_back({q[0], q[1], q[2]});
            out.triangles.push_back({q[0], q[2], q[3]});
        } else {
            out.triangles.push_back({q[0], q[1], q[3]});
            out.triangles.push_back({q[1], q[2], q[3]});
        }
    }
    return out;
}

}  // namespace xylo::meshsoup
