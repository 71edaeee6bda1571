// The pipeline of tetmesh(): options checked once, then either isosurface stuffing
// (stuffing.cpp), or surface (iso_surface.cpp), remeshing (remesh.cpp), the closed-manifold check,
// TetGen (tetgen_child.cpp) and the boundary slivers peeled (boundary_slivers.cpp); the quality
// measures (quality.cpp); and the report, as text and as JSON.

#include "stuffing.h"

#include <adf/core/error.h>
#include <adf/query/query.h>

#include <glm/geometric.hpp>

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace adf::tet {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void checkOptions(const TetMeshOptions& o) {
    const auto bad = [](const std::string& m) { throw InputError(m); };
    if (!(o.edgeLength >= 0.0) || !std::isfinite(o.edgeLength))
        bad("--edge-length must be positive, got " + std::to_string(o.edgeLength));
    if (!(o.radiusEdge >= 1.0) || !std::isfinite(o.radiusEdge))
        bad("--radius-edge must be at least 1 (TetGen does not terminate below), got " +
            std::to_string(o.radiusEdge));
    if (!(o.minDihedral >= 0.0 && o.minDihedral <= 30.0))
        bad("--min-dihedral must be in [0, 30] degrees, got " + std::to_string(o.minDihedral));
    if (!(o.maxDihedral >= 90.0 && o.maxDihedral <= 179.0))
        bad("--max-dihedral must be in [90, 179] degrees, got " + std::to_string(o.maxDihedral));
    if (std::isnan(o.maxVolume) || std::isinf(o.maxVolume)) bad("--max-volume must be finite");
    if (o.remeshIterations < 0 || o.remeshIterations > 100)
        bad("the remeshing iterations must be in [0, 100]");
    if (!(o.timeLimitSeconds > 0.0)) bad("the time limit must be positive");
    if (!std::isnan(o.isovalue) && !std::isfinite(o.isovalue)) bad("--isovalue must be finite");
}

double smallestAngle(const TriangleMesh& s) {
    double worst = 180.0;
    for (const auto& t : s.triangles)
        for (int k = 0; k < 3; ++k) {
            const Vec3 u = s.points[t[(k + 1) % 3]] - s.points[t[k]];
            const Vec3 w = s.points[t[(k + 2) % 3]] - s.points[t[k]];
            const double c = glm::dot(u, w) / (glm::length(u) * glm::length(w));
            worst = std::min(worst, std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI);
        }
    return worst;
}

} // namespace

const char* mesherName(Mesher m) {
    return m == Mesher::Stuffing ? "stuffing" : "tetgen";
}

Mesher parseMesher(const std::string& name) {
    if (name == "stuffing") return Mesher::Stuffing;
    if (name == "tetgen") return Mesher::TetGen;
    throw InputError("the mesher must be 'stuffing' or 'tetgen', got '" + name + "'");
}

TriangleMesh tetSurface(const Adf& adf, const TetMeshOptions& options, TetMeshReport& r,
                        const ProgressFn& progress) {
    checkOptions(options);
    r = {};
    r.mesher = Mesher::TetGen;
    r.isovalue = std::isnan(options.isovalue) ? adf.options.isovalue : options.isovalue;
    const double finest = adf.frame.cellSize(adf.depth);
    r.edgeLength = options.edgeLength > 0.0 ? options.edgeLength : kDefaultEdgeCells * finest;
    // Sampling finer than the finest cell finds no more of the surface; coarser than the edge
    // length would lose features the edges can hold.
    r.sampleSpacing = std::min(finest, r.edgeLength);

    auto t = std::chrono::steady_clock::now();
    TriangleMesh surface = extractIsoSurface(adf, r.isovalue, r.sampleSpacing, progress);
    r.extractedTriangles = surface.triangles.size();
    r.extractSeconds = secondsSince(t);

    t = std::chrono::steady_clock::now();
    r.maxSurfaceDeviation = remeshSurface(surface, adf, r.isovalue, r.edgeLength, options.autoSize,
                                          options.remeshIterations, progress);
    r.remeshSeconds = secondsSince(t);
    r.projectionTolerance = projectionTolerance(adf);
    r.surfaceBound = adf.bound.absolute + std::max(r.projectionTolerance, r.maxSurfaceDeviation);
    if (const MeshTopology topo = meshTopology(surface); !topo.isClosedManifold())
        throw std::logic_error("the remeshed surface is not a closed 2-manifold: " +
                               topo.problem());
    return surface;
}

TetMesh tetmeshSurface(const TriangleMesh& surface, const TetMeshOptions& options, TetMeshReport& r,
                       const ProgressFn& progress) {
    checkOptions(options);
    if (const MeshTopology topo = meshTopology(surface); !topo.isClosedManifold())
        throw InputError("the surface is not a closed 2-manifold: " + topo.problem());
    r.surfaceTriangles = surface.triangles.size();
    r.surfacePoints = surface.points.size();
    r.surfaceMinAngle = smallestAngle(surface);
    const auto t = std::chrono::steady_clock::now();
    r.switches = tetgenSwitches(options, r.edgeLength);
    if (progress) progress("tetgen", 0.0);
    TetMesh mesh = tetrahedralize(surface, r.switches, options.timeLimitSeconds);
    if (progress) progress("tetgen", 1.0);
    if (mesh.tets.empty()) throw InputError("TetGen made no tetrahedra of the surface");
    r.peeled = peelBoundarySlivers(mesh, options.minDihedral);
    r.tetgenSeconds = secondsSince(t); // (the peeling with it: milliseconds)
    r.quality = measureQuality(mesh);
    r.boundary = meshTopology(boundarySurface(mesh));
    r.totalSeconds = r.extractSeconds + r.remeshSeconds + r.tetgenSeconds;
    return mesh;
}

namespace {

/// Mesher::Stuffing: the tets, then the boundary measured against the ADF's iso-surface.
TetMesh stuffAndMeasure(const Adf& adf, const TetMeshOptions& options, TetMeshReport& r,
                        const ProgressFn& progress) {
    checkOptions(options);
    if (options.autoSize)
        throw InputError("--size auto is for --mesher tetgen: the stuffing lattice is uniform at "
                         "the surface (and graded inside unless --uniform-lattice)");
    r = {};
    r.mesher = Mesher::Stuffing;
    r.isovalue = std::isnan(options.isovalue) ? adf.options.isovalue : options.isovalue;
    r.edgeLength = options.edgeLength > 0.0 ? options.edgeLength
                                            : kDefaultEdgeCells * adf.frame.cellSize(adf.depth);
    r.sampleSpacing = r.edgeLength;
    r.projectionTolerance = projectionTolerance(adf);
    TetMesh mesh = stuffIsoSurface(adf, r, options.gradedLattice, progress);

    const TriangleMesh boundary = boundarySurface(mesh);
    r.boundary = meshTopology(boundary);
    r.surfaceTriangles = boundary.triangles.size();
    r.surfaceMinAngle = smallestAngle(boundary);
    std::vector<char> on(mesh.points.size(), 0);
    for (const auto& t : boundary.triangles)
        for (std::uint32_t v : t) on[v] = 1;
    Query q(adf);
    for (std::size_t v = 0; v < mesh.points.size(); ++v)
        if (on[v]) {
            ++r.surfacePoints;
            r.maxSurfaceDeviation =
                std::max(r.maxSurfaceDeviation, std::abs(q.distance(mesh.points[v]) - r.isovalue));
        }
    r.surfaceBound = adf.bound.absolute + std::max(r.projectionTolerance, r.maxSurfaceDeviation);
    r.quality = measureQuality(mesh);
    r.totalSeconds = r.extractSeconds + r.stuffSeconds;
    return mesh;
}

} // namespace

TetMesh tetmesh(const Adf& adf, const TetMeshOptions& options, TetMeshReport* report,
                const ProgressFn& progress) {
    TetMeshReport r;
    TetMesh mesh;
    if (options.mesher == Mesher::Stuffing) {
        mesh = stuffAndMeasure(adf, options, r, progress);
    } else {
        const TriangleMesh surface = tetSurface(adf, options, r, progress);
        mesh = tetmeshSurface(surface, options, r, progress);
    }
    if (report) *report = r;
    return mesh;
}

std::string reportJson(const TetMeshReport& r) {
    std::ostringstream o;
    o.precision(10);
    const TetQuality& q = r.quality;
    o << "{\"mesher\": \"" << mesherName(r.mesher) << "\", \"tets\": " << q.tets
      << ", \"points\": " << q.points << ", \"boundary_triangles\": " << q.boundaryTriangles
      << ", \"volume\": " << q.volume << ", \"min_volume\": " << q.minVolume
      << ", \"min_dihedral\": " << q.minDihedral << ", \"max_dihedral\": " << q.maxDihedral
      << ", \"max_radius_edge\": " << q.maxRadiusEdge << ", \"dihedral_histogram\": [";
    for (std::size_t i = 0; i < q.dihedralHistogram.size(); ++i)
        o << (i ? ", " : "") << q.dihedralHistogram[i];
    o << "], \"isovalue\": " << r.isovalue << ", \"edge_length\": " << r.edgeLength
      << ", \"sample_spacing\": " << r.sampleSpacing
      << ", \"surface\": {\"extracted_triangles\": " << r.extractedTriangles
      << ", \"triangles\": " << r.surfaceTriangles << ", \"points\": " << r.surfacePoints
      << ", \"min_angle\": " << r.surfaceMinAngle
      << ", \"max_deviation\": " << r.maxSurfaceDeviation
      << ", \"projection_tolerance\": " << r.projectionTolerance
      << ", \"bound\": " << r.surfaceBound << "}, \"switches\": \"" << r.switches
      << "\", \"peeled\": {\"tets\": " << r.peeled.tets << ", \"points\": " << r.peeled.points
      << ", \"volume\": " << r.peeled.volume << "}, \"timings\": {\"extract\": " << r.extractSeconds
      << ", \"remesh\": " << r.remeshSeconds << ", \"tetgen\": " << r.tetgenSeconds
      << ", \"stuff\": " << r.stuffSeconds << ", \"total\": " << r.totalSeconds << "}";
    o << ", \"boundary_manifold\": " << (r.boundary.isClosedManifold() ? "true" : "false");
    if (r.mesher == Mesher::Stuffing)
        o << ", \"angle_bound\": [" << kStuffingMinDihedral << ", " << kStuffingMaxDihedral
          << "], \"stuffing\": {\"lattice_spacing\": " << r.edgeLength
          << ", \"lattice_levels\": " << r.latticeLevels << ", \"cut_points\": " << r.cutPoints
          << ", \"warped\": " << r.warpedVertices << ", \"split\": " << r.splitVertices << "}";
    o << "}\n";
    return o.str();
}

std::string reportText(const TetMeshReport& r) {
    std::ostringstream o;
    o.precision(6);
    const TetQuality& q = r.quality;
    o << "tets         " << q.tets << " on " << q.points << " points, " << q.boundaryTriangles
      << " boundary triangles\n"
      << "volume       " << q.volume << " (smallest tet " << q.minVolume << ")\n"
      << "dihedral     " << q.minDihedral << " to " << q.maxDihedral << " degrees\n"
      << "radius-edge  " << q.maxRadiusEdge << " at worst\n"
      << "histogram    dihedral angles per 10 degrees:";
    for (std::uint64_t n : q.dihedralHistogram) o << ' ' << n;
    o << '\n';
    if (!r.boundary.isClosedManifold())
        o << "boundary     not a closed 2-manifold: " << r.boundary.problem()
          << (r.mesher == Mesher::Stuffing ? " (where a gap thinner than the lattice spacing lets "
                                             "two parts of the outside touch; a smaller "
                                             "--edge-length usually resolves it)"
                                           : "")
          << "\n";
    if (r.mesher == Mesher::Stuffing) {
        o << "stuffing     isovalue " << r.isovalue << ", BCC lattice spacing " << r.edgeLength;
        if (r.latticeLevels > 0)
            o << " at the surface, graded to " << (1 << r.latticeLevels) << " times that inside";
        o << ", " << r.cutPoints << " cut points, " << r.warpedVertices
          << " lattice nodes warped onto the surface, " << r.splitVertices
          << " boundary vertices split where parts touched; dihedral angles proven in ["
          << kStuffingMinDihedral << ", " << kStuffingMaxDihedral << "] degrees\n"
          << "deviation    |d - iso| <= " << r.maxSurfaceDeviation << " at every boundary vertex "
          << "(aimed at " << r.projectionTolerance << "), so within " << r.surfaceBound
          << " of the true surface; smallest boundary angle " << r.surfaceMinAngle << " degrees\n"
          << "time         lattice and cut points " << r.extractSeconds << " s, stencils "
          << r.stuffSeconds << " s, total " << r.totalSeconds << " s\n";
        return o.str();
    }
    if (r.extractedTriangles > 0) // an ADF's surface (not a mesh file meshed as it is)
        o << "surface      isovalue " << r.isovalue << ", edge length " << r.edgeLength << ", "
          << r.extractedTriangles << " triangles extracted at spacing " << r.sampleSpacing
          << ", remeshed to " << r.surfaceTriangles << " (smallest angle " << r.surfaceMinAngle
          << " degrees)\n"
          << "deviation    |d - iso| <= " << r.maxSurfaceDeviation << " at every surface vertex "
          << "(aimed at " << r.projectionTolerance << "), so within " << r.surfaceBound
          << " of the true surface\n";
    o << "tetgen       -" << r.switches << "\n";
    if (r.peeled.tets > 0)
        o << "peeled       " << r.peeled.tets
          << " boundary tets below the asked dihedral angle (TetGen keeps the surface and cannot "
             "split them): volume "
          << r.peeled.volume << ", " << r.peeled.points << " boundary points with them\n";
    o << "time         extract " << r.extractSeconds << " s, remesh " << r.remeshSeconds
      << " s, tetgen " << r.tetgenSeconds << " s, total " << r.totalSeconds << " s\n";
    return o.str();
}

} // namespace adf::tet
