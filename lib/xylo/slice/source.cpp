// The two slice sources: the config's WoodField and a .vdb's grids sampled trilinearly.
#include "xylo/slice/source.h"

#include <cmath>
#include <filesystem>
#include <map>

#include <openvdb/tools/Interpolation.h>

#include "xylo/bake/bake.h"
#include "xylo/bake/vdb_io.h"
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
    explicit VdbSource(const std::string& path) : mPath(path) {
        VdbContents c = readVdb(path);
        if (!c.note.empty()) mNote = path + ": unverifiable: " + c.note;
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
        // The active voxels' centres in the log frame (the grid's transform, then xylo:up undone).
        const openvdb::CoordBBox bb = ref.evalActiveVoxelBoundingBox();
        Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
        for (int corner = 0; corner < 8; ++corner) {
            const openvdb::Coord ijk(corner & 1 ? bb.max().x() : bb.min().x(), corner & 2 ? bb.max().y() : bb.min().y(),
                                     corner & 4 ? bb.max().z() : bb.min().z());
            const openvdb::Vec3d w = ref.indexToWorld(ijk) * mMmPerUnit;
            const Vec3d p = worldToLogAxes(mUp, Vec3d{w.x(), w.y(), w.z()});
            for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
        }
        mBounds = {lo, hi};
    }

    bool has(const Attribute& a) const override {
        return a.components() == 1 ? mFloat.count(a.name) > 0 : mVec.count(a.name) > 0;
    }
    std::string description() const override { return "vdb " + mPath; }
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
    std::string mPath, mConfig;
    double mMmPerUnit = 1000;
    WorldUp mUp = WorldUp::Y;
    openvdb::math::Transform::Ptr mTransform;
    std::map<std::string, openvdb::FloatGrid::ConstPtr> mFloat;
    std::map<std::string, openvdb::Vec3SGrid::ConstPtr> mVec;
    openvdb::FloatGrid::ConstPtr mReference;
    openvdb::Vec3SGrid::ConstPtr mReferenceVec;
    BoxMm mBounds;
};

}  // namespace

std::unique_ptr<SliceSource> configSource(const LogConfig& config, const std::string& name, const BoxMm& domain,
                                          double footprintMm) {
    return std::make_unique<ConfigSource>(config, name, domain, footprintMm);
}

std::unique_ptr<SliceSource> vdbSource(const std::string& path) { return std::make_unique<VdbSource>(path); }

OpenedSource openSliceSource(const std::string& path, const std::vector<std::string>& patches,
                             const std::vector<std::string>& sets, const PlaneRequest& request,
                             const std::string& species) {
    const std::string ext = std::filesystem::path(path).extension().string();
    OpenedSource out;
    if (ext == ".vdb") {
        if (!patches.empty() || !sets.empty() || !species.empty())
            throw InputError("--set/--patch/--species: only a .toml source can be changed; a .vdb is already baked");
        auto vdb = std::make_unique<VdbSource>(path);
        if (!vdb->note().empty()) out.warnings.push_back(vdb->note());
        out.source = std::move(vdb);
        out.plane = makePlane(request, out.source->bounds());
    } else if (ext == ".toml") {
        ConfigSources src;
        src.path = path;
        src.patches = patches;
        src.species = species;
        for (const std::string& s : sets) src.overrides.push_back(parseSetOption(s));
        LoadedConfig loaded = loadConfig(src);
        out.warnings = std::move(loaded.warnings);
        out.plane = makePlane(request, WoodField::logBounds(Rings(loaded.config.rings, loaded.config.seed), loaded.config));
        // The vessel tables need only the plane's box (padded by a pixel).
        const BoxMm box = planeBounds(out.plane);
        const Vec3d pad{out.plane.pixelMm, out.plane.pixelMm, out.plane.pixelMm};
        out.source = configSource(loaded.config, path, {box.lo - pad, box.hi + pad}, out.plane.pixelMm / 2);
    } else {
        throw InputError(path + ": expected a .toml config or a baked .vdb");
    }
    return out;
}

}  // namespace xylo
