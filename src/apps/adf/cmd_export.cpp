// adf export: an ADF back to an OpenVDB narrow-band level set.

#include "cli.h"
#include "frames.h"

#include <adf/adf.h>
#include <adf/openvdb/level_set.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <sstream>

namespace adf::cli {

namespace {

/// Export one file (the single-file checks, then vdb::exportLevelSet).
vdb::ExportReport exportOne(const std::string& in, const std::string& out,
                            const vdb::ExportOptions& options) {
    if (!std::filesystem::exists(in)) throw IoError("cannot open '" + in + "': no such file");
    if (sameFile(in, out))
        throw InputError("the output " + out + " is the input; refusing to overwrite it");
    return vdb::exportLevelSet(loadAdf(in), out, options);
}

} // namespace

int runExport(const std::vector<std::string>& args) {
    CLI::App app{"Sample an ADF into an OpenVDB narrow-band level set with the source's transform "
                 "and grid name (or the voxel size given), signed flood fill and metadata naming "
                 "the ADF's parameters. Written atomically. IN and OUT may be frame patterns "
                 "(fluid.####.adf, fluid.%04d.adf, fluid.$F4.adf; quote them).",
                 "adf export"};
    std::string in, out;
    vdb::ExportOptions options;
    app.add_option("IN", in, "input .adf file")->required();
    app.add_option("OUT", out, "output .vdb file")->required();
    app.add_option("--half-width", options.halfWidthVoxels, "narrow band half width, voxels")
        ->capture_default_str();
    app.add_option("--voxel-size", options.voxelSize,
                   "voxel size, world units (default: the source's transform)");
    app.add_option("--grid", options.gridName, "grid name (default: the source's)");
    FrameFlags frameFlags;
    addFrameFlags(app, frameFlags);
    if (const int code = parse(app, args); code >= 0) return code;
    // The exported band is larger than the ADF it samples (armadillo at 2048 voxels: a 106 MiB
    // ADF, a 479 MiB level set; docs/BENCHMARKS.md section 6): 16 bytes per input byte.
    if (isFrameSequence(in, out))
        return runFrameSequence({"export", 16.0}, in, out, frameFlags,
                                [&](const std::string& frameIn, const std::string& frameOut) {
                                    const vdb::ExportReport r =
                                        exportOne(frameIn, frameOut, options);
                                    std::ostringstream line;
                                    line << "wrote " << frameOut << " (grid '" << r.gridName
                                         << "', " << r.activeVoxels << " active voxels, "
                                         << r.seconds << " s)";
                                    return FrameOutcome{line.str(), {}};
                                });
    const vdb::ExportReport r = exportOne(in, out, options);
    std::cout << "grid         '" << r.gridName << "', voxel " << r.voxelSize << ", "
              << r.activeVoxels << " active voxels\n"
              << "queries      " << r.queries << " in " << r.seconds << " s\n"
              << "wrote        " << out << "\n";
    return kOk;
}

} // namespace adf::cli
