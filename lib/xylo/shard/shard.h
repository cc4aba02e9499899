// Scale-out: a bake split into leaf-aligned shards — slabs along the tree's axis, or bricks
// where one slab would be too big — each baked on its own into a self-contained .vdb; a
// manifest (JSON) that names them; and the merge of the shards into the one file a single
// bake would have written.
//
// Shards are exact: their boundaries are multiples of the leaf size (8 voxels) in index space,
// so every leaf of the single bake lies in one shard whole and is evaluated there from the same
// first voxel (leaf_bake.h, VoxelFrame::lattice). The union of the shards' grids is the single
// bake's voxel for voxel, and the merge's file has the single bake's content hash.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <openvdb/openvdb.h>

#include "xylo/bake/bake.h"
#include "xylo/bake/estimate.h"
#include "xylo/core/error.h"

namespace xylo {

/// Metadata names of a shard's file: the plan's identity and "K/N".
inline constexpr const char* kPlanKey = "xylo:plan";
inline constexpr const char* kShardKey = "xylo:shard";

struct Shard {
    int index = 0;
    openvdb::CoordBBox box;      ///< index space: the voxels this shard holds
    std::string file;            ///< relative to the manifest's folder (a plan without one: as given)
    BakeEstimate estimate;       ///< voxels, leaves, memory
    double diskBytes = 0;        ///< the .vdb's expected size
    double seconds = 0;          ///< expected wall time with the plan's threads per shard
};

/// How long a bake takes here, per voxel, and how many bytes each grid's voxels take in the file:
/// measured on a small bake of the log (calibration), or xylo's own figures (stated as estimates).
struct Calibration {
    bool measured = false;
    double coreSecondsPerVoxel = 0;  ///< compute and write, per voxel, on one core
    uint64_t voxels = 0;             ///< of the calibration bake
    double seconds = 0;              ///< its wall time
    int threads = 0;                 ///< its threads
    /// Each grid's bytes in the calibration's file per voxel of the bake (Blosc-compressed, as a
    /// shard is written; a sparse grid's per voxel of the whole bake, not of its own).
    std::vector<std::pair<std::string, double>> bytesPerVoxel;
    double fileOverheadBytes = 0;  ///< the file's bytes besides its grids (header, metadata, the config)
    /// Σ bytesPerVoxel: a voxel of every grid, in the file.
    double bytesPerVoxelTotal() const;
    /// The .vdb of `voxels` voxels: the overhead and bytesPerVoxelTotal() · voxels (measured only).
    double fileBytes(double voxels) const;
};

struct ShardPlan {
    std::string configToml;  ///< the resolved config (its [bake] section the single bake's)
    LogConfig config;
    BakeOptions options;     ///< the single bake's: voxel, region, grids, half, units, up
    openvdb::CoordBBox box;  ///< the single bake's index box
    std::string layout = "slabs";  ///< "slabs" or "bricks"
    int bricksX = 1, bricksZ = 1;
    double maxMemoryBytes = 0;     ///< the limit each shard was planned within (0: none)
    int threadsPerShard = 1;
    BakeEstimate total;            ///< the single bake's
    Calibration calibration;
    std::vector<Shard> shards;
    std::string id;                ///< 32 hex digits: config, options and boxes (what a shard must match)
};

struct PlanRequest {
    double maxMemoryBytes = 0;  ///< per shard; 0: no limit (then `shards` decides)
    int shards = 1;             ///< at least this many
    int bricksX = 0, bricksZ = 0;  ///< force bricks (both > 0); 0: slabs, bricks only where a slab cannot fit
    int threadsPerShard = 1;
    bool calibrate = true;      ///< time a small bake here (about a second); otherwise xylo's figure
    std::string shardFolder;    ///< shard files' folder, relative to the manifest's ("" : beside it)
};

/// Plans the bake of `config` with `options` in shards. Throws InputError when the bake holds no
/// voxel, or when one leaf-thick brick is over the memory limit (naming both).
ShardPlan planShards(const LogConfig& config, const BakeOptions& options, const PlanRequest& request);

/// The bake options of shard `k`: the single bake's with its region the shard's box (half a
/// voxel beyond its voxels' centres) and the plan's identity in the file's metadata.
BakeOptions shardOptions(const ShardPlan& plan, int k);

/// The manifest: format, the plan's id, config, options, totals, calibration and every shard's
/// box (index and mm), file, voxels, memory, disk and time.
nlohmann::json manifestJson(const ShardPlan& plan);
/// Writes the manifest whole or not at all.
void writeManifest(const std::string& path, const ShardPlan& plan);
/// Reads a manifest; throws InputError naming the file and the key for anything missing or wrong.
ShardPlan readManifest(const std::string& path);
/// A shard's file path: `plan.shards[k].file` relative to the manifest's folder.
std::string shardPath(const std::string& manifestPath, const ShardPlan& plan, int k);
/// True for a path that names a manifest (.json).
bool isManifestPath(const std::string& path);

/// What a shard's file on disk is.
struct ShardCheck {
    enum Status { Complete, Missing, Damaged, Foreign } status = Missing;
    std::string message;      ///< one line, without the path
    std::string contentHash;  ///< when complete
};
/// Complete: the file verifies (content hashes and digest) and is shard k of this plan.
ShardCheck checkShard(const std::string& manifestPath, const ShardPlan& plan, int k);

struct MergeStats {
    uint64_t activeVoxels = 0, fileBytes = 0;
    double seconds = 0;
    double peakGridBytes = 0;  ///< the largest merged grid in memory (the merge holds one at a time)
    std::string contentHash;
};

/// The refusal of work that needs shards of a plan that are missing or damaged (the merge, a
/// slice or sample of the manifest): what() names each (the first eight), shards() holds them
/// all. A front end adds how it bakes one (the command line: xylo bake --manifest M --shard K).
class IncompleteShards : public InputError {
public:
    IncompleteShards(const std::string& message, std::string manifest, std::vector<int> shards)
        : InputError(message), mManifest(std::move(manifest)), mShards(std::move(shards)) {}
    const std::string& manifest() const { return mManifest; }
    const std::vector<int>& shards() const { return mShards; }

private:
    std::string mManifest;
    std::vector<int> mShards;
};

/// Checks every shard is present and complete, then merges them grid by grid (OpenVDB's tree
/// merge; one grid in memory at a time, written as it is finished) into `out`, whole or not at
/// all, with the single bake's metadata: its content hash is the single bake's. Throws
/// InputError naming every missing or damaged shard, and for shards whose voxels overlap.
MergeStats mergeShards(const std::string& manifestPath, const ShardPlan& plan, const std::string& out,
                       Reporter* reporter = nullptr);

/// Merges `from`'s tree into `into`'s (the same grid type; OpenVDB's Tree::merge, MERGE_NODES:
/// nodes moved, not copied; `from` is left empty). Throws RuntimeError for different types.
void mergeGridInto(openvdb::GridBase& into, openvdb::GridBase& from);

/// The shards a box of the log (mm, log frame) touches, padded by `padMm`.
std::vector<int> shardsTouching(const ShardPlan& plan, const BoxMm& box, double padMm);
/// The single bake's box of voxel centres, mm, log frame.
BoxMm planBoundsMm(const ShardPlan& plan);

/// The plan as text: totals, per-shard ranges, calibration, and a line per shard (the first and
/// last when there are many), each followed by `status[k]` when given.
std::string formatPlan(const ShardPlan& plan, const std::vector<std::string>& status = {});

/// A Slurm job array for the plan: DIR/bake.sbatch (one task per shard, --requeue, memory and
/// time from the plan, SLURM_ARRAY_TASK_ID → --shard, a failed attempt requeued up to
/// `retries` times), DIR/merge.sbatch (merges to `mergeOutput` — the merge checks every shard
/// first — and verifies the result; without one, verifies the shards) and DIR/submit.sh
/// (submits both, the merge after the array: afterok). `xylo` is the program the jobs run.
struct SlurmFiles {
    std::string bake, merge, submit;
};
SlurmFiles writeSlurmScripts(const std::string& dir, const std::string& manifestPath, const ShardPlan& plan,
                             const std::string& xylo, const std::string& mergeOutput, int retries = 2,
                             const std::string& partition = "");

}  // namespace xylo
