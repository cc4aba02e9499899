// Comma-separated numbers from the command line, and a command's config.
#include "args.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include <cstdio>

#include "xylo/bake/estimate.h"  // formatBytes
#include "xylo/core/error.h"
#include "xylo/core/format.h"

namespace xylo::cli {

std::vector<double> parseNumbers(const std::string& text, size_t count, const std::string& option,
                                 const std::string& what) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    for (std::string part; std::getline(ss, part, ',');) parts.push_back(part);
    if (!text.empty() && text.back() == ',') parts.push_back("");
    if (parts.size() != count) throw InputError(option + ": expected " + what + ", got " + text);
    std::vector<double> out;
    for (const std::string& p : parts) {
        char* end = nullptr;
        const double v = std::strtod(p.c_str(), &end);
        if (p.empty() || *end != 0 || !std::isfinite(v)) throw InputError(option + ": expected " + what + ", got " + text);
        out.push_back(v);
    }
    return out;
}

Vec3d parseVec3(const std::string& text, const std::string& option) {
    const auto v = parseNumbers(text, 3, option, "x,y,z");
    return {v[0], v[1], v[2]};
}

void requireExtension(const std::string& path, const std::string& extension, const std::string& option,
                      const std::string& what) {
    if (path.size() <= extension.size() || path.compare(path.size() - extension.size(), extension.size(), extension) != 0)
        throw InputError(option + " " + path + ": expected " + what + ", a name ending in " + extension);
}

std::string tomlArray(const std::vector<double>& values) {
    std::string out = "[";
    for (size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + formatNumber(values[i]);
    return out + "]";
}

const CLI::Validator kNonNegativeInteger(
    [](std::string& s) -> std::string {
        char* end = nullptr;
        const long long v = std::strtoll(s.c_str(), &end, 10);
        if (s.empty() || *end != 0 || v < 0) return "expected a whole number >= 0, got " + s;
        return {};
    },
    "INT>=0");

LoadedConfig loadCommandConfig(const std::string& path, const std::vector<std::string>& sets,
                               const std::vector<std::string>& patches, const std::string& species) {
    LoadedConfig loaded = loadConfig(configSources(path, sets, patches, species));
    for (const std::string& w : loaded.warnings) std::cerr << "xylo: warning: " << w << "\n";
    return loaded;
}

void addConfigOptions(CLI::App* cmd, ConfigArgs& a, const std::string& name, const std::string& help) {
    cmd->add_option(name, a.config, help + "; default: the embedded configs/default.toml");
    cmd->add_option("--set", a.sets, "override a config key, KEY=VALUE: --set grain.wavy.amplitude=0.1 (repeatable; later wins)")
        ->type_name("KEY=VALUE")
        ->expected(1)
        ->take_all();
    cmd->add_option("--patch", a.patches, "merge a TOML fragment over the config (repeatable), e.g. what xylo fit writes")
        ->type_name("FILE")
        ->expected(1)
        ->take_all();
    cmd->add_option("--species", a.species,
                    "start from a species preset (xylo species lists them): beneath the config, or without one "
                    "beneath the default's log")
        ->type_name("NAME");
}

Override voxelOverride(const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (*end != 0 || !(v > 0) || !std::isfinite(v)) throw InputError("--voxel: expected a voxel size in mm > 0, got " + text);
    return {"bake.voxel_mm", text, "--voxel " + text};
}

Override gridsOverride(const std::string& text) {
    std::string list = "[";
    std::stringstream ss(text);
    int i = 0;
    for (std::string g; std::getline(ss, g, ',');)
        if (!g.empty()) list += (i++ ? ", \"" : "\"") + g + "\"";
    return {"bake.grids", list + "]", "--grids " + text};
}

WorldUnits parseWorldUnits(const std::string& text) {
    if (text == "m") return WorldUnits::Metres;
    if (text == "mm") return WorldUnits::Millimetres;
    throw InputError("--units: expected m or mm, got " + text);
}

WorldUp parseWorldUp(const std::string& text) {
    if (text == "y") return WorldUp::Y;
    if (text == "z") return WorldUp::Z;
    throw InputError("--up: expected y (the log frame's, glTF's) or z (Blender's), got \"" + text + "\"");
}

std::string nanoVdbSummary(const std::string& path, const NanoVdbFile& f) {
    char line[512];
    std::snprintf(line, sizeof line, "wrote %s: %zu grids as NanoVDB, %s, %.2f s (convert %.2f s, write %.2f s)",
                  path.c_str(), f.written.size(), formatBytes(static_cast<double>(f.bytes)).c_str(),
                  f.convertSeconds + f.writeSeconds, f.convertSeconds, f.writeSeconds);
    return line;
}

std::string flagOf(const std::string& parameter) {
    // Every name the library gives with xylo::option or InputError::forParameter
    // (tests/cli/test_architecture.py holds the library to this table).
    static const std::pair<const char*, const char*> kFlags[] = {
        {"SliceOptions::spp", "--spp"},
        {"TextureOptions::spp", "--spp"},
        {"UvAtlas::texelsPerMm", "--texels-per-mm"},
        {"CutOptions::texelsPerMm", "--texels-per-mm"},
        {"CutOptions::growLog", "--grow-log"},
        {"makeAtlas maxSizePx", "--max-texture-px"},
        {"PlaneRequest::height", "--height"},
        {"PlaneRequest::azimuthDeg", "--azimuth"},
        {"PlaneRequest::distanceMm", "--distance"},
        {"PlaneRequest::angleDeg", "--angle"},
        {"PlaneRequest::preset", "--preset"},
        {"PlaneRequest::origin", "--origin"},
        {"PlaneRequest::normal", "--normal"},
        {"PlaneRequest::up", "--up"},
        {"PlaneRequest::widthMm", "--size"},
        {"PlaneRequest::widthPx", "--px"},
        {"PlaneRequest::frame", "--frame"},
        {"PlaneRequest::block", "--frame block"},
        {"TetOptions::tetSizeMm", "--tet-size"},
        {"TetOptions::radiusEdgeRatio", "--tet-quality"},
        {"PlanRequest::maxMemoryBytes", "--max-memory"},
        {"CutOptions::only", "--part"},
        {"CutOptions::place", "--place"},
        {"mmPerMeshUnit", "--mesh-units"},
        {"ConfigSources::species", "--species"},
        {"readProfileCsv ringWidthMm", "--ring-width"},
        {"openSliceSource patches/sets/species", "--set/--patch/--species"},
        {"writeSlicePng", "--png"},
        {"writeFlowPicture", "--lic"},
        {"MeshIntakeOptions::repair", "--repair"},
        {"MeshIntakeOptions::mmPerUnit", "--scale"},
        {"MeshIntakeOptions::skipUnrepairable", "--skip-unrepairable"},
        {"CutOptions::meshes", "--mesh"},
        {"CutOptions::cutlist", "--cutlist"},
        {"CutOptions::layout", "--layout"},
        {"PartBakeOptions::voxelMm", "--voxel"},
        {"BakeOptions::voxelMm", "--voxel"},
        {"BakeOptions::regionMm", "--region"},
        {"BakeOptions::grids", "--grids"},
        {"BakeOptions::units", "--units"},
        {"ConfigSources::overrides", "--set"},
        {"FitOptions::model", "--model"},
        {"FitOptions::outlierSigma", "--outlier-sigma"},
        {"FaceImageOptions::axis", "--axis"},
        {"FaceImageOptions::face", "--face"},
        {"BlockFitOptions::sizeMm", "--size-mm"},
        {"BlockFitOptions::rings", "--rings"},
        {"FaceImageOptions::pixelMm", "--pixel-mm"},
        {"FaceImageOptions::channel", "--channel"},
    };
    for (const auto& [name, flag] : kFlags)
        if (parameter == name) return flag;
    return "";
}

}  // namespace xylo::cli
