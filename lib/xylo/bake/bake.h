// Baking the wood field into sparse OpenVDB grids over a log's volume (or a region of it).
//
// Voxel centres sit at integer multiples of the voxel size (indexToWorld(ijk) = ijk·voxel,
// no offset); a voxel is active when its centre lies inside the log and the region, bounds
// included. Work is split per leaf node (8³ voxels) and done in parallel; every voxel is a
// pure function of its centre and footprint, so results do not depend on threads or region.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "xylo/vdb/nanovdb_io.h"
#include "xylo/config/attributes.h"
#include "xylo/config/config.h"
#include "xylo/core/progress.h"
#include "xylo/core/vec.h"

namespace xylo {

enum class WorldUnits { Metres, Millimetres };
const char* unitsName(WorldUnits units);
/// Millimetres per world unit.
double mmPerUnit(WorldUnits units);

/// Which world axis the tree's axis is: +Y (the log frame's, glTF's) or +Z (Blender's and most
/// CAD tools'). With Z the grids' transform turns the log frame by +90° about x — world =
/// (x, −z, y) of the log frame, the log standing upright — and the fibre vectors with it.
enum class WorldUp { Y, Z };
const char* upName(WorldUp up);
/// The world frame's point or direction of a log-frame one, and back.
Vec3d logToWorldAxes(WorldUp up, const Vec3d& v);
Vec3d worldToLogAxes(WorldUp up, const Vec3d& v);

struct BakeOptions {
    double voxelMm = 1.0;
    std::optional<BoxMm> regionMm;   ///< log frame; unset: the whole log
    /// The grids to make (never empty once resolved): rows of attributeTable(), or rows of the
    /// caller's own (recorded by name in xylo:config, which loadConfig then refuses: only the
    /// table's rows are a config's).
    std::vector<const Attribute*> grids;
    bool half = false;               ///< store float grids as half where their attribute allows it
    WorldUnits units = WorldUnits::Metres;
    WorldUp up = WorldUp::Y;         ///< --up: the world axis the tree's axis is (metadata xylo:up)
    int threads = 0;                 ///< 0: all cores
    Reporter* reporter = nullptr;    ///< told how far the bake is, asked whether to stop (may be null)
    /// String metadata added to the file's (a shard's plan and index: shard.h); not in xylo:config.
    std::vector<std::pair<std::string, std::string>> extraMetadata;
};

/// The options a config asks for (the [bake] section), before command-line changes.
BakeOptions bakeOptionsFrom(const LogConfig& config);

/// A grid the bake leaves out of its default set, and why.
struct OmittedGrid {
    std::string name, reason;
};
/// With the default grids (the config's bake.grids names none), leaves out of options.grids
/// those whose effect reaches no voxel of the bake — as vessel and ray are left out when their
/// effect is off: `knot` when no branch's knot comes into the log (or options.regionMm).
/// Grids named in bake.grids (or --grids) stay, empty or not. Returns what it left out.
std::vector<OmittedGrid> omitEmptyGrids(const LogConfig& config, BakeOptions& options);
/// "left out the knot grid: REASON", as the commands' summaries say it.
std::string omittedGridNote(const OmittedGrid& grid);

/// The index-space box of the voxels a bake makes: log bounds ∩ region, voxel centres inside.
/// Empty (min > max) when the region misses the log.
openvdb::CoordBBox bakeIndexBox(const LogConfig& config, const BakeOptions& options);

/// The transform of a bake's grids; throws InputError when OpenVDB cannot represent the voxel
/// size in the chosen units (under ~14.4 µm in metres).
openvdb::math::Transform::Ptr bakeTransform(double voxelMm, WorldUnits units, WorldUp up = WorldUp::Y);

struct BakeStats {
    uint64_t activeVoxels = 0;  ///< voxels inside the log and the region
    uint64_t leaves = 0;        ///< leaf nodes per full grid
    double setupSeconds = 0;    ///< tables (vessels, noise, inverse)
    double computeSeconds = 0;  ///< evaluating the field into leaves
    uint64_t gridBytes = 0;     ///< Σ memUsage() of the grids
};

struct BakeResult {
    openvdb::GridPtrVec grids;
    openvdb::MetaMap metadata;  ///< file metadata: xylo:version, schema, seed, units, config
    BakeStats stats;
};

/// The file metadata of a bake of `config` with `options`: xylo:version, xylo:schema, xylo:seed,
/// xylo:units, xylo:voxel_mm and xylo:config (the config as baked, its [bake] section the options).
openvdb::MetaMap bakeMetadata(const LogConfig& config, const BakeOptions& options);

/// Bakes `config` with `options`. Throws InputError (bad options), Interrupted.
BakeResult bake(const LogConfig& config, const BakeOptions& options);

/// Throws InputError (naming bake.region_mm and the log's extent) when the bake would hold no
/// voxel: its region misses the log, or holds no voxel centre at the voxel size.
void requireVoxels(const LogConfig& config, const BakeOptions& options);

/// A bake written to a .vdb.
struct BakeFile {
    BakeStats stats;
    std::vector<const Attribute*> grids;
    uint64_t fileBytes = 0;
    double writeSeconds = 0, totalSeconds = 0;
    double hashSeconds = 0;  ///< of writeSeconds: the content hashes and the file digest
    std::string contentHash;  ///< the file's (vdb_hash.h)
    NanoVdbFile nano;  ///< with a NanoVDB path: what was written there
};

/// Bakes and writes the grids to `path` whole or not at all (writeVdbAtomic; "writing PATH ..."
/// on stderr while it writes, with options.progress); with `nanoPath`, the same grids as NanoVDB
/// there too (writeNanoVdb), after the .vdb. Throws as bake(), writeVdbAtomic() and writeNanoVdb().
BakeFile bakeToFile(const LogConfig& config, const BakeOptions& options, const std::string& path,
                    const std::string& nanoPath = "");

/// The bake's statistics as JSON, written to `path` whole or not at all: output, active_voxels,
/// leaves, grids, grid_bytes, file_bytes, setup/compute/write/total_seconds, estimated_bytes;
/// with NanoVDB, nanovdb {file, bytes, convert_seconds, write_seconds}.
void writeBakeReport(const std::string& path, const std::string& output, const BakeFile& bake,
                     double estimatedBytes);

}  // namespace xylo
