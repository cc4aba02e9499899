// The textured .glb of a cut part: read back by tinygltf, and valid for the Khronos validator
// (anisotropy extension included).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <tiny_gltf.h>

#include "cut_test_util.h"
#include "test_util.h"
#include "xylo/texture/gltf_out.h"
#include "xylo/mesh/shapes.h"
#include "xylo/field/wood_field.h"

namespace xylo {
namespace {

TEST(Glb, ABoxPartIsAValidTexturedGlbWithTheAnisotropyExtension) {
    const LogConfig config = test::config(test::kTexturedLog);
    const WoodField field(config);
    const TriangleMesh box = shapes::box({0, 0, 0}, {20, 80, 12});
    Placement placement;
    placement.tMm = Vec3d{60, 300, 20};
    const UvAtlas atlas = makeAtlas(box, 2.0, 4096, 2);
    const SurfaceTextures tex = bakeTextures(field, box, placement, atlas, TextureOptions{});
    const test::TempPath path("box.glb");
    const GlbFiles out = writeGlb(path.path(), "box", renderMesh(box, atlas), tex);
    EXPECT_EQ(out.triangles, 12u);
    EXPECT_EQ(out.vertices, 24u);  // a box's 8 corners, once per face (chart) they belong to

    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path.path())) << err;
    ASSERT_EQ(model.meshes.size(), 1u);
    const auto& prim = model.meshes[0].primitives[0];
    for (const char* a : {"POSITION", "NORMAL", "TANGENT", "TEXCOORD_0"}) EXPECT_EQ(prim.attributes.count(a), 1u) << a;
    // Positions in metres.
    const auto& posAcc = model.accessors[prim.attributes.at("POSITION")];
    EXPECT_NEAR(posAcc.maxValues[1], 0.080, 1e-7);
    ASSERT_EQ(model.images.size(), 3u);  // colour, fibre direction, roughness
    EXPECT_EQ(model.images[0].width, atlas.widthPx);
    const auto& pbr = model.materials[0].pbrMetallicRoughness;
    EXPECT_GE(pbr.metallicRoughnessTexture.index, 0);
    EXPECT_EQ(pbr.metallicFactor, 0.0);
    EXPECT_EQ(model.materials[0].extensions.count("KHR_materials_anisotropy"), 1u);

    // The Khronos validator: no errors, no warnings.
    const std::string report = test::runCommand("node " XYLO_TESTS_DIR "/validate_gltf.js " + path.path() + " 2>&1").second;
    int errors = -1, warnings = -1, infos = -1;
    ASSERT_EQ(std::sscanf(report.c_str(), "%d %d %d", &errors, &warnings, &infos), 3)
        << "the validator did not run (scripts/deps.sh installs it): " << report;
    EXPECT_EQ(errors, 0) << report;
    EXPECT_EQ(warnings, 0) << report;
    EXPECT_THAT(report, ::testing::HasSubstr("KHR_materials_anisotropy"));
}

}  // namespace
}  // namespace xylo
