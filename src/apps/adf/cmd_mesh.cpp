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
ContourReport meshOne(const std::string& in, const std::string& out,
                      const ContourOptions& options) {
    if (!std::filesystem::exists(in)) throw IoError("cannot open '" + in + "': no such file");
    if (sameFile(in, out))
        throw InputError("the output " + out + " is the input; refusing to overwrite it");
    checkOutput(out);
    ContourReport report;
    const TriangleMesh mesh = contourAdf(loadAdf(in), options, &report);
    writeMesh(mesh, out, /*binary=*/true);
    return report;
}

std::string reportText(const ContourReport& r) {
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
                 "not crack-free). OUT's extension picks the "
                 "format: .obj, .ply (binary), .stl (binary) or .off; written atomically. IN and "
                 "OUT may be frame patterns (fluid.####.adf; quote them).",
                 "adf mesh"};
    std::string in, out;
    ContourOptions options;
    app.add_option("IN", in, "input .adf file")->required();
    app.add_option("OUT", out, "output .obj, .ply, .stl or .off")->required();
    app.add_option("--isovalue", options.isovalue,
                   "iso-surface to extract, world units (default: the ADF's build isovalue)");
    app.add_option("--adaptivity", options.adaptivity,
                   "0 (a vertex per crossed lattice cube) to 1 (vertices merged while the "
                   "surface stays within the ADF's bound of their tangent planes)")
        ->capture_default_str();
    FrameFlags frameFlags;
    addFrameFlags(app, frameFlags);
    if (const int code = parse(app, args); code >= 0) return code;
    if (app.count("--isovalue") && !std::isfinite(options.isovalue))
        throw InputError("--isovalue must be a finite number");
    if (!(options.adaptivity >= 0.0 && options.adaptivity <= 1.0)) {
        std::ostringstream message;
        message << "--adaptivity must be in [0, 1], got " << options.adaptivity;
        throw InputError(message.str());
    }
    if (isFrameSequence(in, out)) {
        checkOutput(out); // refused once, not once a frame
        return runFrameSequence({"mesh", 8.0}, in, out, frameFlags,
                                [&](const std::string& frameIn, const std::string& frameOut) {
                                    const ContourReport r = meshOne(frameIn, frameOut, options);
                                    std::ostringstream line;
                                    line << "wrote " << frameOut << " (" << r.triangles
                                         << " triangles, " << r.seconds << " s)";
                                    return FrameOutcome{line.str(), {}};
                                });
    }
    const ContourReport report = meshOne(in, out, options);
    std::cout << reportText(report) << "wrote        " << out << "\n";
    return kOk;
}

} // namespace adf::cli
