// `xylo sample SOURCE --at x,y,z [--at ...] [--voxel MM]`: the field's values at points, as JSON.
#include <cmath>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "xylo/config/attributes.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/slice/source.h"

namespace xylo::cli {

namespace {

struct SampleArgs : ConfigArgs {
    std::string voxel;
    std::vector<std::string> at;
};

int runSample(const SampleArgs& a) {
    if (a.at.empty()) throw InputError("sample: expected --at x,y,z (mm, log frame; repeatable)");
    std::vector<Vec3d> points;
    for (const std::string& s : a.at) {
        points.push_back(parseVec3(s, "--at"));
        const Vec3d& p = points.back();
        if (!(std::fabs(p.x) <= 1e7 && std::fabs(p.y) <= 1e7 && std::fabs(p.z) <= 1e7))
            throw InputError("--at: expected a point in mm with each coordinate within ±1e7 (10 km), got " + s);
    }
    double voxelMm = 0;
    if (!a.voxel.empty()) {
        voxelMm = parseNumbers(a.voxel, 1, "--voxel", "a size in mm")[0];
        if (!(voxelMm > 0)) throw InputError("--voxel: expected a size in mm > 0, got " + a.voxel);
    }
    // The source as xylo slice opens it (a config, a .vdb or a plan's shards), bounded by the
    // points' box padded by a millimetre or two voxels.
    BoxMm domain{points[0], points[0]};
    for (const Vec3d& p : points)
        for (int k = 0; k < 3; ++k) domain.lo[k] = std::min(domain.lo[k], p[k]), domain.hi[k] = std::max(domain.hi[k], p[k]);
    const double pad = std::max(1.0, 2 * voxelMm);
    OpenedSource opened = openPointSource(a.config, a.patches, a.sets, a.species,
                                          {domain.lo - Vec3d{pad, pad, pad}, domain.hi + Vec3d{pad, pad, pad}},
                                          voxelMm > 0 ? voxelMm : 0.1);
    for (const std::string& w : opened.warnings) std::cerr << "xylo: warning: " << w << "\n";
    const std::unique_ptr<SliceSource>& source = opened.source;
    // Every attribute the source has, at each point: a point sample, or a voxel's footprint (as
    // `xylo bake` evaluates a voxel centre) with --voxel.
    const Footprint footprint = voxelMm > 0 ? Footprint::voxel(voxelMm) : Footprint{};
    nlohmann::json out = nlohmann::json::array();
    for (const Vec3d& p : points) {
        std::vector<const Attribute*> asked;
        for (const Attribute& attr : attributeTable())
            if (source->has(attr)) asked.push_back(&attr);
        std::vector<std::vector<float>> values(asked.size());
        uint8_t inside = 0;
        FieldOutputs fo;
        fo.inside = &inside;
        for (size_t i = 0; i < asked.size(); ++i) {
            values[i].assign(asked[i]->components(), 0.0f);
            fo.add(*asked[i], values[i].data());
        }
        Lattice lat;
        lat.origin = p;
        lat.count[0] = lat.count[1] = lat.count[2] = 1;
        lat.stride[0] = lat.stride[1] = lat.stride[2] = 0;
        source->sample(lat, footprint, fo);
        nlohmann::json j;
        j["at_mm"] = {p.x, p.y, p.z};
        j["inside"] = inside != 0;
        for (size_t i = 0; i < asked.size(); ++i) {
            if (asked[i]->components() == 1) j[asked[i]->name] = values[i][0];
            else j[asked[i]->name] = values[i];
        }
        out.push_back(j);
    }
    std::cout << out.dump(2) << "\n";
    return 0;
}

}  // namespace

Runner addSample(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "sample", "Print the field's values at points (mm, log frame) of a config, a baked .vdb or a plan's shards, as JSON");
    auto a = std::make_shared<SampleArgs>();
    addConfigOptions(cmd, *a, "SOURCE", "a log config (.toml), a baked .vdb or a plan's manifest (.json: its shards)");
    cmd->add_option("--at", a->at, "x,y,z: a point in mm, log frame (repeatable)")->expected(1)->take_all();
    cmd->add_option("--voxel", a->voxel,
                    "a config's footprint: a voxel of this size in mm, as xylo bake evaluates a voxel (default: a point)");
    return [a] { return runSample(*a); };
}

}  // namespace xylo::cli
