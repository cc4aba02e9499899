// The two slice sources: the config's WoodField and a .vdb's grids sampled trilinearly.
#include "xylo/slice/source.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <openvdb/tools/Interpolation.h>

#include "xylo/bake/bake.h"
#include "xylo/shard/shard.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"

namespace xylo {

namespace {

class ConfigSource final : public SliceSource {
public:
    ConfigSource(const LogConfig& config, std::string name, const BoxMm& domain, double footprintMm)
        : mField(config, domain, footprintMm), mName(std::move(name)) {}
    void sample(const Lattice& lattice, const Footprint& footprint, const FieldOutputs& out) const override {
        mField.sample(lattice, footprint, out);
    }
    bool has(const Attribute& a) const override { return a.availableIn(mField.config()); }
    std::string description() const override { return "config " + mName; }
    std::string configToml() const override { return toToml(mField.config()); }
    BoxMm bounds() const override { return mField.logBounds(); }

private:
    WoodField mField;
    std::string mName;
};

class VdbSource final : public SliceSource {
public:
    explicit VdbSource(const std::string& path) : VdbSource(std::vector<std::string>{path}, "vdb " + path) {}
    /// Several files of one bake (a plan's shards): their grids merged by name, the first's metadata.
    VdbSource(const std::vector<std::string>& paths, std::string description)
        : mPath(paths.at(0)), mDescription(std::move(description)) {
        const std::string& path = paths[0];
        VdbContents c = readVdb(path);
        if (!c.note.empty()) mNote = path + ": unverifiable: " + c.note;
        for (size_t i = 1; i < paths.size(); ++i) {
            VdbContents more = readVdb(paths[i]);
            for (const auto& g : more.grids) {
                auto same = std::find_if(c.grids.begin(), c.grids.end(),
                                         [&](const openvdb::GridBase::Ptr& h) { return h->getName() == g->getName(); });
                if (same == c.grids.end()) throw InputError(paths[i] + ": grid " + g->getName() + " is not in " + path);
                mergeGridInto(**same, *g);
            }
        }
        std::string units = "m";
        if (auto m = c.metadata->getMetadata<openvdb::StringMetadata>("xylo:units")) units = m->value();
        if (auto m = c.metadata->getMetadata<openvdb::StringMetadata>("xylo:config")) mConfig = m->value();
        if (auto m = c.metadata->getMetadata<openvdb::StringMetadata>("xylo:up")) {
            if (m->value() != "y" && m->value() != "z")
                throw InputError(path + ": metadata xylo:up is \"" + m->value() + "\"; expected y or z");
            mUp = m->value() == "z" ? WorldUp::Z : WorldUp::Y;
        }
        mMmPerUnit = units == "mm" ? 1.0 : 1000.0;
        for (const auto& g : c.grids) {
            if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(g)) mFloat[g->getName()] = f;
            else if (auto v = openvdb::GridBase::grid<openvdb::Vec3SGrid>(g)) mVec[g->getName()] = v;
        }
        // The grid that says where the log is: a dense attribute's (vessel and ray are sparse),
        // a float one if there is one.
        std::string dense;
        for (const Attribute& a : attributeTable()) {
            if (a.sparse) continue;
            dense += (dense.empty() ? "" : ", ") + std::string(a.name);
            if (!mReference && a.components() == 1 && has(a)) mReference = mFloat.at(a.name);
        }
        for (const Attribute& a : attributeTable())
            if (!mReference && !mReferenceVec && !a.sparse && a.components() == 3 && has(a))
                mReferenceVec = mVec.at(a.name);
        if (!mReference && !mReferenceVec) throw InputError(path + ": holds none of xylo's dense grids (" + dense + ")");
        const openvdb::GridBase& ref = mReference ? static_cast<const openvdb::GridBase&>(*mReference)
                                                  : static_cast<const openvdb::GridBase&>(*mReferenceVec);
        mTransform = ref.transform().copy();
        mBounds = logBoxOf(ref.transform(), ref.evalActiveVoxelBoundingBox(), mMmPerUnit, mUp);
    }

    /// The name of the grid that says where the log is, among `names`: a dense attribute's, a
    /// float one if there is one (vessel and ray are sparse).
    static std::string referenceName(const std::vector<std::string>& names) {
        auto has = [&](const char* n) { return std::find(names.begin(), names.end(), n) != names.end(); };
        for (const int components : {1, 3})
            for (const Attribute& a : attributeTable())
                if (!a.sparse && a.components() == components && has(a.name)) return a.name;
        return {};
    }

    /// The centres of the voxels of `bb` in the log frame, mm: the grid's transform, then
    /// xylo:up undone.
    static BoxMm logBoxOf(const openvdb::math::Transform& xform, const openvdb::CoordBBox& bb, double mmPerUnit,
                          WorldUp up) {
        Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
        for (int corner = 0; corner < 8; ++corner) {
            const openvdb::Coord ijk(corner & 1 ? bb.max().x() : bb.min().x(), corner & 2 ? bb.max().y() : bb.min().y(),
                                     corner & 4 ? bb.max().z() : bb.min().z());
            const openvdb::Vec3d w = xform.indexToWorld(ijk) * mmPerUnit;
            const Vec3d p = worldToLogAxes(up, Vec3d{w.x(), w.y(), w.z()});
            for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
        }
        return {lo, hi};
    }

    bool has(const Attribute& a) const override {
        return a.components() == 1 ? mFloat.count(a.name) > 0 : mVec.count(a.name) > 0;
    }
    std::string description() const override { return mDescription; }
    const std::string& note() const { return mNote; }  ///< why the file is unverifiable, or empty
    std::string configToml() const override { return mConfig; }
    BoxMm bounds() const override { return mBounds; }

    void sample(const Lattice& lat, const Footprint&, const FieldOutputs& out) const override {
        using FloatAcc = openvdb::FloatGrid::ConstAccessor;
        using VecAcc = openvdb::Vec3SGrid::ConstAccessor;
        // An accessor per output (none where the file lacks the grid: zeros).
        std::vector<std::optional<FloatAcc>> floats(out.count);
        std::vector<std::optional<VecAcc>> vecs(out.count);
        for (int q = 0; q < out.count; ++q) {
            const Attribute& a = *out.outputs[q].attribute;
            if (a.components() == 1) {
                if (const auto it = mFloat.find(a.name); it != mFloat.end()) floats[q] = it->second->getConstAccessor();
            } else if (const auto it = mVec.find(a.name); it != mVec.end()) {
                vecs[q] = it->second->getConstAccessor();
            }
        }
        std::optional<FloatAcc> refF;
        std::optional<VecAcc> refV;
        if (mReference) refF = mReference->getConstAccessor();
        else refV = mReferenceVec->getConstAccessor();
        const double toWorld = 1.0 / mMmPerUnit;
        // xylo's own Y-up bakes: index = mm / (voxel · mm per unit), as slices of them always were.
        const bool plainScale = mUp == WorldUp::Y && mTransform->mapType() == openvdb::math::UniformScaleMap::mapType();
        const double toIndex = 1.0 / (mTransform->voxelSize()[0] * mMmPerUnit);
        for (int i = 0; i < lat.count[0]; ++i)
            for (int j = 0; j < lat.count[1]; ++j)
                for (int k = 0; k < lat.count[2]; ++k) {
                    const Vec3d p = lat.point(i, j, k);
                    const int64_t o = i * lat.stride[0] + j * lat.stride[1] + k * lat.stride[2];
                    // Log frame (mm) → world (xylo:up, units) → index, by the grid's own transform.
                    const Vec3d w = logToWorldAxes(mUp, p) * toWorld;
                    const openvdb::Vec3d x = plainScale ? openvdb::Vec3d(p.x * toIndex, p.y * toIndex, p.z * toIndex)
                                                        : mTransform->worldToIndex(openvdb::Vec3d(w.x, w.y, w.z));
                    const openvdb::Coord nearest(static_cast<int32_t>(std::lround(x.x())),
                                                 static_cast<int32_t>(std::lround(x.y())),
                                                 static_cast<int32_t>(std::lround(x.z())));
                    const bool inside = refF ? refF->isValueOn(nearest) : refV->isValueOn(nearest);
                    if (out.inside) out.inside[o] = inside ? 1 : 0;
                    for (int q = 0; q < out.count; ++q) {
                        const Attribute& a = *out.outputs[q].attribute;
                        float* dst = out.outputs[q].data;
                        if (a.components() == 1) {
                            dst[o] = (inside && floats[q]) ? openvdb::tools::BoxSampler::sample(*floats[q], x) : 0.0f;
                            continue;
                        }
                        openvdb::Vec3s v = (inside && vecs[q]) ? openvdb::tools::BoxSampler::sample(*vecs[q], x)
                                                               : openvdb::Vec3s(0.0f);
                        if (a.kind == AttributeKind::Direction) {
                            // Interpolated directions are renormalised, in the log frame; +y (the
                            // pith's) where none is.
                            const float len = v.length();
                            if (len > 0 && mUp != WorldUp::Y) {
                                const Vec3d l = worldToLogAxes(mUp, Vec3d{v.x(), v.y(), v.z()});
                                v = openvdb::Vec3s(static_cast<float>(l.x), static_cast<float>(l.y), static_cast<float>(l.z));
                            }
                            v = len > 0 ? v / len : openvdb::Vec3s(0, inside ? 1.0f : 0.0f, 0);
                        }
                        for (int c = 0; c < 3; ++c) dst[3 * o + c] = v[c];
                    }
                }
    }

private:
    std::string mNote;
    std::string mPath, mDescription, mConfig;
    double mMmPerUnit = 1000;
    WorldUp mUp = WorldUp::Y;
    openvdb::math::Transform::Ptr mTransform;
    std::map<std::string, openvdb::FloatGrid::ConstPtr> mFloat;
    std::map<std::string, openvdb::Vec3SGrid::ConstPtr> mVec;
    openvdb::FloatGrid::ConstPtr mReference;
    openvdb::Vec3SGrid::ConstPtr mReferenceVec;
    BoxMm mBounds;
};

/// The log's box as the merged file's VdbSource would have it (its reference grid's active
/// voxels), from the statistics OpenVDB writes in each shard's grid metadata: every shard's
/// header is read, none of its trees.
BoxMm manifestBounds(const std::string& path, const ShardPlan& plan) {
    std::vector<std::string> names;
    for (const Attribute* a : plan.options.grids) names.emplace_back(a->name);
    const std::string ref = VdbSource::referenceName(names);
    if (ref.empty()) throw InputError(path + ": the plan bakes none of xylo's dense grids");
    openvdb::CoordBBox all;
    openvdb::math::Transform::Ptr xform;
    initVdb();
    for (size_t k = 0; k < plan.shards.size(); ++k) {
        const std::string file = shardPath(path, plan, static_cast<int>(k));
        std::error_code ec;
        if (!std::filesystem::exists(file, ec)) continue;  // said below if the plane needs it
        try {
            openvdb::io::File f(file);
            f.open(/*delayLoad=*/false);
            const openvdb::GridBase::Ptr g = f.readGridMetadata(ref);
            f.close();
            if (!xform) xform = g->transform().copy();
            const auto count = g->getMetadata<openvdb::Int64Metadata>(openvdb::GridBase::META_FILE_VOXEL_COUNT);
            const auto lo = g->getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MIN);
            const auto hi = g->getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MAX);
            if (!count || !lo || !hi) throw InputError(file + ": grid " + ref + " has no bounding box in its metadata");
            if (count->value() == 0) continue;
            all.expand(openvdb::CoordBBox(openvdb::Coord(lo->value()), openvdb::Coord(hi->value())));
        } catch (const openvdb::Exception& e) {
            throw InputError(file + ": cannot read its header: " + e.what());
        }
    }
    if (!xform || all.empty()) return planBoundsMm(plan);  // no shard there yet: the plan's box
    return VdbSource::logBoxOf(*xform, all, plan.options.units == WorldUnits::Metres ? 1000.0 : 1.0, plan.options.up);
}

}  // namespace

std::unique_ptr<SliceSource> configSource(const LogConfig& config, const std::string& name, const BoxMm& domain,
                                          double footprintMm) {
    return std::make_unique<ConfigSource>(config, name, domain, footprintMm);
}

std::unique_ptr<SliceSource> vdbSource(const std::string& path) { return std::make_unique<VdbSource>(path); }

namespace {

/// A baked source takes no --set, --patch or --species.
void refuseChanges(const std::vector<std::string>& patches, const std::vector<std::string>& sets,
                   const std::string& species, const char* baked) {
    if (!patches.empty() || !sets.empty() || !species.empty())
        throw InputError::forParameter("openSliceSource patches/sets/species", std::string("only a .toml source can be changed; ") + baked);
}

/// A plan's shards within `pad` of `box` (mm) as one source: only those are read. InputError
/// when none is, or one of them is not complete. `what` is what needs them ("the plane"; plural:
/// "the points").
std::unique_ptr<SliceSource> shardsSource(const std::string& path, const ShardPlan& plan, const BoxMm& box, double pad,
                                          const std::string& what, bool plural) {
    const std::vector<int> needed = shardsTouching(plan, box, pad);
    if (needed.empty()) throw InputError(path + ": " + what + (plural ? " miss" : " misses") + " every shard of the plan");
    std::vector<std::string> files;
    std::string missing, list;
    std::vector<int> incomplete;
    for (const int k : needed) {
        const ShardCheck c = checkShard(path, plan, k);
        if (c.status != ShardCheck::Complete) {
            missing += "\n  shard " + std::to_string(k) + " (" + shardPath(path, plan, k) + "): " + c.message;
            incomplete.push_back(k);
        }
        files.push_back(shardPath(path, plan, k));
        list += (list.empty() ? "" : ", ") + std::to_string(k);
    }
    if (!missing.empty())
        throw IncompleteShards(
            path + ": " + what + (plural ? " need" : " needs") + " shards that are not complete:" + missing, path,
            std::move(incomplete));
    return std::make_unique<VdbSource>(files, "manifest " + path + " (shard" + (needed.size() > 1 ? "s " : " ") + list +
                                                  " of " + std::to_string(plan.shards.size()) + ")");
}

/// A baked .vdb, which takes no --set, --patch or --species; its note (unverifiable) a warning.
OpenedSource openVdb(const std::string& path, const std::vector<std::string>& patches,
                     const std::vector<std::string>& sets, const std::string& species) {
    refuseChanges(patches, sets, species, "a .vdb is already baked");
    OpenedSource out;
    auto vdb = std::make_unique<VdbSource>(path);
    if (!vdb->note().empty()) out.warnings.push_back(vdb->note());
    out.source = std::move(vdb);
    return out;
}

void refuseExtension(const std::string& path) {
    throw InputError(path + ": expected a .toml config or a baked .vdb (or a plan's manifest, .json)");
}

}  // namespace

OpenedSource openPointSource(const std::string& path, const std::vector<std::string>& patches,
                             const std::vector<std::string>& sets, const std::string& species, const BoxMm& box,
                             double footprintMm) {
    const std::string ext = std::filesystem::path(path).extension().string();
    OpenedSource out;
    if (ext == ".vdb") {
        out = openVdb(path, patches, sets, species);
    } else if (ext == ".json") {
        refuseChanges(patches, sets, species, "a manifest's shards are baked");
        const ShardPlan plan = readManifest(path);
        out.source = shardsSource(path, plan, box, 2 * plan.options.voxelMm, "the points", true);
    } else if (ext == ".toml" || path.empty()) {  // empty: the embedded default config
        LoadedConfig loaded = loadConfig(configSources(path, sets, patches, species));
        out.warnings = std::move(loaded.warnings);
        out.source = configSource(loaded.config, loaded.sourceName, box, footprintMm);
    } else {
        refuseExtension(path);
    }
    return out;
}

OpenedSource openSliceSource(const std::string& path, const std::vector<std::string>& patches,
                             const std::vector<std::string>& sets, const PlaneRequest& request,
                             const std::string& species) {
    const std::string ext = std::filesystem::path(path).extension().string();
    OpenedSource out;
    if (request.frame == PlaneRequest::Frame::Block && ext != ".toml" && !path.empty())
        throw InputError::forParameter("PlaneRequest::frame", "block: needs a config with a [block] table (.toml, as a "
                                                              "block fit writes), not " + path);
    if (ext == ".vdb") {
        out = openVdb(path, patches, sets, species);
        out.plane = makePlane(request, out.source->bounds());
    } else if (ext == ".json") {
        // A plan's manifest: only the shards the plane's box touches (a pixel and two voxels
        // beyond it, for the trilinear look-up) are read.
        refuseChanges(patches, sets, species, "a manifest's shards are baked");
        const ShardPlan plan = readManifest(path);
        out.plane = makePlane(request, manifestBounds(path, plan));
        out.source = shardsSource(path, plan, planeBounds(out.plane), out.plane.pixelMm + 2 * plan.options.voxelMm,
                                  "the plane", false);
    } else if (ext == ".toml" || path.empty()) {  // empty: the embedded default config
        LoadedConfig loaded = loadConfig(configSources(path, sets, patches, species));
        out.warnings = std::move(loaded.warnings);
        PlaneRequest q = request;
        if (q.frame == PlaneRequest::Frame::Block) {
            const std::optional<Placement> toLog = blockPlacement(loaded.config);
            if (!toLog)
                throw InputError::forParameter("PlaneRequest::frame", "block: " + (path.empty() ? std::string("the default config") : path) +
                                                                          " has no [block] table (block.size_mm, block.placement)");
            const auto& s = *loaded.config.block.sizeMm;
            q.block = PlaneRequest::Block{{s[0], s[1], s[2]}, *toLog};
        }
        out.plane = makePlane(q, WoodField::logBounds(Rings(loaded.config.rings, loaded.config.seed), loaded.config));
        // The vessel tables need only the plane's box (padded by a pixel).
        const BoxMm box = planeBounds(out.plane);
        const Vec3d pad{out.plane.pixelMm, out.plane.pixelMm, out.plane.pixelMm};
        out.source = configSource(loaded.config, loaded.sourceName, {box.lo - pad, box.hi + pad}, out.plane.pixelMm / 2);
    } else {
        refuseExtension(path);
    }
    return out;
}

}  // namespace xylo
