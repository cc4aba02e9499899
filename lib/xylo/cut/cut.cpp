// `xylo cut` as one library call: intake, placement, part bakes, cutlist.json and the layout,
// made in a staging folder and moved into place together.
#include "xylo/cut/cut.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <nlohmann/json.hpp>

#include "xylo/vdb/vdb_io.h"
#include "xylo/bake/bake.h"
#include "xylo/config/toml_reader.h"  // editDistance
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/cut/layout.h"
#include "xylo/cut/log_fit.h"
#include "xylo/field/wood_field.h"

namespace xylo {

namespace fs = std::filesystem;

namespace {

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string mm(double v) { return formatDecimals(v, 1); }

/// The nearest of `names` to `name`, for "did you mean".
std::string nearest(const std::string& name, const std::vector<std::string>& names) {
    std::string best;
    int bestD = 1 << 30;
    for (const std::string& n : names) {
        const int d = editDistance(name, n);
        if (d < bestD) bestD = d, best = n;
    }
    return bestD <= std::max<int>(2, static_cast<int>(name.size()) / 3) ? best : std::string();
}

/// The request of a part: the cutting list's entry, each unset field from the command line's.
PlacementRequest merged(const PlacementRequest& entry, const PlacementRequest& cli) {
    if (entry.place) return entry;
    PlacementRequest q = entry;
    if (!q.sawing) q.sawing = cli.sawing;
    if (!q.pithDistanceMm) q.pithDistanceMm = cli.pithDistanceMm;
    if (!q.heightMm) q.heightMm = cli.heightMm;
    if (!q.azimuthDeg) q.azimuthDeg = cli.azimuthDeg;
    return q;
}

/// A folder inside outDir that holds the files until every one is made; removed on failure.
class Staging {
public:
    /// A new folder of its own (mkdtemp: never one that exists, so never another run's).
    explicit Staging(const fs::path& outDir) {
        removeStaleTemporaries(outDir.string());
        std::string tmpl = (outDir / (".xylo-cut-" + temporaryTag() + "-XXXXXX")).string();
        if (!mkdtemp(tmpl.data()))
            throw RuntimeError(outDir.string() + ": cannot make a staging folder in it: " + std::strerror(errno));
        mDir = tmpl;
    }
    ~Staging() {
        std::error_code ec;
        fs::remove_all(mDir, ec);  // what is left of this run's own folder
    }
    std::string path(const std::string& name) const { return (mDir / name).string(); }
    /// Moves every staged file into outDir (renames within one file system): each is checked
    /// there first, so that a rename fails only for a reason of the moment.
    void commit(const fs::path& outDir, const std::vector<std::string>& names) {
        for (const std::string& n : names) {
            std::error_code ec;
            if (!fs::is_regular_file(mDir / n, ec)) throw std::logic_error("staging: " + n + " was not made");
            if (fs::is_directory(outDir / n, ec))
                throw InputError((outDir / n).string() + ": a folder is in the way of the file to write there");
        }
        for (const std::string& n : names) {
            std::error_code ec;
            fs::rename(mDir / n, outDir / n, ec);
            if (ec) throw RuntimeError((outDir / n).string() + ": cannot move into place: " + ec.message());
        }
    }

private:
    fs::path mDir;
};

/// The output folder: made when first needed, removed again (if still empty) when the run fails.
class OutputFolder {
public:
    explicit OutputFolder(std::string path) : mPath(std::move(path)) {
        std::error_code ec;
        if (fs::exists(mPath, ec) && !fs::is_directory(mPath, ec))
            throw InputError(mPath + ": -o must name a folder, and this is a file");
        // The nearest folder that exists must be one (a/b/c is made whole).
        fs::path p = fs::absolute(fs::path(mPath)).lexically_normal();
        while (!p.empty() && !fs::exists(p, ec)) p = p.parent_path();
        if (!fs::is_directory(p, ec)) throw InputError(mPath + ": " + p.string() + " is not a folder");
    }
    void make() {
        std::error_code ec;
        if (fs::is_directory(mPath, ec)) return;
        if (!fs::create_directories(mPath, ec)) throw InputError(mPath + ": cannot make the output folder: " + ec.message());
        mMade = true;
    }
    void keep() { mMade = false; }
    ~OutputFolder() {
        std::error_code ec;
        if (mMade) fs::remove(mPath, ec);  // only if empty: remove() leaves a folder with files
    }

private:
    std::string mPath;
    bool mMade = false;
};

/// A part's files' stem: its name with anything but letters, digits, '-', '_' and '.' made '_'.
std::string stemOf(const std::string& part) {
    std::string s = part;
    for (char& c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
    return s;
}
std::string fileNameOf(const std::string& part) { return stemOf(part) + ".vdb"; }

using Say = std::function<void(const std::string&)>;

/// "there is no part NAME (did you mean …?); the parts read are …".
std::string noSuchPart(const std::string& name, const std::vector<std::string>& allNames) {
    const std::string near = nearest(name, allNames);
    std::string list;
    for (const std::string& n : allNames) list += (list.empty() ? "" : ", ") + n;
    return "there is no part " + name + (near.empty() ? "" : " (did you mean " + near + "?)") + "; the parts read are " + list;
}

/// Refuses, before anything is made, what could not be written: a layout or report path.
void checkOutputPaths(const CutOptions& o) {
    if (!o.layout.empty()) {
        checkLayoutPath(o.layout);
        // (Inside the output folder, which this run may make: checked when written.)
        fs::path out = fs::absolute(fs::path(o.outDir)).lexically_normal();
        if (out.filename().empty()) out = out.parent_path();  // "chair/"
        if (fs::absolute(fs::path(o.layout)).lexically_normal().parent_path() != out) checkWritable(o.layout);
    }
    if (!o.report.empty()) checkWritable(o.report);
}

/// Every mesh's parts (the command line's meshes, then the cutting list's), named uniquely, with
/// what cleaning and repair did said; `allNames` gets every part read, before --part selects.
std::vector<MeshPart> readParts(const CutOptions& o, const Cutlist& list, std::vector<std::string>& allNames,
                                CutResult& result, const Say& say) {
    std::vector<std::string> meshes = o.meshes;
    meshes.insert(meshes.end(), list.meshes.begin(), list.meshes.end());
    if (meshes.empty())
        throw InputError("cut: no meshes: give " + option("CutOptions::meshes") +
                         " FILE (repeatable) or a cutting list's meshes = [...]");
    MeshIntakeOptions intake = o.intake;
    if (!o.unitsGiven && list.meshUnits) intake.mmPerUnit = mmPerMeshUnit(*list.meshUnits);

    // A selection cuts the parts it names whatever the others are: their refusals are skipped
    // then, and only a selected part's own refusal stops the cut.
    if (!o.only.empty()) intake.skipUnrepairable = true;

    std::vector<MeshPart> parts;
    std::vector<std::pair<std::string, SkippedPart>> skipped;  // file, part
    std::set<std::string> names;
    std::string refusals;  // every file's, in one run
    for (const std::string& path : meshes) {
        MeshIntakeOptions fileIntake = intake;
        std::string ext = fs::path(path).extension().string();
        for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (!o.unitsGiven && !list.meshUnits && (ext == ".gltf" || ext == ".glb")) {
            fileIntake.mmPerUnit = 1000;  // glTF 2.0 is in metres by its specification
            say(path + ": glTF, read in metres as its specification says (" + option("mmPerMeshUnit") +
                " to say otherwise)");
        }
        MeshIntake in;
        try {
            in = readMeshParts(path, fileIntake);
        } catch (const InputError& e) {
            refusals += (refusals.empty() ? "" : "\n") + std::string(e.what());
            continue;
        }
        for (const std::string& c : in.cleaning) result.cleaning.push_back(path + ": " + c), say(path + ": " + c);
        for (const std::string& w : in.warnings) result.warnings.push_back(w);
        std::vector<std::string> mine;
        for (const MeshPart& p : in.parts) mine.push_back(p.name);
        for (const SkippedPart& s : in.skipped) mine.push_back(s.name);
        for (const std::string& n : mine)
            if (!names.insert(n).second)
                refusals += (refusals.empty() ? "" : "\n") + path + ": its part " + n +
                            " has the name of a part of an earlier mesh; rename one file";
        for (MeshPart& p : in.parts) {
            for (const std::string& rep : p.repairs) say(path + ": part " + p.name + ": " + rep);
            parts.push_back(std::move(p));
        }
        for (SkippedPart& s : in.skipped) skipped.emplace_back(path, std::move(s));
    }
    if (!refusals.empty()) throw InputError(refusals);
    for (const MeshPart& p : parts) allNames.push_back(p.name);
    for (const auto& [path, s] : skipped) allNames.push_back(s.name);
    if (!o.only.empty()) {
        std::vector<MeshPart> kept;
        for (const std::string& n : o.only) {
            for (const auto& [path, s] : skipped) {
                if (s.name != n) continue;
                throw InputError(joined(s.reasons, "\n"));
            }
            auto it = std::find_if(parts.begin(), parts.end(), [&](const MeshPart& p) { return p.name == n; });
            if (it == parts.end()) throw InputError::forParameter("CutOptions::only", noSuchPart(n, allNames));
            if (std::none_of(kept.begin(), kept.end(), [&](const MeshPart& p) { return p.name == n; })) kept.push_back(*it);
        }
        parts = std::move(kept);
    } else {
        for (const auto& [path, s] : skipped) {
            say("skipped part " + s.name + " of " + path + ": " + s.reasons.front() +
                (s.reasons.size() > 1 ? " (and " + std::to_string(s.reasons.size() - 1) + " more problems)" : ""));
            result.skipped.push_back({s.name, path, s.reasons});
        }
        if (parts.empty()) {
            std::string text = "cut: every part is skipped:";
            for (const auto& [path, s] : skipped)
                for (const std::string& r : s.reasons) text += "\n" + r;
            throw InputError(text);
        }
    }
    return parts;
}

/// Each part's files, distinct even where the file system folds case (leg's leg-roughness.png
/// is the colour texture of a part named leg-roughness).
void checkFileNames(const std::vector<MeshPart>& parts, const CutOptions& o) {
    std::map<std::string, std::string> files;
    for (const MeshPart& p : parts) {
        const std::string stem = stemOf(p.name);
        std::vector<std::string> mine;
        if (o.vdb) mine.push_back(fileNameOf(p.name));
        if (o.glb) mine.push_back(stem + ".glb");
        if (o.obj) mine.insert(mine.end(), {stem + ".obj", stem + ".mtl", stem + ".png", stem + "-roughness.png"});
        if (o.exr) mine.push_back(stem + "-maps.exr");
        if (o.tet) mine.insert(mine.end(), {stem + ".vtu", stem + ".inp"});
        for (const std::string& file : mine) {
            std::string key = file;
            for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            auto [it, fresh] = files.emplace(key, p.name);
            if (!fresh)
                throw InputError("parts " + it->second + " and " + p.name + " would both be written to " + file +
                                 "; rename one mesh file");
        }
    }
}

/// What each part asks of its placement: the command line's, under the cutting list's entry.
std::vector<PlacementRequest> placementRequests(const std::vector<MeshPart>& parts, const std::vector<std::string>& allNames,
                                                const Cutlist& list, const CutOptions& o) {
    if (o.place.place && parts.size() > 1)
        throw InputError::forParameter(
            "CutOptions::place", std::to_string(parts.size()) + " parts were read; " + option("CutOptions::place") +
                                     " places one (select it with " + option("CutOptions::only") +
                                     ", or give each part "
                                     "place = [...] in a " +
                                     option("CutOptions::cutlist") + ")");
    std::vector<PlacementRequest> requests(parts.size(), o.place);
    for (const Cutlist::Entry& e : list.entries) {
        auto it = std::find_if(parts.begin(), parts.end(), [&](const MeshPart& p) { return p.name == e.name; });
        if (it == parts.end()) {
            if (std::find(allNames.begin(), allNames.end(), e.name) != allNames.end()) continue;  // not selected
            throw InputError(e.where + ": " + noSuchPart(e.name, allNames));
        }
        requests[it - parts.begin()] = merged(e.request, o.place);
    }
    return requests;
}

/// How a part's textures are laid out: on its own UVs or xylo's charts, at what resolution.
struct TextureChoice {
    bool ownUvs = false;
    double texelsPerMm = 0;
    uint64_t texels = 0;  ///< the atlas's width × height
};

/// A part's texture atlas: the mesh's own UVs, else xylo's charts (the caller names the part).
UvAtlas atlasOf(const MeshPart& part, const TextureChoice& c, const CutOptions& o) {
    return c.ownUvs ? makeAtlasFromUvs(part.mesh, part.cornerUv, c.texelsPerMm, o.maxTexturePx, 4)
                    : makeAtlas(part.mesh, c.texelsPerMm, o.maxTexturePx, 4);
}

/// Whether each part's textures follow its own UVs (where it has usable ones; a warning says why
/// not otherwise), and at what resolution: a part whose atlas would be over the size cap at the
/// default resolution gets the finest that fits, with a warning; at a resolution asked for, it is
/// refused, before any work (each atlas is made once here).
std::vector<TextureChoice> chooseTextures(const std::vector<MeshPart>& parts, const CutOptions& o, CutResult& result,
                                          const Say& say) {
    std::vector<TextureChoice> choices(parts.size(), TextureChoice{false, o.texelsPerMm});
    if (!(o.glb || o.obj || o.exr)) return choices;
    const auto warn = [&](const std::string& w) {
        result.warnings.push_back(w);
        say("warning: " + w);
    };
    for (size_t i = 0; i < parts.size(); ++i) {
        const MeshPart& part = parts[i];
        const std::string uvWhy = part.cornerUv.empty() ? "" : uvProblem(part.mesh, part.cornerUv);
        if (!uvWhy.empty())
            warn(part.source + ": part " + part.name + ": its own UVs are not used: " + uvWhy +
                 "; xylo makes UVs of its own");
        choices[i].ownUvs = !part.cornerUv.empty() && uvWhy.empty();
        try {
            const auto make = [&] {
                const UvAtlas atlas = atlasOf(part, choices[i], o);
                choices[i].texels = static_cast<uint64_t>(atlas.widthPx) * static_cast<uint64_t>(atlas.heightPx);
            };
            try {
                make();
            } catch (const AtlasOverCap& e) {
                if (o.texelsPerMmGiven) throw;
                choices[i].texelsPerMm = e.fitTexelsPerMm();
                make();
                warn(part.source + ": part " + part.name + ": its texture would be over the cap of " +
                     std::to_string(o.maxTexturePx) + " texels at " + option("CutOptions::texelsPerMm") + " " +
                     formatNumber(o.texelsPerMm) + ": made at " + formatNumber(choices[i].texelsPerMm) +
                     " (texels of " + formatSignificant(1 / choices[i].texelsPerMm, 3) +
                     " mm; raise the cap with " + option("makeAtlas maxSizePx") + ", or ask for a resolution with " +
                     option("CutOptions::texelsPerMm") + ")");
            }
        } catch (const InputError& e) {
            throw InputError(part.source + ": part " + part.name + ": " + e.what());
        }
    }
    return choices;
}

/// The work and the files ahead, before any is made: "cutting 19 parts: about 71.1 M voxels and
/// 48.2 M texels, up to about 1.4 GB of files". The bytes are an estimate from what chairs cut
/// from a log with vessels and rays took (a plainer log's files are smaller): the grids' values
/// (half or float as saved) at 0.8 of their size after OpenVDB's Blosc, the textures at 9.5 bytes
/// a texel (the half-float maps after ZIP, the PNGs and the .glb's), the FE meshes at 220 bytes
/// for each of the elements their size makes (about three per regular tetrahedron of it), within
/// their budget.
std::string whatIsToWrite(const std::vector<MeshPart>& parts, const std::vector<PlacedPart>& placed,
                          const std::vector<TextureChoice>& textures, const CutOptions& o) {
    double voxels = 0, texels = 0, bytes = 0;
    double perVoxel = 0;
    for (const Attribute* a : o.bake.grids) perVoxel += a->components() * (o.bake.half && a->halfAllowed ? 2 : 4);
    const double voxelMm3 = o.bake.voxelMm * o.bake.voxelMm * o.bake.voxelMm;
    for (size_t i = 0; i < parts.size(); ++i) {
        const double v = parts[i].volumeMm3 / voxelMm3;
        if (o.vdb) voxels += v, bytes += 0.8 * perVoxel * v;
        const double t = o.glb || o.obj || o.exr ? static_cast<double>(textures[i].texels) : 0;
        texels += t;
        bytes += t * ((o.exr ? 6.5 : 0) + (o.glb ? 1.5 : 0) + (o.obj ? 1.5 : 0));
        if (o.tet) {
            const double size = o.fe.tet.tetSizeMm > 0 ? o.fe.tet.tetSizeMm : 2 * placed[i].box.halfMm[2] / 4;
            double elements = tetElementsAbout(parts[i].volumeMm3, size);
            if (!(o.fe.tet.tetSizeMm > 0)) elements = std::min(elements, static_cast<double>(o.maxFeElements));
            bytes += 220 * elements;
        }
    }
    const auto millions = [](double n) { return formatSignificant(n / 1e6, 3) + " M"; };
    std::string what = "cutting " + std::to_string(parts.size()) + " part" + (parts.size() == 1 ? "" : "s") + ": about ";
    if (o.vdb) what += millions(voxels) + " voxels" + (texels > 0 ? " and " : "");
    if (texels > 0) what += millions(texels) + " texels";
    if (!o.vdb && !(texels > 0)) what += "the FE meshes";
    return what + ", up to about " + formatBytes(bytes) + " of files";
}

/// The files of one part as they are made: in the staging folder, listed for the commit.
struct PartOutput {
    const WoodField& field;
    const LogConfig& config;
    const CutOptions& o;
    Staging& staging;
    std::vector<std::string>& staged;
    CutResult& result;
    const Say& say;

    void grids(CutPart& cp) {
        cp.file = fileNameOf(cp.part.name);
        PartBakeResult baked = bakePart(field, cp.part, cp.placed, o.bake);
        cp.activeVoxels = baked.activeVoxels;
        cp.massKg = baked.massKg;
        cp.voxelVolumeMm3 = baked.voxelVolumeMm3;
        cp.maskSeconds = baked.maskSeconds;
        cp.computeSeconds = baked.computeSeconds;
        const auto writeStart = std::chrono::steady_clock::now();
        {
            Stage writing(o.bake.reporter, "writing " + cp.file, 0);
            writeVdbAtomic(staging.path(cp.file), baked.grids, baked.metadata, o.bake.reporter);
        }
        cp.writeSeconds = seconds(writeStart);
        staged.push_back(cp.file);
        say("wrote " + cp.file + ": " + std::to_string(cp.activeVoxels) + " voxels, " +
            (cp.massKg >= 1 ? formatNumber(std::round(cp.massKg * 1000) / 1000) : formatSignificant(cp.massKg, 3)) + " kg");
    }

    void textures(CutPart& cp, const TextureChoice& choice) {
        const MeshPart& part = cp.part;
        cp.ownUvs = choice.ownUvs;
        const UvAtlas atlas = atlasOf(part, choice, o);
        if (atlas.foldedCharts) {
            const std::string w = part.source + ": part " + part.name + ": " + std::to_string(atlas.foldedCharts) +
                                  " chart" + (atlas.foldedCharts == 1 ? "" : "s") +
                                  " of its surface folded over in projection and were split into their triangles "
                                  "(the texture is as right; it has more seams)";
            result.warnings.push_back(w);
            say("warning: " + w);
        }
        if (atlas.overlappingTexels) {
            const std::string w = part.source + ": part " + part.name + ": its UVs overlap: " +
                                  std::to_string(atlas.overlappingTexels) +
                                  " texels lie in more than one triangle and hold the wood of the first only";
            result.warnings.push_back(w);
            say("warning: " + w);
        }
        TextureOptions to;
        to.threads = o.bake.threads;
        Stage texturing(o.bake.reporter, "texturing " + part.name, 0);
        const SurfaceTextures tex = bakeTextures(field, part.mesh, cp.placed.placement, atlas, to);
        texturing.finish();
        throwIfInterrupted(o.bake.reporter);
        cp.textureSeconds = tex.seconds;
        const std::string texels = std::to_string(atlas.widthPx) + " × " + std::to_string(atlas.heightPx) + " texels" +
                                   (cp.ownUvs ? " on the mesh's own UVs" : " of " + formatSignificant(1 / choice.texelsPerMm, 3) + " mm");
        const RenderMesh surface = o.glb || o.obj ? renderMesh(part.mesh, atlas) : RenderMesh{};  // both files' vertices
        const std::vector<uint8_t> colour = o.glb || o.obj ? colourPng(tex) : std::vector<uint8_t>{};  // both files' too
        if (o.glb) {
            cp.glbFile = stemOf(part.name) + ".glb";
            cp.glbInfo = writeGlb(staging.path(cp.glbFile), part.name, surface, tex, &colour);
            staged.push_back(cp.glbFile);
            say("wrote " + cp.glbFile + ": " + texels + ", " + std::to_string(cp.glbInfo.vertices) + " vertices");
        }
        if (o.obj) {
            cp.objInfo = writeObj(staging.path(stemOf(part.name) + ".obj"), part.name, surface, part.mmPerUnit, tex, &colour);
            for (const std::string* f : {&cp.objInfo.obj, &cp.objInfo.mtl, &cp.objInfo.colourPng, &cp.objInfo.roughnessPng})
                staged.push_back(*f);
            say("wrote " + cp.objInfo.obj + ", " + cp.objInfo.mtl + ", " + cp.objInfo.colourPng + " and " +
                cp.objInfo.roughnessPng + ": " + texels);
        }
        if (o.exr) {
            cp.mapsFile = stemOf(part.name) + "-maps.exr";
            writeTextureMaps(staging.path(cp.mapsFile), part.name, atlas, tex);
            staged.push_back(cp.mapsFile);
            say("wrote " + cp.mapsFile + " (colour, fibre, anisotropy, vessel, ray, dive angle): " + texels);
        }
    }

    static constexpr double kBudgetedTetgenSeconds = 30;

    void feMesh(CutPart& cp) {
        FeOptions fe = o.fe;
        if (!(fe.tet.tetSizeMm > 0)) {  // the default: the least extent / 4, within the element budget
            fe.tet.tetSizeMm = 2 * cp.placed.box.halfMm[2] / 4;
            fe.maxElements = o.maxFeElements;
            // Within the budget TetGen takes seconds (100 000 elements in 1 to 5 s on 2 cores): half a
            // minute is its refinement going on and on (on some rebuilt or sharp-angled surfaces);
            // then it is run without the quality bound, and given as long again.
            fe.tet.timeoutSeconds = std::min(fe.tet.timeoutSeconds, kBudgetedTetgenSeconds);
        }
        fe.threads = o.bake.threads;
        const std::string vtu = stemOf(cp.part.name) + ".vtu", inp = stemOf(cp.part.name) + ".inp";
        Stage meshing(o.bake.reporter, "tetrahedralising " + cp.part.name, 0);
        // TetGen may fail on a surface the checks passed (its quality refinement asserts on some
        // rebuilt surfaces): tried again without it, and beside other outputs the part keeps them,
        // with a warning, rather than the chair failing for one FE mesh.
        try {
            try {
                cp.fe = writeFeMesh(field, cp.part, cp.placed.placement, config, fe, staging.path(vtu), staging.path(inp));
            } catch (const std::runtime_error& e) {
                // (Refused or crashed: InputError; its quality refinement going on and on on some
                // surfaces, past the timeout: RuntimeError.)
                if (std::string(e.what()).rfind("tetgen:", 0) != 0 || !(fe.tet.radiusEdgeRatio > 0)) throw;
                const std::string first = e.what();
                fe.tet.radiusEdgeRatio = 0;
                cp.fe = writeFeMesh(field, cp.part, cp.placed.placement, config, fe, staging.path(vtu), staging.path(inp));
                const std::string w = cp.part.source + ": part " + cp.part.name + ": its FE mesh has no quality bound (" +
                                      first.substr(0, first.find('\n')) + "; meshed again without " +
                                      option("TetOptions::radiusEdgeRatio") + ")";
                result.warnings.push_back(w);
                say("warning: " + w);
            }
        } catch (const std::runtime_error& e) {
            // (TetGen refused or crashed: InputError; killed past its timeout: RuntimeError.)
            if (std::string(e.what()).rfind("tetgen:", 0) != 0 || !(o.vdb || o.glb || o.obj || o.exr)) throw;
            cp.feSkipped = std::string(e.what()).substr(0, std::string(e.what()).find('\n'));
            const std::string w = cp.part.source + ": part " + cp.part.name + ": no FE mesh: " + cp.feSkipped +
                                  " (its other files are written)";
            result.warnings.push_back(w);
            say("warning: " + w);
            return;
        }
        cp.vtu = vtu;
        cp.inp = inp;
        meshing.finish();
        throwIfInterrupted(o.bake.reporter);
        staged.push_back(cp.vtu);
        staged.push_back(cp.inp);
        say("wrote " + cp.vtu + " and " + cp.inp + ": " + std::to_string(cp.fe.elements) + " " +
            (fe.quadratic ? "C3D10" : "C3D4") + " elements of " + mm(cp.fe.tetSizeMm) + " mm" +
            (cp.fe.coarsened ? " (coarser than the least extent / 4, " + mm(fe.tet.tetSizeMm) + " mm, for the budget of " +
                                   std::to_string(o.maxFeElements) + " elements a part; " +
                                   option("TetOptions::tetSizeMm") + " sets the size)"
                             : "") +
            (cp.fe.surfaceRemeshed ? ", its surface remeshed from " + std::to_string(cp.part.mesh.triangles.size()) + " to " +
                                         std::to_string(cp.fe.surfaceTriangles) + " triangles at that size"
                                   : "") +
            ", " + std::to_string(cp.fe.nodes) + " nodes, " + std::to_string(cp.fe.layout.orientations) + " orientations");
    }
};

/// cutlist.json: every part, its placement, volume, mass, repairs and files.
nlohmann::json cutlistJson(const LogConfig& config, const CutOptions& o, const WoodField& logField, double kerfMm,
                           const CutResult& result, const std::vector<std::string>& staged) {
    nlohmann::json j;
    j["xylo"] = XYLO_VERSION;
    j["seed"] = config.seed;
    j["voxel_mm"] = o.bake.voxelMm;
    j["units"] = unitsName(o.bake.units);
    j["up"] = upName(o.bake.up);
    j["log"] = {{"length_mm", config.log.lengthMm},
                {"max_radius_mm", logField.maxRadius()},
                {"rings_years", config.rings.years}};
    if (!result.logGrown.empty()) j["log"]["grown"] = result.logGrown;
    j["kerf_mm"] = kerfMm;
    j["cleaning"] = result.cleaning;
    j["warnings"] = result.warnings;
    nlohmann::json skipped = nlohmann::json::array();
    for (const CutResult::Skipped& s : result.skipped)
        skipped.push_back({{"name", s.name}, {"source", s.source}, {"reasons", s.reasons}});
    j["skipped"] = skipped;
    nlohmann::json list_ = nlohmann::json::array();
    for (const CutPart& cp : result.parts) {
        nlohmann::json p;
        p["name"] = cp.part.name;
        p["source"] = cp.part.source;
        if (!cp.file.empty()) p["file"] = cp.file;
        if (!cp.glbFile.empty()) p["glb"] = cp.glbFile;
        if (!cp.objInfo.obj.empty())
            p["obj"] = {{"obj", cp.objInfo.obj}, {"mtl", cp.objInfo.mtl}, {"color", cp.objInfo.colourPng},
                        {"roughness", cp.objInfo.roughnessPng}};
        if (!cp.mapsFile.empty()) p["maps"] = cp.mapsFile;
        if (!cp.glbFile.empty() || !cp.objInfo.obj.empty() || !cp.mapsFile.empty())
            p["uvs"] = cp.ownUvs ? "own" : "xylo atlas";
        if (!cp.vtu.empty())
            p["fe"] = {{"vtu", cp.vtu},
                       {"inp", cp.inp},
                       {"element_type", cp.fe.nodes > cp.fe.corners ? "C3D10" : "C3D4"},
                       {"elements", cp.fe.elements},
                       {"element_size_mm", cp.fe.tetSizeMm},
                       {"coarsened_for_budget", cp.fe.coarsened},
                       {"nodes", cp.fe.nodes},
                       {"orientations", cp.fe.layout.orientations},
                       {"materials", cp.fe.layout.materials},
                       {"radial_fallbacks", cp.fe.radialFallbacks},
                       {"volume_mm3", cp.fe.volumeMm3}};
        if (!cp.feSkipped.empty()) p["fe_skipped"] = cp.feSkipped;
        p["sawing"] = sawingName(cp.placed.sawing);
        p["placed_as_asked"] = cp.placed.explicitPlace;
        p["pith_distance_mm"] = cp.placed.pithDistanceMm;
        p["height_mm"] = cp.placed.heightMm;
        p["azimuth_deg"] = cp.placed.azimuthDeg;
        p["placement"] = cp.placed.placement.matrix();
        p["box_mm"] = {2 * cp.placed.box.halfMm[0], 2 * cp.placed.box.halfMm[1], 2 * cp.placed.box.halfMm[2]};
        p["volume_mm3"] = cp.part.volumeMm3;
        p["voxel_volume_mm3"] = cp.voxelVolumeMm3;
        p["active_voxels"] = cp.activeVoxels;
        p["mass_kg"] = cp.massKg;
        p["repairs"] = cp.part.repairs;
        if (!cp.part.repairs.empty()) {
            p["volume_before_repair_mm3"] = cp.part.volumeBeforeRepairMm3;
            p["max_displacement_mm"] = cp.part.maxDisplacementMm;
        }
        list_.push_back(p);
    }
    j["parts"] = list_;
    std::vector<std::string> files = staged;
    files.push_back("cutlist.json");
    if (!o.layout.empty()) files.push_back(o.layout);
    j["files"] = files;
    return j;
}

/// Where the time went (not in cutlist.json, which says only what was made).
void writeCutReport(const std::string& path, const CutResult& result) {
    nlohmann::json r;
    r["intake_seconds"] = result.intakeSeconds;
    r["place_seconds"] = result.placeSeconds;
    r["total_seconds"] = result.totalSeconds;
    nlohmann::json ps = nlohmann::json::array();
    for (const CutPart& cp : result.parts)
        ps.push_back({{"name", cp.part.name},
                      {"triangles", cp.part.mesh.triangles.size()},
                      {"active_voxels", cp.activeVoxels},
                      {"setup_seconds", cp.setupSeconds},
                      {"mask_seconds", cp.maskSeconds},
                      {"compute_seconds", cp.computeSeconds},
                      {"write_seconds", cp.writeSeconds},
                      {"texture_seconds", cp.textureSeconds},
                      {"tetgen_seconds", cp.fe.tetgenSeconds},
                      {"fe_frames_seconds", cp.fe.framesSeconds},
                      {"fe_write_seconds", cp.fe.writeSeconds}});
    r["parts"] = ps;
    writeFileAtomic(path, r.dump(2) + "\n");
}

}  // namespace

std::vector<const Attribute*> partDefaultGrids(const LogConfig& config) {
    std::vector<const Attribute*> grids = bakeOptionsFrom(config).grids;
    if (!config.bake.grids.empty()) return grids;
    grids.erase(std::remove_if(grids.begin(), grids.end(),
                               [](const Attribute* a) {
                                   const std::string n = a->name;
                                   return n == "age" || n == "reflectance" || n == "fiber";
                               }),
                grids.end());
    return grids;
}

CutResult cutParts(const LogConfig& asked, const CutOptions& o, const Say& say) {
    const auto start = std::chrono::steady_clock::now();
    CutResult result;
    if (o.outDir.empty()) throw InputError("cut: expected -o DIR (the folder for the part grids and cutlist.json)");
    // The folder is made only once the parts are placed, and removed if the run fails before
    // anything is in it: a refusal leaves nothing behind.
    OutputFolder folder(o.outDir);
    checkOutputPaths(o);

    // The parts: read, selected, their files' names checked, what each asks of its placement.
    Cutlist list;
    if (!o.cutlist.empty()) list = readCutlist(o.cutlist);
    std::vector<std::string> allNames;
    const std::vector<MeshPart> parts = readParts(o, list, allNames, result, say);
    checkFileNames(parts, o);
    const std::vector<PlacementRequest> requests = placementRequests(parts, allNames, list, o);
    result.intakeSeconds = seconds(start);

    // Placement: bark and ends only (a field over no domain builds no vessel tables).
    const auto placeStart = std::chrono::steady_clock::now();
    PackOptions pack = o.pack;
    if (!o.kerfGiven && list.kerfMm) pack.kerfMm = *list.kerfMm;
    if (asked.log.radiusMm) {  // a cap the rings never reach changes nothing: said, not silent
        const WoodField askedLog(asked, BoxMm{Vec3d{0, 0, 0}, Vec3d{0, 0, 0}}, o.bake.voxelMm);
        const Rings& rings = askedLog.rings();
        const double ringsMm = ringsRadiusMm(rings);
        if (*asked.log.radiusMm >= ringsMm) {
            const std::string w = "log.radius_mm = " + formatNumber(*asked.log.radiusMm) +
                                  " changes nothing: it only caps the radius, and the log's " +
                                  std::to_string(rings.years()) + " rings reach " + formatDecimals(ringsMm, 1) +
                                  " mm (rings.years × rings.width_mm, about); more rings.years make a bigger log";
            result.warnings.push_back(w);
            say("warning: " + w);
        }
    }
    LogConfig config = asked;
    std::vector<std::string> grew;
    const std::vector<PlacedPart> placed =
        placeGrowing(config, o.growLog, parts, requests, pack, o.bake.voxelMm, grew);
    const WoodField logField(config, BoxMm{Vec3d{0, 0, 0}, Vec3d{0, 0, 0}}, o.bake.voxelMm);
    if (!grew.empty()) {
        result.logGrown = "grew the log to hold the parts: " + joined(grew, ", ") + " (the bark at " +
                          formatDecimals(logField.maxRadius(), 1) + " mm at the most, " +
                          formatNumber(config.log.lengthMm) + " mm long)";
        say(result.logGrown);
    }
    result.placeSeconds = seconds(placeStart);
    for (size_t i = 0; i < parts.size(); ++i) {
        const PlacedPart& p = placed[i];
        say("part " + parts[i].name + ": " + (p.explicitPlace ? "placed as asked, " : "") + "sawn " + sawingName(p.sawing) +
            ", " + mm(p.pithDistanceMm) + " mm from the pith at " + mm(p.azimuthDeg) + "°, centre " + mm(p.heightMm) +
            " mm up the log");
    }
    const std::vector<TextureChoice> textureChoices = chooseTextures(parts, o, result, say);
    say(whatIsToWrite(parts, placed, textureChoices, o));

    // Each part's outputs, into the staging folder; the field over the part's place alone.
    folder.make();
    Staging staging(o.outDir);
    std::vector<std::string> staged;
    for (size_t i = 0; i < parts.size(); ++i) {
        CutPart cp;
        cp.part = parts[i];
        cp.placed = placed[i];
        const BoxMm box = logBoxOf(placed[i]);
        const double pad = 2 * o.bake.voxelMm;
        const auto setupStart = std::chrono::steady_clock::now();
        const WoodField field(config, BoxMm{box.lo - Vec3d{pad, pad, pad}, box.hi + Vec3d{pad, pad, pad}}, o.bake.voxelMm);
        cp.setupSeconds = seconds(setupStart);
        PartOutput out{field, config, o, staging, staged, result, say};
        // Every error names the part (those about the part's input already do).
        const std::string who = cp.part.source + ": part " + cp.part.name;
        const auto named = [&](const std::string& what) {
            return what.rfind(who, 0) == 0 || what.rfind("part " + cp.part.name + ":", 0) == 0 ? what : who + ": " + what;
        };
        try {
            if (o.vdb) {
                try {
                    out.grids(cp);
                } catch (const PartHasNoVoxels& e) {
                    // (A piece thinner than the voxel: its grids would be empty, and its mesh has
                    // no solid for TetGen either.) Skipped as the intake skips, with its reason.
                    if (!o.intake.skipUnrepairable) throw;
                    const std::string why = named(e.what());
                    say("skipped part " + cp.part.name + " of " + cp.part.source + ": " + why);
                    result.skipped.push_back({cp.part.name, cp.part.source, {why}});
                    continue;
                }
            }
            if (o.glb || o.obj || o.exr) out.textures(cp, textureChoices[i]);
            if (o.tet) out.feMesh(cp);
        } catch (const InputError& e) {
            throw InputError(named(e.what()));
        } catch (const RuntimeError& e) {
            throw RuntimeError(named(e.what()));
        }
        result.parts.push_back(std::move(cp));
    }

    writeFileAtomic(staging.path("cutlist.json"), cutlistJson(config, o, logField, pack.kerfMm, result, staged).dump(2) + "\n");
    staged.push_back("cutlist.json");

    // The layout goes where asked (anywhere), the rest into outDir, all at the end.
    if (!o.layout.empty()) {
        std::vector<LayoutPart> lp;
        for (const CutPart& cp : result.parts) lp.push_back({cp.part.name, cp.placed});
        // Drawn into a temporary beside its own path (any folder, any file system), committed last.
        AtomicFile layout(o.layout);
        writeLayout(layout.tempPath(), logField, lp, o.layout);
        staging.commit(o.outDir, staged);
        layout.commit();
    } else {
        staging.commit(o.outDir, staged);
    }
    folder.keep();
    for (const std::string& f : staged) result.files.push_back((fs::path(o.outDir) / f).string());
    if (!o.layout.empty()) result.files.push_back(o.layout);
    result.totalSeconds = seconds(start);
    if (!o.report.empty()) writeCutReport(o.report, result);
    return result;
}

}  // namespace xylo
