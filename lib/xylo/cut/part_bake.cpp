// A part's grids: OpenVDB's level set of the mesh gives the voxels inside it, the leaf bake
// evaluates the field there in the part's frame turned into the log.
#include "xylo/cut/part_bake.h"

#include <chrono>
#include <cmath>
#include <limits>

#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/ValueTransformer.h>

#include "xylo/bake/leaf_bake.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/field/wood_field.h"

namespace xylo {

namespace {

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string mm(double v) { return formatDecimals(v, 1); }

}  // namespace

BoxMm logBoxOf(const PlacedPart& placed) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    BoxMm b{Vec3d{inf, inf, inf}, Vec3d{-inf, -inf, -inf}};
    for (int c = 0; c < 8; ++c) {
        Vec3d p = placed.box.centre;
        for (int k = 0; k < 3; ++k) p += placed.box.axis[k] * (((c >> k) & 1 ? 1.0 : -1.0) * placed.box.halfMm[k]);
        const Vec3d q = placed.placement.toLog(p);
        for (int k = 0; k < 3; ++k) b.lo[k] = std::min(b.lo[k], q[k]), b.hi[k] = std::max(b.hi[k], q[k]);
    }
    return b;
}

namespace {

/// The part's signed distance (OpenVDB's level set of its mesh) in its own frame and the grids'
/// world units, under the grids' transform (--up z: the same voxels, index by index, under a
/// turned transform: distances do not change).
openvdb::FloatGrid::Ptr partSurface(const MeshPart& part, const PartBakeOptions& o) {
    const double toWorld = 1.0 / mmPerUnit(o.units);
    std::vector<openvdb::Vec3s> points;
    points.reserve(part.mesh.points.size());
    for (const Vec3d& p : part.mesh.points)
        points.emplace_back(static_cast<float>(p.x * toWorld), static_cast<float>(p.y * toWorld),
                            static_cast<float>(p.z * toWorld));
    std::vector<openvdb::Vec3I> triangles;
    triangles.reserve(part.mesh.triangles.size());
    for (const auto& t : part.mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
    openvdb::FloatGrid::Ptr surface = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(
        *bakeTransform(o.voxelMm, o.units), points, triangles, o.surfaceHalfWidthVoxels);
    surface->setTransform(bakeTransform(o.voxelMm, o.units, o.up)->copy());
    surface->setName("surface");
    surface->setSaveFloatAsHalf(o.half);  // distances within 3 voxels: half keeps them to 0.1 % of a voxel
    surface->insertMeta("xylo:unit", openvdb::StringMetadata(unitsName(o.units)));
    return surface;
}

/// The part's voxel frame in the log: voxel ijk at placement.toLog(ijk·s).
VoxelFrame partFrame(const Placement& placement, double s) {
    VoxelFrame frame;
    frame.originMm = placement.toLog(Vec3d{});
    frame.axisMm[0] = placement.dirToLog(Vec3d{s, 0, 0});
    frame.axisMm[1] = placement.dirToLog(Vec3d{0, s, 0});
    frame.axisMm[2] = placement.dirToLog(Vec3d{0, 0, s});
    return frame;
}

/// Every voxel inside the part must be inside the log: the placement checked the mesh's
/// vertices, this checks its voxels (a bark that curves in between them, a config's cap).
void requireInsideLog(const std::string& name, const PartBakeResult& result, const openvdb::MaskTree& mask,
                      const openvdb::FloatGrid& density, const VoxelFrame& frame) {
    if (result.activeVoxels == result.partVoxels) return;
    const auto acc = density.getConstAccessor();
    Vec3d first;
    for (auto it = mask.cbeginValueOn(); it; ++it)
        if (!acc.isValueOn(it.getCoord())) {
            const openvdb::Coord c = it.getCoord();
            first = frame.originMm + frame.axisMm[0] * c.x() + frame.axisMm[1] * c.y() + frame.axisMm[2] * c.z();
            break;
        }
    throw InputError("part " + name + ": " + std::to_string(result.partVoxels - result.activeVoxels) + " of its " +
                     std::to_string(result.partVoxels) + " voxels lie outside the log (the first at (" + mm(first.x) +
                     ", " + mm(first.y) + ", " + mm(first.z) + ") mm, log frame): place it farther inside");
}

/// Mass: Σ density (g/cm³) × voxel (cm³), leaf by leaf in the tree's order (fixed); kg.
double massKg(const openvdb::FloatGrid& density, double voxelMm) {
    double grams = 0;
    const double voxelCm3 = voxelMm * voxelMm * voxelMm / 1000.0;
    for (auto leaf = density.tree().cbeginLeaf(); leaf; ++leaf) {
        double sum = 0;
        for (auto v = leaf->cbeginValueOn(); v; ++v) sum += *v;
        grams += sum * voxelCm3;
    }
    return grams / 1000.0;
}

/// A direction grid's vectors into the part's frame (vectors of the log frame turned by Rᵀ),
/// then into the grids' world (--up).
void directionsToPart(openvdb::Vec3SGrid& grid, const Placement& pl, WorldUp up) {
    openvdb::tools::foreach(grid.beginValueOn(), [pl, up](const openvdb::Vec3SGrid::ValueOnIter& it) {
        const openvdb::Vec3s v = *it;
        const Vec3d d = logToWorldAxes(up, pl.dirToPart(Vec3d{v.x(), v.y(), v.z()}));
        it.setValue(openvdb::Vec3s(static_cast<float>(d.x), static_cast<float>(d.y), static_cast<float>(d.z)));
    });
}

/// The file's metadata: a bake's, with the part and where it sits in the log.
openvdb::MetaMap partMetadata(const LogConfig& config, const MeshPart& part, const PlacedPart& placed,
                              const PartBakeOptions& o, double massKg) {
    BakeOptions bo;
    bo.voxelMm = o.voxelMm;
    bo.grids = o.grids;
    bo.half = o.half;
    bo.units = o.units;
    bo.up = o.up;
    openvdb::MetaMap meta = bakeMetadata(config, bo);
    // OpenVDB's convention (row vectors, the translation in the last row): mat.transform(pPart)
    // is pLog, as with a grid's own transform. (cutlist.json's 16 numbers are the same map
    // row-major for column vectors, pLog = M · (pPart, 1), as numpy users write it.)
    const std::array<double, 16> m = placed.placement.matrix();
    openvdb::Mat4d mat;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) mat(j, i) = m[4 * i + j];
    meta.insertMeta("xylo:frame", openvdb::StringMetadata("part"));
    meta.insertMeta("xylo:part", openvdb::StringMetadata(part.name));
    meta.insertMeta("xylo:placement", openvdb::Mat4DMetadata(mat));
    meta.insertMeta("xylo:sawing", openvdb::StringMetadata(sawingName(placed.sawing)));
    meta.insertMeta("xylo:pith_distance_mm", openvdb::DoubleMetadata(placed.pithDistanceMm));
    meta.insertMeta("xylo:height_mm", openvdb::DoubleMetadata(placed.heightMm));
    meta.insertMeta("xylo:mass_kg", openvdb::DoubleMetadata(massKg));
    return meta;
}

}  // namespace

PartBakeResult bakePart(const WoodField& field, const MeshPart& part, const PlacedPart& placed,
                        const PartBakeOptions& o) {
    initVdb();
    if (o.grids.empty()) throw InputError("cut: no grids to make");
    const auto start = std::chrono::steady_clock::now();
    const double s = o.voxelMm;
    PartBakeResult result;

    // The part's inside: the level set's interior (voxel centres where the signed distance is
    // below zero).
    const openvdb::FloatGrid::Ptr surface = partSurface(part, o);
    const openvdb::BoolGrid::Ptr interior = openvdb::tools::sdfInteriorMask(*surface);
    const auto mask = std::make_shared<openvdb::MaskTree>(interior->tree(), false, openvdb::TopologyCopy());
    result.partVoxels = mask->activeVoxelCount();
    result.maskSeconds = seconds(start);
    if (result.partVoxels == 0)
        throw PartHasNoVoxels("part " + part.name + ": no voxel centre lies inside it at " + formatNumber(s) +
                         " mm voxels (its box is " + formatSignificant(2 * placed.box.halfMm[2], 3) + " mm thin): give " +
                         option("PartBakeOptions::voxelMm") + " " + formatSignificant(placed.box.halfMm[2], 2) + " or less" +
                         (part.sizeNote.empty() ? "" : "; check the file's units: " + part.sizeNote));
    const VoxelFrame frame = partFrame(placed.placement, s);
    const LeafPlan plan = LeafPlan::fromMask(frame, mask);

    // Density as well, for the mass (and the inside test: it is dense), if not asked for.
    std::vector<const Attribute*> attrs = o.grids;
    const Attribute& density = attribute("density");
    bool densityAsked = false;
    for (const Attribute* a : attrs) densityAsked = densityAsked || a == &density;
    if (!densityAsked) attrs.push_back(&density);

    const auto computeStart = std::chrono::steady_clock::now();
    LeafBakeOptions lo;
    lo.half = o.half;
    lo.threads = o.threads;
    lo.reporter = o.reporter;
    lo.label = part.name;
    LeafBakeResult baked = bakeLeaves(field, plan, attrs, lo);
    result.computeSeconds = seconds(computeStart);
    result.activeVoxels = baked.activeVoxels;
    result.voxelVolumeMm3 = static_cast<double>(baked.activeVoxels) * s * s * s;

    size_t densityIndex = 0;
    while (attrs[densityIndex] != &density) ++densityIndex;
    const auto densityGrid = openvdb::gridPtrCast<openvdb::FloatGrid>(baked.grids[densityIndex]);
    requireInsideLog(part.name, result, *mask, *densityGrid, frame);
    result.massKg = massKg(*densityGrid, s);
    if (!densityAsked) baked.grids.pop_back();

    for (size_t j = 0; j < o.grids.size(); ++j)
        if (o.grids[j]->kind == AttributeKind::Direction)
            directionsToPart(*openvdb::gridPtrCast<openvdb::Vec3SGrid>(baked.grids[j]), placed.placement, o.up);
    const openvdb::math::Transform::Ptr worldXform = bakeTransform(s, o.units, o.up);
    for (const auto& g : baked.grids) {
        g->setTransform(worldXform->copy());
        result.grids.push_back(g);
    }
    result.grids.push_back(surface);
    result.metadata = partMetadata(field.config(), part, placed, o, result.massKg);
    return result;
}

}  // namespace xylo
