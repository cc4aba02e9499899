// Mesh intake tests: boxes built in code, written in each format, cleaned, checked, refused and repaired.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"
#include "xylo/core/error.h"
#include "xylo/core/option_name.h"
#include "xylo/mesh/mesh_intake.h"

#include "mesh_case.h"

namespace xylo {
namespace {

using test::TempPath;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
using Faces = std::vector<std::vector<size_t>>;

// A box's 8 corners, corner i at (bit 0 ? hi.x : lo.x, bit 1 ? hi.y : lo.y, bit 2 ? hi.z : lo.z).
std::vector<Vec3d> boxCorners(const Vec3d& lo, const Vec3d& hi) {
    std::vector<Vec3d> p;
    for (int i = 0; i < 8; ++i) p.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
    return p;
}

// The six sides as quads, counter-clockwise seen from outside; first -z, then +z, -y, +y, -x, +x.
Faces boxQuads(size_t base = 0) {
    Faces q = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (auto& f : q)
        for (auto& v : f) v += base;
    return q;
}

Faces triangulate(const Faces& quads) {
    Faces t;
    for (const auto& q : quads) {
        t.push_back({q[0], q[1], q[2]});
        t.push_back({q[0], q[2], q[3]});
    }
    return t;
}

TriangleMesh toMesh(const std::vector<Vec3d>& points, const Faces& tris) {
    TriangleMesh m;
    m.points = points;
    for (const auto& t : tris) m.triangles.push_back({uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});
    return m;
}

TriangleMesh box(const Vec3d& lo, const Vec3d& hi) { return toMesh(boxCorners(lo, hi), triangulate(boxQuads())); }

// Writes an OBJ ("v x y z", "f a b c ...", 1-based).
void writeObj(const std::string& path, const std::vector<Vec3d>& points, const Faces& faces) {
    std::ofstream out(path);
    out.precision(17);
    for (const Vec3d& p : points) out << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
    for (const auto& f : faces) {
        out << 'f';
        for (size_t v : f) out << ' ' << v + 1;
        out << '\n';
    }
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Every directed edge once and its reverse once: closed, manifold along edges, consistently oriented.
bool closedAndOriented(const TriangleMesh& m) {
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (const auto& t : m.triangles)
        for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
    for (const auto& [e, n] : edges) {
        const auto twin = edges.find({e.second, e.first});
        if (n != 1 || twin == edges.end() || twin->second != 1) return false;
    }
    return !m.triangles.empty();
}

std::string intakeError(const std::string& path, const MeshIntakeOptions& options = {}) {
    try {
        readMeshParts(path, options);
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

std::string intakeMeshError(const TriangleMesh& mesh, const std::string& name, const MeshIntakeOptions& options = {}) {
    try {
        intakeMesh(mesh, name, options);
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

bool anyHas(const std::vector<std::string>& lines, const std::string& text) {
    for (const auto& l : lines)
        if (l.find(text) != std::string::npos) return true;
    return false;
}

std::string joined(const std::vector<std::string>& lines) {
    std::string s;
    for (const auto& l : lines) s += l + "\n";
    return s;
}

MeshIntakeOptions withRepair() {
    MeshIntakeOptions o;
    o.repair = true;
    return o;
}

TEST(MeshIntake, CleanClosedBoxKeepsItsExactVolume) {
    TempPath obj("box.obj");
    writeObj(obj.path(), boxCorners({0, 0, 0}, {10, 20, 30}), triangulate(boxQuads()));
    const MeshIntake in = readMeshParts(obj.path(), {});
    ASSERT_EQ(in.parts.size(), 1u);
    const MeshPart& part = in.parts[0];
    EXPECT_DOUBLE_EQ(part.volumeMm3, 6000.0);
    EXPECT_EQ(part.mesh.triangles.size(), 12u);
    EXPECT_EQ(part.mesh.points.size(), 8u);
    EXPECT_TRUE(closedAndOriented(part.mesh));
    EXPECT_TRUE(in.cleaning.empty()) << joined(in.cleaning);
    EXPECT_TRUE(part.repairs.empty());
    EXPECT_TRUE(in.warnings.empty()) << joined(in.warnings);
    EXPECT_EQ(part.source, obj.path());
    EXPECT_EQ(part.name, std::filesystem::path(obj.path()).stem().string());
    EXPECT_EQ(in.pointsRead, 8u);
    EXPECT_EQ(in.facesRead, 12u);
}

TEST(MeshIntake, DoubleSidedBoxDropsTheReversedTwins) {
    Faces tris = triangulate(boxQuads());
    const size_t n = tris.size();
    for (size_t i = 0; i < n; ++i) tris.push_back({tris[i][0], tris[i][2], tris[i][1]});
    TempPath obj("double.obj");
    writeObj(obj.path(), boxCorners({0, 0, 0}, {10, 10, 10}), tris);
    const MeshIntake in = readMeshParts(obj.path(), {});
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_EQ(in.parts[0].mesh.triangles.size(), 12u);
    EXPECT_NEAR(in.parts[0].volumeMm3, 1000.0, 1e-9);
    EXPECT_TRUE(anyHas(in.cleaning, "dropped 12 duplicate faces (reversed twins")) << joined(in.cleaning);
    EXPECT_EQ(in.facesRead, 24u);
}

TEST(MeshIntake, DuplicatePointsAreMerged) {
    // Each triangle with its own three points, as STL-like exporters write OBJ.
    const std::vector<Vec3d> corners = boxCorners({0, 0, 0}, {10, 10, 10});
    std::vector<Vec3d> points;
    Faces tris;
    for (const auto& t : triangulate(boxQuads())) {
        tris.push_back({points.size(), points.size() + 1, points.size() + 2});
        for (size_t v : t) points.push_back(corners[v]);
    }
    TempPath obj("dups.obj");
    writeObj(obj.path(), points, tris);
    const MeshIntake in = readMeshParts(obj.path(), {});
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_EQ(in.parts[0].mesh.points.size(), 8u);
    EXPECT_NEAR(in.parts[0].volumeMm3, 1000.0, 1e-9);
    EXPECT_TRUE(anyHas(in.cleaning, "merged 28 duplicate points")) << joined(in.cleaning);
    EXPECT_EQ(in.pointsRead, 36u);
}

TEST(MeshIntake, UnusedPointsAreDropped) {
    // Like a part cut out of a merged file: its faces use 8 of the file's 1008 points.
    std::vector<Vec3d> points;
    for (int i = 0; i < 1000; ++i) points.push_back({100.0 + i, -50.0, 3.0 * i});
    const std::vector<Vec3d> corners = boxCorners({0, 0, 0}, {10, 10, 10});
    points.insert(points.end(), corners.begin(), corners.end());
    Faces tris = triangulate(boxQuads(1000));
    TempPath obj("unused.obj");
    writeObj(obj.path(), points, tris);
    const MeshIntake in = readMeshParts(obj.path(), {});
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_EQ(in.parts[0].mesh.points.size(), 8u);
    EXPECT_TRUE(anyHas(in.cleaning, "dropped 1000 unused points")) << joined(in.cleaning);
    EXPECT_EQ(in.pointsRead, 1008u);
}

TEST(MeshIntake, QuadsAreTriangulated) {
    TempPath obj("quads.obj");
    writeObj(obj.path(), boxCorners({0, 0, 0}, {10, 20, 30}), boxQuads());
    const MeshIntake in = readMeshParts(obj.path(), {});
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_EQ(in.parts[0].mesh.triangles.size(), 12u);
    EXPECT_NEAR(in.parts[0].volumeMm3, 6000.0, 1e-9);
    EXPECT_TRUE(closedAndOriented(in.parts[0].mesh));
    EXPECT_TRUE(anyHas(in.cleaning, "triangulated 6 polygons")) << joined(in.cleaning);
    EXPECT_EQ(in.facesRead, 6u);
}

TEST(MeshIntake, InvertedBoxIsTurnedOutwardWithoutRepair) {
    Faces tris = triangulate(boxQuads());
    for (auto& t : tris) std::swap(t[1], t[2]);
    const MeshIntake in = intakeMesh(toMesh(boxCorners({0, 0, 0}, {10, 10, 10}), tris), "inverted", {});
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_NEAR(in.parts[0].volumeMm3, 1000.0, 1e-9);
    EXPECT_TRUE(in.parts[0].repairs.empty());
    EXPECT_TRUE(anyHas(in.cleaning, "turned 1 component outward")) << joined(in.cleaning);
}

// A 10-mm box whose sides are 4 x 4 grids of quads, so that a hole's neighbourhood has some detail.
struct GridBox {
    std::vector<Vec3d> points;
    Faces tris;
    std::vector<Faces> sides;  // per side, its triangles
};
GridBox gridBox(int n, double sizeMm) {
    GridBox b;
    std::map<std::array<long, 3>, size_t> index;
    auto point = [&](std::array<long, 3> g) {
        const auto it = index.find(g);
        if (it != index.end()) return it->second;
        index[g] = b.points.size();
        b.points.push_back({g[0] * sizeMm / n, g[1] * sizeMm / n, g[2] * sizeMm / n});
        return b.points.size() - 1;
    };
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            Faces faces;
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    std::array<size_t, 4> q;
                    const int corner[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
                    for (int k = 0; k < 4; ++k) {
                        std::array<long, 3> g{};
                        g[axis] = side * n;
                        g[u] = corner[k][0];
                        g[v] = corner[k][1];
                        q[k] = point(g);
                    }
                    // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
                    if (side == 1) {
                        faces.push_back({q[0], q[1], q[2]});
                        faces.push_back({q[0], q[2], q[3]});
                    } else {
                        faces.push_back({q[0], q[2], q[1]});
                        faces.push_back({q[0], q[3], q[2]});
                    }
                }
            b.sides.push_back(faces);
        }
    for (const auto& s : b.sides) b.tris.insert(b.tris.end(), s.begin(), s.end());
    return b;
}

// The library names its option as its API does; a front end's spelling, once installed, is what
// every message says instead (the command line's "--repair", a binding's keyword).
TEST(MeshIntake, RefusalsNameTheOptionAsTheFrontEndSpellsIt) {
    const GridBox b = gridBox(4, 10);
    Faces open(b.tris.begin() + 2, b.tris.end());
    TempPath obj("spelt.obj");
    writeObj(obj.path(), b.points, open);
    EXPECT_THAT(intakeError(obj.path()), HasSubstr("; MeshIntakeOptions::repair fills it"));
    setOptionSpelling(
        [](const std::string& p) -> std::string { return p == "MeshIntakeOptions::repair" ? "repair=True" : ""; });
    const std::string spelt = intakeError(obj.path());
    setOptionSpelling(nullptr);
    EXPECT_THAT(spelt, HasSubstr("; repair=True fills it"));
    EXPECT_THAT(spelt, Not(HasSubstr("MeshIntakeOptions::repair")));
    EXPECT_THAT(intakeError(obj.path()), HasSubstr("; MeshIntakeOptions::repair fills it")) << "spelling removed";
}

TEST(MeshIntake, OneHoleIsRefusedThenFilledWithRepair) {
    const GridBox b = gridBox(4, 10);
    Faces open;
    for (size_t s = 0; s < 6; ++s)
        for (size_t t = 0; t < b.sides[s].size(); ++t)
            if (!(s == 5 && t < 2)) open.push_back(b.sides[s][t]);  // one quad of the +z side missing
    TempPath obj("holey.obj");
    writeObj(obj.path(), b.points, open);
    const std::string err = intakeError(obj.path());
    const std::string stem = std::filesystem::path(obj.path()).stem().string();
    EXPECT_THAT(err, StartsWith(obj.path() + ": part " + stem + " is not closed: 1 hole with 4 border edges around "));
    EXPECT_THAT(err, HasSubstr("MeshIntakeOptions::repair fills it"));
    // The vertex named is the file's own, at the position given, on the hole's rim in the z = 10 side.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(err, m, std::regex(R"(around vertex (\d+) at \(([-\d.]+), ([-\d.]+), ([-\d.]+)\) mm)")))
        << err;
    const Vec3d named = b.points.at(std::stoul(m[1]));
    EXPECT_EQ(named, Vec3d(std::stod(m[2]), std::stod(m[3]), std::stod(m[4])));
    EXPECT_EQ(named.z, 10.0);
    EXPECT_LE(named.x, 2.5);
    EXPECT_LE(named.y, 2.5);

    const MeshIntake in = readMeshParts(obj.path(), withRepair());
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_TRUE(closedAndOriented(in.parts[0].mesh));
    EXPECT_NEAR(in.parts[0].volumeMm3, 1000.0, 1e-6);
    EXPECT_TRUE(anyHas(in.parts[0].repairs, "filled 1 hole (2 triangles)")) << joined(in.parts[0].repairs);
}

TEST(MeshIntake, OpenEndIsCappedFlatWithRepair) {
    // A whole side gone, as at a rail's open end: the fill is refined and faired, and its planar rim
    // keeps it flat, so the box's volume comes back.
    const GridBox b = gridBox(4, 10);
    Faces open;
    for (size_t s = 0; s < 5; ++s) open.insert(open.end(), b.sides[s].begin(), b.sides[s].end());
    EXPECT_THAT(intakeMeshError(toMesh(b.points, open), "rail"), HasSubstr("1 hole with 16 border edges"));
    const MeshIntake in = intakeMesh(toMesh(b.points, open), "rail", withRepair());
    ASSERT_EQ(in.parts.size(), 1u);
    const MeshPart& part = in.parts[0];
    EXPECT_TRUE(closedAndOriented(part.mesh));
    EXPECT_GT(part.mesh.triangles.size(), open.size() + 16);  // refined, not just fanned
    EXPECT_NEAR(part.volumeMm3, 1000.0, 1e-6);
    EXPECT_NEAR(part.volumeBeforeRepairMm3, 1000.0, 1e-6);
    EXPECT_LT(part.maxDisplacementMm, 1e-6);
    EXPECT_TRUE(anyHas(part.repairs, "filled 1 hole (")) << joined(part.repairs);
    EXPECT_TRUE(anyHas(part.repairs, "volume 1000 -> 1000 mm³ (")) << joined(part.repairs);
}

TEST(MeshIntake, TwoHolesAreCounted) {
    const GridBox b = gridBox(2, 10);
    Faces open;
    for (size_t s = 0; s < 6; ++s)
        for (size_t t = 0; t < b.sides[s].size(); ++t)
            if (!((s == 4 || s == 5) && t < 2)) open.push_back(b.sides[s][t]);  // a quad of -z and of +z gone
    const std::string err = intakeMeshError(toMesh(b.points, open), "rail");
    EXPECT_THAT(err, HasSubstr("rail: part rail is not closed: 2 holes, the largest with 4 border edges"));
    EXPECT_THAT(err, HasSubstr("MeshIntakeOptions::repair fills them"));
    const MeshIntake in = intakeMesh(toMesh(b.points, open), "rail", withRepair());
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_TRUE(closedAndOriented(in.parts[0].mesh));
    EXPECT_TRUE(anyHas(in.parts[0].repairs, "filled 2 holes")) << joined(in.parts[0].repairs);
}

TEST(MeshIntake, SelfIntersectionIsRefusedThenResolvedWithRepair) {
    // Corner 7 (10, 10, 10) pushed through the bottom to (7, 7, -4): its three sides fold through.
    std::vector<Vec3d> points = boxCorners({0, 0, 0}, {10, 10, 10});
    points[7] = {7, 7, -4};
    const TriangleMesh bad = toMesh(points, triangulate(boxQuads()));
    const std::string err = intakeMeshError(bad, "pushed");
    EXPECT_THAT(err, HasSubstr("pushed: part pushed intersects itself: "));
    // One of the first pair is a triangle at the pushed corner (file faces 2, 3, 6, 7, 10, 11).
    std::smatch m;
    ASSERT_TRUE(std::regex_search(err, m, std::regex(R"(pairs of faces cross, the first face (\d+) and face (\d+))"))) << err;
    const std::set<int> atCorner = {2, 3, 6, 7, 10, 11};
    EXPECT_TRUE(atCorner.count(std::stoi(m[1])) || atCorner.count(std::stoi(m[2]))) << err;
    EXPECT_THAT(err, HasSubstr(" near ("));
    EXPECT_THAT(err, HasSubstr("MeshIntakeOptions::repair resolves them"));

    const MeshIntake in = intakeMesh(bad, "pushed", withRepair());
    ASSERT_GE(in.parts.size(), 1u);
    const MeshPart& part = in.parts[0];
    EXPECT_TRUE(closedAndOriented(part.mesh));
    EXPECT_GT(part.volumeMm3, 0.0);
    EXPECT_FALSE(part.repairs.empty());
    EXPECT_TRUE(anyHas(part.repairs, "volume ")) << joined(part.repairs);
    EXPECT_GT(part.maxDisplacementMm, 0.0);
    // The repaired surface passes intake's checks as it is.
    EXPECT_NO_THROW(intakeMesh(part.mesh, "again", {}));
}

// fuzz_mesh (a timeout in CI): a broken cube (duplicated, a mangled coordinate and index) whose
// level-set rebuild leaks (an open surface, 77 000 triangles crossing all over) is refused as not
// closed; the rebuild's remeshing, meant for slivers, is not run on it (it took 8 s, 80 s under ASan).
TEST(MeshIntake, ARebuildThatLeaksIsRefusedNotRemeshed) {
    TempPath p("leak.obj");
    writeText(p.path(), R"(v 0 0 0
v 10 0 0
v 10 10 0
v 0 10 0
v 0 0 10
v 10 0 1T0
v 10 10 10
v 0 10 10
f 1 3 2
f 1 4 3
f 5 6 7
f 5  0 0
v 10 0 0
v 10 10 0
v 0 10 0
v 0 0 10
v 10 0 10
v 10 10 10
v 0 10 10
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f meshesf 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 7 8
f 1 2 6
f meshesf 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
)");
    const std::string err = intakeError(p.path(), withRepair());
    EXPECT_THAT(err, HasSubstr("leak is still not closed: "));
    EXPECT_THAT(err, HasSubstr("MeshIntakeOptions::repair could not fix it"));
}

TEST(MeshIntake, NonManifoldVertexIsRefusedThenSplitWithRepair) {
    // Two cubes sharing the corner (10, 10, 10) and nothing else.
    std::vector<Vec3d> points = boxCorners({0, 0, 0}, {10, 10, 10});
    std::vector<Vec3d> second = boxCorners({10, 10, 10}, {20, 20, 20});
    points.insert(points.end(), second.begin() + 1, second.end());  // second's corner 0 is points[7]
    Faces tris = triangulate(boxQuads());
    for (auto t : triangulate(boxQuads())) {
        for (auto& v : t) v = v == 0 ? 7 : v + 7;
        tris.push_back(t);
    }
    TempPath obj("pinched.obj");
    writeObj(obj.path(), points, tris);
    const std::string err = intakeError(obj.path());
    EXPECT_THAT(err, HasSubstr("has a non-manifold vertex 7 at (10, 10, 10) mm"));
    EXPECT_THAT(err, HasSubstr("MeshIntakeOptions::repair splits it"));

    const MeshIntake in = readMeshParts(obj.path(), withRepair());
    ASSERT_EQ(in.parts.size(), 2u);
    for (const MeshPart& part : in.parts) {
        EXPECT_NEAR(part.volumeMm3, 1000.0, 1e-9);
        EXPECT_TRUE(anyHas(part.repairs, "split 1 non-manifold vertex")) << joined(part.repairs);
        EXPECT_DOUBLE_EQ(part.maxDisplacementMm, 0.0);
    }
}

TEST(MeshIntake, NonManifoldEdgeIsRefusedThenSplitWithRepair) {
    // Two cubes sharing the edge from (10, 10, 0) to (10, 10, 10).
    std::vector<Vec3d> points = boxCorners({0, 0, 0}, {10, 10, 10});
    const std::vector<Vec3d> second = boxCorners({10, 10, 0}, {20, 20, 10});
    points.insert(points.end(), second.begin(), second.end());
    Faces tris = triangulate(boxQuads());
    const Faces more = triangulate(boxQuads(8));
    tris.insert(tris.end(), more.begin(), more.end());
    const std::string err = intakeMeshError(toMesh(points, tris), "hinge");
    EXPECT_THAT(err, HasSubstr("hinge: part hinge has a non-manifold edge from vertex "));
    EXPECT_THAT(err, HasSubstr("more than two faces share it; MeshIntakeOptions::repair splits it"));
    const MeshIntake in = intakeMesh(toMesh(points, tris), "hinge", withRepair());
    ASSERT_EQ(in.parts.size(), 2u);
    EXPECT_NEAR(in.parts[0].volumeMm3 + in.parts[1].volumeMm3, 2000.0, 1e-9);
    EXPECT_TRUE(anyHas(in.parts[0].repairs, "split 1 non-manifold edge")) << joined(in.parts[0].repairs);
}

TEST(MeshIntake, NestedShellIsRefused) {
    std::vector<Vec3d> points = boxCorners({0, 0, 0}, {10, 10, 10});
    const std::vector<Vec3d> inner = boxCorners({2, 2, 2}, {8, 8, 8});
    points.insert(points.end(), inner.begin(), inner.end());
    Faces tris = triangulate(boxQuads());
    const Faces cavity = triangulate(boxQuads(8));
    tris.insert(tris.end(), cavity.begin(), cavity.end());
    for (const MeshIntakeOptions& o : {MeshIntakeOptions{}, withRepair()})
        EXPECT_THAT(intakeMeshError(toMesh(points, tris), "hollow", o),
                    HasSubstr("hollow: part hollow-2 lies inside part hollow (a cavity or a nested shell)"));
}

// Appends `b`'s points and triangles to `a`: two pieces of one file.
void append(TriangleMesh& a, const TriangleMesh& b) {
    const uint32_t offset = uint32_t(a.points.size());
    a.points.insert(a.points.end(), b.points.begin(), b.points.end());
    for (auto t : b.triangles) a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

TEST(MeshIntake, FlatPiecesAreRefusedAndDroppedWithRepair) {
    const TriangleMesh square = toMesh({{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}}, {{0, 1, 2}, {0, 2, 3}});
    const std::string err = intakeMeshError(square, "sheet");
    EXPECT_THAT(err, HasSubstr("sheet: part sheet is flat: the part is 0 mm thick"));
    EXPECT_THAT(err, HasSubstr("MeshIntakeOptions::repair drops it"));
    // A file of nothing else is refused even with repair: nothing would be left.
    EXPECT_THAT(intakeMeshError(square, "sheet", withRepair()),
                StartsWith("sheet: nothing to cut: every piece of it encloses no volume, e.g.:\nsheet: part sheet is flat"));
    // Asked to skip what cannot be cut, the file gives no part and says why (a chair's seat that
    // is one surface: the chair without it).
    {
        MeshIntakeOptions skip = withRepair();
        skip.skipUnrepairable = true;
        const MeshIntake in = intakeMesh(square, "sheet", skip);
        EXPECT_TRUE(in.parts.empty());
        ASSERT_EQ(in.skipped.size(), 1u);
        EXPECT_EQ(in.skipped[0].name, "sheet");
        ASSERT_GE(in.skipped[0].reasons.size(), 2u);
        EXPECT_EQ(in.skipped[0].reasons[0], "sheet: nothing to cut: every piece of it encloses no volume, e.g.:");
        EXPECT_THAT(in.skipped[0].reasons[1], HasSubstr("is flat"));
    }
    // A box of no height: its sides collapse and its top is the bottom's reversed twin.
    EXPECT_THAT(intakeMeshError(box({0, 0, 0}, {10, 10, 0}), "lid", withRepair()), HasSubstr("is flat"));
    // Beside an open box: without repair both are refused; with it the sheet is dropped and the
    // box filled, its volume the box's.
    TriangleMesh both = box({20, 0, 0}, {30, 10, 10});
    both.triangles.pop_back();
    append(both, square);
    const std::string two = intakeMeshError(both, "pair");
    EXPECT_THAT(two, HasSubstr("pair: part pair-2 is flat"));
    EXPECT_THAT(two, HasSubstr("pair: part pair is not closed"));
    const MeshIntake in = intakeMesh(both, "pair", withRepair());
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_EQ(in.parts[0].name, "pair");
    EXPECT_NEAR(in.parts[0].volumeMm3, 1000, 1e-9);
    EXPECT_TRUE(anyHas(in.cleaning, "dropped 1 piece enclosing no volume (open or flat sheets: fins, lone "
                                    "triangles, internal faces; 2 faces), around (5, 5, 0) mm"))
        << joined(in.cleaning);
}

// A part the repair itself refuses is that part's refusal, listed beside the others', and with
// skipUnrepairable skipped while the file's other parts are cut: a prism whose end faces are
// bow-ties (two lobes turning opposite ways: it crosses itself and encloses nothing net, a
// crumpled shell), open where a triangle is missing, beside a box.
TEST(MeshIntake, APartItsRepairRefusesIsSkippedBesideTheOthers) {
    TriangleMesh file = box({0, 0, 0}, {10, 10, 10});
    Faces faces = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}};
    for (size_t i = 0; i < 4; ++i) {
        const size_t j = (i + 1) % 4;
        faces.push_back({i, j, j + 4});
        faces.push_back({i, j + 4, i + 4});
    }
    faces.pop_back();  // open: a side's triangle missing (a small hole: no sheet, and not closed)
    append(file, toMesh({{20, 0, 0}, {30, 10, 0}, {30, 0, 0}, {20, 10, 0}, {20, 0, 10}, {30, 10, 10}, {30, 0, 10}, {20, 10, 10}},
                        faces));
    const std::string err = intakeMeshError(file, "stool", withRepair());
    EXPECT_THAT(err, HasSubstr("encloses next to no volume"));
    MeshIntakeOptions skip = withRepair();
    skip.skipUnrepairable = true;
    const MeshIntake in = intakeMesh(file, "stool", skip);
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_NEAR(in.parts[0].volumeMm3, 1000, 1e-9) << "the box as it is";
    ASSERT_EQ(in.skipped.size(), 1u) << joined(in.cleaning) << " | " << joined(in.warnings) << " | " << (in.parts.empty() ? "" : joined(in.parts[0].repairs));
    ASSERT_FALSE(in.skipped[0].reasons.empty());
    EXPECT_THAT(in.skipped[0].reasons[0], HasSubstr("part " + in.skipped[0].name + " encloses next to no volume"));
}

// Fins, lone triangles and internal faces that are not flat (bent, or crumpled) are open sheets:
// their holes closed would be most of them. Dropping them keeps the solid exactly as it was.
TEST(MeshIntake, OpenSheetsAreRefusedThenDroppedWithRepairKeepingTheShape) {
    TriangleMesh chair = box({0, 0, 0}, {40, 300, 40});
    // A fin bent along an edge, and a crumpled internal sheet of four triangles inside the box.
    append(chair, toMesh({{50, 250, 0}, {90, 250, 0}, {90, 250, 30}, {90, 280, 30}}, {{0, 1, 2}, {1, 3, 2}}));
    append(chair, toMesh({{10, 100, 10}, {30, 100, 10}, {30, 120, 30}, {10, 120, 30}, {20, 110, 15}},
                         {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}}));
    const std::string err = intakeMeshError(chair, "support");
    EXPECT_THAT(err, HasSubstr("is an open sheet of 2 faces around"));
    EXPECT_THAT(err, HasSubstr("is an open sheet of 4 faces around"));
    EXPECT_THAT(err, HasSubstr("it encloses no volume; MeshIntakeOptions::repair drops it"));
    const MeshIntake in = intakeMesh(chair, "support", withRepair());
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_EQ(in.parts[0].volumeMm3, 40.0 * 300 * 40) << "the box as read: nothing repaired, nothing moved";
    EXPECT_TRUE(in.parts[0].repairs.empty());
    EXPECT_TRUE(anyHas(in.cleaning, "dropped 2 pieces enclosing no volume")) << joined(in.cleaning);
    EXPECT_TRUE(anyHas(in.cleaning, "2–4 faces each, 6 in all")) << joined(in.cleaning);
    // A solid with one face missing is no sheet: repair fills it (a fifth of its surface is open).
    TriangleMesh open = box({0, 0, 0}, {10, 10, 10});
    open.triangles.resize(open.triangles.size() - 2);
    EXPECT_THAT(intakeMeshError(open, "open"), HasSubstr("is not closed"));
    EXPECT_NEAR(intakeMesh(open, "open", withRepair()).parts.at(0).volumeMm3, 1000, 1e-6);
}

// With skipUnrepairable a part that no repair makes solid is left out with its reasons; the
// others keep the names they have in the refusal (the pieces' names as read).
TEST(MeshIntake, SkipUnrepairableLeavesOutWhatIsRefusedWithItsReasons) {
    TriangleMesh caster = box({0, 0, 0}, {50, 50, 50});
    append(caster, box({10, 10, 10}, {40, 40, 40}));  // a shell inside: refused even with repair
    append(caster, box({100, 0, 0}, {110, 10, 10}));
    EXPECT_THAT(intakeMeshError(caster, "caster", withRepair()), HasSubstr("part caster-2 lies inside part caster"));
    MeshIntakeOptions o = withRepair();
    o.skipUnrepairable = true;
    const MeshIntake in = intakeMesh(caster, "caster", o);
    ASSERT_EQ(in.parts.size(), 2u);
    EXPECT_EQ(in.parts[0].name, "caster");
    EXPECT_EQ(in.parts[1].name, "caster-3");
    EXPECT_NEAR(in.parts[1].volumeMm3, 1000, 1e-9);
    ASSERT_EQ(in.skipped.size(), 1u);
    EXPECT_EQ(in.skipped[0].name, "caster-2");
    ASSERT_EQ(in.skipped[0].reasons.size(), 1u);
    EXPECT_THAT(in.skipped[0].reasons[0], HasSubstr("lies inside part caster"));
}

// A part under 0.1 % of its file's largest is warned of as a sliver (the leftovers of a broken
// file: 433 mm³ beside a 40 L part), and kept.
TEST(MeshIntake, SliversAreWarnedOf) {
    TriangleMesh seat = box({0, 0, 0}, {400, 400, 40});  // 6.4 L
    append(seat, box({500, 0, 0}, {501, 2, 2}));         // 4 mm³
    append(seat, box({600, 0, 0}, {620, 20, 20}));       // 8000 mm³: 0.125 %, no sliver
    const MeshIntake in = intakeMesh(seat, "seat", {});
    ASSERT_EQ(in.parts.size(), 3u);
    EXPECT_TRUE(anyHas(in.warnings, "seat: part seat-3 is a sliver: 4 mm³, 6.25e-05 % of part seat's 6400000 mm³"))
        << joined(in.warnings);
    EXPECT_FALSE(anyHas(in.warnings, "part seat-2 is a sliver")) << joined(in.warnings);
}

TEST(MeshIntake, EmptyFileIsRefused) {
    TempPath empty("empty.obj"), blank("blank.stl");
    writeText(empty.path(), "");
    writeText(blank.path(), "  \n\t\n");
    EXPECT_EQ(intakeError(empty.path()), empty.path() + ": empty file");
    EXPECT_EQ(intakeError(blank.path()), blank.path() + ": empty file");
}

TEST(MeshIntake, TruncatedBinaryStlIsRefused) {
    TempPath stl("cut.stl");
    writeStl(stl.path(), box({0, 0, 0}, {10, 10, 10}));
    std::string bytes = readBytes(stl.path());
    ASSERT_EQ(bytes.size(), 84u + 50u * 12u);
    writeText(stl.path(), bytes.substr(0, bytes.size() - 10));
    EXPECT_EQ(intakeError(stl.path()), stl.path() + ": truncated binary STL: its header says 12 triangles (684 bytes), "
                                                    "the file has 674 bytes");
}

TEST(MeshIntake, BinaryStlWhoseHeaderSaysSolidIsRead) {
    TempPath stl("solid.stl");
    writeStl(stl.path(), box({0, 0, 0}, {10, 20, 30}));
    std::string bytes = readBytes(stl.path());
    std::memcpy(&bytes[0], "solid box", 9);
    writeText(stl.path(), bytes);
    const MeshIntake in = readMeshParts(stl.path(), {});
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_NEAR(in.parts[0].volumeMm3, 6000.0, 1e-9);
    EXPECT_TRUE(anyHas(in.cleaning, "merged 28 duplicate points")) << joined(in.cleaning);
}

TEST(MeshIntake, NanCoordinateInBinaryStlIsNamed) {
    TempPath stl("nan.stl");
    writeStl(stl.path(), box({0, 0, 0}, {10, 10, 10}));
    std::string bytes = readBytes(stl.path());
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&bytes[84 + 50 * 2 + 12 + 12 + 4], &nan, 4);  // facet 2, corner 1, y
    writeText(stl.path(), bytes);
    const std::string err = intakeError(stl.path());
    EXPECT_THAT(err, StartsWith(stl.path() + ": vertex 7 (corner 1 of facet 2) has a coordinate that is not a number (NaN)"));
}

TEST(MeshIntake, NanCoordinateInObjNamesTheLine) {
    TempPath obj("nan.obj");
    writeText(obj.path(), "# a box gone wrong\nv 0 0 0\nv nan 1 0\nv 0 1 1\nf 1 2 3\n");
    const std::string err = intakeError(obj.path());
    EXPECT_THAT(err, StartsWith(obj.path() + ": "));
    EXPECT_THAT(err, HasSubstr("line 3"));
    EXPECT_THAT(err, HasSubstr("not a number"));
}

TEST(MeshIntake, UnknownExtensionListsTheAcceptedOnes) {
    TempPath f("part.3ds");
    writeText(f.path(), "whatever");
    const std::string err = intakeError(f.path());
    EXPECT_THAT(err, StartsWith(f.path() + ": unknown mesh format '.3ds'"));
    EXPECT_THAT(err, HasSubstr(".obj, .ply, .off, .stl, .gltf, .glb"));
}

TEST(MeshIntake, FaceNamingAMissingVertexIsNamed) {
    TempPath obj("missing.obj");
    writeText(obj.path(), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 9\n");
    const std::string err = intakeError(obj.path());
    EXPECT_THAT(err, HasSubstr("face 1 (OBJ line 5) refers to vertex 8 (0-based), but the file has 3 vertices"));
    // The same in memory.
    const std::string mem = intakeMeshError(toMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 5}}), "m");
    EXPECT_THAT(mem, HasSubstr("m: face 1 refers to vertex 5 (0-based), but the file has 3 vertices"));
}

TEST(MeshIntake, FileWithoutFacesIsRefused) {
    TempPath obj("points.obj"), off("points.off");
    writeText(obj.path(), "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    writeText(off.path(), "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
    EXPECT_THAT(intakeError(obj.path()), HasSubstr("no faces"));
    EXPECT_THAT(intakeError(off.path()), HasSubstr("no faces"));
}

TEST(MeshIntake, SeveralComponentsBecomePartsByDecreasingVolume) {
    std::vector<Vec3d> points = boxCorners({0, 0, 0}, {1, 2, 3});  // small first in the file
    const std::vector<Vec3d> big = boxCorners({10, 0, 0}, {20, 10, 10});
    points.insert(points.end(), big.begin(), big.end());
    Faces tris = triangulate(boxQuads());
    const Faces second = triangulate(boxQuads(8));
    tris.insert(tris.end(), second.begin(), second.end());
    TempPath obj("pair.obj");
    writeObj(obj.path(), points, tris);
    const MeshIntake in = readMeshParts(obj.path(), {});
    ASSERT_EQ(in.parts.size(), 2u);
    const std::string stem = std::filesystem::path(obj.path()).stem().string();
    EXPECT_EQ(in.parts[0].name, stem);
    EXPECT_EQ(in.parts[1].name, stem + "-2");
    EXPECT_NEAR(in.parts[0].volumeMm3, 1000.0, 1e-9);
    EXPECT_NEAR(in.parts[1].volumeMm3, 6.0, 1e-9);
    EXPECT_EQ(in.parts[1].mesh.points.size(), 8u);
    EXPECT_EQ(bounds(in.parts[0].mesh).lo.x, 10.0);
}

std::string base64(const std::string& bytes) {
    static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        uint32_t n = uint32_t(uint8_t(bytes[i])) << 16;
        if (i + 1 < bytes.size()) n |= uint32_t(uint8_t(bytes[i + 1])) << 8;
        if (i + 2 < bytes.size()) n |= uint32_t(uint8_t(bytes[i + 2]));
        out += kAlphabet[(n >> 18) & 63];
        out += kAlphabet[(n >> 12) & 63];
        out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
    }
    return out;
}

// A unit cube (metres, as glTF is) as a glTF file whose scene and nodes are `scenesAndNodes`.
std::string cubeGltf(const std::string& scenesAndNodes) {
    const TriangleMesh cube = box({0, 0, 0}, {1, 1, 1});
    std::string buffer;
    for (const Vec3d& p : cube.points) {
        const float xyz[3] = {float(p.x), float(p.y), float(p.z)};
        buffer.append(reinterpret_cast<const char*>(xyz), 12);
    }
    const size_t positionBytes = buffer.size();
    for (const auto& t : cube.triangles)
        for (uint32_t v : t) {
            const uint16_t i = uint16_t(v);
            buffer.append(reinterpret_cast<const char*>(&i), 2);
        }
    return R"({"asset":{"version":"2.0"},)" + scenesAndNodes + R"(,
 "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"mode":4}]}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":8,"type":"VEC3","min":[0,0,0],"max":[1,1,1]},
              {"bufferView":1,"componentType":5123,"count":36,"type":"SCALAR"}],
 "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)" +
           std::to_string(positionBytes) + R"(},
                {"buffer":0,"byteOffset":)" + std::to_string(positionBytes) +
           R"(,"byteLength":72}],
 "buffers":[{"byteLength":)" + std::to_string(buffer.size()) +
           R"(,"uri":"data:application/octet-stream;base64,)" + base64(buffer) + R"("}]})";
}

TEST(MeshIntake, GltfWithNodeTransformIsRead) {
    // The cube under a node scaled by 2 and moved by (5, 0, 0).
    TempPath gltf("cube.gltf");
    writeText(gltf.path(), cubeGltf(R"("scene":0,"scenes":[{"nodes":[0]}],
 "nodes":[{"mesh":0,"scale":[2,2,2],"translation":[5,0,0]}])"));
    MeshIntakeOptions o;
    o.mmPerUnit = mmPerMeshUnit("m");
    const MeshIntake in = readMeshParts(gltf.path(), o);
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_NEAR(in.parts[0].volumeMm3, 8e9, 1);  // (2 m)³
    EXPECT_NEAR(bounds(in.parts[0].mesh).lo.x, 5000, 1e-6);
    EXPECT_NEAR(bounds(in.parts[0].mesh).hi.x, 7000, 1e-6);
}

// References to nodes or meshes a glTF file does not have, and node graphs that are not trees
// (fuzz_mesh found a scene listing node 8 of 1: an uncaught std::out_of_range), are refused by name.
TEST(MeshIntake, GltfNodeReferencesOutsideTheFileAreRefused) {
    TempPath gltf("cube.gltf");
    const auto refusal = [&](const std::string& scenesAndNodes) {
        writeText(gltf.path(), cubeGltf(scenesAndNodes));
        return intakeError(gltf.path());
    };
    EXPECT_THAT(refusal(R"("scene":0,"scenes":[{"nodes":[8]}],"nodes":[{"mesh":0}])"),
                HasSubstr("cube.gltf: scene 0 lists node 8, but the file has 1 node"));
    EXPECT_THAT(refusal(R"("scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0,"children":[2]},{"mesh":0}])"),
                HasSubstr("cube.gltf: node 0 lists node 2, but the file has 2 nodes"));
    EXPECT_THAT(refusal(R"("scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":3}])"),
                HasSubstr("cube.gltf: node 0 refers to mesh 3, but the file has 1 mesh"));
    EXPECT_THAT(refusal(R"("scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0,"children":[1]},{"children":[0]}])"),
                HasSubstr("cube.gltf: node 0 is reached twice (from node 1); glTF nodes form trees"));
    EXPECT_THAT(refusal(R"("scene":2,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}])"),
                HasSubstr("cube.gltf: the default scene is 2, but the file has 1 scene"));
}

// PLY headers CGAL's reader does not survive (fuzz_mesh found a property before any element:
// CGAL adds it to the last element of an empty list, a crash in the release build) are refused
// with the line, before CGAL sees them.
TEST(MeshIntake, APlyHeaderWithAPropertyBeforeAnyElementIsRefused) {
    TempPath p("bad.ply");
    writeText(p.path(), "ply\nformat ascii 1.0\ne enemltvertex 8\nproperty float x\nend_header\n0\n");
    EXPECT_THAT(intakeError(p.path()),
                HasSubstr("bad.ply: could not be parsed as PLY: line 4: a property before any element in the PLY header"));
    writeText(p.path(), "plyx\nformat ascii 1.0\nend_header\n");
    EXPECT_THAT(intakeError(p.path()), HasSubstr("its first line is not \"ply\""));
    writeText(p.path(), "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
    EXPECT_THAT(intakeError(p.path()), HasSubstr("no end_header line"));
}

TEST(MeshIntake, PlyOffAndAsciiStlBoxesAreRead) {
    const std::vector<Vec3d> corners = boxCorners({0, 0, 0}, {10, 20, 30});
    const Faces tris = triangulate(boxQuads());
    std::ostringstream ply, off, stl;
    ply << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
           "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
    off << "OFF\n8 12 0\n";
    for (const Vec3d& p : corners) {
        ply << p.x << ' ' << p.y << ' ' << p.z << '\n';
        off << p.x << ' ' << p.y << ' ' << p.z << '\n';
    }
    stl << "solid box\n";
    for (const auto& t : tris) {
        ply << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
        off << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
        stl << "facet normal 0 0 0\nouter loop\n";
        for (size_t v : t) stl << "vertex " << corners[v].x << ' ' << corners[v].y << ' ' << corners[v].z << '\n';
        stl << "endloop\nendfacet\n";
    }
    stl << "endsolid box\n";
    TempPath p("box.ply"), o("box.off"), s("box.stl");
    writeText(p.path(), ply.str());
    writeText(o.path(), off.str());
    writeText(s.path(), stl.str());
    for (const std::string& path : {p.path(), o.path(), s.path()}) {
        const MeshIntake in = readMeshParts(path, {});
        ASSERT_EQ(in.parts.size(), 1u) << path;
        EXPECT_NEAR(in.parts[0].volumeMm3, 6000.0, 1e-9) << path;
        EXPECT_TRUE(closedAndOriented(in.parts[0].mesh)) << path;
    }
}

TEST(MeshIntake, UnitsScaleTheMesh) {
    EXPECT_EQ(mmPerMeshUnit("mm"), 1.0);
    EXPECT_EQ(mmPerMeshUnit("cm"), 10.0);
    EXPECT_EQ(mmPerMeshUnit("m"), 1000.0);
    EXPECT_EQ(mmPerMeshUnit("in"), 25.4);
    try {
        mmPerMeshUnit("ft");
        ADD_FAILURE() << "ft accepted";
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("'ft'"));
        EXPECT_THAT(e.what(), HasSubstr("mm, cm, m or in"));
    }
    TempPath obj("cmbox.obj");
    writeObj(obj.path(), boxCorners({0, 0, 0}, {10, 20, 30}), triangulate(boxQuads()));
    MeshIntakeOptions cm;
    cm.mmPerUnit = mmPerMeshUnit("cm");
    const MeshIntake in = readMeshParts(obj.path(), cm);
    ASSERT_EQ(in.parts.size(), 1u);
    EXPECT_NEAR(in.parts[0].volumeMm3, 6000.0 * 1000, 1e-6);
    EXPECT_EQ(bounds(in.parts[0].mesh).hi.z, 300.0);
}

TEST(MeshIntake, SizesOutOfProportionAreWarnedOf) {
    // A chair leg in "unit" scale: 1.3 long, 0.04 thick.
    const MeshIntake leg = intakeMesh(box({0, 0, 0}, {0.04, 1.3, 0.04}), "leg", {});
    ASSERT_EQ(leg.warnings.size(), 1u);
    EXPECT_THAT(leg.warnings[0], HasSubstr("leg: part leg is 1.3 mm long and 0.04 mm thick"));
    EXPECT_THAT(leg.warnings[0], HasSubstr("with mmPerMeshUnit m it would be 1300 mm"));
    // A table in mm read as metres.
    MeshIntakeOptions m;
    m.mmPerUnit = 1000;
    const MeshIntake table = intakeMesh(box({0, 0, 0}, {1200, 750, 800}), "table", m);
    ASSERT_EQ(table.warnings.size(), 1u);
    EXPECT_THAT(table.warnings[0], HasSubstr("is 1200000 mm long"));
    EXPECT_THAT(table.warnings[0], HasSubstr("with mmPerMeshUnit mm it would be 1200 mm"));
    EXPECT_TRUE(intakeMesh(box({0, 0, 0}, {40, 1300, 40}), "fine", {}).warnings.empty());
}

// Every input fuzz_mesh found that broke the intake (tests/fuzz/corpus/mesh/regression-*: a
// CGAL assertion, an uncaught std::out_of_range, a floating-point exception in GMP, remeshing for
// minutes) holds the fuzz target's property here, in the normal build: parts that can be cut, or
// a refusal.
TEST(MeshIntake, FuzzRegressionInputsGivePartsOrARefusal) {
    size_t cases = 0;
    for (const auto& entry : std::filesystem::directory_iterator(XYLO_MESH_CORPUS_DIR)) {
        if (entry.path().filename().string().rfind("regression-", 0) != 0) continue;
        std::ifstream in(entry.path(), std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        SCOPED_TRACE(entry.path().filename().string());
        EXPECT_EQ(fuzz::runMeshCase(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), "");
        ++cases;
    }
    EXPECT_GE(cases, 6u);  // the corpus's regression inputs as of this test
}

}  // namespace
}  // namespace xylo
