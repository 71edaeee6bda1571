// adf tetmesh: a tetrahedral mesh of an ADF's interior (plugins/tetgen): isosurface stuffing, or
// the remeshed surface through TetGen.

#include "cli.h"
#include "frames.h"

#include <adf/adf.h>
#include <adf/mesh/mesh_io.h>
#include <adf/tetgen/tetmesh.h>

#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace adf::cli {

namespace {

/// One file: IN's surface (extracted and remeshed, or read as it is), tetrahedralized into OUT
/// (and the surface into @p surfaceOut if named); the report of what was made.
tet::TetMeshReport tetmeshOne(const std::string& in, const std::string& out,
                              const std::string& surfaceOut, const tet::TetMeshOptions& options,
                              const ProgressFn& progress) {
    tet::TetMeshReport report;
    TriangleMesh surface;
    if (isMeshPath(in)) {
        if (options.mesher != tet::Mesher::TetGen)
            throw InputError(in + " is a triangle mesh, which only --mesher tetgen meshes as it "
                                  "is (isosurface stuffing needs an ADF: adf convert it first)");
        surface = readMesh(in);
        report.edgeLength = options.edgeLength;
        if (const MeshTopology t = meshTopology(surface); !t.isClosedManifold())
            throw InputError(in + " is not a closed 2-manifold: " + t.problem());
    } else {
        const Adf adf = loadAdf(in);
        if (options.mesher == tet::Mesher::Stuffing) {
            const tet::TetMesh mesh = tet::tetmesh(adf, options, &report, progress);
            tet::writeTetMesh(mesh, out);
            if (!surfaceOut.empty()) writeMesh(tet::boundarySurface(mesh), surfaceOut, true);
            return report;
        }
        // The paper's reconstruction jumps where cells of different sizes meet; the remesher's
        // projection onto the iso-surface stalls at those jumps (far smaller minimum angles, on
        // the surface and in the tets, than from a crack-free ADF).
        if (!adf.options.crackFree)
            std::cerr << "adf tetmesh: warning: " << in
                      << " is not crack-free: its iso-surface jumps where cells of different sizes "
                         "meet, which the remesher cannot always follow; convert without "
                         "--no-crack-free for the best tets\n";
        surface = tet::tetSurface(adf, options, report, progress);
    }
    // Before TetGen runs, so that a surface TetGen rejects can be looked at.
    if (!surfaceOut.empty()) writeMesh(surface, surfaceOut, true);
    const tet::TetMesh mesh = tet::tetmeshSurface(surface, options, report, progress);
    tet::writeTetMesh(mesh, out);
    return report;
}

} // namespace

int runTetmesh(const std::vector<std::string>& args) {
    CLI::App app{"Mesh the interior of an ADF's iso-surface with tetrahedra. --mesher stuffing "
                 "(the default): isosurface stuffing (Labelle & Shewchuk 2007) on a BCC lattice, "
                 "uniform at the surface and graded inside, every dihedral angle proven to lie in "
                 "[10.7, 164.8] degrees whatever "
                 "the input, boundary vertices on the iso-surface. --mesher tetgen: the surface is "
                 "extracted (marching tetrahedra), remeshed isotropically onto the iso-surface and "
                 "tetrahedralized by TetGen (in a child process) with Delaunay refinement: fewer "
                 "tets, no proven bound. The format "
                 "comes from OUT's extension: .vtu (VTK), .msh (Gmsh 4.1), .mesh (Medit), .node "
                 "(TetGen, with the .ele next to it); written atomically. Prints the mesh's "
                 "quality. IN may also be a closed triangle mesh (.off .obj .stl .ply), meshed by "
                 "TetGen as it is (--mesher tetgen).",
                 "adf tetmesh"};
    std::string in, out, size = "edge", surfaceOut, mesher = "stuffing";
    tet::TetMeshOptions options;
    bool json = false;
    app.add_option("IN", in, "input .adf file (or a closed triangle mesh)")->required();
    app.add_option("OUT", out, "output .vtu, .msh, .mesh or .node")->required();
    app.add_option("--mesher", mesher,
                   "stuffing: proven angle bounds, uniform tets at the surface; tetgen: remeshed "
                   "surface and "
                   "Delaunay refinement, fewer tets")
        ->capture_default_str();
    app.add_option("--isovalue", options.isovalue,
                   "iso-surface to mesh, world units (default: the ADF's build isovalue)");
    app.add_option("--edge-length", options.edgeLength,
                   "target edge length, world units (stuffing: the lattice spacing, the longest "
                   "lattice edge; default: 2.5 finest cells)");
    app.add_option("--size", size,
                   "edge: every edge near --edge-length, tets of that size inside; auto (tetgen "
                   "only): edges as long as the octree's leaves on the surface (1 to 8 times "
                   "--edge-length), tets growing inside")
        ->capture_default_str();
    app.add_option("--radius-edge", options.radiusEdge,
                   "tetgen: TetGen -q, largest circumradius / shortest edge")
        ->capture_default_str();
    app.add_option(
           "--min-dihedral", options.minDihedral,
           "tetgen: TetGen -q, smallest dihedral angle asked for, degrees (tets below it with two "
           "or three faces on the surface, which TetGen keeps, are peeled off)")
        ->capture_default_str();
    app.add_option("--max-dihedral", options.maxDihedral,
                   "tetgen: TetGen -o/, largest dihedral angle the optimisation works towards, "
                   "degrees")
        ->capture_default_str();
    app.add_option(
        "--max-volume", options.maxVolume,
        "tetgen: TetGen -a, largest tet volume (default: a regular tet of --edge-length; "
        "negative: none)");
    app.add_option("--remesh-iterations", options.remeshIterations,
                   "tetgen: isotropic remeshing passes")
        ->capture_default_str();
    app.add_option("--time-limit", options.timeLimitSeconds, "TetGen's time limit, seconds")
        ->capture_default_str();
    app.add_option("--surface", surfaceOut,
                   "also write the surface (.off .obj .stl .ply): the tet mesh's boundary "
                   "(stuffing), or the remeshed surface TetGen was given");
    bool uniform = false;
    app.add_flag("--uniform-lattice", uniform,
                 "stuffing: tets of the surface's size everywhere (default: up to 32 times larger "
                 "inside, where no stencil cuts them)");
    app.add_flag("--json", json, "print the report as one JSON object (single files)");
    FrameFlags frameFlags;
    addFrameFlags(app, frameFlags);
    if (const int code = parse(app, args); code >= 0) return code;
    options.gradedLattice = !uniform;
    if (size != "edge" && size != "auto")
        throw UsageError("--size must be edge or auto, got '" + size + "'");
    options.autoSize = size == "auto";
    options.mesher = tet::parseMesher(mesher);
    if (app.count("--isovalue") && !std::isfinite(options.isovalue))
        throw UsageError("--isovalue must be a finite number");
    if (isFrameSequence(in, out)) {
        if (json || !surfaceOut.empty())
            throw UsageError("--json and --surface are for one file, not a sequence");
        if (!tet::isTetMeshPath(out))
            throw InputError("unknown output format of '" + out +
                             "' (use .vtu, .msh, .mesh or .node)");
        // One frame at a time: TetGen runs in a forked child, and a fork while other frames'
        // threads hold the allocator's locks could leave the child waiting on them.
        return runFrameSequence({"tetmesh", 8.0, 1}, in, out, frameFlags,
                                [&](const std::string& frameIn, const std::string& frameOut) {
                                    const tet::TetMeshReport r =
                                        tetmeshOne(frameIn, frameOut, {}, options, {});
                                    std::ostringstream line;
                                    line << "wrote " << frameOut << " (" << r.quality.tets
                                         << " tets, "
                                         << "min dihedral " << r.quality.minDihedral << " deg)";
                                    return FrameOutcome{line.str(), {}};
                                });
    }
    if (!std::filesystem::exists(in)) throw IoError("cannot open '" + in + "': no such file");
    if (!tet::isTetMeshPath(out))
        throw InputError("unknown output format of '" + out + "' (use .vtu, .msh, .mesh or .node)");
    if (sameFile(in, out))
        throw InputError("the output " + out + " is the input; refusing to overwrite it");
    if (!surfaceOut.empty() && sameFile(in, surfaceOut))
        throw InputError("the surface output " + surfaceOut +
                         " is the input; refusing to "
                         "overwrite it");

    const tet::TetMeshReport report =
        tetmeshOne(in, out, surfaceOut, options, terminalProgress("tetmesh"));
    endProgress();
    std::cout << (json ? tet::reportJson(report) : tet::reportText(report));
    if (!json) std::cout << "wrote        " << out << "\n";
    return kOk;
}

} // namespace adf::cli
