// Mesh files into polygon soups: OBJ, PLY, OFF, ASCII STL by CGAL's readers, binary STL and glTF here;
// an OBJ's UVs by tinyobjloader.
#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/mesh/mesh_soup.h"

namespace xylo::meshsoup {
namespace {

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

std::string readWholeFile(const std::string& path) {
    checkReadable(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return bytes.str();
}

// Binary STL is read here rather than by CGAL: CGAL's reader keys points in a std::map, whose order a
// NaN breaks, and it guesses ASCII from "solid" alone, which some binary exporters write too.
PolygonSoup readBinaryStl(const std::string& bytes) {
    PolygonSoup soup;
    soup.format = "binary STL";
    soup.pointsAreFacetCorners = true;
    uint32_t n = 0;
    std::memcpy(&n, bytes.data() + 80, 4);
    soup.points.reserve(size_t(n) * 3);
    soup.polygons.reserve(n);
    for (uint32_t f = 0; f < n; ++f) {
        const char* rec = bytes.data() + 84 + size_t(f) * 50;
        float xyz[9];
        std::memcpy(xyz, rec + 12, sizeof xyz);  // after the facet normal, which intake recomputes
        const size_t first = soup.points.size();
        for (int c = 0; c < 3; ++c) soup.points.push_back({xyz[3 * c], xyz[3 * c + 1], xyz[3 * c + 2]});
        soup.polygons.push_back({first, first + 1, first + 2});
    }
    return soup;
}

// The first line of a text mesh that holds a "nan" or "inf" token, 1-based; 0 when none does. Only
// called once CGAL's reader has failed, to say why.
size_t firstNonNumberLine(const std::string& text) {
    std::istringstream in(text);
    std::string line;
    for (size_t number = 1; std::getline(in, line); ++number) {
        std::istringstream words(line);
        std::string w;
        while (words >> w) {
            if (w[0] == '#') break;  // a comment may say "info"
            std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return char(std::tolower(c)); });
            if (w[0] == '-' || w[0] == '+') w.erase(0, 1);
            if (w == "nan" || w == "inf" || w == "infinity" || w.rfind("nan(", 0) == 0 || w == "1.#qnan" || w == "1.#inf")
                return number;
        }
    }
    return 0;
}

// Why CGAL's OBJ reader refused a file, when it is one of the common reasons: it fails on a file
// without faces and on a face naming a vertex past the last, without saying which.
std::string diagnoseObj(const std::string& text) {
    std::istringstream in(text);
    std::string line;
    size_t vertices = 0, faces = 0;
    std::vector<std::pair<size_t, long>> faceRefs;  // (OBJ line, 1-based index) past the end, checked at the end
    std::vector<size_t> faceOfRef;
    for (size_t number = 1; std::getline(in, line); ++number) {
        std::istringstream words(line);
        std::string key;
        if (!(words >> key)) continue;
        if (key == "v") ++vertices;
        if (key != "f") continue;
        std::string item;
        while (words >> item) {
            const long index = std::strtol(item.c_str(), nullptr, 10);
            const long absolute = index < 0 ? long(vertices) + index + 1 : index;
            if (absolute < 1) return "face " + std::to_string(faces) + " (OBJ line " + std::to_string(number) +
                                     ") refers to vertex " + std::to_string(index) + ", before the first vertex";
            faceRefs.push_back({number, absolute});
            faceOfRef.push_back(faces);
        }
        ++faces;
    }
    if (faces == 0) return "no faces (" + std::to_string(vertices) + " vertices): a point cloud is not a part";
    for (size_t i = 0; i < faceRefs.size(); ++i)
        if (size_t(faceRefs[i].second) > vertices)
            return "face " + std::to_string(faceOfRef[i]) + " (OBJ line " + std::to_string(faceRefs[i].first) +
                   ") refers to vertex " + std::to_string(faceRefs[i].second - 1) + " (0-based), but the file has " +
                   std::to_string(vertices) + " vertices";
    return "";
}

// A 4x4 column-major glTF matrix applied to a point.
Vec3d transformPoint(const std::array<double, 16>& m, const Vec3d& p) {
    return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
            m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

std::array<double, 16> multiply(const std::array<double, 16>& a, const std::array<double, 16>& b) {
    std::array<double, 16> r{};
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row)
            for (int k = 0; k < 4; ++k) r[col * 4 + row] += a[k * 4 + row] * b[col * 4 + k];
    return r;
}

std::array<double, 16> nodeMatrix(const tinygltf::Node& node) {
    std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    if (node.matrix.size() == 16) {
        std::copy(node.matrix.begin(), node.matrix.end(), m.begin());
        return m;
    }
    // T · R · S, the spec's order; the rotation a unit quaternion (x, y, z, w).
    const double sx = node.scale.size() == 3 ? node.scale[0] : 1, sy = node.scale.size() == 3 ? node.scale[1] : 1,
                 sz = node.scale.size() == 3 ? node.scale[2] : 1;
    double x = 0, y = 0, z = 0, w = 1;
    if (node.rotation.size() == 4) x = node.rotation[0], y = node.rotation[1], z = node.rotation[2], w = node.rotation[3];
    const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                         2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                         2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};  // columns
    const double s[3] = {sx, sy, sz};
    for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row) m[col * 4 + row] = r[col * 3 + row] * s[col];
    if (node.translation.size() == 3)
        for (int k = 0; k < 3; ++k) m[12 + k] = node.translation[k];
    return m;
}

// Pointer to element i of an accessor, or null when the buffer is too short for it.
const unsigned char* accessorElement(const tinygltf::Model& model, const tinygltf::Accessor& acc, size_t i,
                                     size_t elementBytes) {
    if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size()) return nullptr;
    const tinygltf::BufferView& view = model.bufferViews[acc.bufferView];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) return nullptr;
    const std::vector<unsigned char>& data = model.buffers[view.buffer].data;
    const int stride = acc.ByteStride(view);
    if (stride <= 0) return nullptr;
    const size_t offset = view.byteOffset + acc.byteOffset + i * size_t(stride);
    if (offset + elementBytes > data.size() || acc.byteOffset + i * size_t(stride) + elementBytes > view.byteLength)
        return nullptr;
    return data.data() + offset;
}

/// A primitive's TEXCOORD_0, float or normalised unsigned bytes/shorts (the spec's three kinds),
/// one per POSITION; empty where it has none or they cannot be read (as if there were none).
std::vector<Vec2d> gltfTexcoords(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                                 const tinygltf::Accessor& pa) {
    std::vector<Vec2d> uvs;
    const auto tc = prim.attributes.find("TEXCOORD_0");
    if (tc == prim.attributes.end() || tc->second < 0 || size_t(tc->second) >= model.accessors.size()) return uvs;
    const tinygltf::Accessor& ta = model.accessors[tc->second];
    const int bytes = tinygltf::GetComponentSizeInBytes(uint32_t(ta.componentType));
    const bool known = ta.type == TINYGLTF_TYPE_VEC2 && !ta.sparse.isSparse && ta.count == pa.count &&
                       (ta.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                        (ta.normalized && (ta.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                           ta.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)));
    for (size_t i = 0; known && i < ta.count; ++i) {
        const unsigned char* e = accessorElement(model, ta, i, size_t(2 * bytes));
        if (!e) break;
        double u, v;
        if (bytes == 4) {
            float f[2];
            std::memcpy(f, e, 8);
            u = f[0], v = f[1];
        } else if (bytes == 2) {
            uint16_t q[2];
            std::memcpy(q, e, 4);
            u = q[0] / 65535.0, v = q[1] / 65535.0;
        } else {
            u = e[0] / 255.0, v = e[1] / 255.0;
        }
        uvs.push_back({u, v});
    }
    if (uvs.size() != pa.count) uvs.clear();
    return uvs;
}

/// The triangles' corners of a primitive as soup indices (its vertices start at `first`); false
/// where its index accessor does not exist (the primitive is skipped).
bool gltfCorners(const std::string& path, const tinygltf::Model& model, const tinygltf::Primitive& prim,
                 int meshIndex, size_t first, size_t vertices, std::vector<size_t>& corners) {
    if (prim.indices < 0) {
        for (size_t i = 0; i < vertices; ++i) corners.push_back(first + i);
        return true;
    }
    if (size_t(prim.indices) >= model.accessors.size()) return false;
    const tinygltf::Accessor& ia = model.accessors[prim.indices];
    const int bytes = tinygltf::GetComponentSizeInBytes(uint32_t(ia.componentType));
    for (size_t i = 0; i < ia.count; ++i) {
        const unsigned char* e = bytes > 0 ? accessorElement(model, ia, i, size_t(bytes)) : nullptr;
        if (!e)
            throw InputError(path + ": mesh " + std::to_string(meshIndex) + ": index " + std::to_string(i) +
                             " lies past the end of its buffer (truncated file?)");
        uint32_t v = 0;
        if (bytes == 1) v = *e;
        else if (bytes == 2) { uint16_t s; std::memcpy(&s, e, 2); v = s; }
        else { std::memcpy(&v, e, 4); }
        corners.push_back(first + v);  // a missing vertex is caught by intake, named by face
    }
    return true;
}

/// A mesh's triangle primitives into the soup, its positions turned into the world.
void addGltfMesh(const std::string& path, const tinygltf::Model& model, int meshIndex,
                 const std::array<double, 16>& worldFromMesh, PolygonSoup& soup) {
    if (meshIndex < 0 || size_t(meshIndex) >= model.meshes.size()) return;
    for (const tinygltf::Primitive& prim : model.meshes[meshIndex].primitives) {
        if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) continue;  // points, lines, strips: no solid
        const auto pos = prim.attributes.find("POSITION");
        if (pos == prim.attributes.end() || pos->second < 0 || size_t(pos->second) >= model.accessors.size())
            continue;
        const tinygltf::Accessor& pa = model.accessors[pos->second];
        if (pa.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || pa.type != TINYGLTF_TYPE_VEC3)
            throw InputError(path + ": mesh " + std::to_string(meshIndex) +
                             ": POSITION is not float VEC3 (quantized positions are not read); export plain floats");
        if (pa.sparse.isSparse)
            throw InputError(path + ": mesh " + std::to_string(meshIndex) +
                             ": sparse POSITION accessors are not read; export without sparse accessors");
        const size_t first = soup.points.size();
        for (size_t i = 0; i < pa.count; ++i) {
            const unsigned char* e = accessorElement(model, pa, i, 12);
            if (!e)
                throw InputError(path + ": mesh " + std::to_string(meshIndex) + ": POSITION element " +
                                 std::to_string(i) + " lies past the end of its buffer (truncated file?)");
            float xyz[3];
            std::memcpy(xyz, e, 12);
            soup.points.push_back(transformPoint(worldFromMesh, {xyz[0], xyz[1], xyz[2]}));
        }
        const std::vector<Vec2d> uvs = gltfTexcoords(model, prim, pa);
        std::vector<size_t> corners;
        if (!gltfCorners(path, model, prim, meshIndex, first, pa.count, corners)) continue;
        for (size_t i = 0; i + 2 < corners.size(); i += 3) {
            soup.polygons.push_back({corners[i], corners[i + 1], corners[i + 2]});
            std::vector<Vec2d> faceUv;
            for (int k = 0; k < 3 && !uvs.empty(); ++k)
                if (corners[i + k] - first < uvs.size()) faceUv.push_back(uvs[corners[i + k] - first]);
            if (faceUv.size() != 3) faceUv.clear();
            soup.polygonUvs.resize(soup.polygons.size() - 1);
            soup.polygonUvs.push_back(std::move(faceUv));
        }
    }
}

PolygonSoup readGltf(const std::string& path, bool binary) {
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                           : loader.LoadASCIIFromFile(&model, &err, &warn, path);
    if (!ok) throw InputError(path + ": could not be parsed as glTF 2.0: " + (err.empty() ? warn : err));

    PolygonSoup soup;
    soup.format = binary ? "glTF (binary)" : "glTF";
    // The default scene's node trees; a file without scenes still has its meshes, placed as they are.
    // A reference to a node or a mesh the file does not have, or a node reached twice (glTF's nodes
    // form disjoint trees: at most one parent each, no cycles), is refused: such a file is not glTF 2.0.
    const auto count = [](size_t n, const std::string& one) {
        return std::to_string(n) + " " + one + (n == 1 ? "" : one.back() == 'h' ? "es" : "s");
    };
    const int sceneIndex = model.defaultScene >= 0 ? model.defaultScene : (model.scenes.empty() ? -1 : 0);
    if (model.defaultScene >= 0 && size_t(model.defaultScene) >= model.scenes.size())
        throw InputError(path + ": the default scene is " + std::to_string(model.defaultScene) + ", but the file has " +
                         count(model.scenes.size(), "scene"));
    if (sceneIndex >= 0) {
        std::vector<char> reached(model.nodes.size(), 0);
        std::vector<std::pair<int, std::array<double, 16>>> stack;
        const auto visit = [&](int n, const std::string& by, const std::array<double, 16>* parent) {
            if (n < 0 || size_t(n) >= model.nodes.size())
                throw InputError(path + ": " + by + " lists node " + std::to_string(n) + ", but the file has " +
                                 count(model.nodes.size(), "node"));
            if (reached[size_t(n)])
                throw InputError(path + ": node " + std::to_string(n) + " is reached twice (from " + by +
                                 "); glTF nodes form trees, each node with at most one parent");
            reached[size_t(n)] = 1;
            const tinygltf::Node& node = model.nodes[size_t(n)];
            if (node.mesh >= 0 && size_t(node.mesh) >= model.meshes.size())
                throw InputError(path + ": node " + std::to_string(n) + " refers to mesh " + std::to_string(node.mesh) +
                                 ", but the file has " + count(model.meshes.size(), "mesh"));
            stack.push_back({n, parent ? multiply(*parent, nodeMatrix(node)) : nodeMatrix(node)});
        };
        for (int n : model.scenes[size_t(sceneIndex)].nodes)
            visit(n, "scene " + std::to_string(sceneIndex), nullptr);
        while (!stack.empty()) {
            const auto [n, worldFromNode] = stack.back();
            stack.pop_back();
            const tinygltf::Node& node = model.nodes[size_t(n)];
            addGltfMesh(path, model, node.mesh, worldFromNode, soup);
            for (int c : node.children) visit(c, "node " + std::to_string(n), &worldFromNode);
        }
    } else {
        for (size_t m = 0; m < model.meshes.size(); ++m) addGltfMesh(path, model, int(m), nodeMatrix(tinygltf::Node{}), soup);
    }
    if (std::all_of(soup.polygonUvs.begin(), soup.polygonUvs.end(), [](const auto& f) { return f.empty(); }))
        soup.polygonUvs.clear();
    else
        soup.polygonUvs.resize(soup.polygons.size());
    return soup;
}

// Whether an OBJ has texture coordinates: a line whose first word is "vt".
bool objHasUvs(const std::string& text) {
    for (size_t at = 0; at < text.size();) {
        size_t p = at;
        while (p < text.size() && (text[p] == ' ' || text[p] == '\t')) ++p;
        if (text.compare(p, 2, "vt") == 0 && p + 2 < text.size() && std::isspace(static_cast<unsigned char>(text[p + 2])))
            return true;
        const size_t eol = text.find('\n', at);
        if (eol == std::string::npos) break;
        at = eol + 1;
    }
    return false;
}

// An OBJ's texture coordinates (vt), per face corner, by tinyobjloader: the faces as CGAL read
// them. Nothing, with the reason in `why`, when tinyobjloader fails or the two readers disagree
// on the faces (then the file is read without UVs). OBJ's v runs up the image; glTF's (xylo's)
// down: v is turned.
std::vector<std::vector<Vec2d>> objUvs(const std::string& text, const std::vector<std::vector<size_t>>& polygons,
                                       std::string& why) {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    std::istringstream in(text);
    if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr, false, false)) {
        why = "tinyobjloader could not read them" + (err.empty() ? std::string() : ": " + err);
        return {};
    }
    if (attrib.texcoords.empty()) {
        why = "tinyobjloader found no vt in them";
        return {};
    }
    std::vector<std::vector<Vec2d>> uvs;
    uvs.reserve(polygons.size());
    const std::string disagree = "tinyobjloader and CGAL read its faces differently";
    for (const tinyobj::shape_t& shape : shapes) {
        size_t next = 0;
        for (const unsigned int corners : shape.mesh.num_face_vertices) {
            if (uvs.size() >= polygons.size() || polygons[uvs.size()].size() != corners) {
                why = disagree + " (face " + std::to_string(uvs.size()) + ")";
                return {};
            }
            std::vector<Vec2d> face;
            for (size_t k = 0; k < corners; ++k) {
                const tinyobj::index_t& idx = shape.mesh.indices[next + k];
                if (size_t(idx.vertex_index) != polygons[uvs.size()][k]) {
                    why = disagree + " (face " + std::to_string(uvs.size()) + ")";
                    return {};
                }
                if (idx.texcoord_index >= 0 && 2 * size_t(idx.texcoord_index) + 1 < attrib.texcoords.size())
                    face.push_back({attrib.texcoords[2 * size_t(idx.texcoord_index)],
                                    1.0 - attrib.texcoords[2 * size_t(idx.texcoord_index) + 1]});
            }
            if (face.size() != corners) face.clear();
            uvs.push_back(std::move(face));
            next += corners;
        }
    }
    if (uvs.size() != polygons.size()) {
        why = disagree + " (" + std::to_string(uvs.size()) + " faces against " + std::to_string(polygons.size()) + ")";
        return {};
    }
    return uvs;
}

/// What is wrong with a PLY header that CGAL's reader would not survive ("" if nothing found):
/// CGAL 5.5 adds a `property` to the last `element` without looking whether there is one (UB,
/// a crash in the release build, found by fuzz_mesh), so a header must start with "ply", have
/// an element before any property, and end with "end_header".
std::string diagnosePlyHeader(const std::string& bytes) {
    std::istringstream in(bytes);
    std::string line;
    bool element = false;
    for (size_t n = 1; std::getline(in, line); ++n) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::istringstream words(line);
        std::string first;
        words >> first;
        if (n == 1) {
            if (first != "ply") return "not a PLY file: its first line is not \"ply\"";
            continue;
        }
        if (first == "end_header") return "";
        if (first == "element") element = true;
        if (first == "property" && !element)
            return "line " + std::to_string(n) + ": a property before any element in the PLY header";
    }
    return "the PLY header has no end_header line";
}

}  // namespace

PolygonSoup readPolygonSoup(const std::string& path) {
    const std::string ext = lowerExtension(path);
    const char* kAccepted = ".obj, .ply, .off, .stl, .gltf, .glb";
    if (ext != ".obj" && ext != ".ply" && ext != ".off" && ext != ".stl" && ext != ".gltf" && ext != ".glb")
        throw InputError(path + ": unknown mesh format '" + ext + "': xylo reads " + kAccepted);

    const std::string bytes = readWholeFile(path);
    if (std::all_of(bytes.begin(), bytes.end(), [](unsigned char c) { return std::isspace(c); }))
        throw InputError(path + ": empty file");

    if (ext == ".gltf" || ext == ".glb") return readGltf(path, ext == ".glb");

    std::string format = ext == ".obj" ? "OBJ" : ext == ".ply" ? "PLY" : ext == ".off" ? "OFF" : "ASCII STL";
    if (ext == ".stl") {
        uint32_t n = 0;
        if (bytes.size() >= 84) std::memcpy(&n, bytes.data() + 80, 4);
        const uint64_t expected = 84 + 50 * uint64_t(n);
        // Some binary exporters begin their header with "solid" too: a size that matches the header's
        // count settles it.
        const bool ascii = bytes.compare(0, 5, "solid") == 0 && !(bytes.size() >= 84 && bytes.size() == expected);
        if (!ascii) {
            if (bytes.size() < 84)
                throw InputError(path + ": truncated binary STL: " + std::to_string(bytes.size()) +
                                 " bytes, less than the 84-byte header");
            if (bytes.size() != expected)
                throw InputError(path + ": truncated binary STL: its header says " + std::to_string(n) + " triangles (" +
                                 std::to_string(expected) + " bytes), the file has " + std::to_string(bytes.size()) +
                                 " bytes");
            return readBinaryStl(bytes);
        }
    }

    if (ext == ".ply")
        if (const std::string why = diagnosePlyHeader(bytes); !why.empty())
            throw InputError(path + ": could not be parsed as PLY: " + why);

    PolygonSoup soup;
    soup.format = format;
    std::vector<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3> points;  // PLY and OFF need a kernel's point
    std::vector<std::vector<size_t>> polygons;
    bool ok = false;
    try {
        ok = CGAL::IO::read_polygon_soup(path, points, polygons);
    } catch (const std::exception&) {  // CGAL's PLY reader throws on some malformed headers
        ok = false;
    }
    if (!ok) {
        // A precise reason stands alone; the rest is a parse failure, with a likely cause if one is found.
        if (ext == ".obj")
            if (const std::string why = diagnoseObj(bytes); !why.empty()) throw InputError(path + ": " + why);
        std::string why;
        if (const size_t line = firstNonNumberLine(bytes))
            why = "line " + std::to_string(line) + " has a coordinate that is not a number (NaN or infinite)";
        if (why.empty() && ext == ".stl") {
            uint32_t n = 0;
            if (bytes.size() >= 84) std::memcpy(&n, bytes.data() + 80, 4);
            why = "it begins with \"solid\" but is no ASCII STL; if it is binary, it is truncated (its header says " +
                  std::to_string(n) + " triangles)";
        }
        throw InputError(path + ": could not be parsed as " + format + (why.empty() ? "" : ": " + why));
    }
    soup.points.reserve(points.size());
    for (const auto& p : points) soup.points.push_back({p.x(), p.y(), p.z()});
    soup.polygons = std::move(polygons);
    if (ext == ".obj" && objHasUvs(bytes)) soup.polygonUvs = objUvs(bytes, soup.polygons, soup.uvsNotRead);
    return soup;
}

}  // namespace xylo::meshsoup
