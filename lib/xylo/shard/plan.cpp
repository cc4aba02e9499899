// Shard plans: slabs and bricks within a memory limit, the calibration bake, the plan in words.
#include "xylo/shard/shard.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <unistd.h>
#include <xxhash.h>

#include "xylo/vdb/vdb_hash.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/config/load.h"
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/core/progress.h"
#include "xylo/shard/shard_detail.h"

namespace xylo {

namespace fs = std::filesystem;
using namespace shard_detail;

namespace {

/// Splits [lo, hi] into `n` leaf-aligned parts (inner bounds multiples of 8) of nearly equal
/// numbers of leaf columns; fewer when there are fewer leaf columns than n.
std::vector<std::pair<int32_t, int32_t>> splitAligned(int32_t lo, int32_t hi, int n) {
    const int32_t first = lo >> 3, last = hi >> 3, count = last - first + 1;
    n = std::max(1, std::min(n, count));
    std::vector<std::pair<int32_t, int32_t>> parts;
    for (int p = 0; p < n; ++p) {
        const int32_t a = first + static_cast<int32_t>(static_cast<int64_t>(count) * p / n);
        const int32_t b = first + static_cast<int32_t>(static_cast<int64_t>(count) * (p + 1) / n) - 1;
        parts.emplace_back(std::max(lo, a * 8), std::min(hi, b * 8 + 7));
    }
    return parts;
}

/// Groups the profile's layers into `n` contiguous runs of nearly equal voxels (each at least one
/// layer). Returns the runs' first layers (relative to the profile's first), and n itself.
std::vector<size_t> balancedCuts(const std::vector<double>& voxels, size_t n) {
    const size_t layers = voxels.size();
    n = std::max<size_t>(1, std::min(n, layers));
    double total = 0;
    for (double v : voxels) total += v;
    std::vector<size_t> starts{0};
    double cumulative = 0;
    for (size_t l = 0; l < layers && starts.size() < n; ++l) {
        cumulative += voxels[l];
        const size_t remainingLayers = layers - (l + 1), remainingRuns = n - starts.size();
        if (remainingLayers == 0) break;
        const bool reached = cumulative >= total * static_cast<double>(starts.size()) / static_cast<double>(n);
        if (reached || remainingLayers == remainingRuns) starts.push_back(l + 1);
    }
    return starts;
}

/// Slabs of the cell `cell` (a box of the bake) within the limit: at least `minimum`.
/// Returns an empty list when even one leaf layer is over the limit.
std::vector<Shard> planSlabs(const LogConfig& config, const BakeOptions& options, const openvdb::CoordBBox& cell,
                             int minimum, double limit) {
    BakeOptions o = options;
    o.regionMm = regionOf(cell, options.voxelMm);
    const LayerProfile profile = estimateLayers(config, o);
    if (profile.box.empty()) return {};
    const size_t layers = profile.voxels.size();
    size_t n = static_cast<size_t>(std::max(1, minimum));
    for (;;) {
        const std::vector<size_t> starts = balancedCuts(profile.voxels, n);
        std::vector<Shard> slabs;
        double worst = 0;
        for (size_t r = 0; r < starts.size(); ++r) {
            const size_t endLayer = r + 1 < starts.size() ? starts[r + 1] : layers;  // exclusive
            const int32_t j0 = std::max(profile.box.min().y(), static_cast<int32_t>(profile.firstLayer + starts[r]) * 8);
            const int32_t j1 = std::min(profile.box.max().y(), static_cast<int32_t>(profile.firstLayer + endLayer) * 8 - 1);
            Shard s;
            s.box = openvdb::CoordBBox(openvdb::Coord(profile.box.min().x(), j0, profile.box.min().z()),
                                       openvdb::Coord(profile.box.max().x(), j1, profile.box.max().z()));
            s.estimate = estimateSlab(profile, config, o, j0, j1);
            worst = std::max(worst, s.estimate.totalBytes);
            slabs.push_back(s);
        }
        if (limit <= 0 || worst <= limit) return slabs;
        if (starts.size() >= layers) return {};  // one layer per slab and still too big
        // More slabs: in proportion to how far over the worst one is (at least one more).
        n = std::max(n + 1, static_cast<size_t>(std::ceil(static_cast<double>(starts.size()) * worst / limit)));
        n = std::min(n, layers);
    }
}

Calibration calibrate(const LogConfig& config, const BakeOptions& options, const openvdb::CoordBBox& box) {
    Calibration c;
    // A block of up to 64³ voxels halfway between the pith and the bark, at mid-height.
    const openvdb::Coord mid((box.min().x() + 3 * box.max().x()) / 4, (box.min().y() + box.max().y()) / 2,
                             (box.min().z() + box.max().z()) / 2);
    openvdb::CoordBBox cube(mid.offsetBy(-32), mid.offsetBy(31));
    cube.intersect(box);
    BakeOptions o = options;
    o.regionMm = regionOf(cube, options.voxelMm);
    o.reporter = nullptr;
    o.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const fs::path dir = fs::temp_directory_path();
    const std::string path = (dir / ("xylo-calibrate-" + temporaryTag() + ".vdb")).string();
    const auto start = std::chrono::steady_clock::now();
    try {
        const BakeFile f = bakeToFile(config, o, path);
        c.seconds = seconds(start);
        c.voxels = f.stats.activeVoxels;
        // What the grids take in the file, as the shards will be written (Blosc).
        double grids = 0;
        for (const auto& [name, bytes] : gridFileBytes(path)) {
            c.bytesPerVoxel.emplace_back(name, c.voxels ? static_cast<double>(bytes) / static_cast<double>(c.voxels) : 0.0);
            grids += static_cast<double>(bytes);
        }
        c.fileOverheadBytes = std::max(0.0, static_cast<double>(f.fileBytes) - grids);
    } catch (...) {
        std::error_code ec;
        fs::remove(path, ec);
        throw;
    }
    std::error_code ec;
    fs::remove(path, ec);
    c.threads = o.threads;
    if (c.voxels < 1000) return {};  // the block missed the wood: no measurement
    c.measured = true;
    c.coreSecondsPerVoxel = c.seconds * c.threads / static_cast<double>(c.voxels);
    return c;
}

std::string shardFileName(int k, int n) {
    const int width = std::max(3, static_cast<int>(std::to_string(n - 1).size()));
    std::string digits = std::to_string(k);
    digits.insert(0, static_cast<size_t>(std::max(0, width - static_cast<int>(digits.size()))), '0');
    return "shard-" + digits + ".vdb";
}

}  // namespace

namespace shard_detail {

std::string planId(const nlohmann::json& identity) {
    const std::string text = identity.dump();
    const XXH128_hash_t h = XXH3_128bits(text.data(), text.size());
    return Hash128{h.high64, h.low64}.hex();
}

nlohmann::json identityOf(const ShardPlan& p) {
    nlohmann::json shards = nlohmann::json::array();
    for (const Shard& s : p.shards) shards.push_back({{"box", boxJson(s.box)}, {"file", s.file}});
    return {{"config", p.configToml}, {"units", unitsName(p.options.units)}, {"up", upName(p.options.up)},
            {"box", boxJson(p.box)}, {"shards", shards}};
}

}  // namespace shard_detail


double Calibration::bytesPerVoxelTotal() const {
    double perVoxel = 0;
    for (const auto& g : bytesPerVoxel) perVoxel += g.second;
    return perVoxel;
}

double Calibration::fileBytes(double voxelCount) const { return fileOverheadBytes + bytesPerVoxelTotal() * voxelCount; }

ShardPlan planShards(const LogConfig& config, const BakeOptions& options, const PlanRequest& r) {
    requireVoxels(config, options);
    ShardPlan plan;
    plan.options = options;
    plan.options.reporter = nullptr;
    plan.options.threads = 0;
    plan.options.extraMetadata.clear();
    // The config as a single bake records it: its [bake] section these options.
    LogConfig recorded = config;
    recorded.bake.voxelMm = options.voxelMm;
    recorded.bake.regionMm.reset();
    if (options.regionMm)
        recorded.bake.regionMm = std::array<double, 6>{options.regionMm->lo.x, options.regionMm->lo.y,
                                                       options.regionMm->lo.z, options.regionMm->hi.x,
                                                       options.regionMm->hi.y, options.regionMm->hi.z};
    recorded.bake.grids = options.grids;
    recorded.bake.half = options.half;
    plan.config = recorded;
    plan.configToml = toToml(recorded);
    plan.box = bakeIndexBox(config, options);
    plan.maxMemoryBytes = r.maxMemoryBytes;
    plan.threadsPerShard = std::max(1, r.threadsPerShard);
    plan.total = estimateBake(config, options);

    const bool forced = r.bricksX > 0 && r.bricksZ > 0;
    int bx = forced ? r.bricksX : 1, bz = forced ? r.bricksZ : 1;
    for (;;) {
        const auto xs = splitAligned(plan.box.min().x(), plan.box.max().x(), bx);
        const auto zs = splitAligned(plan.box.min().z(), plan.box.max().z(), bz);
        const int cells = static_cast<int>(xs.size() * zs.size());
        const int perCell = (std::max(1, r.shards) + cells - 1) / cells;
        std::vector<Shard> shards;
        bool fits = true;
        for (const auto& [x0, x1] : xs) {
            for (const auto& [z0, z1] : zs) {
                const openvdb::CoordBBox cell(openvdb::Coord(x0, plan.box.min().y(), z0),
                                              openvdb::Coord(x1, plan.box.max().y(), z1));
                std::vector<Shard> slabs = planSlabs(config, options, cell, perCell, r.maxMemoryBytes);
                if (slabs.empty()) {
                    fits = false;
                    break;
                }
                for (Shard& s : slabs) shards.push_back(std::move(s));
            }
            if (!fits) break;
        }
        if (fits) {
            plan.shards = std::move(shards);
            plan.bricksX = static_cast<int>(xs.size());
            plan.bricksZ = static_cast<int>(zs.size());
            plan.layout = cells > 1 ? "bricks" : "slabs";
            break;
        }
        const bool finest = static_cast<int>(xs.size()) < bx && static_cast<int>(zs.size()) < bz;
        if (finest || bx >= 4096) {
            // What a brick of one leaf at the middle of the bake needs.
            BakeOptions one = options;
            const openvdb::Coord c = openvdb::Coord::round(plan.box.getCenter());
            one.regionMm = regionOf(openvdb::CoordBBox(openvdb::Coord(c.x() & ~7, c.y() & ~7, c.z() & ~7),
                                                       openvdb::Coord((c.x() & ~7) + 7, (c.y() & ~7) + 7, (c.z() & ~7) + 7)),
                                    options.voxelMm);
            throw InputError::forParameter(
                "PlanRequest::maxMemoryBytes",
                formatBytes(r.maxMemoryBytes) +
                    " per shard is below what even a brick of one leaf (8³ voxels) needs, about " +
                    formatBytes(estimateBake(config, one).totalBytes) +
                    " with the field's tables; allow more memory, or use a larger " + option("BakeOptions::voxelMm"));
        }
        bx = std::max(bx + 1, bx * 2);
        bz = std::max(bz + 1, bz * 2);
    }
    const int n = static_cast<int>(plan.shards.size());
    const std::string folder = r.shardFolder.empty() ? "" : r.shardFolder + "/";
    plan.calibration = r.calibrate ? calibrate(config, options, plan.box) : Calibration{};
    const double perVoxel =
        plan.calibration.measured ? plan.calibration.coreSecondsPerVoxel : kDefaultCoreSecondsPerVoxel;
    for (int k = 0; k < n; ++k) {
        Shard& s = plan.shards[static_cast<size_t>(k)];
        s.index = k;
        s.file = folder + shardFileName(k, n);
        // Disk: the calibration's encoded bytes per voxel where it was measured (the memory-based
        // figure was a fifth low for the default config's Blosc-compressed grids).
        s.diskBytes = plan.calibration.measured ? plan.calibration.fileBytes(static_cast<double>(s.estimate.activeVoxels))
                                                : vdbFileEstimate(s.estimate.gridBytes);
        s.seconds = 0.5 + static_cast<double>(s.estimate.activeVoxels) * perVoxel / plan.threadsPerShard;
    }
    plan.id = planId(identityOf(plan));
    return plan;
}

BakeOptions shardOptions(const ShardPlan& plan, int k) {
    BakeOptions o = plan.options;
    o.regionMm = regionOf(plan.shards.at(static_cast<size_t>(k)).box, plan.options.voxelMm);
    o.extraMetadata = {{kPlanKey, plan.id},
                       {kShardKey, std::to_string(k) + "/" + std::to_string(plan.shards.size())}};
    return o;
}

BoxMm planBoundsMm(const ShardPlan& plan) {
    const double s = plan.options.voxelMm;
    return {Vec3d(plan.box.min().x(), plan.box.min().y(), plan.box.min().z()) * s,
            Vec3d(plan.box.max().x(), plan.box.max().y(), plan.box.max().z()) * s};
}

std::vector<int> shardsTouching(const ShardPlan& plan, const BoxMm& box, double pad) {
    std::vector<int> out;
    const double s = plan.options.voxelMm;
    for (const Shard& sh : plan.shards) {
        const BoxMm b = regionOf(sh.box, s);
        const bool apart = b.hi.x < box.lo.x - pad || b.lo.x > box.hi.x + pad || b.hi.y < box.lo.y - pad ||
                           b.lo.y > box.hi.y + pad || b.hi.z < box.lo.z - pad || b.lo.z > box.hi.z + pad;
        if (!apart) out.push_back(sh.index);
    }
    return out;
}


namespace {

std::string duration(double s) {
    char buf[64];
    if (s < 120) std::snprintf(buf, sizeof buf, "%.1f s", s);
    else if (s < 7200) std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
    else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
    return buf;
}

}  // namespace

std::string formatPlan(const ShardPlan& p, const std::vector<std::string>& status) {
    std::ostringstream o;
    const size_t n = p.shards.size();
    double worstMem = 0, worstDisk = 0, worstTime = 0, disk = 0, coreSeconds = 0;
    uint64_t fewest = UINT64_MAX, most = 0;
    for (const Shard& s : p.shards) {
        worstMem = std::max(worstMem, s.estimate.totalBytes);
        worstDisk = std::max(worstDisk, s.diskBytes);
        worstTime = std::max(worstTime, s.seconds);
        disk += s.diskBytes;
        coreSeconds += s.seconds * p.threadsPerShard;
        fewest = std::min(fewest, s.estimate.activeVoxels);
        most = std::max(most, s.estimate.activeVoxels);
    }
    const double s = p.options.voxelMm;
    o << "plan " << p.id << ": " << n << (p.layout == "bricks" ? " bricks" : " slabs");
    if (p.layout == "bricks") o << " (" << p.bricksX << " × " << p.bricksZ << " columns across, slabs along y)";
    else o << " along the tree's axis (y)";
    o << ", leaf-aligned, at " << formatNumber(s) << " mm";
    if (p.maxMemoryBytes > 0) o << ", each within " << formatBytes(p.maxMemoryBytes);
    o << "\n";
    o << "  single bake: " << (p.total.exact ? "" : "about ") << p.total.activeVoxels << " voxels, "
      << p.options.grids.size() << " grids, memory " << formatBytes(p.total.totalBytes) << "\n";
    o << "  per shard:   " << fewest << " … " << most << " voxels, memory up to " << formatBytes(worstMem)
      << ", disk up to " << formatBytes(worstDisk) << ", time up to " << duration(worstTime) << " on "
      << p.threadsPerShard << (p.threadsPerShard == 1 ? " core" : " cores") << "\n";
    o << "  in all:      disk " << formatBytes(disk) << ", " << formatSignificant(coreSeconds / 3600, 3)
      << " core-hours\n";
    if (p.calibration.measured && !p.calibration.bytesPerVoxel.empty()) {
        std::string each;
        for (const Attribute* g : p.options.grids)  // in the file's order (a manifest's JSON sorts them)
            for (const auto& [name, bytes] : p.calibration.bytesPerVoxel)
                if (name == g->name) each += (each.empty() ? "" : ", ") + name + " " + formatDecimals(bytes, 2);
        o << "  disk:        measured here: " << formatDecimals(p.calibration.bytesPerVoxelTotal(), 1) << " bytes per voxel (" << each << ")\n";
    } else {
        o << "  disk:        an estimate (0.6 of the grids' memory), not measured\n";
    }
    if (p.calibration.measured)
        o << "  time:        measured here: " << formatSignificant(p.calibration.coreSecondsPerVoxel * 1e6, 3)
          << " µs per voxel and core (a bake of " << p.calibration.voxels << " voxels in "
          << formatDecimals(p.calibration.seconds, 2) << " s on " << p.calibration.threads << " threads)\n";
    else
        o << "  time:        an estimate (" << formatSignificant(kDefaultCoreSecondsPerVoxel * 1e6, 3)
          << " µs per voxel and core, xylo's figure for this kind of machine), not measured\n";
    const bool all = n <= 24;
    o << "  shard  y rows (mm)              voxels     memory     disk       time     file\n";
    for (size_t k = 0; k < n; ++k) {
        if (!all && k == 8) o << "  …\n";
        if (!all && k >= 8 && k + 4 < n) continue;
        const Shard& sh = p.shards[k];
        char line[512];
        std::snprintf(line, sizeof line, "  %5zu  %9.2f … %-9.2f  %12llu  %-9s  %-9s  %-7s  %s", k,
                      (sh.box.min().y() - 0.5) * s, (sh.box.max().y() + 0.5) * s,
                      static_cast<unsigned long long>(sh.estimate.activeVoxels), formatBytes(sh.estimate.totalBytes).c_str(),
                      formatBytes(sh.diskBytes).c_str(), duration(sh.seconds).c_str(), sh.file.c_str());
        o << line;
        if (k < status.size() && !status[k].empty()) o << "  " << status[k];
        o << "\n";
    }
    return o.str();
}

}  // namespace xylo
