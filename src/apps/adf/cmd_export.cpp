// adf export: an ADF back to an OpenVDB narrow-band level set.

#include "cli.h"

#include <adf/adf.h>
#include <adf/openvdb/level_set.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>

namespace adf::cli {

int runExport(const std::vector<std::string>& args) {
    CLI::App app{"Sample an ADF into an OpenVDB narrow-band level set with the source's transform "
                 "and grid name (or the voxel size given), signed flood fill and metadata naming "
                 "the ADF's parameters. Written atomically.",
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
    if (const int code = parse(app, args); code >= 0) return code;
    if (!std::filesystem::exists(in)) throw IoError("cannot open '" + in + "': no such file");
    if (sameFile(in, out))
        throw InputError("the output " + out + " is the input; refusing to overwrite it");
    const Adf adf = loadAdf(in);
    const vdb::ExportReport r = vdb::exportLevelSet(adf, out, options);
    std::cout << "grid         '" << r.gridName << "', voxel " << r.voxelSize << ", "
              << r.activeVoxels << " active voxels\n"
              << "queries      " << r.queries << " in " << r.seconds << " s\n"
              << "wrote        " << out << "\n";
    return kOk;
}

} // namespace adf::cli
