// Manifests: a plan as JSON, read back with every field checked, and each shard's file checked against it.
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
#include "xylo/core/progress.h"
#include "xylo/shard/shard_detail.h"

namespace xylo {

namespace fs = std::filesystem;
using namespace shard_detail;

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

}  // namespace xylo
