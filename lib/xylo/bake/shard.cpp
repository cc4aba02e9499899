// Shard plans (slabs and bricks within a memory limit), manifests, shard checks, the merge, and
// the Slurm scripts that run a plan.
#include "xylo/bake/shard.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <unistd.h>
#include <xxhash.h>

#include "xylo/bake/vdb_hash.h"
#include "xylo/bake/vdb_io.h"
#include "xylo/config/load.h"
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/progress.h"

namespace xylo {

namespace fs = std::filesystem;

namespace {

constexpr int kManifestVersion = 1;
constexpr const char* kManifestFormat = "xylo-shard-manifest";
/// xylo's own figure when no calibration is run: the default config's bake on this kind of
/// machine (README, "Speed of the bake": about 0.4 µs per voxel and core to compute, a tenth
/// more to hash and write), rounded up.
constexpr double kDefaultCoreSecondsPerVoxel = 0.6e-6;

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

/// The region (mm) that bakes exactly the voxels of `box`: half a voxel beyond their centres.
BoxMm regionOf(const openvdb::CoordBBox& box, double s) {
    return {Vec3d(box.min().x() - 0.5, box.min().y() - 0.5, box.min().z() - 0.5) * s,
            Vec3d(box.max().x() + 0.5, box.max().y() + 0.5, box.max().z() + 0.5) * s};
}

nlohmann::json boxJson(const openvdb::CoordBBox& b) {
    return {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()};
}
nlohmann::json mmJson(const BoxMm& b) { return {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z}; }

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
    double total = 0;
    for (double v : profile.voxels) total += v;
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

std::string planId(const nlohmann::json& identity) {
    const std::string text = identity.dump();
    const XXH128_hash_t h = XXH3_128bits(text.data(), text.size());
    return Hash128{h.high64, h.low64}.hex();
}

/// What a plan's id covers: what its shards' voxels depend on, and where they go.
nlohmann::json identityOf(const ShardPlan& p) {
    nlohmann::json shards = nlohmann::json::array();
    for (const Shard& s : p.shards) shards.push_back({{"box", boxJson(s.box)}, {"file", s.file}});
    return {{"config", p.configToml}, {"units", unitsName(p.options.units)}, {"up", upName(p.options.up)},
            {"box", boxJson(p.box)}, {"shards", shards}};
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
    o.progress = false;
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
    plan.options.progress = false;
    plan.options.interrupt = nullptr;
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
            throw InputError("--max-memory: " + formatBytes(r.maxMemoryBytes) +
                             " per shard is below what even a brick of one leaf (8³ voxels) needs, about " +
                             formatBytes(estimateBake(config, one).totalBytes) +
                             " with the field's tables; allow more memory, or use a larger --voxel");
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

namespace {
nlohmann::json bytesPerVoxelJson(const Calibration& c) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [name, bytes] : c.bytesPerVoxel) j[name] = bytes;
    return j;
}
}  // namespace

nlohmann::json manifestJson(const ShardPlan& p) {
    nlohmann::json shards = nlohmann::json::array();
    double disk = 0, coreSeconds = 0, worstMemory = 0;
    for (const Shard& s : p.shards) {
        shards.push_back({{"index", s.index},
                          {"file", s.file},
                          {"index_box", boxJson(s.box)},
                          {"region_mm", mmJson(regionOf(s.box, p.options.voxelMm))},
                          {"active_voxels", s.estimate.activeVoxels},
                          {"memory_bytes", s.estimate.totalBytes},
                          {"disk_bytes", s.diskBytes},
                          {"seconds", s.seconds}});
        disk += s.diskBytes;
        coreSeconds += s.seconds * p.threadsPerShard;
        worstMemory = std::max(worstMemory, s.estimate.totalBytes);
    }
    std::vector<std::string> grids;
    for (const Attribute* a : p.options.grids) grids.emplace_back(a->name);
    return {{"format", kManifestFormat},
            {"version", kManifestVersion},
            {"plan", p.id},
            {"xylo_version", XYLO_VERSION},
            {"layout", p.layout},
            {"bricks", {p.bricksX, p.bricksZ}},
            {"voxel_mm", p.options.voxelMm},
            {"units", unitsName(p.options.units)},
            {"up", upName(p.options.up)},
            {"grids", grids},
            {"half", p.options.half},
            {"index_box", boxJson(p.box)},
            {"bounds_mm", mmJson(planBoundsMm(p))},
            {"max_memory_bytes", p.maxMemoryBytes},
            {"threads_per_shard", p.threadsPerShard},
            {"total",
             {{"active_voxels", p.total.activeVoxels},
              {"exact", p.total.exact},
              {"single_bake_memory_bytes", p.total.totalBytes},
              {"grid_bytes", p.total.gridBytes},
              {"largest_shard_memory_bytes", worstMemory},
              {"disk_bytes", disk},
              {"core_hours", coreSeconds / 3600}}},
            {"calibration",
             {{"measured", p.calibration.measured},
              {"core_seconds_per_voxel",
               p.calibration.measured ? p.calibration.coreSecondsPerVoxel : kDefaultCoreSecondsPerVoxel},
              {"voxels", p.calibration.voxels},
              {"seconds", p.calibration.seconds},
              {"threads", p.calibration.threads},
              {"bytes_per_voxel", bytesPerVoxelJson(p.calibration)},
              {"file_overhead_bytes", p.calibration.fileOverheadBytes}}},
            {"shards", shards},
            {"config", p.configToml}};
}

void writeManifest(const std::string& path, const ShardPlan& plan) {
    writeFileAtomic(path, manifestJson(plan).dump(2) + "\n");
}

bool isManifestPath(const std::string& path) { return fs::path(path).extension() == ".json"; }

std::string shardPath(const std::string& manifestPath, const ShardPlan& plan, int k) {
    const fs::path file(plan.shards.at(static_cast<size_t>(k)).file);
    if (file.is_absolute()) return file.string();
    return (fs::path(manifestPath).parent_path() / file).lexically_normal().string();
}

ShardPlan readManifest(const std::string& path) {
    checkReadable(path);
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text.str());
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path + ": not a manifest: " + e.what());
    }
    auto fail = [&](const std::string& key, const std::string& what) -> InputError {
        return InputError(path + ": manifest key " + key + ": " + what);
    };
    auto need = [&](const nlohmann::json& obj, const char* key, const std::string& where) -> const nlohmann::json& {
        if (!obj.is_object() || !obj.contains(key)) throw fail(where + key, "missing");
        return obj.at(key);
    };
    auto boxOf = [&](const nlohmann::json& v, const std::string& key) {
        if (!v.is_array() || v.size() != 6) throw fail(key, "expected 6 integers");
        int32_t c[6];
        for (int i = 0; i < 6; ++i) {
            if (!v[i].is_number_integer()) throw fail(key, "expected 6 integers");
            c[i] = v[i].get<int32_t>();
        }
        return openvdb::CoordBBox(openvdb::Coord(c[0], c[1], c[2]), openvdb::Coord(c[3], c[4], c[5]));
    };
    // (json's value() and get() throw on another type: the format is checked as what it is.)
    const auto format = j.is_object() ? j.find("format") : j.end();
    if (!j.is_object() || format == j.end() || !format->is_string() || format->get<std::string>() != kManifestFormat)
        throw InputError(path + ": not a manifest of xylo plan (expected \"format\": \"" + kManifestFormat + "\")");
    const nlohmann::json& version = need(j, "version", "");
    if (!version.is_number_integer() || version.get<int64_t>() != kManifestVersion)
        throw fail("version", "expected " + std::to_string(kManifestVersion));
    ShardPlan p;
    try {
        const nlohmann::json& config = need(j, "config", "");
        if (!config.is_string()) throw fail("config", "expected the config's TOML as a string");
        p.configToml = config.get<std::string>();
        p.config = parseConfig(p.configToml, path + " (config)").config;
        p.options = bakeOptionsFrom(p.config);
        const std::string units = need(j, "units", "").get<std::string>(), up = need(j, "up", "").get<std::string>();
        if (units != "m" && units != "mm") throw fail("units", "expected \"m\" or \"mm\"");
        if (up != "y" && up != "z") throw fail("up", "expected \"y\" or \"z\"");
        p.options.units = units == "m" ? WorldUnits::Metres : WorldUnits::Millimetres;
        p.options.up = up == "y" ? WorldUp::Y : WorldUp::Z;
        p.id = need(j, "plan", "").get<std::string>();
        p.layout = need(j, "layout", "").get<std::string>();
        const nlohmann::json& bricks = need(j, "bricks", "");
        if (!bricks.is_array() || bricks.size() != 2) throw fail("bricks", "expected [x, z]");
        p.bricksX = bricks[0].get<int>();
        p.bricksZ = bricks[1].get<int>();
        p.box = boxOf(need(j, "index_box", ""), "index_box");
        p.maxMemoryBytes = need(j, "max_memory_bytes", "").get<double>();
        p.threadsPerShard = need(j, "threads_per_shard", "").get<int>();
        const nlohmann::json& cal = need(j, "calibration", "");
        p.calibration.measured = need(cal, "measured", "calibration.").get<bool>();
        p.calibration.coreSecondsPerVoxel = need(cal, "core_seconds_per_voxel", "calibration.").get<double>();
        p.calibration.voxels = need(cal, "voxels", "calibration.").get<uint64_t>();
        p.calibration.seconds = need(cal, "seconds", "calibration.").get<double>();
        p.calibration.threads = need(cal, "threads", "calibration.").get<int>();
        if (const auto it = cal.find("bytes_per_voxel"); it != cal.end() && it->is_object())  // (newer manifests)
            for (const auto& [name, v] : it->items())
                if (v.is_number()) p.calibration.bytesPerVoxel.emplace_back(name, v.get<double>());
        if (const auto it = cal.find("file_overhead_bytes"); it != cal.end() && it->is_number())
            p.calibration.fileOverheadBytes = it->get<double>();
        const nlohmann::json& total = need(j, "total", "");
        p.total.activeVoxels = need(total, "active_voxels", "total.").get<uint64_t>();
        p.total.exact = need(total, "exact", "total.").get<bool>();
        p.total.totalBytes = need(total, "single_bake_memory_bytes", "total.").get<double>();
        p.total.gridBytes = need(total, "grid_bytes", "total.").get<double>();
        const nlohmann::json& shards = need(j, "shards", "");
        if (!shards.is_array() || shards.empty()) throw fail("shards", "expected a non-empty array");
        uint64_t volume = 0;
        for (size_t k = 0; k < shards.size(); ++k) {
            const std::string where = "shards[" + std::to_string(k) + "].";
            const nlohmann::json& s = shards[k];
            Shard sh;
            sh.index = need(s, "index", where).get<int>();
            if (sh.index != static_cast<int>(k)) throw fail(where + "index", "expected " + std::to_string(k));
            sh.file = need(s, "file", where).get<std::string>();
            if (sh.file.empty()) throw fail(where + "file", "empty");
            sh.box = boxOf(need(s, "index_box", where), where + "index_box");
            sh.estimate.activeVoxels = need(s, "active_voxels", where).get<uint64_t>();
            sh.estimate.totalBytes = need(s, "memory_bytes", where).get<double>();
            sh.diskBytes = need(s, "disk_bytes", where).get<double>();
            sh.seconds = need(s, "seconds", where).get<double>();
            if (sh.box.empty() || !p.box.isInside(sh.box))
                throw fail(where + "index_box", "not inside the plan's index_box");
            volume += sh.box.volume();
            p.shards.push_back(sh);
        }
        if (volume != p.box.volume()) throw fail("shards", "their boxes do not tile the plan's index_box");
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path + ": manifest: " + e.what());
    }
    if (planId(identityOf(p)) != p.id)
        throw fail("plan", "does not match the manifest's config, boxes and files (was it edited? plan again)");
    if (bakeIndexBox(p.config, p.options) != p.box)
        throw fail("index_box", "is not the config's (a manifest of another version of xylo? plan again)");
    return p;
}

ShardCheck checkShard(const std::string& manifestPath, const ShardPlan& plan, int k) {
    ShardCheck c;
    const std::string file = shardPath(manifestPath, plan, k);
    std::error_code ec;
    if (!fs::exists(file, ec)) {
        c.message = "missing";
        return c;
    }
    const VdbCheck v = verifyVdb(file);
    if (v.verdict != VdbCheck::Verified) {
        c.status = ShardCheck::Damaged;
        c.message = std::string(verdictName(v.verdict)) + ": " + v.message;
        return c;
    }
    // Its bytes are xylo's: the header says whose shard it is.
    openvdb::io::File f(file);
    f.open(/*delayLoad=*/false);
    const openvdb::MetaMap::Ptr meta = f.getMetadata();
    f.close();
    const auto planMeta = meta->getMetadata<openvdb::StringMetadata>(kPlanKey);
    const auto shardMeta = meta->getMetadata<openvdb::StringMetadata>(kShardKey);
    const std::string want = std::to_string(k) + "/" + std::to_string(plan.shards.size());
    if (!planMeta || !shardMeta || planMeta->value() != plan.id || shardMeta->value() != want) {
        c.status = ShardCheck::Foreign;
        c.message = planMeta && shardMeta ? "is shard " + shardMeta->value() + " of plan " + planMeta->value() +
                                                ", not shard " + want + " of plan " + plan.id
                                          : "is not a shard of a plan (a single bake?)";
        return c;
    }
    c.status = ShardCheck::Complete;
    c.message = "complete";
    c.contentHash = v.contentHash;
    return c;
}

namespace {

}  // namespace

void mergeGridInto(openvdb::GridBase& into, openvdb::GridBase& from) {
    const bool known = into.apply<openvdb::GridTypes>([&](auto& typed) {
        using GridT = std::decay_t<decltype(typed)>;
        auto* other = dynamic_cast<GridT*>(&from);
        if (!other) throw RuntimeError("grid " + into.getName() + ": shards hold it with different types");
        typed.tree().merge(other->tree(), openvdb::MERGE_NODES);
    });
    if (!known) throw RuntimeError("grid " + into.getName() + ": type " + into.type() + " cannot be merged");
}

namespace {

/// A grid as a shard's file holds it, without what the file added (statistics, its hash).
void stripFileMetadata(openvdb::GridBase& grid) {
    std::vector<std::string> drop;
    for (auto it = grid.beginMeta(); it != grid.endMeta(); ++it)
        if (it->first.rfind("file_", 0) == 0 || it->first == kContentHashKey) drop.push_back(it->first);
    for (const std::string& name : drop) grid.removeMeta(name);
}

}  // namespace

MergeStats mergeShards(const std::string& manifestPath, const ShardPlan& plan, const std::string& out, bool progress,
                       const std::atomic<bool>* interrupt) {
    const auto start = std::chrono::steady_clock::now();
    const int n = static_cast<int>(plan.shards.size());
    std::string problems;
    int bad = 0;
    std::vector<int> missing;
    {
        Progress bar("verify", static_cast<uint64_t>(n), progress);
        for (int k = 0; k < n; ++k) {
            const ShardCheck c = checkShard(manifestPath, plan, k);
            bar.add();
            if (c.status == ShardCheck::Complete) continue;
            if (++bad <= 8) problems += "\n  shard " + std::to_string(k) + " (" + shardPath(manifestPath, plan, k) + "): " + c.message;
            missing.push_back(k);
        }
        bar.finish();
    }
    if (bad > 0) {
        if (bad > 8) problems += "\n  … and " + std::to_string(bad - 8) + " more";
        throw InputError(manifestPath + ": " + std::to_string(bad) + " of " + std::to_string(n) +
                         " shards are not complete:" + problems + "\nbake them with: xylo bake --manifest " +
                         manifestPath + " --shard K (each K above)");
    }
    MergeStats stats;
    const openvdb::MetaMap metadata = bakeMetadata(plan.config, plan.options);
    VdbStreamWriter writer(out, metadata, static_cast<int>(plan.options.grids.size()));
    Progress bar("merge", static_cast<uint64_t>(n) * plan.options.grids.size(), progress);
    for (const Attribute* a : plan.options.grids) {
        openvdb::GridBase::Ptr merged;
        uint64_t voxels = 0;
        for (int k = 0; k < n; ++k) {
            if (interrupt && interrupt->load()) throw Interrupted();
            const std::string file = shardPath(manifestPath, plan, k);
            openvdb::io::File f(file);
            openvdb::GridBase::Ptr g;
            try {
                f.open(/*delayLoad=*/false);
                if (!f.hasGrid(a->name)) throw InputError(file + ": has no grid " + std::string(a->name));
                g = f.readGrid(a->name);
                f.close();
            } catch (const openvdb::Exception& e) {
                throw InputError(file + ": cannot read grid " + std::string(a->name) + ": " + e.what());
            }
            stripFileMetadata(*g);
            voxels += g->activeVoxelCount();
            if (!merged) merged = g;
            else mergeGridInto(*merged, *g);
            bar.add();
        }
        if (merged->activeVoxelCount() != voxels)
            throw RuntimeError(std::string("grid ") + a->name + ": the shards' voxels overlap (" +
                               std::to_string(voxels) + " in the shards, " + std::to_string(merged->activeVoxelCount()) +
                               " merged): the manifest's boxes are not disjoint");
        stats.peakGridBytes = std::max(stats.peakGridBytes, static_cast<double>(merged->memUsage()));
        stats.activeVoxels = std::max<uint64_t>(stats.activeVoxels, voxels);
        writer.add(merged);
    }
    bar.finish();
    stats.fileBytes = writer.commit(interrupt);
    stats.contentHash = writer.contentHash();
    stats.seconds = seconds(start);
    return stats;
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

std::string quoted(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

/// Slurm's --time: D-HH:MM:SS, at least a minute.
std::string slurmTime(double seconds) {
    const int64_t t = std::max<int64_t>(60, static_cast<int64_t>(std::ceil(seconds / 60.0)) * 60);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%lld-%02lld:%02lld:%02lld", static_cast<long long>(t / 86400),
                  static_cast<long long>(t / 3600 % 24), static_cast<long long>(t / 60 % 60),
                  static_cast<long long>(t % 60));
    return buf;
}

void writeScript(const std::string& path, const std::string& text) {
    writeFileAtomic(path, text);
    fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
}

}  // namespace

SlurmFiles writeSlurmScripts(const std::string& dirIn, const std::string& manifestPathIn, const ShardPlan& plan,
                             const std::string& xylo, const std::string& mergeOutputIn, int retries,
                             const std::string& partition) {
    std::error_code ec;
    fs::create_directories(dirIn, ec);
    // A runtime failure: the command checked the folder (checkFolderWritable) before it wrote the
    // manifest, so what fails here is the moment's (a full disk, a quota, a race).
    if (ec) throw RuntimeError(dirIn + ": cannot make the folder: " + ec.message());
    const std::string dir = fs::absolute(dirIn).lexically_normal().string();
    const std::string manifest = fs::absolute(manifestPathIn).lexically_normal().string();
    const std::string mergeOutput = mergeOutputIn.empty() ? "" : fs::absolute(mergeOutputIn).lexically_normal().string();
    fs::create_directories(dir + "/logs", ec);
    const int n = static_cast<int>(plan.shards.size());
    double worstMemory = 0, worstSeconds = 0;
    for (const Shard& s : plan.shards) {
        worstMemory = std::max(worstMemory, s.estimate.totalBytes);
        worstSeconds = std::max(worstSeconds, s.seconds);
    }
    // Memory: the estimate, a quarter more and 256 MB for the program; time: twice the estimate
    // and five minutes (the plan's figure is from a calibration or an estimate, not a promise).
    // With a limit, never more than it (the machine the user planned for), never less than the estimate.
    const double bakeMemory = plan.maxMemoryBytes > 0
                                  ? std::max(worstMemory, std::min(plan.maxMemoryBytes, worstMemory * 1.25 + 256e6))
                                  : worstMemory * 1.25 + 256e6;
    const auto mb = [](double bytes) { return std::to_string(static_cast<int64_t>(std::ceil(bytes / (1 << 20)))); };
    const std::string tag = plan.id.substr(0, 8);
    const std::string part = partition.empty() ? "" : "#SBATCH --partition=" + partition + "\n";
    SlurmFiles files{dir + "/bake.sbatch", dir + "/merge.sbatch", dir + "/submit.sh"};
    // The program: $XYLO when the environment names one (a wrapper, another build), else the plan's.
    const std::string program = "if [ -z \"${XYLO:-}\" ]; then XYLO=" + quoted(xylo) + "; fi\n";
    std::ostringstream bake;
    bake << "#!/bin/bash\n"
         << "# xylo plan " << plan.id << ": one array task per shard (" << n << "), written by xylo plan --slurm.\n"
         << "# A task that fails requeues itself up to " << retries
         << " times; a shard already complete and verified is skipped.\n"
         << "#SBATCH --job-name=xylo-bake-" << tag << "\n"
         << "#SBATCH --array=0-" << n - 1 << "\n"
         << "#SBATCH --requeue\n"
         << "#SBATCH --cpus-per-task=" << plan.threadsPerShard << "\n"
         << "#SBATCH --mem=" << mb(bakeMemory) << "M\n"
         << "#SBATCH --time=" << slurmTime(2 * worstSeconds + 300) << "\n"
         << "#SBATCH --output=\"" << dir << "/logs/bake-%A_%a.out\"\n"  // sbatch takes quotes here
         << "#SBATCH --open-mode=append\n"
         << part
         << "#\n"
         << "# Why the retry is a self-requeue, and why it is done before this script ends:\n"
         << "# - Slurm does not requeue a task that fails by itself (--requeue covers node failures and\n"
         << "#   preemption only), and RequeueExit is the cluster's setting, not a job's: the task asks.\n"
         << "# - The merge waits with afterok on the whole array and --kill-on-invalid-dep=yes: a task that\n"
         << "#   ends FAILED, even for a moment, cancels the merge for good (within seconds, under\n"
         << "#   DependencyParameters=kill_invalid_depend). So the task requeues itself while it still runs:\n"
         << "#   it then never ends FAILED, only goes back to PENDING, and the merge keeps waiting. Only the\n"
         << "#   last allowed attempt's failure is final (and then cancels the merge, as it should).\n"
         << "# - scontrol requeue ends this script (SIGTERM) once Slurm has accepted it: nothing after it\n"
         << "#   runs then. The next attempt (SLURM_RESTART_COUNT=1, 2, ...) appends to the same log.\n"
         << "# - Slurm holds a requeued job for the cluster's credential lifetime (AuthInfo cred_expire,\n"
         << "#   120 s by default) after it has finished ending. `scontrol update StartTime=now` cannot\n"
         << "#   shorten that from here: it would have to run after this script has ended (run inside the\n"
         << "#   job it is accepted but overwritten when the requeue takes effect). Expect that wait per retry.\n"
         << "# - Each attempt bakes the shard into a temporary and renames it whole, and removes a killed\n"
         << "#   attempt's temporary; an attempt finding the shard complete and verified skips it.\n"
         << program
         << "attempt=$(( ${SLURM_RESTART_COUNT:-0} + 1 ))\n"
         << "echo \"shard $SLURM_ARRAY_TASK_ID, attempt $attempt of at most " << retries + 1
         << ", on $(hostname), $(date '+%F %T')\"\n"
         << "\"$XYLO\" bake --manifest " << quoted(manifest)
         << " --shard \"$SLURM_ARRAY_TASK_ID\" --threads \"${SLURM_CPUS_PER_TASK:-" << plan.threadsPerShard << "}\"\n"
         << "status=$?\n"
         << "if [ \"$status\" -ne 0 ] && [ \"$attempt\" -le " << retries << " ]; then\n"
         << "  echo \"shard $SLURM_ARRAY_TASK_ID failed (exit $status) on attempt $attempt; requeueing it\" >&2\n"
         << "  scontrol requeue \"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\" ||\n"
         << "    echo \"shard $SLURM_ARRAY_TASK_ID: scontrol requeue failed; the task fails\" >&2\n"
         << "elif [ \"$status\" -ne 0 ]; then\n"
         << "  echo \"shard $SLURM_ARRAY_TASK_ID failed (exit $status) on attempt $attempt, the last allowed\" >&2\n"
         << "fi\n"
         << "exit \"$status\"\n";
    writeScript(files.bake, bake.str());
    std::ostringstream merge;
    // The merge holds one grid at a time: the largest (a Vec3 grid is three floats' worth).
    int components = 0, widest = 1;
    for (const Attribute* a : plan.options.grids) components += a->components(), widest = std::max(widest, a->components());
    const double largestGrid = plan.total.gridBytes * widest / std::max(1, components);
    merge << "#!/bin/bash\n"
          << "# xylo plan " << plan.id << ": after every shard (afterok), "
          << (mergeOutput.empty() ? "verify them" : "merge them into " + mergeOutput + " and verify it") << ".\n"
          << "#SBATCH --job-name=xylo-merge-" << tag << "\n"
          << "#SBATCH --cpus-per-task=1\n"
          << "#SBATCH --mem=" << mb(3 * largestGrid + 512e6) << "M\n"
          << "#SBATCH --time=" << slurmTime(600 + 2e-8 * static_cast<double>(plan.total.activeVoxels) * plan.options.grids.size()) << "\n"
          << "#SBATCH --output=\"" << dir << "/logs/merge-%j.out\"\n"
          << part << program
          << "set -e\n";
    if (!mergeOutput.empty()) {
        // xylo merge checks every shard first (complete, verified, this plan's), then writes the
        // file whole or not at all; `xylo verify` of the result puts its content hash in the log.
        merge << "\"$XYLO\" merge " << quoted(manifest) << " -o " << quoted(mergeOutput) << "\n"
              << "\"$XYLO\" verify " << quoted(mergeOutput) << "\n";
    } else {
        merge << "\"$XYLO\" verify " << quoted(manifest) << "\n";  // every shard: complete, this plan's
    }
    writeScript(files.merge, merge.str());
    std::ostringstream submit;
    submit << "#!/bin/bash\n"
           << "# Submits xylo plan " << plan.id << ": the bake array, then the merge after it (afterok).\n"
           << "set -euo pipefail\n"
           << "cd " << quoted(dir) << "\n"
           << "array=$(sbatch --parsable bake.sbatch)\n"
           << "array=${array%%;*}\n"
           << "merge=$(sbatch --parsable --dependency=afterok:$array --kill-on-invalid-dep=yes merge.sbatch)\n"
           << "merge=${merge%%;*}\n"
           << "echo \"submitted: bake array $array (" << n << " shards), merge $merge\"\n"
           << "echo \"$array $merge\" > jobs\n";
    writeScript(files.submit, submit.str());
    return files;
}

}  // namespace xylo

namespace xylo {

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
