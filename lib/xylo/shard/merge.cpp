// The merge of a plan's shards into the one file a single bake would have written.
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

MergeStats mergeShards(const std::string& manifestPath, const ShardPlan& plan, const std::string& out,
                       Reporter* reporter) {
    const auto start = std::chrono::steady_clock::now();
    const int n = static_cast<int>(plan.shards.size());
    std::string problems;
    int bad = 0;
    std::vector<int> missing;
    {
        Stage bar(reporter, "verify", static_cast<uint64_t>(n));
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
        throw IncompleteShards(manifestPath + ": " + std::to_string(bad) + " of " + std::to_string(n) +
                                   " shards are not complete:" + problems,
                               manifestPath, std::move(missing));
    }
    MergeStats stats;
    const openvdb::MetaMap metadata = bakeMetadata(plan.config, plan.options);
    VdbStreamWriter writer(out, metadata, static_cast<int>(plan.options.grids.size()));
    Stage bar(reporter, "merge", static_cast<uint64_t>(n) * plan.options.grids.size());
    for (const Attribute* a : plan.options.grids) {
        openvdb::GridBase::Ptr merged;
        uint64_t voxels = 0;
        for (int k = 0; k < n; ++k) {
            throwIfInterrupted(reporter);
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
    stats.fileBytes = writer.commit(reporter);
    stats.contentHash = writer.contentHash();
    stats.seconds = seconds(start);
    return stats;
}

}  // namespace xylo
