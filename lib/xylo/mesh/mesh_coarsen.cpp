// A part's surface at a coarser edge length for its FE mesh: TetGen keeps every triangle it is
// given, so a surface rebuilt at a fraction of a millimetre (hundreds of thousands of triangles)
// makes millions of elements at any element size, and hours of TetGen.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include "xylo/mesh/mesh.h"

namespace xylo {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

}  // namespace

std::optional<TriangleMesh> coarsenedSurface(const TriangleMesh& mesh, double edgeMm, double sharpDeg) {
    Mesh m;
    std::vector<Mesh::Vertex_index> v;
    v.reserve(mesh.points.size());
    for (const Vec3d& p : mesh.points) v.push_back(m.add_vertex(Point(p.x, p.y, p.z)));
    for (const auto& t : mesh.triangles)
        if (m.add_face(v[t[0]], v[t[1]], v[t[2]]) == Mesh::null_face()) return std::nullopt;  // not a manifold surface
    // The sharp edges (a box's, a rail's) stay where they are: remeshed along, never across.
    auto sharp = m.add_property_map<Mesh::Edge_index, bool>("e:sharp", false).first;
    PMP::detect_sharp_edges(m, sharpDeg, sharp);
    try {
        PMP::isotropic_remeshing(faces(m), edgeMm, m,
                                 CGAL::parameters::number_of_iterations(3).edge_is_constrained_map(sharp).protect_constraints(false));
    } catch (const CGAL::Failure_exception&) {
        return std::nullopt;
    }
    m.collect_garbage();
    if (!CGAL::is_closed(m) || PMP::does_self_intersect(m)) return std::nullopt;
    TriangleMesh out;
    out.points.reserve(m.number_of_vertices());
    for (const Mesh::Vertex_index u : m.vertices()) {
        const Point& p = m.point(u);
        out.points.push_back(Vec3d{p.x(), p.y(), p.z()});
    }
    for (const Mesh::Face_index f : m.faces()) {
        std::array<uint32_t, 3> t{};
        int k = 0;
        for (const Mesh::Vertex_index u : CGAL::vertices_around_face(m.halfedge(f), m)) t[k++ % 3] = static_cast<uint32_t>(u.idx());
        if (k != 3) return std::nullopt;
        out.triangles.push_back(t);
    }
    return out;
}

}  // namespace xylo
