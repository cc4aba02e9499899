// The textured glTF binary of a cut part, through tinygltf; images embedded as PNG buffer views.
#include "xylo/texture/gltf_out.h"

#include <cmath>
#include <cstring>
#include <algorithm>
#include <filesystem>

#include <tiny_gltf.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/image/png.h"

namespace xylo {

namespace {

/// Appends bytes to the buffer, 4-byte aligned, as a buffer view; returns its index.
int addView(tinygltf::Model& model, const void* data, size_t bytes, int target) {
    std::vector<unsigned char>& buf = model.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    if (target) v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model.bufferViews.push_back(v);
    return static_cast<int>(model.bufferViews.size() - 1);
}

int addAccessor(tinygltf::Model& model, int view, int componentType, size_t count, int type,
                const std::vector<double>& min = {}, const std::vector<double>& max = {}) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = componentType;
    a.count = count;
    a.type = type;
    a.minValues = min;
    a.maxValues = max;
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size() - 1);
}

int addImage(tinygltf::Model& model, const std::vector<uint8_t>& png, const std::string& name) {
    tinygltf::Image img;
    img.name = name;
    img.mimeType = "image/png";
    img.bufferView = addView(model, png.data(), png.size(), 0);
    model.images.push_back(img);
    tinygltf::Texture tex;
    tex.source = static_cast<int>(model.images.size() - 1);
    tex.sampler = 0;
    model.textures.push_back(tex);
    return static_cast<int>(model.textures.size() - 1);
}

}  // namespace

std::vector<uint8_t> colourPng(const SurfaceTextures& textures) {
    const ImageF& img = textures.image;
    const int w = img.width(), h = img.height();
    return encodePng(w, h, toSrgb8(img.find("color.R"), img.find("color.G"), img.find("color.B"), w, h).data(), true);
}

GlbFiles writeGlb(const std::string& path, const std::string& name, const RenderMesh& r,
                  const SurfaceTextures& textures, const std::vector<uint8_t>* colourPngMade) {
    const ImageF& img = textures.image;
    const int w = img.width(), h = img.height();
    const size_t nv = r.positions.size();
    std::vector<float> pos, nrm, tan, uv;
    pos.reserve(3 * nv), nrm.reserve(3 * nv), tan.reserve(4 * nv), uv.reserve(2 * nv);
    for (size_t v = 0; v < nv; ++v) {
        const Vec3d &p = r.positions[v], &n = r.normals[v];
        pos.insert(pos.end(), {float(p.x * 1e-3), float(p.y * 1e-3), float(p.z * 1e-3)});
        nrm.insert(nrm.end(), {float(n.x), float(n.y), float(n.z)});
        tan.insert(tan.end(), {float(r.tangents[v][0]), float(r.tangents[v][1]), float(r.tangents[v][2]), float(r.tangents[v][3])});
        uv.insert(uv.end(), {float(r.uvs[v].x), float(r.uvs[v].y)});
    }
    const std::vector<uint32_t>& indices = r.indices;
    std::vector<double> lo(3, 1e300), hi(3, -1e300);
    for (size_t i = 0; i < nv; ++i)
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], double(pos[3 * i + k])), hi[k] = std::max(hi[k], double(pos[3 * i + k]));

    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "xylo " XYLO_VERSION;
    model.buffers.resize(1);
    const int iIdx = addAccessor(model, addView(model, indices.data(), indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, indices.size(), TINYGLTF_TYPE_SCALAR);
    const int iPos = addAccessor(model, addView(model, pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                 TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC3, lo, hi);
    const int iNrm = addAccessor(model, addView(model, nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                 TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC3);
    const int iTan = addAccessor(model, addView(model, tan.data(), tan.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                 TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC4);
    const int iUv = addAccessor(model, addView(model, uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC2);

    // Textures: the colour as sRGB, the anisotropy as data.
    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    model.samplers.push_back(sampler);
    const int tColour = addImage(model, colourPngMade ? *colourPngMade : colourPng(textures), name + " colour");
    std::vector<uint8_t> aniso(static_cast<size_t>(w) * h * 3);
    const float *au = img.find("anisotropy.U"), *av = img.find("anisotropy.V"), *as = img.find("anisotropy.strength");
    auto byte = [](double v) { return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
    for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i) {
        aniso[3 * i] = byte(0.5 * au[i] + 0.5);
        aniso[3 * i + 1] = byte(0.5 * av[i] + 0.5);
        aniso[3 * i + 2] = byte(as[i]);
    }
    const int tAniso = addImage(model, encodePng(w, h, aniso.data(), false), name + " fibre direction");
    // Roughness (G; metalness B is 0): rougher where vessels open at the surface.
    std::vector<uint8_t> rough(static_cast<size_t>(w) * h * 3, 0);
    const float* vessel = img.find("vessel.V");
    for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i) {
        rough[3 * i] = 255;
        rough[3 * i + 1] = byte(roughnessOf(vessel[i]));
    }
    const int tRough = addImage(model, encodePng(w, h, rough.data(), false), name + " roughness");

    tinygltf::Material mat;
    mat.name = name;
    mat.pbrMetallicRoughness.baseColorTexture.index = tColour;
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = 1.0;  // the texture's
    mat.pbrMetallicRoughness.metallicRoughnessTexture.index = tRough;
    tinygltf::Value::Object anisoTex{{"index", tinygltf::Value(tAniso)}};
    tinygltf::Value::Object ext{{"anisotropyStrength", tinygltf::Value(1.0)},
                                {"anisotropyTexture", tinygltf::Value(anisoTex)}};
    mat.extensions["KHR_materials_anisotropy"] = tinygltf::Value(ext);
    model.materials.push_back(mat);
    model.extensionsUsed.push_back("KHR_materials_anisotropy");

    tinygltf::Primitive prim;
    prim.attributes = {{"POSITION", iPos}, {"NORMAL", iNrm}, {"TANGENT", iTan}, {"TEXCOORD_0", iUv}};
    prim.indices = iIdx;
    prim.material = 0;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh gm;
    gm.name = name;
    gm.primitives.push_back(prim);
    model.meshes.push_back(gm);
    tinygltf::Node node;
    node.name = name;
    node.mesh = 0;
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    model.scenes.push_back(scene);
    model.defaultScene = 0;
    model.buffers[0].name = name;

    AtomicFile file(path);
    tinygltf::TinyGLTF gltf;
    if (!gltf.WriteGltfSceneToFile(&model, file.tempPath(), false, true, false, true))
        throw RuntimeError(path + ": tinygltf could not write the .glb");
    file.commit();
    GlbFiles out;
    out.vertices = nv;
    out.triangles = r.indices.size() / 3;
    std::error_code ec;
    out.bytes = std::filesystem::file_size(path, ec);
    return out;
}

}  // namespace xylo
