// A part mesh with its own UVs: read from OBJ (vt, by tinyobjloader) and glTF (TEXCOORD_0), kept
// through intake's cleaning, baked on them (every texel the field at its surface point, the
// fibre's direction in the tangent frame the .glb gives a renderer), written out unchanged; and
// dropped, with the reason said, where they cannot hold a texture baked point by point.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>

#include <tiny_gltf.h>

#include "cut_test_util.h"
#include "test_util.h"
#include "xylo/core/error.h"
#include "xylo/texture/gltf_out.h"
#include "xylo/mesh/mesh_intake.h"
#include "xylo/cut/placement.h"
#include "xylo/mesh/shapes.h"
#include "xylo/texture/surface_texture.h"
#include "xylo/field/wood_field.h"

namespace xylo {
namespace {

using ::testing::HasSubstr;

const std::string& kLog = test::kTexturedLog;

const Vec3d kLo{-10, -40, -6}, kHi{10, 40, 6};  // a 20 × 80 × 12 mm box

/// The box's own UV layout, as a modeller might make it: each face in a cell of a 3 × 2 grid over
/// the unit square (cell by the face's axis and side), its two other coordinates, in increasing
/// axis order, scaled into the cell with a margin. Opposite faces share the orientation, so one
/// of each pair is mirrored (its tangent frame left-handed).
Vec2d boxUv(const Vec3d& p, const Vec3d& outward) {
    int axis = 0;
    for (int i = 1; i < 3; ++i)
        if (std::fabs(outward[i]) > std::fabs(outward[axis])) axis = i;
    const int a = axis == 0 ? 1 : 0, b = axis == 2 ? 1 : 2;
    const double s = (p[a] - kLo[a]) / (kHi[a] - kLo[a]), t = (p[b] - kLo[b]) / (kHi[b] - kLo[b]);
    const int col = axis, row = outward[axis] > 0 ? 0 : 1;
    return {(col + 0.05 + 0.9 * s) / 3, (row + 0.05 + 0.9 * t) / 2};
}

Vec3d normalOf(const TriangleMesh& m, size_t t) {
    const auto& tri = m.triangles[t];
    return normalize(cross(m.points[tri[1]] - m.points[tri[0]], m.points[tri[2]] - m.points[tri[0]]));
}

/// The box as an OBJ with those UVs (vt's v up, OBJ's convention; "vt" and its numbers apart by
/// a tab, as some exporters write them), every face twice (the second reversed, as double-sided
/// exports have it), without `skipTriangles` of its triangles; with `withoutUvFrom`, the
/// triangles from that one on name no vt.
void writeBoxObj(const std::string& path, size_t skipTriangles = 0, size_t withoutUvFrom = 99) {
    const TriangleMesh box = shapes::box(kLo, kHi);
    std::ofstream out(path);
    for (const Vec3d& p : box.points) out << "v " << p.x << " " << p.y << " " << p.z << "\n";
    size_t vt = 0;
    for (size_t t = skipTriangles; t < box.triangles.size(); ++t) {
        const Vec3d n = normalOf(box, t);
        for (uint32_t i : box.triangles[t]) {
            const Vec2d uv = boxUv(box.points[i], n);
            out << "vt\t" << uv.x << " " << 1 - uv.y << "\n";
        }
        const auto& tri = box.triangles[t];
        if (t >= withoutUvFrom) {
            out << "f " << tri[0] + 1 << " " << tri[1] + 1 << " " << tri[2] + 1 << "\n";
            vt += 3;
            continue;
        }
        out << "f " << tri[0] + 1 << "/" << vt + 1 << " " << tri[1] + 1 << "/" << vt + 2 << " " << tri[2] + 1 << "/"
            << vt + 3 << "\n";
        out << "f " << tri[2] + 1 << "/" << vt + 3 << " " << tri[1] + 1 << "/" << vt + 2 << " " << tri[0] + 1 << "/"
            << vt + 1 << "\n";
        vt += 3;
    }
}

/// UVs are written with the stream's default 6 significant digits: that is how close they come back.
constexpr double kUvWritten = 1e-6;

TEST(OwnUvs, AnObjKeepsItsUvsThroughCleaning) {
    const test::TempPath obj("own_uv_box.obj");
    writeBoxObj(obj.path());
    const MeshIntake in = readMeshParts(obj.path(), MeshIntakeOptions{});
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_THAT(in.cleaning, ::testing::Contains(HasSubstr("reversed twins")));  // the cleaning did happen
    const MeshPart& part = in.parts[0];
    ASSERT_EQ(part.cornerUv.size(), part.mesh.triangles.size());
    ASSERT_EQ(part.mesh.triangles.size(), 12u);
    for (size_t t = 0; t < 12; ++t)
        for (int k = 0; k < 3; ++k) {
            // The UV the file gave this corner of this face (outward, as intake turned it).
            const Vec2d want = boxUv(part.mesh.points[part.mesh.triangles[t][k]], normalOf(part.mesh, t));
            EXPECT_NEAR(part.cornerUv[t][k].x, want.x, kUvWritten) << t << " " << k;
            EXPECT_NEAR(part.cornerUv[t][k].y, want.y, kUvWritten) << t << " " << k;
        }
    EXPECT_TRUE(in.warnings.empty());
}

TEST(OwnUvs, ARepairedPartDropsItsUvsAndSaysSo) {
    const test::TempPath obj("own_uv_open_box.obj");
    writeBoxObj(obj.path(), 2);  // one face missing: a hole that --repair fills with triangles of its own
    MeshIntakeOptions o;
    o.repair = true;
    const MeshIntake in = readMeshParts(obj.path(), o);
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_TRUE(in.parts[0].cornerUv.empty());
    EXPECT_THAT(in.warnings, ::testing::Contains(HasSubstr("its UVs are not kept")));
    EXPECT_THAT(in.warnings, ::testing::Contains(HasSubstr("are not the file's (the repair made them)")));
}

TEST(OwnUvs, APartWithFacesWithoutUvsDropsThemAndSaysHowMany) {
    const test::TempPath obj("own_uv_partial.obj");
    writeBoxObj(obj.path(), 0, 10);  // the last two triangles name no vt
    const MeshIntake in = readMeshParts(obj.path(), MeshIntakeOptions{});
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_TRUE(in.parts[0].cornerUv.empty());
    EXPECT_THAT(in.warnings, ::testing::Contains(HasSubstr("its UVs are not kept: 2 of its 12 triangles have no UVs in the file")));
}

TEST(OwnUvs, UvsAcrossAHardEdgeKeepItHard) {
    // One UV island over the box's four long sides (u around, v along), as a strip unwrap makes
    // it: the corners on the island's inner edges share a UV, but not a normal.
    const TriangleMesh box = shapes::box(kLo, kHi);
    std::vector<std::array<Vec2d, 3>> uv(box.triangles.size());
    const double perimeter = 2 * (20 + 12);
    for (size_t t = 0; t < box.triangles.size(); ++t) {
        const Vec3d n = normalOf(box, t);
        for (int k = 0; k < 3; ++k) {
            const Vec3d& p = box.points[box.triangles[t][k]];
            // Distance around the section from the corner (−10, −6), through +x, +z, −x, −z.
            double around;
            if (n.z < -0.5) around = p.x + 10;
            else if (n.x > 0.5) around = 20 + (p.z + 6);
            else if (n.z > 0.5) around = 32 + (10 - p.x);
            else if (n.x < -0.5) around = 52 + (6 - p.z);
            else around = (n.y > 0 ? 0.1 : 0.5) * perimeter + (p.x + 10) * 0.2;  // the ends: their own cells
            const double along = std::fabs(n.y) > 0.5 ? (n.y > 0 ? 0.9 : 0.95) + (p.z + 6) * 0.002 : (p.y + 40) / 80 * 0.8;
            uv[t][k] = {around / perimeter * 0.99, along};
        }
    }
    ASSERT_EQ(uvProblem(box, uv), "");
    const UvAtlas atlas = makeAtlasFromUvs(box, uv, 2, 4096, 2);
    const RenderMesh r = renderMesh(box, atlas);
    for (size_t v = 0; v < r.positions.size(); ++v) {
        const Vec3d& n = r.normals[v];
        EXPECT_GT(std::max({std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)}), 1 - 1e-12) << "vertex " << v;
        const Vec3d T{r.tangents[v][0], r.tangents[v][1], r.tangents[v][2]};
        EXPECT_NEAR(length(T), 1, 1e-12);
        EXPECT_NEAR(dot(T, n), 0, 1e-12);
        EXPECT_EQ(std::fabs(r.tangents[v][3]), 1.0);
    }
    // Every triangle's corners are vertices of its own face's normal.
    for (size_t t = 0; t < box.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) EXPECT_GT(dot(r.normals[r.indices[3 * t + k]], normalOf(box, t)), 1 - 1e-12);
}

TEST(OwnUvs, TilingUvsAreRefusedWithTheReason) {
    const TriangleMesh box = shapes::box(kLo, kHi);
    std::vector<std::array<Vec2d, 3>> uv(box.triangles.size());
    for (size_t t = 0; t < box.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) uv[t][k] = boxUv(box.points[box.triangles[t][k]], normalOf(box, t));
    EXPECT_EQ(uvProblem(box, uv), "");
    uv[5][1].x = 1.5;  // a texture repeated along u
    EXPECT_THAT(uvProblem(box, uv), HasSubstr("triangle 5 has the UV (1.5, "));
    EXPECT_THAT(uvProblem(box, uv), HasSubstr("outside [0, 1]²"));
    EXPECT_THROW(makeAtlasFromUvs(box, uv, 4, 4096, 4), InputError);
    uv.pop_back();
    EXPECT_THAT(uvProblem(box, uv), HasSubstr("UVs for 11 of its 12 triangles"));
}

struct Baked {
    MeshPart part;
    Placement placement;
    UvAtlas atlas;
    SurfaceTextures tex;
};

Baked bakeOwn(const WoodField& field, int spp) {
    const test::TempPath obj("own_uv_bake.obj");
    writeBoxObj(obj.path());
    Baked b;
    b.part = readMeshParts(obj.path(), MeshIntakeOptions{}).parts.at(0);
    PlacementRequest q;
    q.place = std::array<double, 6>{40, 300, -30, 20, 35, -10};  // a general rotation
    b.placement = placeParts(field, {b.part}, {q}, PackOptions{}).at(0).placement;
    b.atlas = makeAtlasFromUvs(b.part.mesh, b.part.cornerUv, 4, 4096, 4);
    TextureOptions o;
    o.spp = spp;
    b.tex = bakeTextures(field, b.part.mesh, b.placement, b.atlas, o);
    return b;
}

float at(const SurfaceTextures& t, const char* plane, size_t i) { return t.image.find(plane)[i]; }

TEST(OwnUvs, TexelsAreTheFieldAtTheirSurfacePoints) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const Baked b = bakeOwn(field, 1);
    const UvAtlas& atlas = b.atlas;
    // The size that gives 4 texels per mm on average: the box's 5600 mm² over its UV area
    // (six cells of 0.9 × 0.9 of 1/3 × 1/2: 0.81) is 4 · √(5600 / 0.81) = 332.6 texels a side.
    EXPECT_EQ(atlas.widthPx, 333);
    EXPECT_EQ(atlas.heightPx, 333);
    EXPECT_TRUE(atlas.ownUvs);
    EXPECT_EQ(atlas.overlappingTexels, 0u);
    // Both handednesses: the mirrored faces are told apart.
    EXPECT_THAT(atlas.tangentW, ::testing::Contains(1.0f));
    EXPECT_THAT(atlas.tangentW, ::testing::Contains(-1.0f));

    // Each texel's value from single-point queries at its surface point, found here from the
    // triangle's barycentric coordinates in UV space, with the footprint of one texel on the face:
    // its sides are the surface's derivatives along x and y in texels (the face's extents over
    // its cell's in texels).
    const RenderMesh r = renderMesh(b.part.mesh, atlas);
    const int W = atlas.widthPx, H = atlas.heightPx;
    int checked = 0, vessels = 0;
    double worstColour = 0, worstAniso = 0;
    for (size_t i = 0; i < static_cast<size_t>(W) * H; i += 7) {
        const int32_t t = atlas.texelTriangle[i];
        if (t < 0) continue;
        const auto& tri = b.part.mesh.triangles[t];
        const Vec2d m{(i % W + 0.5) / W, (i / W + 0.5) / H};
        Vec2d q[3];
        Vec3d p[3];
        for (int k = 0; k < 3; ++k) q[k] = atlas.cornerUv[t][k], p[k] = b.part.mesh.points[tri[k]];
        auto area = [](const Vec2d& a, const Vec2d& c, const Vec2d& d) {
            return (c.x - a.x) * (d.y - a.y) - (c.y - a.y) * (d.x - a.x);
        };
        const double whole = area(q[0], q[1], q[2]);
        const double l0 = area(m, q[1], q[2]) / whole, l1 = area(q[0], m, q[2]) / whole, l2 = 1 - l0 - l1;
        const Vec3d surface = p[0] * l0 + p[1] * l1 + p[2] * l2;
        // dP/dx, dP/dy in texels: solve the triangle's edges in texel units.
        const Vec2d e1{(q[1].x - q[0].x) * W, (q[1].y - q[0].y) * H}, e2{(q[2].x - q[0].x) * W, (q[2].y - q[0].y) * H};
        const double det = e1.x * e2.y - e1.y * e2.x;
        const Vec3d dX = ((p[1] - p[0]) * e2.y - (p[2] - p[0]) * e1.y) / det;
        const Vec3d dY = ((p[2] - p[0]) * e1.x - (p[1] - p[0]) * e2.x) / det;
        Footprint fp;
        fp.halfAxis[0] = b.placement.dirToLog(dX) * 0.5;
        fp.halfAxis[1] = b.placement.dirToLog(-dY) * 0.5;
        const WoodSample s = field.sample(b.placement.toLog(surface), fp);
        ASSERT_TRUE(s.inside);
        ++checked;
        if (at(b.tex, "vessel.V", i) > 0) ++vessels;
        for (int c = 0; c < 3; ++c) worstColour = std::max(worstColour, std::fabs(double(s.color[c]) - at(b.tex, c == 0 ? "color.R" : c == 1 ? "color.G" : "color.B", i)));

        // The fibre's direction as a renderer rebuilds it: T from the vertex's TANGENT, B = w (N × T).
        const uint32_t v = r.indices[3 * t];
        const Vec3d N = r.normals[v], T{r.tangents[v][0], r.tangents[v][1], r.tangents[v][2]};
        const Vec3d B = cross(N, T) * r.tangents[v][3];
        const Vec3d fPart = b.placement.dirToPart(Vec3d{s.fiber[0], s.fiber[1], s.fiber[2]});
        const Vec3d inPlane = fPart - N * dot(fPart, N);
        if (length(inPlane) < 1e-3) continue;
        const Vec3d shown = T * at(b.tex, "anisotropy.U", i) + B * at(b.tex, "anisotropy.V", i);
        worstAniso = std::max(worstAniso, length(shown - normalize(inPlane)));
    }
    EXPECT_GT(checked, 12000);  // every 7th of 333² texels, 81 % of them covered
    EXPECT_GT(vessels, 100);  // the comparison saw vessels too
    // The points agree to rounding (~1e-13 mm): what is left is the float the texture stores.
    EXPECT_LT(worstColour, 1e-6);
    // The anisotropy's direction: floats, and the tangent orthogonalised in double.
    EXPECT_LT(worstAniso, 1e-5);
}

TEST(OwnUvs, TheGlbCarriesTheMeshUvsAndReadsBackWithThem) {
    const LogConfig config = test::config(kLog);
    const WoodField field(config);
    const Baked b = bakeOwn(field, 1);
    const test::TempPath path("own_uv_box.glb");
    writeGlb(path.path(), "box", renderMesh(b.part.mesh, b.atlas), b.tex);

    // Every vertex of the .glb has the UV of the part's corners at its position.
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path.path())) << err;
    const auto& prim = model.meshes.at(0).primitives.at(0);
    const auto& pa = model.accessors[prim.attributes.at("POSITION")];
    const auto& ta = model.accessors[prim.attributes.at("TEXCOORD_0")];
    auto floats = [&](const tinygltf::Accessor& a) {
        const auto& view = model.bufferViews[a.bufferView];
        return reinterpret_cast<const float*>(model.buffers[view.buffer].data.data() + view.byteOffset + a.byteOffset);
    };
    const auto& na = model.accessors[prim.attributes.at("NORMAL")];
    const float *pos = floats(pa), *uv = floats(ta), *nrm = floats(na);
    EXPECT_EQ(pa.count, 24u);  // 8 corners, once per face: the faces' UVs differ at shared points
    for (size_t v = 0; v < pa.count; ++v) {
        // The corners at its position on the face of its normal: their UV is its UV.
        const Vec3d p{pos[3 * v] * 1e3, pos[3 * v + 1] * 1e3, pos[3 * v + 2] * 1e3};
        const Vec3d n{nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]};
        int corners = 0;
        for (size_t t = 0; t < b.part.mesh.triangles.size(); ++t)
            for (int k = 0; k < 3; ++k)
                if (length(b.part.mesh.points[b.part.mesh.triangles[t][k]] - p) < 1e-3 &&
                    dot(normalOf(b.part.mesh, t), n) > 0.999) {
                    ++corners;
                    EXPECT_NEAR(b.part.cornerUv[t][k].x, uv[2 * v], 1e-7) << "vertex " << v;  // float
                    EXPECT_NEAR(b.part.cornerUv[t][k].y, uv[2 * v + 1], 1e-7) << "vertex " << v;
                }
        EXPECT_GE(corners, 1) << "vertex " << v;
    }

    // Cut again from that .glb (metres), the part keeps those UVs.
    MeshIntakeOptions o;
    o.mmPerUnit = 1000;
    const MeshIntake again = readMeshParts(path.path(), o);
    ASSERT_EQ(again.parts.size(), 1u);
    const MeshPart& p2 = again.parts[0];
    ASSERT_EQ(p2.cornerUv.size(), 12u);
    for (size_t t = 0; t < 12; ++t)
        for (int k = 0; k < 3; ++k) {
            const Vec2d want = boxUv(p2.mesh.points[p2.mesh.triangles[t][k]], normalOf(p2.mesh, t));
            EXPECT_NEAR(p2.cornerUv[t][k].x, want.x, kUvWritten + 1e-7);
            EXPECT_NEAR(p2.cornerUv[t][k].y, want.y, kUvWritten + 1e-7);
        }

    const std::string report = test::runCommand("node " XYLO_TESTS_DIR "/validate_gltf.js " + path.path() + " 2>&1").second;
    int errors = -1, warnings = -1, infos = -1;
    ASSERT_EQ(std::sscanf(report.c_str(), "%d %d %d", &errors, &warnings, &infos), 3) << report;
    EXPECT_EQ(errors, 0) << report;
    EXPECT_EQ(warnings, 0) << report;
}

}  // namespace
}  // namespace xylo
