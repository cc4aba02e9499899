// `xylo info FILE.vdb [--json]`: grids, types, voxel counts, bounds in mm, ranges, metadata.
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "xylo/vdb/info.h"
#include "xylo/shard/shard.h"
#include "xylo/core/format.h"

namespace xylo::cli {

Runner addInfo(CLI::App& app) {
    auto* cmd = app.add_subcommand("info", "Describe a .vdb: grids, types, active voxels, bounds (mm), ranges, metadata");
    auto path = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    auto brief = std::make_shared<bool>(false);
    cmd->add_option("FILE", *path, "a .vdb file, or a plan's manifest (.json: the plan and which shards are there)")
        ->required();
    cmd->add_flag("--json", *json, "print JSON instead of text");
    cmd->add_flag("--brief", *brief, "a line per grid and the metadata, without the resolved config");
    return [path, json, brief] {
        if (isManifestPath(*path)) {
            // A manifest: the plan, and each shard's file as it stands (present and its size, or
            // missing; `xylo verify MANIFEST` checks them).
            const ShardPlan plan = readManifest(*path);
            std::vector<std::string> status;
            nlohmann::json j = manifestJson(plan);
            int present = 0;
            for (size_t k = 0; k < plan.shards.size(); ++k) {
                std::error_code ec;
                const std::string file = shardPath(*path, plan, static_cast<int>(k));
                const auto size = std::filesystem::file_size(file, ec);
                status.push_back(ec ? "missing" : "present, " + formatBytes(static_cast<double>(size)));
                present += ec ? 0 : 1;
                j["shards"][k]["present"] = !ec;
            }
            if (*json) std::cout << j.dump(2) << "\n";
            else
                std::cout << *path << ": " << formatPlan(plan, status) << present << " of " << plan.shards.size()
                          << " shards present (xylo verify " << *path << " checks them)\n";
            return 0;
        }
        const FileSummary s = summarizeVdb(*path);
        if (*json) std::cout << summaryToJson(s).dump(2) << "\n";
        else std::cout << formatSummary(s, *brief);
        return 0;
    };
}

}  // namespace xylo::cli
