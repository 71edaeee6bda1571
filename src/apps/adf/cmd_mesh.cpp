// adf mesh: an ADF's iso-surface as a closed, oriented triangle mesh (src/adf/mesh/contour.h).

#include "cli.h"
#include "frames.h"

#include <adf/adf.h>
#include <adf/mesh/contour.h>
#include <adf/mesh/mesh_io.h>

#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace adf::cli {

namespace {

/// @throw InputError unless @p out ends in a mesh extension writeMesh knows
void checkOutput(const std::string& out) {
    if (!isMeshPath(out))
        throw InputError("unknown output format '" +
                         std::filesystem::path(out).extension().string() + "' of " + out +
                         "; expected .obj, .ply, .stl or .off");
}

/// Mesh one file; the report of what was written.
ContourReport meshOne(const std::string& in, const std::string& out, const ContourOptions& options,
                      double& bound) {
    if (!std::filesystem::exists(in)) throw IoError("cannot open '" + in + "': no such file");
    if (sameFile(in, out))
        throw InputError("the output " + out + " is the input; refusing to overwrite it");
    checkOutput(out);
    ContourReport report;
    const Adf adf = loadAdf(in);
    const TriangleMesh mesh = contourAdf(adf, options, &report);
    writeMesh(mesh, out, /*binary=*/true);
    bound = adf.bound.absolute;
    return report;
}

std::string reportText(const ContourReport& r, double bound) {
    std::ostringstream s;
    s << "isovalue     " << r.isovalue << "\n"
      << "lattice      " << (1u << r.latticeLevel) << "^3 cubes, spacing " << r.spacing << ", "
      << r.crossedCubes << " crossed\n"
      << "mesh         " << r.vertices << " vertices, " << r.triangles
      << " triangles, closed 2-manifold (" << r.splitClusters << " vertices split to keep it)\n"
      << "vertices     |f - isovalue| <= " << r.tolerance << " (largest " << r.maxResidual << ")";
    if (r.jumpVertices)
        s << "; " << r.jumpVertices
          << " on jumps of the reconstruction (convert with --crack-free for none)";
    if (r.simplified)
        s << "\nsimplified   " << r.contouredTriangles << " contoured triangles, " << r.collapses
          << " edges collapsed; sample points' |f - isovalue| <= " << r.maxSampleResidual
          << ", so the source's |phi - isovalue| <= " << r.maxSampleResidual + bound << " there";
    s << "\ntime         " << r.seconds << " s\n";
    return s.str();
}

} // namespace

int runMesh(const std::vector<std::string>& args) {
    CLI::App app{"Extract an ADF's iso-surface as a closed, consistently oriented 2-manifold "
                 "triangle mesh (dual contouring on the lattice of the ADF's finest cells, "
                 "vertices merged up the octree as --adaptivity allows, sharp edges kept where "
                 "the gradients show one). Every vertex v has |f(v) - isovalue| at most the ADF's "
                 "absolute bound plus a hundredth of the lattice spacing, f the ADF's "
                 "reconstruction (or sits where f jumps across the isovalue, in an ADF that is "
                 "not crack-free). With --tolerance T the mesh is then simplified by edge "
                 "collapse, cheapest quadric error first, keeping it a closed oriented 2-manifold "
                 "and every triangle a collapse makes within T - bound of the isovalue by the "
                 "ADF's queries at its vertices, centroid and a lattice of points one finest cell "
                 "apart: there the source the ADF was built from is within T. OUT's extension "
                 "picks the "
                 "format: .obj, .ply (binary), .stl (binary) or .off; written atomically. IN and "
                 "OUT may be frame patterns (fluid.####.adf; quote them).",
                 "adf mesh"};
    std::string in, out;
    ContourOptions options;
    double adaptivity = 0.0;
    app.add_option("IN", in, "input .adf file")->required();
    app.add_option("OUT", out, "output .obj, .ply, .stl or .off")->required();
    app.add_option("--isovalue", options.isovalue,
                   "iso-surface to extract, world units (default: the ADF's build isovalue)");
    app.add_option("--adaptivity", adaptivity,
                   "0 (a vertex per crossed lattice cube) to 1 (vertices merged while the "
                   "surface stays within the ADF's bound of their tangent planes); default 0, or 1 "
                   "with --tolerance");
    app.add_option("--tolerance", options.tolerance,
                   "simplify to this distance from the isovalue, world units: the source's "
                   "|phi - isovalue| at every triangle's sample points; at least the ADF's bound "
                   "(adf info shows it)");
    FrameFlags frameFlags;
    addFrameFlags(app, frameFlags);
    if (const int code = parse(app, args); code >= 0) return code;
    if (app.count("--isovalue") && !std::isfinite(options.isovalue))
        throw InputError("--isovalue must be a finite number");
    if (app.count("--adaptivity")) {
        if (!(adaptivity >= 0.0 && adaptivity <= 1.0)) {
            std::ostringstream message;
            message << "--adaptivity must be in [0, 1], got " << adaptivity;
            throw InputError(message.str());
        }
        options.adaptivity = adaptivity;
    }
    if (app.count("--tolerance")) {
        if (!std::isfinite(options.tolerance) || options.tolerance <= 0)
            throw InputError("--tolerance must be a positive finite number, world units");
    }
    if (isFrameSequence(in, out)) {
        checkOutput(out); // refused once, not once a frame
        return runFrameSequence({"mesh", 8.0}, in, out, frameFlags,
                                [&](const std::string& frameIn, const std::string& frameOut) {
                                    double bound = 0;
                                    const ContourReport r =
                                        meshOne(frameIn, frameOut, options, bound);
                                    std::ostringstream line;
                                    line << "wrote " << frameOut << " (" << r.triangles
                                         << " triangles, " << r.seconds << " s)";
                                    return FrameOutcome{line.str(), {}};
                                });
    }
    double bound = 0;
    const ContourReport report = meshOne(in, out, options, bound);
    std::cout << reportText(report, bound) << "wrote        " << out << "\n";
    return kOk;
}

} // namespace adf::cli
