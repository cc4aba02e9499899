// Textured OBJ + MTL + PNG of a cut part, and the baked maps as OpenEXR.
#include "xylo/texture/obj_out.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/texture/gltf_out.h"
#include "xylo/image/exr.h"
#include "xylo/image/png.h"

namespace xylo {

namespace {

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v + 0.0);
    return buf;
}

}  // namespace

ObjFiles writeObj(const std::string& objPath, const std::string& name, const RenderMesh& r, double mmPerUnit,
                  const SurfaceTextures& textures, const std::vector<uint8_t>* colourPngMade) {
    namespace fs = std::filesystem;
    const fs::path path(objPath);
    const std::string stem = path.stem().string();
    const fs::path dir = path.parent_path();
    ObjFiles files;
    files.obj = path.filename().string();
    files.mtl = stem + ".mtl";
    files.colourPng = stem + ".png";
    files.roughnessPng = stem + "-roughness.png";

    const ImageF& img = textures.image;
    const int w = img.width(), h = img.height();
    const std::vector<uint8_t> colour = colourPngMade ? std::vector<uint8_t>{} : colourPng(textures);
    const std::vector<uint8_t>& colourBytes = colourPngMade ? *colourPngMade : colour;
    writeFileAtomic((dir / files.colourPng).string(), std::string(colourBytes.begin(), colourBytes.end()));
    std::vector<uint8_t> rough(static_cast<size_t>(w) * h * 3);
    const float* vessel = img.find("vessel.V");
    for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i)
        std::fill_n(rough.begin() + 3 * i, 3,
                    static_cast<uint8_t>(std::lround(std::clamp(roughnessOf(vessel[i]), 0.0, 1.0) * 255.0)));
    // Data, not colour: no sRGB chunk (as the .glb's).
    const std::vector<uint8_t> roughPng = encodePng(w, h, rough.data(), false);
    writeFileAtomic((dir / files.roughnessPng).string(), std::string(roughPng.begin(), roughPng.end()));

    std::string mtl = "# " + name + ", cut by xylo " XYLO_VERSION " from its log: the wood's colour baked from the 3D field\n";
    mtl += "newmtl " + stem + "\nKa 0 0 0\nKd 1 1 1\nKs 0.04 0.04 0.04\nNs 60\nillum 2\n";
    mtl += "Pr " + number(roughnessOf(0)) + "\nPm 0\n";
    mtl += "map_Kd " + files.colourPng + "\nmap_Pr " + files.roughnessPng + "\n";
    writeFileAtomic((dir / files.mtl).string(), mtl);

    const double scale = 1.0 / mmPerUnit;
    std::string text;
    text.reserve(r.positions.size() * 96 + r.indices.size() * 12);
    text += "# " + name + ", cut by xylo " XYLO_VERSION "; units: " +
            (mmPerUnit == 1 ? std::string("mm") : number(mmPerUnit) + " mm") + ", the part's frame as modelled\n";
    text += "mtllib " + files.mtl + "\no " + name + "\n";
    for (const Vec3d& p : r.positions) text += "v " + number(p.x * scale) + " " + number(p.y * scale) + " " + number(p.z * scale) + "\n";
    for (const Vec2d& uv : r.uvs) text += "vt " + number(uv.x) + " " + number(1.0 - uv.y) + "\n";
    for (const Vec3d& n : r.normals) text += "vn " + number(n.x) + " " + number(n.y) + " " + number(n.z) + "\n";
    text += "usemtl " + stem + "\ns off\n";
    for (size_t i = 0; i + 2 < r.indices.size(); i += 3) {
        text += "f";
        for (int k = 0; k < 3; ++k) {
            const std::string v = std::to_string(r.indices[i + k] + 1);
            text += " " + v + "/" + v + "/" + v;
        }
        text += "\n";
    }
    writeFileAtomic(objPath, text);
    files.vertices = r.positions.size();
    files.triangles = r.indices.size() / 3;
    return files;
}

void writeTextureMaps(const std::string& path, const std::string& name, const UvAtlas& atlas,
                      const SurfaceTextures& textures) {
    ImageAttributes a;
    a.strings.push_back({"xylo:part", name});
    a.strings.push_back({"xylo:uvs", atlas.ownUvs ? "own" : "xylo atlas"});
    a.strings.push_back({"xylo:version", XYLO_VERSION});
    a.numbers.push_back({"xylo:texelsPerMm", atlas.texelsPerMm});
    writeExr(path, textures.image, a, ExrPixels::Half);
}

}  // namespace xylo
