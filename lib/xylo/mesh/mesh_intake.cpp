// Mesh intake: a polygon soup cleaned, split into parts, checked and, on request, repaired (CGAL).
// Over 800 lines because its stages share one translation unit of CGAL's Polygon_mesh_processing,
// which costs ~40 s and 1.4 GB to compile each time a file includes it.
#include "xylo/mesh/mesh_intake.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include <CGAL/Cartesian_converter.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/boost/graph/Face_filtered_graph.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/exceptions.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/intersections.h>
#include <Eigen/Eigenvalues>

#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/mesh/mesh_soup.h"

namespace xylo {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Polygons = std::vector<std::vector<size_t>>;
using meshsoup::PolygonSoup;

constexpr double kFlatRelative = 1e-6;        // thickness / diagonal below which a part is a sheet
constexpr double kFlatVolumeRelative = 1e-9;  // |volume| / diagonal³ below which a closed part is flat
constexpr double kLongMm = 5000, kThinMm = 1;
// An open piece is a sheet, enclosing no volume, when its holes closed flat would be more than
// this fraction of its surface: a fin, a lone triangle or an internal face closes onto itself
// (the closure is about all of it), a solid with a missing face or an open end (a leg without its
// cap: a few per cent; a box without one side: a fifth; a bowl: a half) much less.
constexpr double kSheetClosureOfSurface = 0.5;
// A part under this fraction of its file's largest part's volume is warned of as a sliver: a
// screw is some 0.5 % of a chair leg, a repair's leftover of a broken file 0.001 %.
constexpr double kSliverOfLargest = 1e-3;
constexpr double kFurnitureMinMm = 100, kFurnitureMaxMm = 3000;
// A rebuilt surface is remeshed where it crosses itself only if at most one face pair in this
// many faces does: slivers at sharp edges, not a level set whose sign leaked.
constexpr size_t kMaxSliverCrossingsPerFace = 100;
// A part to be rebuilt must enclose at least this fraction of its box (its holes closed flat):
// a chair's curved 5-mm back fills some 5 % of its box.
constexpr double kMinVolumeOfBox = 1e-3;
// The displacement's samples over a repair's changed faces, at most (their grid's spacing grows
// past 1/200 of the diagonal beyond): a rebuilt surface, all changed, is measured in a fraction
// of a second, not in seconds (80 000 samples on a 10-mm cube took 12 s under ASan).
constexpr double kMaxFaceSamples = 20000;

Vec3d toVec(const Point& p) { return {p.x(), p.y(), p.z()}; }

// Positions in messages to 0.1 µm: enough to find the spot, without the noise of a scaled float.
std::string num(double v) { return formatDecimals(v, 4); }
std::string mm(const Vec3d& p) { return "(" + num(p.x) + ", " + num(p.y) + ", " + num(p.z) + ") mm"; }

struct CoordHash {
    size_t operator()(const std::array<double, 3>& c) const {
        size_t h = 0;
        for (double v : c) {
            uint64_t bits;
            const double w = v + 0.0;  // -0 and +0 alike
            std::memcpy(&bits, &w, 8);
            h = h * 1000003u ^ std::hash<uint64_t>()(bits);
        }
        return h;
    }
};
std::array<double, 3> key(const Vec3d& p) { return {p.x + 0.0, p.y + 0.0, p.z + 0.0}; }

// Where things are in the file's own numbering. Cleaning renumbers points and faces, but never
// moves a point: the exact coordinates lead back to the first file vertex that had them.
class SourceIndex {
public:
    SourceIndex(const PolygonSoup& soup) : mCorners(soup.pointsAreFacetCorners) {
        std::vector<uint32_t> canonical(soup.points.size());
        for (size_t i = 0; i < soup.points.size(); ++i)
            canonical[i] = uint32_t(mFirst.emplace(key(soup.points[i]), i).first->second);
        mFacesOf.resize(soup.points.size());
        for (size_t f = 0; f < soup.polygons.size(); ++f)
            for (size_t v : soup.polygons[f]) mFacesOf[canonical[v]].push_back(uint32_t(f));
    }

    std::string vertexName(size_t i) const {
        if (!mCorners) return "vertex " + std::to_string(i);
        return "vertex " + std::to_string(i) + " (corner " + std::to_string(i % 3) + " of facet " +
               std::to_string(i / 3) + ")";
    }
    /// "vertex 17 at (1, 2, 3) mm", or just the position for a point the file does not have.
    std::string vertexAt(const Vec3d& p) const {
        const auto it = mFirst.find(key(p));
        return it == mFirst.end() ? "at " + mm(p) : vertexName(it->second) + " at " + mm(p);
    }
    /// The first file face with points at a, b and c among its vertices; -1 if none.
    long faceWith(const Vec3d& a, const Vec3d& b, const Vec3d& c) const {
        const auto ia = mFirst.find(key(a)), ib = mFirst.find(key(b)), ic = mFirst.find(key(c));
        if (ia == mFirst.end() || ib == mFirst.end() || ic == mFirst.end()) return -1;
        const auto& fb = mFacesOf[ib->second];
        const auto& fc = mFacesOf[ic->second];
        for (uint32_t f : mFacesOf[ia->second])
            if (std::find(fb.begin(), fb.end(), f) != fb.end() && std::find(fc.begin(), fc.end(), f) != fc.end())
                return long(f);
        return -1;
    }

private:
    bool mCorners;
    std::unordered_map<std::array<double, 3>, size_t, CoordHash> mFirst;
    std::vector<std::vector<uint32_t>> mFacesOf;  // by the first file vertex at a position
};

// What orient_polygon_soup met: it duplicates points at non-manifold vertices and edges to make a
// manifold, and says where through these calls (soup indices, which only grow there).
struct OrientVisitor : PMP::Default_orientation_visitor {
    std::vector<size_t>* vertices;
    std::vector<std::array<size_t, 2>>* edges;
    void non_manifold_edge(size_t a, size_t b, size_t) { edges->push_back({a, b}); }
    void non_manifold_vertex(size_t v, size_t) { vertices->push_back(v); }
};

struct Cleaning {
    size_t mergedPoints = 0, degenerateFaces = 0, duplicateFaces = 0, reversedTwins = 0, unusedPoints = 0;
    size_t polygonsTriangulated = 0, zeroAreaFaces = 0, turnedOutward = 0;
    std::vector<Vec3d> nonManifoldVertices;               // positions, mm
    std::vector<std::array<Vec3d, 2>> nonManifoldEdges;   // positions, mm
};

// A soup (mm) into a triangulated, consistently oriented, manifold surface: the cleaning of step 2.
Mesh soupToMesh(std::vector<Point>& points, Polygons& polygons, Cleaning& c, const std::string& where) {
    c.mergedPoints += PMP::merge_duplicate_points_in_polygon_soup(points, polygons);

    // Repeated vertices: consecutive repeats are dropped; a face left with fewer than three corners,
    // or pinched (a vertex twice, apart), is degenerate.
    size_t kept = 0;
    for (std::vector<size_t>& poly : polygons) {
        std::vector<size_t> simple;
        for (size_t i = 0; i < poly.size(); ++i)
            if (poly[i] != poly[(i + 1) % poly.size()]) simple.push_back(poly[i]);
        std::vector<size_t> sorted = simple;
        std::sort(sorted.begin(), sorted.end());
        if (simple.size() < 3 || std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
            ++c.degenerateFaces;
            continue;
        }
        polygons[kept++] = std::move(simple);
    }
    polygons.resize(kept);

    // Same orientation first, so that what the second pass drops are the reversed twins.
    c.duplicateFaces += PMP::merge_duplicate_polygons_in_polygon_soup(
        points, polygons, CGAL::parameters::erase_all_duplicates(false).require_same_orientation(true));
    c.reversedTwins += PMP::merge_duplicate_polygons_in_polygon_soup(
        points, polygons, CGAL::parameters::erase_all_duplicates(false).require_same_orientation(false));
    c.unusedPoints += PMP::remove_isolated_points_in_polygon_soup(points, polygons);
    if (polygons.empty()) throw InputError(where + ": no faces left after cleaning: every face was degenerate");

    std::vector<size_t> nmVertices;
    std::vector<std::array<size_t, 2>> nmEdges;
    OrientVisitor visitor;
    visitor.vertices = &nmVertices;
    visitor.edges = &nmEdges;
    PMP::orient_polygon_soup(points, polygons, CGAL::parameters::visitor(visitor));
    // Reported once per face along the edge, either way round: each edge once.
    std::sort(nmEdges.begin(), nmEdges.end(), [](auto a, auto b) {
        return std::minmax(a[0], a[1]) < std::minmax(b[0], b[1]);
    });
    nmEdges.erase(std::unique(nmEdges.begin(), nmEdges.end(),
                              [](auto a, auto b) { return std::minmax(a[0], a[1]) == std::minmax(b[0], b[1]); }),
                  nmEdges.end());
    for (const auto& e : nmEdges) c.nonManifoldEdges.push_back({toVec(points[e[0]]), toVec(points[e[1]])});
    for (size_t v : nmVertices) {
        const Vec3d p = toVec(points[v]);
        const bool onEdge = std::any_of(c.nonManifoldEdges.begin(), c.nonManifoldEdges.end(),
                                        [&](const auto& e) { return e[0] == p || e[1] == p; });
        if (!onEdge) c.nonManifoldVertices.push_back(p);
    }

    Mesh mesh;
    if (!PMP::is_polygon_soup_a_polygon_mesh(polygons))
        throw InputError(where + ": the faces could not be made into a surface, even with non-manifold points split");
    PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);

    for (Mesh::Face_index f : mesh.faces())
        if (mesh.degree(f) > 3) ++c.polygonsTriangulated;
    if (c.polygonsTriangulated > 0 && !PMP::triangulate_faces(mesh))
        throw InputError(where + ": a polygon could not be triangulated (is it folded onto itself?)");

    size_t zeroArea = 0;
    for (Mesh::Face_index f : mesh.faces())
        if (PMP::is_degenerate_triangle_face(f, mesh)) ++zeroArea;
    if (zeroArea > 0) {
        // Collapsing the short edges keeps the surface closed where dropping the face would open it.
        PMP::remove_degenerate_faces(mesh);
        mesh.collect_garbage();
        c.zeroAreaFaces += zeroArea;
    }
    return mesh;
}

TriangleMesh toTriangleMesh(const Mesh& m) {
    TriangleMesh out;
    std::vector<uint32_t> id(m.number_of_vertices() + m.number_of_removed_vertices());
    for (Mesh::Vertex_index v : m.vertices()) {
        id[v.idx()] = uint32_t(out.points.size());
        out.points.push_back(toVec(m.point(v)));
    }
    for (Mesh::Face_index f : m.faces()) {
        std::array<uint32_t, 3> t{};
        int k = 0;
        for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m))
            if (k < 3) t[k++] = id[v.idx()];
        out.triangles.push_back(t);
    }
    return out;
}

// The thickness of a point set across its best-fit plane (principal axes) or its box, whichever is
// thinner; a planar sheet at any tilt comes out 0.
double thicknessMm(const TriangleMesh& m) {
    const BoxMm box = bounds(m);
    double thinnest = std::min({box.hi.x - box.lo.x, box.hi.y - box.lo.y, box.hi.z - box.lo.z});
    if (m.points.size() < 4) return 0;
    Vec3d centre;
    for (const Vec3d& p : m.points) centre += p;
    centre = centre / double(m.points.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Vec3d& p : m.points) {
        const Eigen::Vector3d d(p.x - centre.x, p.y - centre.y, p.z - centre.z);
        cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(cov);
    const Eigen::Vector3d n = eigen.eigenvectors().col(0);  // the least spread
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec3d& p : m.points) {
        const double s = n.x() * p.x + n.y() * p.y + n.z() * p.z;
        lo = std::min(lo, s);
        hi = std::max(hi, s);
    }
    return std::min(thinnest, hi - lo);
}

double diagonalMm(const BoxMm& b) { return length(b.hi - b.lo); }
double longestMm(const BoxMm& b) { return std::max({b.hi.x - b.lo.x, b.hi.y - b.lo.y, b.hi.z - b.lo.z}); }

struct Hole {
    Mesh::Halfedge_index border;
    size_t edges = 0;
};

// What the checks of step 4 find in one part.
struct Findings {
    bool flat = false;
    bool sheet = false;  // open, and its holes closed flat would be most of it (kSheetClosureOfSurface)
    double thicknessMm = 0;
    std::vector<Hole> holes;  // largest first
    std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> intersections;
    bool boundsVolume = true;
    bool nested = false;
    std::string nestedIn;
    bool ok() const { return !flat && holes.empty() && intersections.empty() && boundsVolume && !nested; }
};

Findings inspect(const Mesh& mesh) {
    Findings f;
    const TriangleMesh plain = toTriangleMesh(mesh);
    const BoxMm box = bounds(plain);
    const double diag = diagonalMm(box);
    f.thicknessMm = thicknessMm(plain);
    const bool closed = CGAL::is_closed(mesh);
    if (f.thicknessMm <= kFlatRelative * diag ||
        (closed && std::fabs(signedVolume(plain)) < kFlatVolumeRelative * diag * diag * diag)) {
        f.flat = true;  // nothing else matters for a sheet: it is refused either way
        return f;
    }
    std::vector<Mesh::Halfedge_index> cycles;
    PMP::extract_boundary_cycles(mesh, std::back_inserter(cycles));
    for (Mesh::Halfedge_index h : cycles) {
        Hole hole{h, 0};
        Mesh::Halfedge_index g = h;
        do {
            ++hole.edges;
            g = mesh.next(g);
        } while (g != h && hole.edges <= mesh.number_of_halfedges());
        f.holes.push_back(hole);
    }
    std::stable_sort(f.holes.begin(), f.holes.end(), [](const Hole& a, const Hole& b) { return a.edges > b.edges; });
    if (!f.holes.empty()) {
        double closure = 0;  // each hole's vector area: the least area a surface spanning it can have
        for (const Hole& hole : f.holes) {
            Vec3d sum{0, 0, 0};
            Mesh::Halfedge_index g = hole.border;
            for (size_t e = 0; e < hole.edges; ++e, g = mesh.next(g))
                sum += cross(toVec(mesh.point(mesh.source(g))), toVec(mesh.point(mesh.target(g))));
            closure += 0.5 * length(sum);
        }
        f.sheet = closure > kSheetClosureOfSurface * PMP::area(mesh);
    }
    PMP::self_intersections(mesh, std::back_inserter(f.intersections));
    if (f.holes.empty() && f.intersections.empty()) f.boundsVolume = PMP::does_bound_a_volume(mesh);
    return f;
}

// A point where two faces cross, for the message: one of their intersection's points, else midway.
// Constructed exactly: with the inexact kernel's constructions, fuzz_mesh found faces of tiny
// coordinates that made NaN (a floating-point exception in GMP) or broke a CGAL assertion.
Vec3d crossingPoint(const Mesh& m, Mesh::Face_index a, Mesh::Face_index b) {
    using Exact = CGAL::Exact_predicates_exact_constructions_kernel;
    const CGAL::Cartesian_converter<Kernel, Exact> toExact;
    const auto toDouble = [](const Exact::Point_3& p) {
        return Vec3d{CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
    };
    auto triangle = [&](Mesh::Face_index f) {
        const Mesh::Halfedge_index h = m.halfedge(f);
        return Exact::Triangle_3(toExact(m.point(m.source(h))), toExact(m.point(m.target(h))),
                                 toExact(m.point(m.target(m.next(h)))));
    };
    const Exact::Triangle_3 ta = triangle(a), tb = triangle(b);
    if (const auto result = CGAL::intersection(ta, tb)) {
        if (const auto* p = boost::get<Exact::Point_3>(&*result)) return toDouble(*p);
        if (const auto* s = boost::get<Exact::Segment_3>(&*result)) return toDouble(CGAL::midpoint(s->source(), s->target()));
        if (const auto* t = boost::get<Exact::Triangle_3>(&*result)) return toDouble(CGAL::centroid(*t));
        if (const auto* ps = boost::get<std::vector<Exact::Point_3>>(&*result))
            if (!ps->empty()) return toDouble(ps->front());
    }
    return (toDouble(CGAL::centroid(ta)) + toDouble(CGAL::centroid(tb))) * 0.5;
}

std::string faceName(const Mesh& m, Mesh::Face_index f, const SourceIndex& source) {
    std::array<Vec3d, 3> p;
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m))
        if (k < 3) p[k++] = toVec(m.point(v));
    const long index = source.faceWith(p[0], p[1], p[2]);
    return index >= 0 ? "face " + std::to_string(index) : "a face (not the file's) near " + mm(p[0]);
}

// The messages for what `f` found, one per problem, each with where and the fix.
std::vector<std::string> describe(const Findings& f, const Mesh& mesh, const std::string& head,
                                  const SourceIndex& source, bool afterRepair) {
    std::vector<std::string> out;
    const std::string still = afterRepair ? " still" : "";
    const std::string fix =
        afterRepair ? "; " + option("MeshIntakeOptions::repair") + " could not fix it: mend it in the modeller" : "";
    if (f.flat) {
        const TriangleMesh plain = toTriangleMesh(mesh);
        out.push_back(head + " is flat: the part is " + num(f.thicknessMm) + " mm thick (it spans " +
                      num(longestMm(bounds(plain))) + " mm), around " + source.vertexAt(plain.points.at(0)) +
                      "; a sheet has no volume to cut: " + option("MeshIntakeOptions::repair") +
                      " drops it, and a thickness given in the modeller (e.g. Solidify) makes it a part");
        return out;
    }
    if (f.sheet && !afterRepair) {
        const size_t faces = mesh.number_of_faces();
        out.push_back(head + " is an open sheet of " + std::to_string(faces) + (faces == 1 ? " face" : " faces") +
                      " around " + source.vertexAt(toVec(mesh.point(mesh.target(f.holes.front().border)))) +
                      " (a fin, a lone triangle or an internal face: closed, its holes would be most of it): it "
                      "encloses no volume; " +
                      option("MeshIntakeOptions::repair") +
                      " drops it, and a thickness given in the modeller (e.g. Solidify) makes it a part");
        return out;
    }
    if (!f.holes.empty()) {
        const Hole& h = f.holes.front();
        const std::string n = std::to_string(f.holes.size());
        out.push_back(head + " is" + still +
                      " not closed: " + (f.holes.size() == 1 ? "1 hole with " : n + " holes, the largest with ") +
                      std::to_string(h.edges) + " border edges around " +
                      source.vertexAt(toVec(mesh.point(mesh.target(h.border)))) +
                      (afterRepair ? fix
                                   : "; " + option("MeshIntakeOptions::repair") + " fills " +
                                         std::string(f.holes.size() == 1 ? "it" : "them")));
    }
    if (!f.intersections.empty()) {
        const auto& [a, b] = f.intersections.front();
        out.push_back(head + still + " intersects itself: " + std::to_string(f.intersections.size()) +
                      (f.intersections.size() == 1 ? " pair" : " pairs") + " of faces cross, the first " +
                      faceName(mesh, a, source) + " and " + faceName(mesh, b, source) + " near " +
                      mm(crossingPoint(mesh, a, b)) +
                      (afterRepair ? fix : "; " + option("MeshIntakeOptions::repair") + " resolves them"));
    }
    if (!f.boundsVolume)
        out.push_back(head + still + " does not bound a volume (its surface is inside out in places) near " +
                      source.vertexAt(toVec(mesh.point(*mesh.vertices().begin()))) +
                      (afterRepair ? fix : "; " + option("MeshIntakeOptions::repair") + " rebuilds it"));
    if (f.nested)
        out.push_back(head + " lies inside part " + f.nestedIn +
                      " (a cavity or a nested shell): xylo cuts solid parts; remove the inner shell in the modeller");
    return out;
}

void orientOutward(Mesh& mesh, Cleaning& c) {
    if (CGAL::is_closed(mesh) && !PMP::is_outward_oriented(mesh)) {
        PMP::reverse_face_orientations(mesh);
        ++c.turnedOutward;
    }
}

// The repaired surface's largest distance from the one as read, both ways (a rebuilt surface may
// leave an original spike behind, or add a bulge), sampled on a grid of 1/200 of the part's diagonal
// (coarser where that would be over kMaxFaceSamples) over faces and edges, and at the vertices.
// With holes, "as read" has them closed flat: a fill that bulges counts by its bulge, not by the
// hole's radius. A face both surfaces have is 0 from the
// other and is not sampled: a fill or a local remeshing costs what it changed, not the whole part.
double displacementMm(const Mesh& repaired, const Mesh& original, double diagMm) {
    using Corners = std::array<double, 9>;
    const auto corners = [](const Mesh& m, Mesh::Face_index f) {
        std::array<std::array<double, 3>, 3> c;
        int k = 0;
        for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m))
            if (k < 3) c[size_t(k++)] = {m.point(v).x(), m.point(v).y(), m.point(v).z()};
        std::sort(c.begin(), c.end());
        return Corners{c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2]};
    };
    const auto faceSet = [&](const Mesh& m) {
        std::set<Corners> set;
        for (Mesh::Face_index f : m.faces()) set.insert(corners(m, f));
        return set;
    };
    const auto changedFaces = [&](const Mesh& from, const std::set<Corners>& toFaces) {
        std::vector<Mesh::Face_index> changed;
        for (Mesh::Face_index f : from.faces())
            if (!toFaces.count(corners(from, f))) changed.push_back(f);
        return changed;
    };
    const std::vector<Mesh::Face_index> added = changedFaces(repaired, faceSet(original));
    const std::vector<Mesh::Face_index> removed = changedFaces(original, faceSet(repaired));
    double changedArea = 0;
    for (Mesh::Face_index f : added) changedArea += PMP::face_area(f, repaired);
    for (Mesh::Face_index f : removed) changedArea += PMP::face_area(f, original);
    const double spacing = std::max(diagMm / 200, std::sqrt(changedArea / kMaxFaceSamples));
    const auto np = CGAL::parameters::use_grid_sampling(true).grid_spacing(spacing);
    const auto oneSided = [&](const Mesh& from, const std::vector<Mesh::Face_index>& changed, const Mesh& to) {
        if (changed.empty()) return 0.0;
        std::vector<Point> samples;
        PMP::sample_triangle_mesh(CGAL::Face_filtered_graph<Mesh>(from, changed), std::back_inserter(samples), np);
        return samples.empty() ? 0.0 : PMP::max_distance_to_triangle_mesh<CGAL::Sequential_tag>(samples, to);
    };
    return std::max(oneSided(repaired, added, original), oneSided(original, removed, repaired));
}

Mesh meshFromTriangles(const TriangleMesh& t, Cleaning& c, const std::string& where) {
    std::vector<Point> points;
    for (const Vec3d& p : t.points) points.emplace_back(p.x, p.y, p.z);
    Polygons polygons;
    for (const auto& tri : t.triangles) polygons.push_back({tri[0], tri[1], tri[2]});
    return soupToMesh(points, polygons, c, where);
}

struct PartWork {
    Mesh mesh;
    double volumeAsReadMm3 = 0;
    std::string name;
    std::vector<Vec3d> nonManifoldVertices;
    std::vector<std::array<Vec3d, 2>> nonManifoldEdges;
};

// Step 5 for one part: fills, resolves and, as a last resort, rebuilds; fills `part`'s record but
// for the displacement, and gives what that is measured from: the part as read, its holes closed flat.
Mesh repair(PartWork& work, const Findings& found, const MeshIntakeOptions& options, const std::string& where,
            Cleaning& cleaning, MeshPart& part) {
    const Mesh original = work.mesh;
    Mesh reference = original;
    Mesh& mesh = work.mesh;

    if (!found.holes.empty()) {
        // The volume as read: the holes closed flat, the least a reader would assume.
        Mesh flat = original;
        std::vector<Mesh::Halfedge_index> cycles;
        PMP::extract_boundary_cycles(flat, std::back_inserter(cycles));
        for (Mesh::Halfedge_index h : cycles) {
            std::vector<Mesh::Face_index> patch;
            PMP::triangulate_hole(flat, h, std::back_inserter(patch));
        }
        Cleaning ignored;
        orientOutward(flat, ignored);
        part.volumeBeforeRepairMm3 = signedVolume(toTriangleMesh(flat));
        reference = flat;
        size_t triangles = 0, unfaired = 0;
        for (const Hole& h : found.holes) {
            std::vector<Mesh::Face_index> patch;
            std::vector<Mesh::Vertex_index> added;
            // Continuity 0 (a membrane): a hole with a planar rim, as at a rail's open end, gets a flat
            // cap; the default, tangent continuity, bulges it out to meet the side walls' tangents.
            const auto result = PMP::triangulate_refine_and_fair_hole(
                mesh, h.border, std::back_inserter(patch), std::back_inserter(added),
                CGAL::parameters::fairing_continuity(0));
            if (!std::get<0>(result)) ++unfaired;
            triangles += patch.size();
        }
        const size_t n = found.holes.size();
        part.repairs.push_back("filled " + std::to_string(n) + (n == 1 ? " hole (" : " holes (") +
                               std::to_string(triangles) + (triangles == 1 ? " triangle" : " triangles") +
                               (unfaired ? ", " + std::to_string(unfaired) + " left unfaired" : "") + ")");
        orientOutward(mesh, cleaning);
    } else {
        part.volumeBeforeRepairMm3 = signedVolume(toTriangleMesh(original));
    }

    if (!found.intersections.empty() || PMP::does_self_intersect(mesh)) {
        // (Crossings the checks found, or, when a hole's fill made them, those there are now.)
        std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> now;
        if (found.intersections.empty()) PMP::self_intersections(mesh, std::back_inserter(now));
        const size_t pairs = found.intersections.empty() ? now.size() : found.intersections.size();
        PMP::experimental::remove_self_intersections(mesh);
        mesh.collect_garbage();
        Cleaning ignored;  // the remeshing can leave it inside out (fuzz_mesh: a damaged cube, -1000 mm³)
        orientOutward(mesh, ignored);
        if (CGAL::is_closed(mesh) && !PMP::does_self_intersect(mesh))
            part.repairs.push_back("resolved " + std::to_string(pairs) + " crossing face pairs by local remeshing");
    }

    const bool closed = CGAL::is_closed(mesh);
    if (!closed || PMP::does_self_intersect(mesh) || !PMP::does_bound_a_volume(mesh)) {
        const TriangleMesh plain = toTriangleMesh(mesh);  // with what the fills closed
        const BoxMm box = bounds(plain);
        // A surface that encloses next to nothing even with its holes closed flat is a sheet or a
        // crumpled shell: its rebuild would be a skin round it, no solid (fuzz_mesh: a 0-mm³ part
        // rebuilt into 1.9 million triangles in half a minute).
        const Vec3d size = box.hi - box.lo;
        const double boxMm3 = size.x * size.y * size.z;
        if (!(std::abs(part.volumeBeforeRepairMm3) >= kMinVolumeOfBox * boxMm3))
            throw InputError(where + " encloses next to no volume (" + num(part.volumeBeforeRepairMm3) +
                             " mm³ with its holes closed flat, in a box of " + num(boxMm3) +
                             " mm³): a sheet or a crumpled surface, from which " + option("MeshIntakeOptions::repair") +
                             " cannot rebuild a solid; "
                             "mend it in the modeller");
        double voxelMm = options.rebuildVoxelMm;
        if (!(voxelMm > 0)) {
            voxelMm = thicknessMm(plain) / options.rebuildVoxelsAcrossThinnest;
            // (An open part's rebuild is a shell round it: twice its surface.)
            const double rebuiltArea = (closed ? 1 : 2) * surfaceArea(plain);
            voxelMm = std::max(voxelMm, std::sqrt(rebuiltArea / options.rebuildMaxSurfaceVoxels));
        }
        voxelMm = std::max(voxelMm, 1e-9 * diagonalMm(box));
        const TriangleMesh rebuilt = meshsoup::rebuildThroughLevelSet(plain, voxelMm, closed);
        if (rebuilt.triangles.empty())
            throw InputError(where + ": the level-set rebuild at " + num(voxelMm) +
                             " mm voxels left no surface; give a smaller rebuild voxel");
        Cleaning ignored;  // the rebuild's own seams are no news to the user
        mesh = meshFromTriangles(rebuilt, ignored, where);
        // Slivers where the level set has a sharp edge are resolved. A rebuilt surface that is open
        // or crosses itself all over (the level set's sign leaked: what the faces enclose is no
        // volume) is left to the check to refuse: remeshing it locally takes minutes and mends nothing
        // (fuzz_mesh: a 320-byte broken cube gave 77 000 triangles and 48 000 crossing pairs).
        std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> crossings;
        PMP::self_intersections(mesh, std::back_inserter(crossings));
        if (!crossings.empty() && CGAL::is_closed(mesh) &&
            crossings.size() <= mesh.number_of_faces() / kMaxSliverCrossingsPerFace) {
            PMP::experimental::remove_self_intersections(mesh);
            mesh.collect_garbage();
        }
        if (CGAL::is_closed(mesh)) PMP::orient_to_bound_a_volume(mesh);
        part.repairs.push_back("rebuilt the surface through a level set at " + num(voxelMm) + " mm voxels (" +
                               std::to_string(mesh.number_of_faces()) + " triangles)");
    }
    return reference;
}

std::string stemOf(const std::string& path) {
    const std::string stem = std::filesystem::path(path).stem().string();
    return stem.empty() ? path : stem;
}

/// "is 1.3 mm long; with … m it would be 1300 mm" for a part out of proportion for furniture
/// (the subject left to the caller); "" for one in proportion.
std::string sizeNote(const MeshPart& part, double mmPerUnit) {
    const BoxMm box = bounds(part.mesh);
    const double longest = longestMm(box), thinnest = thicknessMm(part.mesh);
    if (longest <= kLongMm && thinnest >= kThinMm) return "";
    std::string text = "is " + num(longest) + " mm long";
    if (thinnest < kThinMm) text += " and " + num(thinnest) + " mm thick";
    std::string advice;
    for (const char* units : {"mm", "cm", "m", "in"}) {
        const double factor = mmPerMeshUnit(units) / mmPerUnit;
        if (std::fabs(factor - 1) < 1e-12) continue;
        const double scaled = longest * factor;
        if (scaled >= kFurnitureMinMm && scaled <= kFurnitureMaxMm)
            advice += std::string(advice.empty() ? "; with" : ", with") + " " + option("mmPerMeshUnit") + " " + units +
                      " it would be " + num(scaled) + " mm";
    }
    if (advice.empty())
        advice = "; check the file's units (" + option("mmPerMeshUnit") + " mm|cm|m|in, or " +
                 option("MeshIntakeOptions::mmPerUnit") + ")";
    return text + advice;
}

constexpr double kFarMm = 1e7;  // 10 km

/// The soup's first checks, in the file's units (faces naming missing points, coordinates that
/// are not numbers), then its points scaled to mm.
void checkAndScale(PolygonSoup& soup, const std::string& where, const MeshIntakeOptions& options) {
    // Faces naming missing points first: the index of where things are (SourceIndex) follows them.
    for (size_t f = 0; f < soup.polygons.size(); ++f)
        for (size_t v : soup.polygons[f])
            if (v >= soup.points.size())
                throw InputError(where + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                                 " (0-based), but the file has " + std::to_string(soup.points.size()) + " vertices");
    const SourceIndex rawNames(soup);  // for the first checks, before scaling
    for (size_t i = 0; i < soup.points.size(); ++i) {
        const Vec3d& p = soup.points[i];
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(p[k]))
                throw InputError(where + ": " + rawNames.vertexName(i) + " has a coordinate that is " +
                                 (std::isnan(p[k]) ? "not a number (NaN)" : "infinite") + ": (" + num(p.x) + ", " +
                                 num(p.y) + ", " + num(p.z) + "); fix or delete it in the modeller and export again");
    }

    for (Vec3d& p : soup.points) p *= options.mmPerUnit;
}

/// No face's corner beyond 10 km.
void requireNear(const PolygonSoup& soup, const SourceIndex& source, const std::string& where) {
    // A face's corner beyond 10 km is no furniture's (a stray point no face uses is dropped by
    // cleaning): said here, before it makes the part "flat" or its bounding box overflow.
    for (const auto& polygon : soup.polygons)
        for (size_t v : polygon) {
            const Vec3d& p = soup.points[v];
            if (!(std::fabs(p.x) <= kFarMm && std::fabs(p.y) <= kFarMm && std::fabs(p.z) <= kFarMm))
                throw InputError(where + ": " + source.vertexName(v) + " is at (" + num(p.x) + ", " + num(p.y) + ", " +
                                 num(p.z) + ") mm, beyond 10 km: check the file's units (" + option("mmPerMeshUnit") +
                                 ") or that vertex");
        }
}

/// The cleaned mesh's connected components as parts: oriented outward, largest first, named
/// STEM, STEM-2, …, each with the non-manifold spots where it has a vertex (orient_polygon_soup
/// split them).
std::vector<PartWork> splitParts(Mesh& whole, Cleaning& cleaning, const std::string& stem) {
    std::vector<Mesh> components;
    PMP::split_connected_components(whole, components);
    std::vector<PartWork> work(components.size());
    for (size_t i = 0; i < components.size(); ++i) {
        work[i].mesh = std::move(components[i]);
        orientOutward(work[i].mesh, cleaning);
        work[i].volumeAsReadMm3 = signedVolume(toTriangleMesh(work[i].mesh));
    }
    std::stable_sort(work.begin(), work.end(),
                     [](const PartWork& a, const PartWork& b) { return a.volumeAsReadMm3 > b.volumeAsReadMm3; });
    for (size_t i = 0; i < work.size(); ++i) work[i].name = i == 0 ? stem : stem + "-" + std::to_string(i + 1);

    for (PartWork& w : work) {
        std::unordered_set<std::array<double, 3>, CoordHash> at;
        for (Mesh::Vertex_index v : w.mesh.vertices()) at.insert(key(toVec(w.mesh.point(v))));
        for (const Vec3d& p : cleaning.nonManifoldVertices)
            if (at.count(key(p))) w.nonManifoldVertices.push_back(p);
        for (const auto& e : cleaning.nonManifoldEdges)
            if (at.count(key(e[0])) && at.count(key(e[1]))) w.nonManifoldEdges.push_back(e);
    }

    return work;
}

/// The pieces dropped for enclosing no volume, said in one line of `intake.cleaning`: how many,
/// their faces, and where the largest are.
void reportDropped(const std::vector<PartWork>& work, const std::vector<bool>& dropped, MeshIntake& intake) {
    std::vector<std::pair<size_t, Vec3d>> pieces;  // faces, box centre
    size_t faces = 0;
    for (size_t i = 0; i < work.size(); ++i) {
        if (!dropped[i]) continue;
        const TriangleMesh plain = toTriangleMesh(work[i].mesh);
        const BoxMm box = bounds(plain);
        pieces.emplace_back(plain.triangles.size(), (box.lo + box.hi) * 0.5);
        faces += plain.triangles.size();
    }
    if (pieces.empty()) return;
    std::stable_sort(pieces.begin(), pieces.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    const size_t n = pieces.size(), most = pieces.front().first, least = pieces.back().first;
    std::string text = "dropped " + std::to_string(n) + (n == 1 ? " piece" : " pieces") +
                       " enclosing no volume (open or flat sheets: fins, lone triangles, internal faces; " +
                       (n == 1 ? std::to_string(faces) + (faces == 1 ? " face" : " faces")
                               : (most == least ? std::to_string(most) : std::to_string(least) + "–" + std::to_string(most)) +
                                     " faces each, " + std::to_string(faces) + " in all") +
                       "), around ";
    const size_t shown = std::min<size_t>(n, 3);
    for (size_t k = 0; k < shown; ++k) text += (k == 0 ? "" : k + 1 == shown && n == shown ? " and " : ", ") + mm(pieces[k].second);
    if (n > shown) text += " and " + std::to_string(n - shown) + " more";
    intake.cleaning.push_back(text);
}

/// Nested shells: a closed part with a point inside another closed part (boxes first, as a filter).
void findNested(const std::vector<PartWork>& work, std::vector<Findings>& findings) {
    for (size_t i = 0; i < work.size(); ++i) {
        if (findings[i].flat || !findings[i].holes.empty() || !findings[i].intersections.empty()) continue;
        const BoxMm outer = bounds(toTriangleMesh(work[i].mesh));
        std::unique_ptr<CGAL::Side_of_triangle_mesh<Mesh, Kernel>> inside;
        for (size_t j = 0; j < work.size(); ++j) {
            if (j == i || findings[j].nested) continue;
            const TriangleMesh inner = toTriangleMesh(work[j].mesh);
            const BoxMm b = bounds(inner);
            if (!(outer.contains(b.lo) && outer.contains(b.hi))) continue;
            if (!inside) inside = std::make_unique<CGAL::Side_of_triangle_mesh<Mesh, Kernel>>(work[i].mesh);
            const Vec3d& p = inner.points.front();
            if ((*inside)(Point(p.x, p.y, p.z)) == CGAL::ON_BOUNDED_SIDE) {
                findings[j].nested = true;
                findings[j].nestedIn = work[i].name;
            }
        }
    }

}

/// One part admitted (as read, or repaired where asked), or its refusals added and null. A
/// part that needs repair while another is refused anyway is not repaired: counted in
/// `repairsSkipped`.
std::optional<MeshPart> admitPart(PartWork& w, const Findings& f, const std::string& where, const MeshIntakeOptions& options,
                                  const SourceIndex& source, Cleaning& cleaning, bool refusedAnyway,
                                  std::vector<std::string>& refusals, size_t& repairsSkipped) {
    const std::string head = where + ": part " + w.name;
    MeshPart part;
    part.name = w.name;
    part.source = where;
    part.mmPerUnit = options.mmPerUnit;
    const bool nonManifold = !w.nonManifoldVertices.empty() || !w.nonManifoldEdges.empty();
    if (nonManifold && !options.repair) {
        for (const Vec3d& p : w.nonManifoldVertices)
            refusals.push_back(head + " has a non-manifold " + source.vertexAt(p) +
                               ": sheets of the surface meet only at that point; " +
                               option("MeshIntakeOptions::repair") + " splits it");
        for (const auto& e : w.nonManifoldEdges)
            refusals.push_back(head + " has a non-manifold edge from " + source.vertexAt(e[0]) + " to " + mm(e[1]) +
                               ": more than two faces share it; " + option("MeshIntakeOptions::repair") + " splits it");
    }
    if (f.flat || f.nested || (!f.ok() && !options.repair)) {
        for (std::string& line : describe(f, w.mesh, head, source, false)) refusals.push_back(std::move(line));
        return std::nullopt;
    }
    if (nonManifold && options.repair) {
        const size_t nv = w.nonManifoldVertices.size(), ne = w.nonManifoldEdges.size();
        if (nv) part.repairs.push_back("split " + std::to_string(nv) + " non-manifold vertex" + (nv == 1 ? "" : "es") +
                                       ", the first at " + mm(w.nonManifoldVertices.front()));
        if (ne) part.repairs.push_back("split " + std::to_string(ne) + " non-manifold edge" + (ne == 1 ? "" : "s") +
                                       ", the first from " + mm(w.nonManifoldEdges.front()[0]));
    }
    const bool repaired = !f.ok();
    if (repaired && refusedAnyway) {
        ++repairsSkipped;
        return std::nullopt;
    }
    if (repaired) {
        Mesh reference;
        try {
            reference = repair(w, f, options, head, cleaning, part);
        } catch (const CGAL::Failure_exception& e) {
            // fuzz_mesh: a CGAL assertion inside the repair of a badly broken part took xylo
            // down (terminate); the part is refused instead.
            refusals.push_back(head + " cannot be repaired: CGAL stopped on it (" + e.message() +
                               (e.expression().empty() ? "" : ": " + e.expression()) + ")");
            return std::nullopt;
        } catch (const InputError& e) {
            // What the repair refuses (a crumpled sheet, a rebuild left with no surface) is this
            // part's reason, beside the others' (and skipped with --skip-unrepairable).
            refusals.push_back(e.what());
            return std::nullopt;
        }
        const Findings after = inspect(w.mesh);
        if (!after.ok()) {
            for (std::string& line : describe(after, w.mesh, head, source, true)) refusals.push_back(std::move(line));
            return std::nullopt;
        }
        part.maxDisplacementMm = displacementMm(w.mesh, reference, diagonalMm(bounds(toTriangleMesh(reference))));
    }
    part.mesh = toTriangleMesh(w.mesh);
    part.volumeMm3 = signedVolume(part.mesh);
    if (!(part.volumeMm3 > 0)) {  // what the checks cannot tell from a solid: the cut would be empty
        refusals.push_back(head + " encloses no volume (" + num(part.volumeMm3) + " mm³" +
                           (repaired ? " after " + option("MeshIntakeOptions::repair") : "") +
                           "): mend it in the modeller");
        return std::nullopt;
    }
    if (!repaired) part.volumeBeforeRepairMm3 = part.volumeMm3;  // splitting moves nothing
    if (!part.repairs.empty()) {
        const double before = part.volumeBeforeRepairMm3, change = part.volumeMm3 - before;
        const auto signedText = [](double v) { return (v > 0 ? "+" : "") + formatSignificant(v, 3); };
        part.repairs.push_back(
            "volume " + num(before) + " -> " + num(part.volumeMm3) + " mm³ (" +
            (change == 0 ? std::string("unchanged")
                         : signedText(change) + " mm³, " + signedText(100 * change / std::fabs(before)) + " %") +
            "), the surface moved by up to " + num(part.maxDisplacementMm) +
            " mm (the symmetric Hausdorff distance, sampled)");
    }
    return part;
}

/// The file's UVs for each part, found by the positions of each triangle's corners (cleaning
/// moves no point): a face of the file with those three points, its UVs at them. A part with a
/// triangle the file does not have (repair made it) or without UVs in the file keeps none.
void keepFileUvs(MeshIntake& intake, const std::vector<std::vector<Vec2d>>& fileUvs,
                 const std::vector<std::vector<size_t>>& filePolygons, const std::vector<Vec3d>& filePoints,
                 const SourceIndex& source, const std::string& where) {
    for (MeshPart& part : intake.parts) {
        size_t notTheFiles = 0, withoutUvs = 0;
        part.cornerUv.resize(part.mesh.triangles.size());
        for (size_t t = 0; t < part.mesh.triangles.size(); ++t) {
            const auto& tri = part.mesh.triangles[t];
            const Vec3d* p[3] = {&part.mesh.points[tri[0]], &part.mesh.points[tri[1]], &part.mesh.points[tri[2]]};
            const long f = source.faceWith(*p[0], *p[1], *p[2]);
            if (f < 0) {
                ++notTheFiles;
                continue;
            }
            if (fileUvs[size_t(f)].empty()) {
                ++withoutUvs;
                continue;
            }
            const std::vector<size_t>& poly = filePolygons[size_t(f)];
            for (int k = 0; k < 3; ++k)
                for (size_t j = 0; j < poly.size(); ++j)
                    if (key(filePoints[poly[j]]) == key(*p[k])) {
                        part.cornerUv[t][k] = fileUvs[size_t(f)][j];
                        break;
                    }
        }
        if (notTheFiles + withoutUvs) {
            part.cornerUv.clear();
            const std::string of = " of its " + std::to_string(part.mesh.triangles.size()) + " triangles";
            std::string why;
            if (notTheFiles)
                why = std::to_string(notTheFiles) + of + " are not the file's (" +
                      (part.repairs.empty() ? "cleaning" : "the repair") + " made them)";
            if (withoutUvs)
                why += (why.empty() ? "" : ", ") + std::to_string(withoutUvs) + (notTheFiles ? " have" : of + " have") +
                       " no UVs in the file";
            intake.warnings.push_back(where + ": part " + part.name + ": its UVs are not kept: " + why +
                                      "; xylo makes UVs of its own");
        }
    }
}

/// What cleaning did, one line per kind of fix.
void reportCleaning(MeshIntake& intake, const Cleaning& cleaning) {
    auto count = [&](const char* verb, size_t n, const std::string& one, const std::string& many) {
        if (n) intake.cleaning.push_back(std::string(verb) + " " + std::to_string(n) + " " + (n == 1 ? one : many));
    };
    count("merged", cleaning.mergedPoints, "duplicate point", "duplicate points");
    count("dropped", cleaning.degenerateFaces, "degenerate face (a repeated vertex)", "degenerate faces (a repeated vertex)");
    count("dropped", cleaning.duplicateFaces, "duplicate face", "duplicate faces");
    count("dropped", cleaning.reversedTwins, "duplicate face (the reversed twin of a double-sided face)",
          "duplicate faces (reversed twins of double-sided faces)");
    count("dropped", cleaning.unusedPoints, "unused point", "unused points");
    count("triangulated", cleaning.polygonsTriangulated, "polygon", "polygons");
    count("removed", cleaning.zeroAreaFaces, "zero-area face (collapsing its short edge)",
          "zero-area faces (collapsing their short edges)");
    count("turned", cleaning.turnedOutward, "component outward", "components outward");

}

MeshIntake intakeCheckedSoup(PolygonSoup soup, const std::string& where, const MeshIntakeOptions& options) {
    MeshIntake intake;
    intake.pointsRead = soup.points.size();
    intake.facesRead = soup.polygons.size();
    if (!(options.mmPerUnit > 0) || !std::isfinite(options.mmPerUnit))
        throw InputError(where + ": the mesh unit must be a positive length in mm, got " + num(options.mmPerUnit));
    if (soup.polygons.empty())
        throw InputError(where + ": no faces (" + std::to_string(soup.points.size()) +
                         " points): a point cloud is not a part");

    checkAndScale(soup, where, options);
    const SourceIndex source(soup);
    requireNear(soup, source, where);
    // The file's UVs, if any, to be found again by position once the parts are made.
    const std::vector<std::vector<Vec2d>> fileUvs = std::move(soup.polygonUvs);
    const std::string uvsNotRead = soup.uvsNotRead;
    const std::vector<std::vector<size_t>> filePolygons = fileUvs.empty() ? std::vector<std::vector<size_t>>{} : soup.polygons;

    std::vector<Point> points;
    points.reserve(soup.points.size());
    for (const Vec3d& p : soup.points) points.emplace_back(p.x, p.y, p.z);
    Polygons polygons = std::move(soup.polygons);
    Cleaning cleaning;
    Mesh whole = soupToMesh(points, polygons, cleaning, where);

    const std::string stem = stemOf(where);
    std::vector<PartWork> work = splitParts(whole, cleaning, stem);

    std::vector<Findings> findings(work.size());
    for (size_t i = 0; i < work.size(); ++i) findings[i] = inspect(work[i].mesh);
    findNested(work, findings);

    // With repair, the pieces that enclose no volume (flat, or open sheets: fins, lone triangles,
    // internal faces) are dropped: the shape is the same without them.
    std::vector<bool> dropped(work.size(), false);
    if (options.repair) {
        for (size_t i = 0; i < work.size(); ++i) dropped[i] = findings[i].flat || findings[i].sheet;
        if (std::all_of(dropped.begin(), dropped.end(), [](bool d) { return d; })) {
            // A file of sheets only (a seat modelled as one surface): nothing of it can be cut.
            std::vector<std::string> why{where + ": nothing to cut: every piece of it encloses no volume, e.g.:"};
            for (std::string& line : describe(findings[0], work[0].mesh, where + ": part " + work[0].name, source, false))
                why.push_back(line);
            if (!options.skipUnrepairable) throw InputError(joined(why, "\n"));
            intake.skipped.push_back({work[0].name, std::move(why)});  // the file's part, with its reasons
            return intake;
        }
        reportDropped(work, dropped, intake);
    }

    // A flat or nested part is refused even with repair, and the file with it: the other parts'
    // repairs (seconds each, for a rebuild) are not attempted then, only named. Skipping the
    // parts refused instead attempts every one.
    bool refusedAnyway = false;
    for (size_t i = 0; i < work.size(); ++i)
        refusedAnyway |= !dropped[i] && (findings[i].flat || findings[i].nested) && !options.skipUnrepairable;
    std::vector<std::string> refusals;
    std::vector<std::string> unusedNames;  // the names of the pieces kept, in order: the parts take them
    size_t repairsSkipped = 0;
    for (size_t i = 0; i < work.size(); ++i) {
        if (dropped[i]) continue;
        std::vector<std::string> mine;
        std::optional<MeshPart> part = admitPart(work[i], findings[i], where, options, source, cleaning,
                                                 refusedAnyway, mine, repairsSkipped);
        if (part && mine.empty()) {  // (a non-manifold part is refused without repair, yet returned)
            intake.parts.push_back(std::move(*part));
            unusedNames.push_back(work[i].name);
        } else if (options.skipUnrepairable && !mine.empty()) {
            intake.skipped.push_back({work[i].name, std::move(mine)});
        } else {
            refusals.insert(refusals.end(), mine.begin(), mine.end());
        }
    }
    if (!refusals.empty()) {
        if (repairsSkipped)
            refusals.push_back(where + ": " + std::to_string(repairsSkipped) + " other part" +
                               (repairsSkipped == 1 ? " needs" : "s need") + " " + option("MeshIntakeOptions::repair") +
                               "'s fixes, not attempted: the file is refused for the above");
        throw InputError(joined(refusals, "\n"));
    }

    // The repaired volumes may reorder the parts: sorted, and named again with the names of the
    // pieces they are (those of the pieces dropped or skipped are not given to another).
    std::stable_sort(intake.parts.begin(), intake.parts.end(),
                     [](const MeshPart& a, const MeshPart& b) { return a.volumeMm3 > b.volumeMm3; });
    for (size_t i = 0; i < intake.parts.size(); ++i) intake.parts[i].name = unusedNames[i];

    if (!uvsNotRead.empty())
        intake.warnings.push_back(where + ": its UVs are not read: " + uvsNotRead + "; xylo makes UVs of its own");
    if (!fileUvs.empty()) keepFileUvs(intake, fileUvs, filePolygons, soup.points, source, where);
    reportCleaning(intake, cleaning);
    for (size_t i = 1; i < intake.parts.size(); ++i) {
        const MeshPart& a = intake.parts[0];
        const MeshPart& b = intake.parts[i];
        if (b.volumeMm3 < kSliverOfLargest * a.volumeMm3)
            intake.warnings.push_back(where + ": part " + b.name + " is a sliver: " + num(b.volumeMm3) + " mm³, " +
                                      formatNumber(100 * b.volumeMm3 / a.volumeMm3) + " % of part " + a.name + "'s " +
                                      num(a.volumeMm3) + " mm³ (kept as it is)");
    }
    for (MeshPart& part : intake.parts) {
        const std::string note = sizeNote(part, options.mmPerUnit);
        if (note.empty()) continue;
        intake.warnings.push_back(where + ": part " + part.name + " " + note);
        part.sizeNote = "it " + note;
    }
    return intake;
}

// The intake, with a CGAL failure outside a part's repair (an assertion, where they are on: the
// sanitizer and fuzz builds) refused as the file's: fuzz_mesh found polygons whose triangulation,
// components or orientation broke one.
MeshIntake intakeSoup(PolygonSoup soup, const std::string& where, const MeshIntakeOptions& options) {
    try {
        return intakeCheckedSoup(std::move(soup), where, options);
    } catch (const CGAL::Failure_exception& e) {
        throw InputError(where + ": cannot be read as a surface: CGAL stopped on its faces (" + e.message() +
                         (e.expression().empty() ? "" : ": " + e.expression()) + "); mend it in the modeller");
    }
}

}  // namespace

double mmPerMeshUnit(const std::string& units) {
    if (units == "mm") return 1;
    if (units == "cm") return 10;
    if (units == "m") return 1000;
    if (units == "in") return 25.4;
    throw InputError::forParameter("mmPerMeshUnit", "unknown unit '" + units + "': expected mm, cm, m or in");
}

MeshIntake readMeshParts(const std::string& path, const MeshIntakeOptions& options) {
    return intakeSoup(meshsoup::readPolygonSoup(path), path, options);
}

MeshIntake intakeMesh(const TriangleMesh& soup, const std::string& name, const MeshIntakeOptions& options) {
    PolygonSoup s;
    s.format = "mesh";
    s.points = soup.points;
    s.polygons.reserve(soup.triangles.size());
    for (const auto& t : soup.triangles) s.polygons.push_back({t[0], t[1], t[2]});
    return intakeSoup(std::move(s), name, options);
}

}  // namespace xylo
