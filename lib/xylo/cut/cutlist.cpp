// The cutting list (`--cutlist FILE`): its TOML read into each part's placement request, the
// meshes it names and its kerf, every key checked.
#include <filesystem>
#include <set>

#include <toml++/toml.h>

#include "xylo/config/toml_reader.h"
#include "xylo/core/error.h"
#include "xylo/cut/cut.h"

namespace xylo {

namespace fs = std::filesystem;

namespace {

PlacementRequest readRequest(TomlReader& r, const std::string& prefix) {
    PlacementRequest q;
    if (r.has(prefix + "sawing")) {
        const std::string s = r.choice(prefix + "sawing", "flat", {"flat", "quarter", "rift"});
        q.sawing = sawingFromName(s, prefix + "sawing");
    }
    q.pithDistanceMm = r.optionalNumber(prefix + "pith_distance_mm", 0, 1e6);
    q.heightMm = r.optionalNumber(prefix + "height_mm", -1e6, 1e6);
    q.azimuthDeg = r.optionalNumber(prefix + "azimuth_deg", -360, 360);
    q.place = r.numbers<6>(prefix + "place", -1e6, 1e6);
    if (q.place && (q.sawing || q.pithDistanceMm || q.heightMm || q.azimuthDeg))
        r.error(prefix + "place", "place = [x, y, z, rx, ry, rz] says everything: leave out sawing, pith_distance_mm, "
                                  "height_mm and azimuth_deg beside it");
    return q;
}

}  // namespace

Cutlist readCutlist(const std::string& path) {
    toml::table root;
    try {
        root = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        throw InputError(describeSource(e.source()) + ": " + std::string(e.description()));
    } catch (const std::exception& e) {
        throw InputError(path + ": cannot read the cutting list: " + e.what());
    }
    Cutlist list;
    list.path = path;
    TomlReader r(root, path);
    const int64_t version = r.integer("xylo_cutlist", 1, 1, 1);
    (void)version;
    const fs::path folder = fs::path(path).parent_path();
    if (auto meshes = r.strings("meshes"))
        for (const std::string& m : *meshes) list.meshes.push_back(fs::path(m).is_absolute() ? m : (folder / m).string());
    if (r.has("mesh_units")) list.meshUnits = r.choice("mesh_units", "mm", {"mm", "cm", "m", "in"});
    list.kerfMm = r.optionalNumber("kerf_mm", 0, 100);
    if (const toml::node* parts = r.find("part")) {
        const toml::array* arr = parts->as_array();
        if (!arr || !arr->is_array_of_tables()) {
            r.error("part", "expected [[part]] tables, one per part");
        } else {
            for (size_t i = 0; i < arr->size(); ++i) {
                const toml::table& t = *arr->get(i)->as_table();
                TomlReader pr(t, path);
                Cutlist::Entry e;
                e.where = describeSource(t.source());
                const toml::node* name = pr.find("name");
                if (!name || !name->is_string()) {
                    throw InputError(e.where + ": part: expected name = \"PART\" (a part's name: its mesh file's stem, or stem-2, stem-3, ...)");
                }
                e.name = name->as_string()->get();
                e.request = readRequest(pr, "");
                try {
                    pr.finish();
                } catch (const InputError& err) {
                    throw InputError(std::string(err.what()) + " (in [[part]] " + e.name + ")");
                }
                list.entries.push_back(e);
            }
        }
    }
    r.finish();
    std::set<std::string> seen;
    for (const auto& e : list.entries)
        if (!seen.insert(e.name).second) throw InputError(e.where + ": part " + e.name + " is listed twice");
    return list;
}

}  // namespace xylo
