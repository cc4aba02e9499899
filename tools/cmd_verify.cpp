// `xylo verify FILE.vdb... [--json]`: is each file what xylo wrote? And the hidden reader
// helper `xylo __check-vdb` that verify, info, slice and convert run files whose bytes xylo
// cannot vouch for through (vdb_io.h).
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "xylo/shard/shard.h"
#include "xylo/vdb/vdb_io.h"

namespace xylo::cli {

Runner addVerify(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "verify", "Check .vdb files against their content hashes and file digest: verified, unverifiable "
                  "(no hash: another tool wrote it), damaged or unreadable. Exit 0 when all are verified, 1 when "
                  "some are unverifiable, 2 when any is damaged or unreadable (or a manifest's shard is missing or another plan's)");
    auto paths = std::make_shared<std::vector<std::string>>();
    auto json = std::make_shared<bool>(false);
    cmd->add_option("FILE", *paths, "one or more .vdb files, or plans' manifests (.json: every shard checked)")->required();
    cmd->add_flag("--json", *json, "print a JSON array, one object per file");
    return [paths, json] {
        int code = 0;
        nlohmann::json all = nlohmann::json::array();
        for (const std::string& p : *paths) {
            if (isManifestPath(p)) {
                // A plan's manifest: every shard is complete (verified, and this plan's).
                const ShardPlan plan = readManifest(p);
                int complete = 0;
                for (size_t k = 0; k < plan.shards.size(); ++k) {
                    const ShardCheck c = checkShard(p, plan, static_cast<int>(k));
                    const std::string file = shardPath(p, plan, static_cast<int>(k));
                    const char* names[] = {"complete", "missing", "damaged", "foreign"};
                    if (c.status != ShardCheck::Complete) code = 2;
                    else ++complete;
                    if (*json)
                        all.push_back({{"file", file}, {"manifest", p}, {"shard", k}, {"verdict", names[c.status]},
                                       {"message", c.message}, {"content_hash", c.contentHash}});
                    else if (c.status != ShardCheck::Complete || plan.shards.size() <= 24)
                        std::cout << p << ": shard " << k << " (" << file << "): "
                                  << (c.status == ShardCheck::Complete ? "complete, content hash " + c.contentHash
                                                                       : c.message)
                                  << "\n";
                }
                if (!*json)
                    std::cout << p << ": " << complete << " of " << plan.shards.size() << " shards complete"
                              << (complete == static_cast<int>(plan.shards.size()) ? " (xylo merge " + p + " -o OUT.vdb)" : "")
                              << "\n";
                continue;
            }
            const VdbCheck c = verifyVdb(p);
            code = std::max(code, c.verdict == VdbCheck::Verified ? 0 : c.verdict == VdbCheck::Unverifiable ? 1 : 2);
            if (*json) {
                all.push_back({{"file", p},
                               {"verdict", verdictName(c.verdict)},
                               {"message", c.message},
                               {"content_hash", c.contentHash},
                               {"grids", c.grids}});
            } else {
                std::cout << p << ": " << verdictName(c.verdict);
                if (c.verdict == VdbCheck::Verified)
                    std::cout << " (" << c.grids.size() << " grids, content hash " << c.contentHash << ")\n";
                else
                    std::cout << ": " << c.message << "\n";
            }
        }
        if (*json) std::cout << all.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
        return code;
    };
}

Runner addCheckVdb(CLI::App& app) {
    auto* cmd = app.add_subcommand("__check-vdb", "");  // internal; an empty group hides it
    cmd->group("");
    return [] { return runVdbCheckHelper(); };
}

}  // namespace xylo::cli
