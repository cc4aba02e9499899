// The Slurm scripts that run a plan: a job array of the shards and the merge after it, from the
// templates of slurm/ (embedded at build time).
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

#include "slurm_templates.inc"  // kEmbeddedTemplates: lib/xylo/shard/slurm/*
#include "xylo/shard/shard_detail.h"

namespace xylo {

namespace fs = std::filesystem;
using namespace shard_detail;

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

/// The embedded template `name` (lib/xylo/shard/slurm/) with its placeholders filled in: `@KEY@`
/// within a line becomes values[KEY]; a line that is nothing but `@KEY@` becomes values[KEY] as it
/// is (its own lines, or nothing when empty). A placeholder without a value is this code's error.
std::string fillTemplate(const std::string& name, const std::map<std::string, std::string>& values) {
    const char* text = nullptr;
    for (const auto& t : kEmbeddedTemplates)
        if (name == t.name) text = t.text;
    if (!text) throw std::logic_error("no embedded template " + name);
    const auto value = [&](const std::string& key) -> const std::string& {
        const auto it = values.find(key);
        if (it == values.end()) throw std::logic_error("template " + name + ": no value for @" + key + "@");
        return it->second;
    };
    std::string out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        if (line.size() > 2 && line.front() == '@' && line.back() == '@' &&
            line.find('@', 1) == line.size() - 1) {
            out += value(line.substr(1, line.size() - 2));
            continue;
        }
        for (size_t at = line.find('@'); at != std::string::npos; at = line.find('@', at)) {
            const size_t end = line.find('@', at + 1);
            if (end == std::string::npos) break;
            const std::string& v = value(line.substr(at + 1, end - at - 1));
            line.replace(at, end - at + 1, v);
            at += v.size();
        }
        out += line + "\n";
    }
    return out;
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
    const std::map<std::string, std::string> common = {
        {"PLAN_ID", plan.id}, {"TAG", tag}, {"DIR", dir}, {"SHARDS", std::to_string(n)},
        {"PARTITION", part}, {"XYLO", quoted(xylo)}};
    auto with = [&](std::map<std::string, std::string> more) {
        more.insert(common.begin(), common.end());
        return more;
    };
    writeScript(files.bake, fillTemplate("bake.sbatch",
                                         with({{"RETRIES", std::to_string(retries)},
                                               {"ATTEMPTS", std::to_string(retries + 1)},
                                               {"LAST_SHARD", std::to_string(n - 1)},
                                               {"THREADS", std::to_string(plan.threadsPerShard)},
                                               {"MEMORY_MB", mb(bakeMemory)},
                                               {"TIME", slurmTime(2 * worstSeconds + 300)},
                                               {"MANIFEST", quoted(manifest)}})));
    // The merge holds one grid at a time: the largest (a Vec3 grid is three floats' worth).
    int components = 0, widest = 1;
    for (const Attribute* a : plan.options.grids) components += a->components(), widest = std::max(widest, a->components());
    const double largestGrid = plan.total.gridBytes * widest / std::max(1, components);
    // With an output, xylo merge checks every shard first (complete, verified, this plan's), then
    // writes the file whole or not at all; `xylo verify` of the result puts its content hash in
    // the log. Without, every shard is verified: complete, this plan's.
    const std::string commands = mergeOutput.empty()
                                     ? "\"$XYLO\" verify " + quoted(manifest) + "\n"
                                     : "\"$XYLO\" merge " + quoted(manifest) + " -o " + quoted(mergeOutput) + "\n" +
                                           "\"$XYLO\" verify " + quoted(mergeOutput) + "\n";
    writeScript(files.merge,
                fillTemplate("merge.sbatch",
                             with({{"MERGE_WHAT", mergeOutput.empty() ? "verify them"
                                                                      : "merge them into " + mergeOutput + " and verify it"},
                                   {"MEMORY_MB", mb(3 * largestGrid + 512e6)},
                                   {"TIME", slurmTime(600 + 2e-8 * static_cast<double>(plan.total.activeVoxels) *
                                                                plan.options.grids.size())},
                                   {"COMMANDS", commands}})));
    writeScript(files.submit, fillTemplate("submit.sh", with({{"DIR_QUOTED", quoted(dir)}})));
    return files;
}

}  // namespace xylo
