// The bake of the log frame: its index box and transform, the candidate leaves of the log and
// region (evaluated by leaf_bake.cpp), the metadata; and the bake written to a file.
#include "xylo/bake/bake.h"

#include "xylo/bake/leaf_bake.h"
#include "xylo/core/option_name.h"
#include "xylo/vdb/vdb_io.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include <nlohmann/json.hpp>
#include <openvdb/tools/ValueTransformer.h>
#include <cmath>
#include <cstring>
#include <memory>

#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/field/knots_in_log.h"
#include "xylo/field/wood_field.h"
#include "xylo/model/knots.h"

namespace xylo {

namespace {

constexpr int kLeafDim = 8;

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

const char* unitsName(WorldUnits units) { return units == WorldUnits::Metres ? "m" : "mm"; }
const char* upName(WorldUp up) { return up == WorldUp::Y ? "y" : "z"; }
Vec3d logToWorldAxes(WorldUp up, const Vec3d& v) { return up == WorldUp::Y ? v : Vec3d{v.x, -v.z, v.y}; }
Vec3d worldToLogAxes(WorldUp up, const Vec3d& v) { return up == WorldUp::Y ? v : Vec3d{v.x, v.z, -v.y}; }
double mmPerUnit(WorldUnits units) { return units == WorldUnits::Metres ? 1000.0 : 1.0; }

BakeOptions bakeOptionsFrom(const LogConfig& c) {
    BakeOptions o;
    o.voxelMm = c.bake.voxelMm;
    if (c.bake.regionMm) {
        const auto& r = *c.bake.regionMm;
        o.regionMm = BoxMm{Vec3d{r[0], r[1], r[2]}, Vec3d{r[3], r[4], r[5]}};
    }
    o.grids = c.bake.grids.empty() ? defaultAttributes(c) : c.bake.grids;
    o.half = c.bake.half.value_or(false);
    return o;
}

std::vector<OmittedGrid> omitEmptyGrids(const LogConfig& config, BakeOptions& options) {
    std::vector<OmittedGrid> out;
    if (!config.bake.grids.empty() || !config.knotsOn()) return out;
    const Attribute& knot = attribute("knot");
    const auto it = std::find(options.grids.begin(), options.grids.end(), &knot);
    if (it == options.grids.end()) return out;
    // The rings, the knots and the bark are what decide it: a field without the vessel and ray
    // tables (built before any memory check, so kept small).
    LogConfig bare = config;
    bare.vessels = VesselParams{};
    bare.rays = RayParams{};
    const WoodField field(bare, options.regionMm);
    if (!knotsInLog(field, options.regionMm).empty()) return out;
    options.grids.erase(it);
    const size_t placed = field.knots()->index().branches().size();
    out.push_back({"knot", "no branch's knot comes into the " + std::string(options.regionMm ? "region" : "log") + " (" +
                               std::to_string(placed) + " branch" + (placed == 1 ? "" : "es") +
                               " placed near it, none reaching it)"});
    return out;
}

std::string omittedGridNote(const OmittedGrid& g) { return "left out the " + g.name + " grid: " + g.reason; }

openvdb::math::Transform::Ptr bakeTransform(double voxelMm, WorldUnits units, WorldUp up) {
    const double size = voxelMm / mmPerUnit(units);
    // OpenVDB's ScaleMap refuses a scale whose determinant is under 3e-15 (OpenVDB 10, tried).
    const std::string hint = std::string("bake.voxel_mm: ") + formatNumber(voxelMm) + " mm is " +
                             formatNumber(size) + " " + unitsName(units) +
                             ", below what OpenVDB's transform can represent (about 14.4 µm in metres)";
    if (size * size * size < 3e-15)
        throw InputError(hint + (units == WorldUnits::Metres
                                     ? "; use " + option("BakeOptions::units") + " mm for vessel-resolution voxels"
                                     : ""));
    try {
        if (up == WorldUp::Y) return openvdb::math::Transform::createLinearTransform(size);
        // The index axes mapped as logToWorldAxes maps the log frame's: x → x, y → z, z → −y.
        openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();  // row vectors: world = index · m
        m.setRow(0, openvdb::math::Vec4d(size, 0, 0, 0));
        m.setRow(1, openvdb::math::Vec4d(0, 0, size, 0));
        m.setRow(2, openvdb::math::Vec4d(0, -size, 0, 0));
        return openvdb::math::Transform::createLinearTransform(m);
    } catch (const openvdb::Exception& e) {
        throw InputError(hint + ": " + e.what());
    }
}

openvdb::CoordBBox bakeIndexBox(const LogConfig& config, const BakeOptions& o) {
    const Rings rings(config.rings, config.seed);
    BoxMm box = WoodField::logBounds(rings, config);
    if (o.regionMm) {
        const BoxMm& r = *o.regionMm;
        box.lo = {std::max(box.lo.x, r.lo.x), std::max(box.lo.y, r.lo.y), std::max(box.lo.z, r.lo.z)};
        box.hi = {std::min(box.hi.x, r.hi.x), std::min(box.hi.y, r.hi.y), std::min(box.hi.z, r.hi.z)};
    }
    // Voxels whose centre i·s lies in [lo, hi], bounds included (a relative 1e-9 absorbs the
    // rounding of lo/s for bounds that are exact multiples of the voxel size).
    const double s = o.voxelMm;
    auto lower = [&](double v) { return static_cast<int32_t>(std::ceil(v / s - 1e-9)); };
    auto upper = [&](double v) { return static_cast<int32_t>(std::floor(v / s + 1e-9)); };
    for (double v : {box.lo.x, box.lo.y, box.lo.z, box.hi.x, box.hi.y, box.hi.z})
        if (std::fabs(v / s) > 1e9)
            throw InputError("bake.voxel_mm: " + formatNumber(s) + " mm makes over 1e9 voxels along an axis");
    return openvdb::CoordBBox(openvdb::Coord(lower(box.lo.x), lower(box.lo.y), lower(box.lo.z)),
                              openvdb::Coord(upper(box.hi.x), upper(box.hi.y), upper(box.hi.z)));
}

void requireVoxels(const LogConfig& config, const BakeOptions& o) {
    if (!bakeIndexBox(config, o).empty()) return;
    const BoxMm log = WoodField::logBounds(Rings(config.rings, config.seed), config);
    auto mm = [](double v) { return formatDecimals(v, 3); };
    throw InputError("bake.region_mm: the region misses the log (which spans x, z in [" + mm(log.lo.x) + ", " +
                     mm(log.hi.x) + "] mm and y in [0, " + mm(log.hi.y) + "] mm), or holds no voxel centre at " +
                     formatNumber(o.voxelMm) + " mm");
}

BakeFile bakeToFile(const LogConfig& config, const BakeOptions& o, const std::string& path, const std::string& nanoPath) {
    const auto start = std::chrono::steady_clock::now();
    BakeResult result = bake(config, o);
    const auto writeStart = std::chrono::steady_clock::now();
    BakeFile out;
    {
        Stage writing(o.reporter, "writing " + path, 0);
        out.fileBytes = writeVdbAtomic(path, result.grids, result.metadata, o.reporter, &out.hashSeconds, &out.contentHash);
    }
    out.writeSeconds = seconds(writeStart);
    if (!nanoPath.empty()) {
        Stage writing(o.reporter, "writing " + nanoPath, 0);
        out.nano = writeNanoVdb(nanoPath, result.grids, o.reporter);
    }
    out.stats = result.stats;
    out.grids = o.grids;
    out.totalSeconds = seconds(start);
    return out;
}

void writeBakeReport(const std::string& path, const std::string& output, const BakeFile& b, double estimatedBytes) {
    nlohmann::json j;
    j["output"] = output;
    j["active_voxels"] = b.stats.activeVoxels;
    j["leaves"] = b.stats.leaves;
    j["grids"] = b.grids.size();
    j["grid_bytes"] = b.stats.gridBytes;
    j["file_bytes"] = b.fileBytes;
    j["setup_seconds"] = b.stats.setupSeconds;
    j["compute_seconds"] = b.stats.computeSeconds;
    j["write_seconds"] = b.writeSeconds;
    j["hash_seconds"] = b.hashSeconds;  // of write_seconds: content hashes and file digest
    j["total_seconds"] = b.totalSeconds;
    j["estimated_bytes"] = estimatedBytes;
    if (!b.nano.written.empty())
        j["nanovdb"] = {{"grids", b.nano.written},
                        {"bytes", b.nano.bytes},
                        {"convert_seconds", b.nano.convertSeconds},
                        {"write_seconds", b.nano.writeSeconds}};
    writeFileAtomic(path, j.dump(2) + "\n");
}

openvdb::MetaMap bakeMetadata(const LogConfig& config, const BakeOptions& o) {
    openvdb::MetaMap m;
    m.insertMeta("xylo:version", openvdb::StringMetadata(XYLO_VERSION));
    m.insertMeta("xylo:schema", openvdb::Int32Metadata(kSchemaVersion));
    m.insertMeta("xylo:seed", openvdb::Int64Metadata(static_cast<int64_t>(config.seed)));
    m.insertMeta("xylo:units", openvdb::StringMetadata(unitsName(o.units)));
    m.insertMeta("xylo:up", openvdb::StringMetadata(upName(o.up)));
    m.insertMeta("xylo:voxel_mm", openvdb::DoubleMetadata(o.voxelMm));
    // Measured rings: where they came from (file, site, core, years), as xylo info shows it.
    if (!config.rings.widthsMm.empty())
        m.insertMeta("xylo:rings", openvdb::StringMetadata(config.rings.seriesSource.empty()
                                                               ? "measured widths (rings.widths_mm), first year " +
                                                                     std::to_string(config.rings.firstYear)
                                                               : config.rings.seriesSource));
    // The config as baked: the [bake] section says what these options were.
    LogConfig recorded = config;
    recorded.bake.voxelMm = o.voxelMm;
    recorded.bake.regionMm.reset();
    if (o.regionMm)
        recorded.bake.regionMm = std::array<double, 6>{o.regionMm->lo.x, o.regionMm->lo.y, o.regionMm->lo.z,
                                                       o.regionMm->hi.x, o.regionMm->hi.y, o.regionMm->hi.z};
    recorded.bake.grids = o.grids;  // (any rows: toToml writes their names)
    recorded.bake.half = o.half;
    m.insertMeta("xylo:config", openvdb::StringMetadata(toToml(recorded)));
    return m;
}

BakeResult bake(const LogConfig& config, const BakeOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    if (o.grids.empty()) throw InputError("bake: no grids to make");
    const openvdb::math::Transform::Ptr xform = bakeTransform(o.voxelMm, o.units, o.up);
    const openvdb::CoordBBox box = bakeIndexBox(config, o);
    const double s = o.voxelMm;

    BakeResult result;
    result.metadata = bakeMetadata(config, o);
    for (const auto& [key, value] : o.extraMetadata) result.metadata.insertMeta(key, openvdb::StringMetadata(value));

    auto finish = [&](const openvdb::GridPtrVec& grids) {
        for (const auto& g : grids) {
            g->setTransform(xform->copy());
            // Directions are the world frame's: turned with it (the voxels stay where they are).
            if (auto v = openvdb::GridBase::grid<openvdb::Vec3SGrid>(g); v && o.up != WorldUp::Y &&
                                                                      v->getVectorType() != openvdb::VEC_INVARIANT)
                openvdb::tools::foreach(v->beginValueOn(), [&](const openvdb::Vec3SGrid::ValueOnIter& it) {
                    const openvdb::Vec3s f = *it;
                    const Vec3d w = logToWorldAxes(o.up, Vec3d{f.x(), f.y(), f.z()});
                    it.setValue(openvdb::Vec3s(static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z)));
                });
            result.grids.push_back(g);
        }
    };
    if (box.empty()) {
        openvdb::GridPtrVec empty;
        for (const Attribute* a : o.grids) empty.push_back(makeAttributeGrid(*a, o.half));
        finish(empty);
        result.stats.setupSeconds = seconds(start);
        return result;
    }

    // The field, with vessel tables for the region only (padded by two voxels).
    const BoxMm domain{Vec3d(box.min().x(), box.min().y(), box.min().z()) * s - Vec3d{2 * s, 2 * s, 2 * s},
                       Vec3d(box.max().x(), box.max().y(), box.max().z()) * s + Vec3d{2 * s, 2 * s, 2 * s}};
    const WoodField field(config, domain, s);
    const double maxR = field.maxRadius();

    // Candidate leaves: leaf-aligned blocks over the box whose xz square comes within the bark.
    LeafPlan plan;
    plan.frame = VoxelFrame::aligned(s);
    plan.clip = box;
    auto leafFloor = [](int32_t v) { return v & ~(kLeafDim - 1); };
    for (int32_t lx = leafFloor(box.min().x()); lx <= box.max().x(); lx += kLeafDim) {
        for (int32_t lz = leafFloor(box.min().z()); lz <= box.max().z(); lz += kLeafDim) {
            const double nx = std::clamp(0.0, lx * s, (lx + kLeafDim - 1) * s);
            const double nz = std::clamp(0.0, lz * s, (lz + kLeafDim - 1) * s);
            if (std::hypot(nx, nz) > maxR) continue;
            for (int32_t ly = leafFloor(box.min().y()); ly <= box.max().y(); ly += kLeafDim)
                plan.leaves.emplace_back(lx, ly, lz);
        }
    }
    result.stats.setupSeconds = seconds(start);

    const auto computeStart = std::chrono::steady_clock::now();
    LeafBakeOptions lo;
    lo.half = o.half;
    lo.threads = o.threads;
    lo.reporter = o.reporter;
    LeafBakeResult baked = bakeLeaves(field, plan, o.grids, lo);
    finish(baked.grids);
    result.stats.computeSeconds = seconds(computeStart);
    result.stats.activeVoxels = baked.activeVoxels;
    for (const auto& g : result.grids) {
        result.stats.gridBytes += g->memUsage();
        result.stats.leaves = std::max<uint64_t>(result.stats.leaves, g->baseTree().leafCount());
    }
    return result;
}

}  // namespace xylo
