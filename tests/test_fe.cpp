// Finite-element meshes of cut parts: the [elastic] config, TetGen in a child process (volumes,
// failures), material frames per element, .vtu read back by meshio, and CalculiX cantilevers cut
// along, across and at a spiral to the grain.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/stat.h>

#include "cut_test_util.h"
#include "test_util.h"
#include "xylo/config/load.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/fe/fe_mesh.h"
#include "xylo/cut/placement.h"
#include "xylo/mesh/shapes.h"
#include "xylo/field/wood_field.h"

namespace xylo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using test::TempDir;

using test::partOf;
using test::runCommand;

std::string readText(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}


PlacementRequest placeAt(double x, double y, double z, double rx, double ry, double rz) {
    PlacementRequest q;
    q.place = std::array<double, 6>{x, y, z, rx, ry, rz};
    return q;
}

// ---------------------------------------------------------------------------------------- config

TEST(ElasticConfig, DefaultsAreYellowBirchFromTheWoodHandbook) {
    const LogConfig c = test::config("xylo = 1\n");
    EXPECT_EQ(c.elastic.eLMpa, 15290);
    EXPECT_EQ(c.elastic.eRMpa, 1193);
    EXPECT_EQ(c.elastic.eTMpa, 764);
    EXPECT_EQ(c.elastic.gLRMpa, 1131);
    EXPECT_EQ(c.elastic.gLTMpa, 1040);
    EXPECT_EQ(c.elastic.gRTMpa, 260);
    EXPECT_EQ(c.elastic.nuLR, 0.426);
    EXPECT_EQ(c.elastic.nuLT, 0.451);
    EXPECT_EQ(c.elastic.nuRT, 0.697);
    EXPECT_FALSE(c.elastic.scaleWithDensity);
    // A config without [elastic] writes none: outputs made before it existed keep their bytes.
    EXPECT_THAT(toToml(c), ::testing::Not(HasSubstr("[elastic]")));
}

TEST(ElasticConfig, ReadsWritesAndReadsBack) {
    const LogConfig c = test::config(R"(xylo = 1
[elastic]
e_l_mpa = 12205
e_r_mpa = 1858
e_t_mpa = 774
g_lr_mpa = 899
g_lt_mpa = 595
g_rt_mpa = 195
nu_lr = 0.502
nu_lt = 0.705
nu_rt = 0.526
scale_with_density = true
)");
    EXPECT_EQ(c.elastic.eLMpa, 12205);
    EXPECT_EQ(c.elastic.nuLT, 0.705);
    EXPECT_TRUE(c.elastic.scaleWithDensity);
    const std::string text = toToml(c);
    EXPECT_THAT(text, HasSubstr("[elastic]\ne_l_mpa = 12205.0\n"));
    const LogConfig back = test::config(text);
    EXPECT_TRUE(back == c);  // every key, [elastic] among them
    EXPECT_EQ(toToml(back), text);
}

TEST(ElasticConfig, RefusesOutOfRangeAndIndefiniteConstants) {
    auto message = [](const std::string& body) {
        try {
            test::config("xylo = 1\n[elastic]\n" + body);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("(accepted)");
    };
    EXPECT_THAT(message("e_r_mpa = 0\n"), HasSubstr("elastic.e_r_mpa"));
    EXPECT_THAT(message("g_rt_mpa = -5\n"), HasSubstr("elastic.g_rt_mpa"));
    EXPECT_THAT(message("nu_lr = 1.0\n"), HasSubstr("elastic.nu_lr"));
    EXPECT_THAT(message("nu_lt = 0\n"), HasSubstr("elastic.nu_lt"));
    // Each ratio in (0, 1), but together not positive definite: E_R close to E_L with
    // ν_RT ≈ 1 makes 1 − ν_RT·ν_TR − ... negative.
    const std::string indefinite = message("e_l_mpa = 1000\ne_r_mpa = 1000\ne_t_mpa = 1000\nnu_lr = 0.6\nnu_lt = 0.6\nnu_rt = 0.6\n");
    EXPECT_THAT(indefinite, HasSubstr("positive-definite"));
    EXPECT_THAT(indefinite, HasSubstr("elastic.nu_rt"));
    EXPECT_THAT(message("scale_with_density = 3\n"), HasSubstr("elastic.scale_with_density"));
    EXPECT_THAT(message("e_q_mpa = 3\n"), HasSubstr("elastic.e_l_mpa"));  // unknown key: the nearest known
}

// --------------------------------------------------------------------------------------- tetgen

TEST(TetMesh, BoxVolumesSumToTheBox) {
    const TriangleMesh box = shapes::box({-3.5, 1.25, 7}, {16.5, 41.25, 19});
    TetOptions o;
    o.tetSizeMm = 4;
    EXPECT_EQ(tetgenSwitches(o), "-pq1.414a" + formatNumber(64 / (6 * std::sqrt(2.0))) + "z");
    const TetMesh m = tetrahedralize(box, o);
    ASSERT_GT(m.tets.size(), 100u);
    double sum = 0;
    for (const auto& t : m.tets) {
        const double v = tetVolume(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]);
        ASSERT_GT(v, 0);
        sum += v;
    }
    const double exact = 20.0 * 40 * 12;
    EXPECT_NEAR(sum, exact, 1e-9 * exact);
    EXPECT_NEAR(totalVolume(m), exact, 1e-9 * exact);
    // The volume bound: no element is larger than a(1 + rounding).
    const double bound = 64 / (6 * std::sqrt(2.0));
    for (const auto& t : m.tets)
        ASSERT_LE(tetVolume(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]), bound * (1 + 1e-6));
}

TEST(TetMesh, FailuresBecomeErrorsNotCrashes) {
    const TriangleMesh box = shapes::box({0, 0, 0}, {10, 10, 10});
    TempDir dir("fail");
    auto script = [&](const std::string& name, const std::string& body) {
        const std::string path = dir.file(name);
        std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
        chmod(path.c_str(), 0755);
        return path;
    };
    TetOptions o;
    o.tetSizeMm = 3;

    // No such program.
    o.program = dir.file("no-such-tetgen");
    try {
        tetrahedralize(box, o);
        ADD_FAILURE() << "a missing program was run";
    } catch (const RuntimeError& e) {
        EXPECT_THAT(e.what(), HasSubstr("cannot run the program"));
        EXPECT_THAT(e.what(), HasSubstr("no-such-tetgen"));
    }
    // A crash by a signal (as TetGen's SIGSEGV on a self-intersecting surface).
    o.program = script("segv.sh", "echo 'Delaunizing vertices...'\nkill -SEGV $$");
    try {
        tetrahedralize(box, o);
        ADD_FAILURE() << "a crash went unnoticed";
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("crashed"));
        EXPECT_THAT(e.what(), HasSubstr("signal 11"));
        EXPECT_THAT(e.what(), HasSubstr("Delaunizing vertices"));  // its log is quoted
    }
    // A normal exit without output, and garbled output.
    o.program = script("quiet.sh", "exit 0");
    EXPECT_THROW(tetrahedralize(box, o), RuntimeError);
    o.program = script("garbled.sh",
                       "b=\"${2%.smesh}\"\nprintf '8 3 0 0\\n0 0 0 0\\n' > \"$b.1.node\"\nprintf '1 4 0\\n' > \"$b.1.ele\"");
    try {
        tetrahedralize(box, o);
        ADD_FAILURE() << "garbled output was accepted";
    } catch (const RuntimeError& e) {
        EXPECT_THAT(e.what(), HasSubstr("garbled"));
        EXPECT_THAT(e.what(), HasSubstr(".node"));
    }
    // Past the timeout: killed.
    o.program = script("slow.sh", "sleep 20");
    o.timeoutSeconds = 0.3;
    const auto start = std::chrono::steady_clock::now();
    try {
        tetrahedralize(box, o);
        ADD_FAILURE() << "the timeout did not fire";
    } catch (const RuntimeError& e) {
        EXPECT_THAT(e.what(), HasSubstr("timeout"));
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);

    // The real tetgen on a self-intersecting surface (two boxes through each other): an error.
    o = TetOptions{};
    o.tetSizeMm = 3;
    TriangleMesh two = box;
    shapes::append(two, shapes::box({5, 5, 5}, {15, 15, 15}));
    EXPECT_THROW(tetrahedralize(two, o), InputError);
    // Nothing to mesh.
    EXPECT_THROW(tetrahedralize(TriangleMesh{}, o), InputError);
}

TEST(TetMesh, RemovesItsTemporaryFolderOnSuccessAndFailure) {
    TempDir dir("tmpdir");
    const char* old = std::getenv("TMPDIR");
    const std::string saved = old ? old : "";
    setenv("TMPDIR", dir.path().c_str(), 1);
    TetOptions o;
    o.tetSizeMm = 4;
    tetrahedralize(shapes::box({0, 0, 0}, {10, 10, 10}), o);
    o.program = "/bin/false";
    EXPECT_THROW(tetrahedralize(shapes::box({0, 0, 0}, {10, 10, 10}), o), InputError);
    if (old) {
        setenv("TMPDIR", saved.c_str(), 1);
    } else {
        unsetenv("TMPDIR");
    }
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(TetMesh, TorusOfTenThousandTrianglesTakesSeconds) {
    const TriangleMesh torus = shapes::torus({0, 0, 0}, 40, 12, 100, 50);
    ASSERT_EQ(torus.triangles.size(), 10000u);
    TetOptions o;
    o.tetSizeMm = 3;
    const auto start = std::chrono::steady_clock::now();
    const TetMesh m = tetrahedralize(torus, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("[ timing   ] torus 10000 triangles, %s: %zu points, %zu tetrahedra in %.2f s (tetgen %.2f s)\n",
                tetgenSwitches(o).c_str(), m.points.size(), m.tets.size(), s, m.tetgenSeconds);
    RecordProperty("seconds", std::to_string(s));
    EXPECT_NEAR(totalVolume(m), signedVolume(torus), 1e-9 * signedVolume(torus));
    EXPECT_LT(s, 30.0);
}

// ------------------------------------------------------------------------------- frames, files

/// Spiral and wavy grain with a taper, so that L, R and T vary element to element.
constexpr const char* kTwistedLog = R"(xylo = 1
seed = 3
[log]
length_mm = 400
[rings]
years = 50
width_mm = 2.5
taper_mm_per_m = 10
[grain]
spiral = 0.08
[grain.wavy]
amplitude = 0.12
wavelength_mm = 30
)";

TEST(FeFrames, OrthonormalRightHandedAndLIsTheFieldsFibre) {
    const LogConfig config = test::config(kTwistedLog);
    const WoodField field(config);
    const MeshPart part = partOf("block", shapes::box({0, 0, 0}, {30, 60, 20}));
    // Rotated about all three axes, across the pith (x from about −20 to 30): the fallback may hit.
    const PlacedPart placed = placeParts(field, {part}, {placeAt(5, 200, 3, 20, 35, -50)}, PackOptions{}).at(0);
    TetOptions o;
    o.tetSizeMm = 6;
    const TetMesh m = tetrahedralize(part.mesh, o);
    const ElementFrames f = elementFrames(field, m, placed.placement);
    ASSERT_EQ(f.l.size(), m.tets.size());
    constexpr double kTol = 1e-12;  // unit vectors from normalize and cross products: rounding only
    for (size_t e = 0; e < m.tets.size(); ++e) {
        const Vec3d &l = f.l[e], &r = f.r[e], &t = f.t[e];
        ASSERT_NEAR(length(l), 1, kTol) << e;
        ASSERT_NEAR(length(r), 1, kTol) << e;
        ASSERT_NEAR(length(t), 1, kTol) << e;
        ASSERT_NEAR(dot(l, r), 0, kTol) << e;
        ASSERT_NEAR(dot(l, t), 0, kTol) << e;
        ASSERT_NEAR(dot(r, t), 0, kTol) << e;
        ASSERT_NEAR(dot(cross(l, r), t), 1, kTol) << e;  // right-handed
        // L is the field's fibre at the centroid (log frame, a point sample: the fibre does not
        // depend on the footprint).
        const auto& q = m.tets[e];
        const Vec3d c = (m.points[q[0]] + m.points[q[1]] + m.points[q[2]] + m.points[q[3]]) * 0.25;
        const WoodSample s = field.sample(placed.placement.toLog(c));
        const Vec3d lLog = placed.placement.dirToLog(l);
        ASSERT_NEAR(length(lLog - normalize(s.fiber)), 0, 1e-12) << e;
        // R leans outward (with ∇t) away from the fallback.
        if (!f.radialFallback[e]) {
            ASSERT_GT(dot(placed.placement.dirToLog(r), s.gradAge), 0) << e;
        }
        ASSERT_NEAR(f.ageYears[e], s.ageYears, 1e-12) << e;
    }
}

TEST(FeFrames, AnElementOnThePithStillGetsAFrame) {
    const LogConfig config = test::config(kTwistedLog);
    const WoodField field(config);
    // One tetrahedron whose centroid is on the pith (x = z = 0), unrotated.
    TetMesh m;
    m.points = {{-1, 99, -1}, {3, 99, -1}, {-1, 103, -1}, {-1, 99, 3}};
    m.tets = {{0, 1, 2, 3}};
    ASSERT_GT(tetVolume(m.points[0], m.points[1], m.points[2], m.points[3]), 0);
    const ElementFrames f = elementFrames(field, m, Placement{});
    const Vec3d &l = f.l[0], &r = f.r[0], &t = f.t[0];
    std::printf("[ pith     ] fallback %d: L (%g %g %g) R (%g %g %g)\n", int(f.radialFallback[0]), l.x, l.y, l.z, r.x,
                r.y, r.z);
    // ∇t is degenerate there: the documented fallback, the log's x axis (the radial direction from
    // the pith is zero on it), orthogonalised against L.
    EXPECT_EQ(f.fallbackCount, 1u);
    EXPECT_NEAR(length(r - normalize(Vec3d{1, 0, 0} - l * l.x)), 0, 1e-12);
    EXPECT_NEAR(length(l), 1, 1e-12);
    EXPECT_NEAR(length(r), 1, 1e-12);
    EXPECT_NEAR(dot(l, r), 0, 1e-12);
    EXPECT_NEAR(dot(cross(l, r), t), 1, 1e-12);
}

TEST(FeFrames, VtuReadsBackWithMeshioAndInpHasItsSections) {
    const LogConfig config = test::config(kTwistedLog);
    const WoodField field(config);
    const MeshPart part = partOf("rail", shapes::box({0, 0, 0}, {20, 80, 15}));
    const PlacedPart placed = placeParts(field, {part}, {placeAt(60, 200, 10, 0, 0, 0)}, PackOptions{}).at(0);
    TempDir dir("vtu");
    FeOptions o;
    o.tet.tetSizeMm = 5;
    const FeFiles files =
        writeFeMesh(field, part, placed.placement, config, o, dir.file("rail.vtu"), dir.file("rail.inp"));
    ASSERT_GT(files.elements, 100u);
    EXPECT_NEAR(files.volumeMm3, 20.0 * 80 * 15, 1e-9 * 20 * 80 * 15);
    EXPECT_GT(files.nodes, files.corners);  // C3D10's midpoints
    std::printf("[ rail     ] %zu elements, %zu nodes, %zu orientations, %zu sections; tetgen %.3f s, frames %.3f s, "
                "write %.3f s\n",
                files.elements, files.nodes, files.layout.orientations, files.layout.sections, files.tetgenSeconds,
                files.framesSeconds, files.writeSeconds);

    const std::string script =
        "import meshio\n"
        "m = meshio.read('" + dir.file("rail.vtu") + "')\n"
        "c = m.cells[0]\n"
        "L = m.cell_data['L'][0]\n"
        "print(c.type, len(c.data), len(m.points), L.shape[0], L.shape[1], m.cell_data['density'][0].min() > 0, "
        "abs((L * L).sum(axis=1) - 1).max() < 1e-9)\n";
    std::ofstream(dir.file("read.py")) << script;
    const auto [status, out] = runCommand("/usr/bin/python3 " + dir.file("read.py") + " 2>&1");
    ASSERT_EQ(status, 0) << out;
    std::ostringstream expected;
    expected << "tetra10 " << files.elements << " " << files.nodes << " " << files.elements << " 3 True True";
    EXPECT_EQ(out.substr(0, out.find('\n')), expected.str()) << out;

    // The .inp: its headers and one section per set of similar frames, every element in one.
    const std::string inp = readText(dir.file("rail.inp"));
    EXPECT_THAT(inp, HasSubstr("*ELEMENT, TYPE=C3D10, ELSET=EALL\n"));
    EXPECT_THAT(inp, HasSubstr("*ELASTIC, TYPE=ENGINEERING CONSTANTS\n15290, 1193, 764, 0.426, 0.451, 0.697, 1131, 1040\n260\n"));
    EXPECT_THAT(inp, HasSubstr("*ORIENTATION, NAME=O1, SYSTEM=RECTANGULAR\n"));
    EXPECT_THAT(inp, HasSubstr("*SOLID SECTION, ELSET=S1, MATERIAL=M1, ORIENTATION=O1\n"));
    EXPECT_EQ(files.layout.sectionOfElement.size(), files.elements);
    EXPECT_GT(files.layout.orientations, 1u);  // spiral and wavy grain: the frames vary
}

TEST(FeFrames, AnElementBudgetCoarsensTheMeshToItAndTheFramesAreTheSameOnAnyThreadCount) {
    const LogConfig config = test::config(kTwistedLog);
    const WoodField field(config);
    const MeshPart part = partOf("rail", shapes::box({0, 0, 0}, {20, 80, 15}));
    const PlacedPart placed = placeParts(field, {part}, {placeAt(60, 200, 10, 0, 0, 0)}, PackOptions{}).at(0);
    TempDir dir("budget");
    FeOptions o;
    o.tet.tetSizeMm = 3;  // thousands of elements
    const FeFiles fine = writeFeMesh(field, part, placed.placement, config, o, dir.file("a.vtu"), "");
    ASSERT_GT(fine.elements, 1000u);
    EXPECT_FALSE(fine.coarsened);
    EXPECT_EQ(fine.tetSizeMm, 3);
    o.maxElements = 300;
    const FeFiles capped = writeFeMesh(field, part, placed.placement, config, o, dir.file("b.vtu"), "");
    EXPECT_TRUE(capped.coarsened);
    EXPECT_LE(capped.elements, 300u);
    EXPECT_GT(capped.elements, 30u) << "coarsened far past the budget";
    EXPECT_GT(capped.tetSizeMm, 3);
    EXPECT_NEAR(capped.volumeMm3, 20.0 * 80 * 15, 1e-9 * 20 * 80 * 15);  // the same box, fewer elements
    // The frames in parallel are those of one thread, bit for bit.
    const TetMesh m = tetrahedralize(part.mesh, o.tet);
    const ElementFrames one = elementFrames(field, m, placed.placement, 1);
    const ElementFrames two = elementFrames(field, m, placed.placement, 2);
    ASSERT_EQ(one.l.size(), m.tets.size());
    for (size_t e = 0; e < m.tets.size(); ++e) {
        ASSERT_EQ(one.l[e], two.l[e]) << e;
        ASSERT_EQ(one.r[e], two.r[e]) << e;
        ASSERT_EQ(one.densityGcm3[e], two.densityGcm3[e]) << e;
    }
    // The density is the mean over the element (4 quadrature points), not the centroid's alone:
    // across elements spanning rings it varies less than the point samples at their centroids.
    double spreadMean = 0, spreadPoint = 0, meanMean = 0, meanPoint = 0;
    std::vector<double> point(m.tets.size());
    for (size_t e = 0; e < m.tets.size(); ++e) {
        const auto& q = m.tets[e];
        const Vec3d c = (m.points[q[0]] + m.points[q[1]] + m.points[q[2]] + m.points[q[3]]) * 0.25;
        point[e] = field.sample(placed.placement.toLog(c)).densityGcm3;
        meanMean += one.densityGcm3[e] / m.tets.size();
        meanPoint += point[e] / m.tets.size();
    }
    for (size_t e = 0; e < m.tets.size(); ++e) {
        spreadMean += std::pow(one.densityGcm3[e] - meanMean, 2);
        spreadPoint += std::pow(point[e] - meanPoint, 2);
    }
    EXPECT_NEAR(meanMean, meanPoint, 0.05 * meanPoint) << "the same wood on average (within 5 %)";
    EXPECT_LT(spreadMean, spreadPoint);
}

TEST(FeFrames, ASurfaceFinerThanTheBudgetAllowsIsRemeshedForTetgen) {
    // A part's surface of 48 000 triangles (a rebuilt one has as many), a budget of 20 000
    // elements: TetGen keeps every triangle it is given, so the surface is first remeshed to at
    // most a quarter of the budget, and the elements come within it. The solid is the torus's to
    // the chords of the coarser edges: about 3 mm on the tube's 8 mm radius cut its section by
    // e²/(4r²), 3.5 %; 5 % allowed.
    const LogConfig config = test::config(kTwistedLog);
    const WoodField field(config);
    const MeshPart part = partOf("ring", shapes::torus({0, 0, 0}, 30, 8, 300, 80));
    ASSERT_EQ(part.mesh.triangles.size(), 48000u);
    const PlacedPart placed = placeParts(field, {part}, {placeAt(80, 200, 0, 90, 0, 0)}, PackOptions{}).at(0);
    TempDir dir("remesh");
    FeOptions o;
    o.tet.tetSizeMm = 4;
    o.maxElements = 20000;
    const FeFiles fe = writeFeMesh(field, part, placed.placement, config, o, dir.file("a.vtu"), "");
    EXPECT_TRUE(fe.surfaceRemeshed);
    EXPECT_LE(fe.surfaceTriangles, 5000u);
    EXPECT_GT(fe.surfaceTriangles, 500u) << "remeshed far coarser than asked";
    EXPECT_LE(fe.elements, 20000u);
    EXPECT_NEAR(fe.volumeMm3, 2 * M_PI * M_PI * 30 * 8 * 8, 0.05 * 2 * M_PI * M_PI * 30 * 8 * 8);
}

TEST(FeFrames, ScaleWithDensityMakesMaterialsByDensity) {
    LogConfig config = test::config(std::string(kTwistedLog) + "[elastic]\nscale_with_density = true\n");
    const WoodField field(config);
    const MeshPart part = partOf("block", shapes::box({0, 0, 0}, {12, 30, 12}));
    const PlacedPart placed = placeParts(field, {part}, {placeAt(60, 200, 10, 0, 0, 0)}, PackOptions{}).at(0);
    TempDir dir("scaled");
    FeOptions o;
    o.tet.tetSizeMm = 3;
    o.quadratic = false;
    const FeFiles files = writeFeMesh(field, part, placed.placement, config, o, "", dir.file("b.inp"));
    EXPECT_GT(files.layout.materials, 3u);  // earlywood to latewood: 0.42–0.82 g/cm³ about a mean 0.54
    const std::string inp = readText(dir.file("b.inp"));
    EXPECT_THAT(inp, HasSubstr("*ELEMENT, TYPE=C3D4, ELSET=EALL\n"));
    EXPECT_THAT(inp, HasSubstr("** moduli x "));
    EXPECT_FALSE(fs::exists(dir.file("b.vtu")));
}

// ----------------------------------------------------------------------------------- CalculiX

/// A log 1000 mm long, 500 mm in radius (200 rings of 2.5 mm), straight grain: a 200-mm beam
/// across it at 150–350 mm from the pith runs along the radius.
constexpr const char* kBeamLog = R"(xylo = 1
[log]
length_mm = 1000
[rings]
years = 200
width_mm = 2.5
)";

struct Cantilever {
    double tipMm = 0;        ///< mean deflection of the loaded end's nodes along the load
    size_t elements = 0, nodes = 0;
    std::string ccxLog;
    double seconds = 0;
};

constexpr double kBeamMm = 200, kSideMm = 20, kLoadN = 10;

/// The 20 × 200 × 20 mm leg (length along its y) placed by `request`, meshed with C3D10 of edge
/// about 5 mm (4 across the section), clamped at y = 0 (all three displacements of every node
/// there), loaded at y = 200 by kLoadN along its x, spread evenly over the end's nodes; CalculiX's
/// tip deflection.
Cantilever solveCantilever(const std::string& configText, const PlacementRequest& request, const std::string& name) {
    const LogConfig config = test::config(configText);
    const WoodField field(config);
    const MeshPart leg = partOf(name, shapes::box({0, 0, 0}, {kSideMm, kBeamMm, kSideMm}));
    const PlacedPart placed = placeParts(field, {leg}, {request}, PackOptions{}).at(0);
    TempDir dir("ccx_" + name);
    const auto start = std::chrono::steady_clock::now();
    FeOptions o;
    o.tet.tetSizeMm = 5;
    const TetMesh tets = tetrahedralize(leg.mesh, o.tet);
    const ElementFrames frames = elementFrames(field, tets, placed.placement);
    const FeMesh fe = feMesh(tets, true);
    writeInp(dir.file("leg.inp"), fe, tets, frames, config, o, name);

    std::vector<size_t> fixed, tip;
    for (size_t i = 0; i < fe.points.size(); ++i) {
        if (fe.points[i].y <= 1e-9) fixed.push_back(i + 1);
        if (fe.points[i].y >= kBeamMm - 1e-9) tip.push_back(i + 1);
    }
    auto nset = [](std::ostream& os, const std::string& setName, const std::vector<size_t>& ids) {
        os << "*NSET, NSET=" << setName << "\n";
        for (size_t i = 0; i < ids.size(); ++i) os << ids[i] << ((i + 1) % 10 == 0 || i + 1 == ids.size() ? "\n" : ", ");
    };
    std::ofstream job(dir.file("job.inp"));
    job << "*INCLUDE, INPUT=leg.inp\n";
    nset(job, "FIX", fixed);
    nset(job, "TIP", tip);
    job << "*BOUNDARY\nFIX, 1, 3\n*STEP\n*STATIC\n*CLOAD\nTIP, 1, " << kLoadN / double(tip.size())
        << "\n*NODE PRINT, NSET=TIP\nU\n*END STEP\n";
    job.close();
    const auto [status, out] = runCommand("cd " + dir.path().string() + " && OMP_NUM_THREADS=1 /usr/bin/ccx -i job 2>&1");
    Cantilever c;
    c.ccxLog = out;
    c.elements = fe.elementCount();
    c.nodes = fe.points.size();
    EXPECT_EQ(status, 0) << out;
    // The .dat: "displacements (vx,vy,vz) for set TIP ...", then "node ux uy uz" lines.
    std::ifstream dat(dir.file("job.dat"));
    bool inTable = false;
    double sum = 0;
    size_t count = 0;
    for (std::string line; std::getline(dat, line);) {
        if (line.find("displacements") != std::string::npos) {
            inTable = true;
            continue;
        }
        if (!inTable) continue;
        std::istringstream is(line);
        long node;
        double ux, uy, uz;
        if (is >> node >> ux >> uy >> uz) {
            sum += ux;
            ++count;
        }
    }
    EXPECT_EQ(count, tip.size()) << "job.dat in " << dir.path();
    c.tipMm = count ? sum / double(count) : 0;
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return c;
}

void expectNoMaterialWarnings(const Cantilever& c) {
    // CalculiX flags a bad or missing material, orientation or section with "*WARNING" or
    // "*ERROR"; a clean run has neither.
    EXPECT_THAT(c.ccxLog, ::testing::Not(HasSubstr("WARNING"))) << c.ccxLog;
    EXPECT_THAT(c.ccxLog, ::testing::Not(HasSubstr("ERROR"))) << c.ccxLog;
    EXPECT_THAT(c.ccxLog, HasSubstr("Job finished")) << c.ccxLog;
}

TEST(CalculiX, LegAcrossTheGrainDeflectsManyTimesMoreThanAlongIt) {
    if (!fs::exists("/usr/bin/ccx")) GTEST_SKIP() << "CalculiX (calculix-ccx) is not installed";
    // Along: the leg's y along the tree axis, centred 250 mm from the pith (x = 250, z = 0), the
    // load along the log's x: radial. Across: turned 90° about the log's z axis, its length along
    // the radius (x from 150 to 350 at z = 0) and the load along the tree axis.
    const Cantilever along = solveCantilever(kBeamLog, placeAt(250, 500, 0, 0, 0, 0), "along");
    const Cantilever across = solveCantilever(kBeamLog, placeAt(250, 500, 0, 0, 0, 90), "across");
    expectNoMaterialWarnings(along);
    expectNoMaterialWarnings(across);

    const ElasticParams e;  // the defaults, yellow birch
    const double inertiaMm4 = std::pow(kSideMm, 4) / 12;
    const double eulerBernoulliMm = kLoadN * std::pow(kBeamMm, 3) / (3 * e.eLMpa * inertiaMm4);
    // Timoshenko's shear term F·L / (κ G A), κ = 5/6 for a rectangle: with wood's low G_LR about 4 %
    // here (L/h = 10), part of the expected difference from Euler–Bernoulli.
    const double shearMm = kLoadN * kBeamMm / (5.0 / 6 * e.gLRMpa * kSideMm * kSideMm);
    const double ratio = across.tipMm / along.tipMm;
    std::printf("[ ccx      ] along: %.5f mm (%zu C3D10, %zu nodes, %.1f s); Euler-Bernoulli %.5f mm, + shear %.5f mm; "
                "across: %.5f mm (%.1f s); across/along %.2f (E_L/E_R %.2f)\n",
                along.tipMm, along.elements, along.nodes, along.seconds, eulerBernoulliMm, eulerBernoulliMm + shearMm,
                across.tipMm, across.seconds, ratio, e.eLMpa / e.eRMpa);
    RecordProperty("along_mm", std::to_string(along.tipMm));
    RecordProperty("across_mm", std::to_string(across.tipMm));
    // Both deflect with the load (+x of the part).
    EXPECT_GT(along.tipMm, 0);
    EXPECT_GT(across.tipMm, 0);
    // Within 10 % of Euler–Bernoulli with E_L.
    EXPECT_NEAR(along.tipMm, eulerBernoulliMm, 0.10 * eulerBernoulliMm);
    // Across: bending with E_R (1193 MPa) instead of E_L (15290): E_L/E_R = 12.8 for bending alone;
    // the shear terms (G_LR in both) pull it down a little. More than 5 is "many times" with margin
    // for the mesh and the clamp; less than E_L/E_R + 20 % (nothing should exceed the pure ratio
    // much).
    EXPECT_GT(ratio, 5.0);
    EXPECT_LT(ratio, 1.2 * e.eLMpa / e.eRMpa);
}

TEST(CalculiX, SpiralGrainOfOneInTenCostsTheStiffnessTheTensorRulePredicts) {
    if (!fs::exists("/usr/bin/ccx")) GTEST_SKIP() << "CalculiX (calculix-ccx) is not installed";
    const Cantilever straight = solveCantilever(kBeamLog, placeAt(250, 500, 0, 0, 0, 0), "straight");
    const Cantilever spiral = solveCantilever(std::string(kBeamLog) + "[grain]\nspiral = 0.1\n",
                                              placeAt(250, 500, 0, 0, 0, 0), "spiral");
    expectNoMaterialWarnings(spiral);
    // A slope of 1:10 turns L by θ = atan(0.1) = 5.71° in the L–T plane (spiral grain is tangential).
    // The modulus along the leg then follows the orthotropic compliance transformation (e.g. Bodig &
    // Jayne, Mechanics of Wood and Wood Composites, 1982):
    //   1/E_θ = cos⁴θ/E_L + sin⁴θ/E_T + (1/G_LT − 2ν_LT/E_L) sin²θ cos²θ,
    // while Hankinson's formula, the grading rule of the Wood Handbook (ch. 5, "Slope of grain":
    // N = P Q / (P sinⁿθ + Q cosⁿθ), n = 2 for the modulus of elasticity), with P = E_L and
    // Q = E_T, E_θ = E_L E_T / (E_L sin²θ + E_T cos²θ), predicts a larger loss.
    const ElasticParams e;
    const double theta = std::atan(0.1), c2 = std::cos(theta) * std::cos(theta), s2 = 1 - c2;
    const double eTensor = 1 / (c2 * c2 / e.eLMpa + s2 * s2 / e.eTMpa + (1 / e.gLTMpa - 2 * e.nuLT / e.eLMpa) * s2 * c2);
    const double eHankinson = e.eLMpa * e.eTMpa / (e.eLMpa * s2 + e.eTMpa * c2);
    const double measured = straight.tipMm / spiral.tipMm;  // E_θ / E_L as the beam sees it
    std::printf("[ ccx      ] spiral 1:10: %.5f mm against straight %.5f mm: stiffness x %.4f; tensor rule %.4f, "
                "Hankinson %.4f\n",
                spiral.tipMm, straight.tipMm, measured, eTensor / e.eLMpa, eHankinson / e.eLMpa);
    // Softer, by about the tensor rule's 10 % (bending only: the shear share of the deflection,
    // ~4 %, barely changes, so the measured loss is a little smaller); at most Hankinson's.
    EXPECT_LT(measured, 0.97);
    EXPECT_GT(measured, eHankinson / e.eLMpa - 0.02);
    EXPECT_NEAR(measured, eTensor / e.eLMpa, 0.04);
}

// A knot through the leg: a horizontal branch born at the pith at 450 mm, running out along the
// log's x through the leg (a quarter of its span from the clamp, across its whole depth, along
// the load), live throughout, 6.0 mm in radius where the leg is (0.06 mm a year for the 100 years
// to r = 250 mm: a knot 12 mm across a 20 mm face). Inside it the fibres run along the branch,
// across the leg (its modulus along the leg is E_R or E_T); round it they turn within their growth
// layers (flow-grain). Expectation: the knotty leg is less stiff — the Wood Handbook (FPL-GTR-282,
// ch. 5, "Knots") has knots and the cross grain round them lower the modulus of a beam, by less
// than its strength; Foley (2003) and Lukacevic et al. model that loss as the flow-grain fibre
// deviation round the knot. Bounds: at least 2 % softer; at most what a beam of Euler–Bernoulli
// with the knot's 12 mm of the 20 mm width gone (no stiffness at all) over the knot's diameter
// plus its flow zone (4 radii each way: 48 mm) would lose: ΔI / I = 0.6 there, the extra
// deflection ∫ M m (1/0.4 − 1) / (E I) over that length, +30 % here (the section's lost width
// is the knot's at its axis; the flow zone's is far less).
TEST(CalculiX, AKnotMakesTheLegLessStiff) {
    if (!fs::exists("/usr/bin/ccx")) GTEST_SKIP() << "CalculiX (calculix-ccx) is not installed";
    const std::string knotty = std::string(kBeamLog) +
                               "[knots]\nrise = 0\nslope = 0\nradius_per_year_mm = 0.06\nlife_years = 300\n"
                               "occlusion_years = 0\n[[knots.branch]]\ny_mm = 450\nazimuth_deg = 0\n";
    const Cantilever clear = solveCantilever(kBeamLog, placeAt(250, 500, 0, 0, 0, 0), "clear");
    const Cantilever knot = solveCantilever(knotty, placeAt(250, 500, 0, 0, 0, 0), "knot");
    expectNoMaterialWarnings(knot);
    // The knot's elements: their L along the branch (the log's x, the part's x here).
    const LogConfig config = test::config(knotty);
    const WoodField field(config);
    const WoodSample inKnot = field.sample({250, 450, 2});
    ASSERT_EQ(inKnot.knot, 1);
    EXPECT_GT(std::fabs(inKnot.fiber.x), 0.999);
    const double softer = knot.tipMm / clear.tipMm;
    // The bound: Euler–Bernoulli, clamp at s = 0, load at L, the segment [a − h, a + h] with I × 0.4.
    const double L = kBeamMm, a = 50, h = 24;
    auto cube = [](double x) { return x * x * x; };
    const double base = cube(L) / 3, extra = (1 / 0.4 - 1) * (cube(L - a + h) - cube(L - a - h)) / 3;
    std::printf("[ ccx      ] knot: %.5f mm against clear %.5f mm: deflection x %.4f (bound x %.4f; %zu C3D10)\n",
                knot.tipMm, clear.tipMm, softer, 1 + extra / base, knot.elements);
    RecordProperty("knot_over_clear", std::to_string(softer));
    EXPECT_GT(softer, 1.02);
    EXPECT_LT(softer, 1 + extra / base);
}

}  // namespace
}  // namespace xylo
