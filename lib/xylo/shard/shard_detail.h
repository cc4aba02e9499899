// What the files of shard/ share: the manifest's format, the plan's identity, boxes as regions
// and as JSON. Private to shard/ (not installed, not included from elsewhere).
#pragma once

#include <chrono>
#include <string>

#include <nlohmann/json.hpp>
#include <openvdb/openvdb.h>

#include "xylo/shard/shard.h"

namespace xylo::shard_detail {

inline constexpr int kManifestVersion = 1;
inline constexpr const char* kManifestFormat = "xylo-shard-manifest";
/// xylo's own figure when no calibration is run: the default config's bake on this kind of
/// machine (README, "Speed of the bake": about 0.4 µs per voxel and core to compute, a tenth
/// more to hash and write), rounded up.
inline constexpr double kDefaultCoreSecondsPerVoxel = 0.6e-6;

inline double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

/// The region (mm) that bakes exactly the voxels of `box`: half a voxel beyond their centres.
inline BoxMm regionOf(const openvdb::CoordBBox& box, double s) {
    return {Vec3d(box.min().x() - 0.5, box.min().y() - 0.5, box.min().z() - 0.5) * s,
            Vec3d(box.max().x() + 0.5, box.max().y() + 0.5, box.max().z() + 0.5) * s};
}

inline nlohmann::json boxJson(const openvdb::CoordBBox& b) {
    return {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()};
}
inline nlohmann::json mmJson(const BoxMm& b) { return {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z}; }

/// The plan's id: 32 hex digits of the hash of its identity.
std::string planId(const nlohmann::json& identity);
/// What a plan's id covers: what its shards' voxels depend on, and where they go.
nlohmann::json identityOf(const ShardPlan& p);

}  // namespace xylo::shard_detail
