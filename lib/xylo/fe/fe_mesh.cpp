// Material frames per tetrahedron from the wood field, and the .vtu and CalculiX .inp writers.
#include "xylo/fe/fe_mesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"
#include "xylo/core/format.h"
#include "xylo/core/option_name.h"
#include "xylo/field/wood_field.h"
#include "xylo/mesh/mesh.h"

namespace xylo {

namespace {

/// The largest side of the cube each quadrature point's density is sampled over (elementFrames).
constexpr double kDensityFootprintMm = 1.0;

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string num(double v, int digits = 12) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

std::string point(const Vec3d& p) { return "(" + formatNumber(p.x) + ", " + formatNumber(p.y) + ", " + formatNumber(p.z) + ")"; }

/// Any unit vector orthogonal to `l`, from `candidate` first (then the log's x, then z axis).
Vec3d orthogonalTo(const Vec3d& l, const Vec3d& candidate) {
    for (const Vec3d& c : {candidate, Vec3d{1, 0, 0}, Vec3d{0, 0, 1}}) {
        const Vec3d v = c - l * dot(c, l);
        if (length(v) > 1e-6 * std::max(length(c), 1e-300)) return normalize(v);
    }
    return normalize(cross(l, Vec3d{0, 1, 0}));  // unreachable for a unit l
}

}  // namespace

ElementFrames elementFrames(const WoodField& field, const TetMesh& mesh, const Placement& placement, int threads) {
    ElementFrames f;
    const size_t n = mesh.tets.size();
    f.l.resize(n);
    f.r.resize(n);
    f.t.resize(n);
    f.ageYears.resize(n);
    f.densityGcm3.resize(n);
    f.radialFallback.assign(n, 0);
    std::vector<uint8_t> outside(n, 0);
    // The 4-point rule of a tetrahedron (exact to degree 2): barycentric (a, b, b, b) and its
    // permutations, equal weights.
    constexpr double kA = 0.5854101966249685, kB = 0.1381966011250105;
    const auto frameOf = [&](size_t e) {
        const auto& tet = mesh.tets[e];
        const Vec3d* corner[4] = {&mesh.points[tet[0]], &mesh.points[tet[1]], &mesh.points[tet[2]], &mesh.points[tet[3]]};
        const Vec3d centroidPart = (*corner[0] + *corner[1] + *corner[2] + *corner[3]) * 0.25;
        const Vec3d pLog = placement.toLog(centroidPart);
        const WoodSample s = field.sample(pLog);
        if (!s.inside) {
            outside[e] = 1;
            return;
        }
        // The density: the mean of the quadrature points', each sampled over a cube of a quarter
        // of the element's volume, at most kDensityFootprintMm on a side (vessel occupancy is an
        // average over many vessels by then, and the look-up stays as fast as a voxel's).
        const double edge = std::min(std::cbrt(std::max(tetVolume(*corner[0], *corner[1], *corner[2], *corner[3]), 0.0) / 4),
                                     kDensityFootprintMm);
        const Footprint footprint{{placement.dirToLog({edge / 2, 0, 0}), placement.dirToLog({0, edge / 2, 0}),
                                   placement.dirToLog({0, 0, edge / 2})}};
        double density = 0;
        int inside = 0;
        for (int q = 0; q < 4; ++q) {
            Vec3d pq{0, 0, 0};
            for (int k = 0; k < 4; ++k) pq = pq + *corner[k] * (k == q ? kA : kB);
            const WoodSample sq = field.sample(placement.toLog(pq), footprint);
            if (sq.inside) density += sq.densityGcm3, ++inside;
        }
        const Vec3d l = normalize(s.fiber);
        const Vec3d g = s.gradAge;
        const Vec3d gPerp = g - l * dot(g, l);
        Vec3d r;
        if (length(gPerp) >= 1e-3 * length(g) && length(gPerp) >= 1e-12) {
            r = normalize(gPerp);
        } else {
            r = orthogonalTo(l, Vec3d{pLog.x, 0, pLog.z});
            f.radialFallback[e] = 1;
        }
        const Vec3d t = cross(l, r);
        f.l[e] = placement.dirToPart(l);
        f.r[e] = placement.dirToPart(r);
        f.t[e] = placement.dirToPart(t);
        f.ageYears[e] = s.ageYears;
        f.densityGcm3[e] = inside ? density / inside : s.densityGcm3;
    };
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t>& range) {
            for (size_t e = range.begin(); e != range.end(); ++e) frameOf(e);
        });
    });
    f.fallbackCount = static_cast<size_t>(std::count(f.radialFallback.begin(), f.radialFallback.end(), 1));
    const size_t outsideCount = static_cast<size_t>(std::count(outside.begin(), outside.end(), 1));
    if (outsideCount > 0) {
        const size_t first = static_cast<size_t>(std::find(outside.begin(), outside.end(), 1) - outside.begin());
        const auto& q = mesh.tets[first];
        const Vec3d c = (mesh.points[q[0]] + mesh.points[q[1]] + mesh.points[q[2]] + mesh.points[q[3]]) * 0.25;
        throw InputError("fe mesh: " + std::to_string(outsideCount) + " of " + std::to_string(n) +
                         " elements have their centroid outside the log (the first at " + point(c) +
                         " in the part's frame); place the part inside the log");
    }
    return f;
}

FeMesh feMesh(const TetMesh& mesh, bool quadratic) {
    FeMesh fe;
    fe.points = mesh.points;
    fe.nodesPerElement = quadratic ? 10 : 4;
    fe.nodes.reserve(mesh.tets.size() * size_t(fe.nodesPerElement));
    std::unordered_map<uint64_t, uint32_t> midpoint;
    if (quadratic) midpoint.reserve(mesh.tets.size() * 2);
    static constexpr int kEdges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
    for (const auto& t : mesh.tets) {
        fe.nodes.insert(fe.nodes.end(), t.begin(), t.end());
        if (!quadratic) continue;
        for (const auto& edge : kEdges) {
            const uint32_t a = t[edge[0]], b = t[edge[1]];
            const uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
            auto [it, inserted] = midpoint.try_emplace(key, uint32_t(fe.points.size()));
            if (inserted) fe.points.push_back((mesh.points[a] + mesh.points[b]) * 0.5);
            fe.nodes.push_back(it->second);
        }
    }
    return fe;
}

double meanDensityGcm3(const LogConfig& c) {
    const double f = c.rings.latewoodFraction;
    return (1 - f) * c.density.earlywoodGcm3 + f * c.density.latewoodGcm3;
}

namespace {

/// Orientation sets: an element joins the first set whose written frame is within the tolerance
/// (rotation angle θ of A·Bᵀ, trace = 1 + 2 cos θ); the last set hit is tried first. Returns the
/// element whose frame each set writes; `orientationOf` gets each element's set.
std::vector<size_t> orientationSets(const ElementFrames& frames, double toleranceDeg,
                                    std::vector<uint32_t>& orientationOf) {
    const size_t n = orientationOf.size();
    const double minTrace = 1 + 2 * std::cos(toleranceDeg * kPi / 180);
    std::vector<size_t> orientationSeed;  // element whose frame a set writes
    size_t last = 0;
    for (size_t e = 0; e < n; ++e) {
        auto within = [&](size_t set) {
            const size_t s = orientationSeed[set];
            return dot(frames.l[e], frames.l[s]) + dot(frames.r[e], frames.r[s]) + dot(frames.t[e], frames.t[s]) >= minTrace;
        };
        size_t found = orientationSeed.size();
        if (toleranceDeg > 0 && !orientationSeed.empty()) {
            if (within(last)) {
                found = last;
            } else {
                for (size_t k = 0; k < orientationSeed.size(); ++k)
                    if (within(k)) {
                        found = k;
                        break;
                    }
            }
        }
        if (found == orientationSeed.size()) orientationSeed.push_back(e);
        orientationOf[e] = uint32_t(found);
        last = found;
    }
    return orientationSeed;
}

}  // namespace

InpLayout writeInp(const std::string& path, const FeMesh& fe, const TetMesh& tets, const ElementFrames& frames,
                   const LogConfig& config, const FeOptions& options, const std::string& partName) {
    const size_t n = fe.elementCount();
    if (frames.l.size() != n || tets.tets.size() != n)
        throw std::logic_error("writeInp: the frames, tetrahedra and elements differ in number");
    InpLayout layout;

    // Orientation sets: each element's, and the element whose frame each set writes.
    std::vector<uint32_t> orientationOf(n);
    const std::vector<size_t> orientationSeed = orientationSets(frames, options.orientationToleranceDeg, orientationOf);
    layout.orientations = orientationSeed.size();

    // Materials: the density factor's step, or one.
    const ElasticParams& el = config.elastic;
    const double rhoMean = meanDensityGcm3(config);
    std::vector<int64_t> materialOf(n, 0);
    if (el.scaleWithDensity)
        for (size_t e = 0; e < n; ++e)
            materialOf[e] = std::llround(std::max(frames.densityGcm3[e] / rhoMean, 0.01) / options.densityStep);
    std::map<int64_t, uint32_t> materialIndex;
    for (size_t e = 0; e < n; ++e) materialIndex.emplace(materialOf[e], 0);
    {
        uint32_t k = 0;
        for (auto& [key, index] : materialIndex) index = k++;
    }
    layout.materials = materialIndex.size();
    std::vector<double> massSum(layout.materials, 0), volumeSum(layout.materials, 0);
    for (size_t e = 0; e < n; ++e) {
        const auto& t = tets.tets[e];
        const double v = tetVolume(tets.points[t[0]], tets.points[t[1]], tets.points[t[2]], tets.points[t[3]]);
        const uint32_t m = materialIndex[materialOf[e]];
        massSum[m] += frames.densityGcm3[e] * v;
        volumeSum[m] += v;
    }

    // Sections: one per (material, orientation) pair, numbered in order of first element.
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> sectionIndex;
    std::vector<std::pair<uint32_t, uint32_t>> sections;
    layout.sectionOfElement.resize(n);
    std::vector<std::vector<uint32_t>> members;
    for (size_t e = 0; e < n; ++e) {
        const std::pair<uint32_t, uint32_t> key{materialIndex[materialOf[e]], orientationOf[e]};
        auto [it, inserted] = sectionIndex.try_emplace(key, uint32_t(sections.size()));
        if (inserted) {
            sections.push_back(key);
            members.emplace_back();
        }
        layout.sectionOfElement[e] = it->second;
        members[it->second].push_back(uint32_t(e));
    }
    layout.sections = sections.size();

    std::ostringstream os;
    os << "** xylo finite-element mesh of part " << partName << "\n"
       << "** Units: N, mm, MPa (N/mm^2), tonne/mm^3, s. Part frame (the mesh's coordinates, mm).\n"
       << "** Material axes per section: 1 = L (fibre), 2 = R (normal to the growth layer), 3 = T = L x R;\n"
       << "** each element's own axes lie within " << formatNumber(options.orientationToleranceDeg)
       << " deg of its section's *ORIENTATION.\n"
       << "** Model data only: add boundary conditions, loads and a *STEP (e.g. *INCLUDE, INPUT=this file).\n"
       << "*HEADING\nxylo part " << partName << "\n";
    os << "*NODE, NSET=NALL\n";
    for (size_t i = 0; i < fe.points.size(); ++i) {
        const Vec3d& p = fe.points[i];
        os << i + 1 << ", " << num(p.x, 15) << ", " << num(p.y, 15) << ", " << num(p.z, 15) << "\n";
    }
    os << "*ELEMENT, TYPE=" << (fe.nodesPerElement == 10 ? "C3D10" : "C3D4") << ", ELSET=EALL\n";
    for (size_t e = 0; e < n; ++e) {
        os << e + 1;
        for (int k = 0; k < fe.nodesPerElement; ++k) os << ", " << fe.nodes[e * size_t(fe.nodesPerElement) + size_t(k)] + 1;
        os << "\n";
    }
    for (const auto& [key, m] : materialIndex) {
        const double scale = el.scaleWithDensity ? double(key) * options.densityStep : 1.0;
        const double rho = volumeSum[m] > 0 ? massSum[m] / volumeSum[m] : rhoMean;
        os << "*MATERIAL, NAME=M" << m + 1 << "\n";
        if (el.scaleWithDensity) os << "** moduli x " << num(scale, 6) << " (density / " << num(rhoMean, 6) << " g/cm^3)\n";
        os << "*ELASTIC, TYPE=ENGINEERING CONSTANTS\n"
           << num(el.eLMpa * scale) << ", " << num(el.eRMpa * scale) << ", " << num(el.eTMpa * scale) << ", "
           << num(el.nuLR) << ", " << num(el.nuLT) << ", " << num(el.nuRT) << ", " << num(el.gLRMpa * scale) << ", "
           << num(el.gLTMpa * scale) << "\n"
           << num(el.gRTMpa * scale) << "\n";
        os << "*DENSITY\n" << num(rho * 1e-9) << "\n";
    }
    for (size_t j = 0; j < orientationSeed.size(); ++j) {
        const size_t s = orientationSeed[j];
        const Vec3d& l = frames.l[s];
        const Vec3d& r = frames.r[s];
        os << "*ORIENTATION, NAME=O" << j + 1 << ", SYSTEM=RECTANGULAR\n"
           << num(l.x, 15) << ", " << num(l.y, 15) << ", " << num(l.z, 15) << ", " << num(r.x, 15) << ", "
           << num(r.y, 15) << ", " << num(r.z, 15) << "\n";
    }
    for (size_t k = 0; k < sections.size(); ++k) {
        os << "*ELSET, ELSET=S" << k + 1 << "\n";
        const auto& list = members[k];
        for (size_t i = 0; i < list.size(); ++i) os << list[i] + 1 << ((i + 1) % 10 == 0 || i + 1 == list.size() ? "\n" : ", ");
        os << "*SOLID SECTION, ELSET=S" << k + 1 << ", MATERIAL=M" << sections[k].first + 1 << ", ORIENTATION=O"
           << sections[k].second + 1 << "\n";
    }
    writeFileAtomic(path, os.str());
    return layout;
}

void writeVtu(const std::string& path, const FeMesh& fe, const ElementFrames& frames,
              const std::vector<uint32_t>& sectionOfElement) {
    const size_t n = fe.elementCount();
    static_assert(sizeof(double) == 8 && sizeof(int64_t) == 8, "VTK's Float64 and Int64");
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "writeVtu writes the host's bytes as byte_order=LittleEndian"
#endif
    // VTK's XML with the arrays appended raw (each a UInt64 byte count, then its little-endian
    // values): a quarter of the ASCII's bytes, read by ParaView, VTK and meshio alike.
    std::string data;
    std::ostringstream os;
    const auto array = [&](const char* type, const char* name, int components, const void* bytes, size_t size) {
        os << "<DataArray type=\"" << type << "\"" << (*name ? std::string(" Name=\"") + name + "\"" : "")
           << " NumberOfComponents=\"" << components << "\" format=\"appended\" offset=\"" << data.size() << "\"/>\n";
        const uint64_t count = size;
        data.append(reinterpret_cast<const char*>(&count), sizeof count);
        data.append(static_cast<const char*>(bytes), size);
    };
    const auto vectors = [&](const char* name, const std::vector<Vec3d>& v) {
        static_assert(sizeof(Vec3d) == 3 * sizeof(double), "Vec3d is three packed doubles");
        array("Float64", name, 3, v.data(), v.size() * sizeof(Vec3d));
    };
    os << "<?xml version=\"1.0\"?>\n"
       << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
       << "<!-- xylo finite-element mesh: mm, part frame; L, R, T unit material axes; age in years; density in g/cm^3 -->\n"
       << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << fe.points.size() << "\" NumberOfCells=\"" << n << "\">\n"
       << "<Points>\n";
    vectors("", fe.points);
    os << "</Points>\n<Cells>\n";
    std::vector<int64_t> connectivity(fe.nodes.begin(), fe.nodes.end()), offsets(n);
    for (size_t e = 0; e < n; ++e) offsets[e] = static_cast<int64_t>((e + 1) * size_t(fe.nodesPerElement));
    const std::vector<uint8_t> types(n, fe.nodesPerElement == 10 ? 24 : 10);  // VTK_QUADRATIC_TETRA, VTK_TETRA
    array("Int64", "connectivity", 1, connectivity.data(), connectivity.size() * sizeof(int64_t));
    array("Int64", "offsets", 1, offsets.data(), offsets.size() * sizeof(int64_t));
    array("UInt8", "types", 1, types.data(), types.size());
    os << "</Cells>\n<CellData Vectors=\"L\" Scalars=\"age\">\n";
    vectors("L", frames.l);
    vectors("R", frames.r);
    vectors("T", frames.t);
    array("Float64", "age", 1, frames.ageYears.data(), frames.ageYears.size() * sizeof(double));
    array("Float64", "density", 1, frames.densityGcm3.data(), frames.densityGcm3.size() * sizeof(double));
    std::vector<int32_t> section(n);
    for (size_t e = 0; e < n; ++e) section[e] = e < sectionOfElement.size() ? static_cast<int32_t>(sectionOfElement[e] + 1) : 0;
    array("Int32", "section", 1, section.data(), section.size() * sizeof(int32_t));
    os << "</CellData>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
    std::string text = os.str();
    text += data;
    text += "\n</AppendedData>\n</VTKFile>\n";
    writeFileAtomic(path, text);
}

namespace {
constexpr double kElementsPerRegular = 3 * 6 * 1.4142135623730951;  // 3 × a regular tet's edge³ / volume
// A surface is remeshed for TetGen when it has more than this many triangles and this many times
// those of its area in equilateral triangles of the element size (a modelled part has hundreds
// to thousands; a rebuilt one 10⁵ and more).
constexpr size_t kTrianglesWorthCoarsening = 20000;
constexpr double kFinerThanElements = 8;
}  // namespace

double tetElementsAbout(double volumeMm3, double sizeMm) {
    return kElementsPerRegular * volumeMm3 / (sizeMm * sizeMm * sizeMm);
}

double tetSizeForElements(double volumeMm3, double elements) {
    return std::cbrt(kElementsPerRegular * volumeMm3 / elements);
}

FeFiles writeFeMesh(const WoodField& field, const MeshPart& part, const Placement& placement, const LogConfig& config,
                    const FeOptions& options, const std::string& vtuPath, const std::string& inpPath) {
    if (!vtuPath.empty()) checkWritable(vtuPath);
    if (!inpPath.empty()) checkWritable(inpPath);
    FeFiles out;
    TetOptions to = options.tet;
    if (options.maxElements > 0 && part.volumeMm3 > 0) {
        const double least = tetSizeForElements(part.volumeMm3, static_cast<double>(options.maxElements));
        if (to.tetSizeMm < least) to.tetSizeMm = least, out.coarsened = true;
    }
    // TetGen keeps every triangle it is given: a surface far finer than the elements (one
    // --repair rebuilt, hundreds of thousands of triangles) is remeshed to the element size
    // first, else it alone makes millions of elements and hours of TetGen.
    // Within an element budget, the surface has at most a quarter of the budget's triangles (a
    // thin part's elements are mostly at its surface): a finer one is remeshed to the edge that
    // gives half that, and refused (no FE mesh) if it cannot be.
    const TriangleMesh* surface = &part.mesh;
    std::optional<TriangleMesh> coarse;
    const size_t n = part.mesh.triangles.size();
    out.surfaceTriangles = n;
    const double area = surfaceArea(part.mesh);
    const auto trianglesAt = [&](double edgeMm) { return area / (0.25 * std::sqrt(3.0) * edgeMm * edgeMm); };
    double edge = 0;
    if (to.tetSizeMm > 0 && n > kTrianglesWorthCoarsening && static_cast<double>(n) > kFinerThanElements * trianglesAt(to.tetSizeMm))
        edge = to.tetSizeMm;
    const size_t surfaceBudget = options.maxElements / 4;
    const bool overBudget = options.maxElements > 0 && n > surfaceBudget;
    if (overBudget) edge = std::max(edge, std::sqrt(area / (0.25 * std::sqrt(3.0) * 0.5 * static_cast<double>(surfaceBudget))));
    if (edge > 0) {
        const auto start = std::chrono::steady_clock::now();
        coarse = coarsenedSurface(part.mesh, edge);
        out.remeshSeconds = seconds(start);
        if (coarse && coarse->triangles.size() < n && (!overBudget || coarse->triangles.size() <= surfaceBudget)) {
            surface = &*coarse;
            out.surfaceTriangles = coarse->triangles.size();
            out.surfaceRemeshed = true;
        } else if (overBudget) {
            throw InputError("tetgen: not run: the surface's " + std::to_string(n) + " triangles are more than the element "
                             "budget of " + std::to_string(options.maxElements) + " allows (" + std::to_string(surfaceBudget) +
                             "), and remeshed to " + formatSignificant(edge, 3) + " mm edges it " +
                             (coarse ? "still has " + std::to_string(coarse->triangles.size())
                                     : "opens or crosses itself (the part is thinner than that somewhere)") +
                             "; " + option("TetOptions::tetSizeMm") + " meshes it as it is, at the size given");
        }
    }
    TetMesh tets = tetrahedralize(*surface, to);
    out.tetgenSeconds = tets.tetgenSeconds;
    for (int k = 0; options.maxElements > 0 && tets.tets.size() > options.maxElements && k < 8; ++k) {
        const size_t before = tets.tets.size();
        to.tetSizeMm *= 1.02 * std::cbrt(static_cast<double>(tets.tets.size()) / static_cast<double>(options.maxElements));
        out.coarsened = true;
        tets = tetrahedralize(*surface, to);
        out.tetgenSeconds += tets.tetgenSeconds;
        if (tets.tets.size() > 0.9 * static_cast<double>(before)) break;  // the surface's triangles set the count: no use
    }
    out.tetSizeMm = to.tetSizeMm;
    out.corners = tets.points.size();
    out.elements = tets.tets.size();
    out.volumeMm3 = totalVolume(tets);
    auto start = std::chrono::steady_clock::now();
    const ElementFrames frames = elementFrames(field, tets, placement, options.threads);
    out.radialFallbacks = frames.fallbackCount;
    out.framesSeconds = seconds(start);
    start = std::chrono::steady_clock::now();
    const FeMesh fe = feMesh(tets, options.quadratic);
    out.nodes = fe.points.size();
    if (!inpPath.empty()) out.layout = writeInp(inpPath, fe, tets, frames, config, options, part.name);
    if (!vtuPath.empty()) writeVtu(vtuPath, fe, frames, out.layout.sectionOfElement);
    out.writeSeconds = seconds(start);
    return out;
}

}  // namespace xylo
