// adf export: an ADF back to a narrow-band level set, as an OpenVDB (.vdb) or NanoVDB (.nvdb) file.

#include "cli.h"
#include "frames.h"
#include "nano_flags.h"

#include <adf/adf.h>
#include <adf/openvdb/level_set.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <sstream>

namespace adf::cli {

namespace {

/// @throw InputError unless @p out ends in .vdb or .nvdb
void checkOutput(const std::string& out) {
    if (!vdb::isVdbPath(out) && !vdb::isNanoVdbPath(out))
        throw InputError("unknown output format '" +
                         std::filesystem::path(out).extension().string() + "' of " + out +
                         "; expected .vdb (OpenVDB) or .nvdb (NanoVDB)");
}

/// What an export wrote: lines for a single file, a few words for a frame ("grid 'x', ...").
struct Exported {
    std::string text, summary;
};

/// Export one file (the single-file checks, then vdb::exportLevelSet or vdb::exportNanoVdb by the
/// output's extension).
Exported exportOne(const std::string& in, const std::string& out, const vdb::ExportOptions& options,
                   const vdb::NanoOptions& nano) {
    if (!std::filesystem::exists(in)) throw IoError("cannot open '" + in + "': no such file");
    if (sameFile(in, out))
        throw InputError("the output " + out + " is the input; refusing to overwrite it");
    checkOutput(out);
    std::ostringstream line;
    vdb::ExportReport grid;
    if (vdb::isNanoVdbPath(out)) {
        const vdb::NanoReport r = vdb::exportNanoVdb(loadAdf(in), out, options, nano);
        grid = r.grid;
        line << "grid         '" << r.grid.gridName << "', voxel " << r.grid.voxelSize << ", "
             << r.grid.activeVoxels << " active voxels\n"
             << "codec        " << vdb::nanoCodecName(r.codec);
        if (r.codec == vdb::NanoCodec::FpN) line << ", tolerance " << r.tolerance;
        line << ", values within " << r.quantisationWorld << " of the ADF's, " << r.gridBytes
             << " bytes\n"
             << "queries      " << r.grid.queries << " in " << r.grid.seconds << " s\n";
    } else {
        const vdb::ExportReport r = vdb::exportLevelSet(loadAdf(in), out, options);
        grid = r;
        line << "grid         '" << r.gridName << "', voxel " << r.voxelSize << ", "
             << r.activeVoxels << " active voxels\n"
             << "queries      " << r.queries << " in " << r.seconds << " s\n";
    }
    std::ostringstream summary;
    summary << "grid '" << grid.gridName << "', " << grid.activeVoxels << " active voxels, "
            << grid.seconds << " s";
    return {line.str(), summary.str()};
}

} // namespace

int runExport(const std::vector<std::string>& args) {
    CLI::App app{
        "Sample an ADF into a narrow-band level set with the source's transform and grid "
        "name (or the voxel size given), signed flood fill and, in a .vdb, metadata "
        "naming the ADF's parameters. OUT ending in .vdb: an OpenVDB file; in .nvdb: a "
        "NanoVDB file of the same grid (nanovdb::openToNanoVDB, full checksum) with "
        "--codec. Its values are within the codec's bound of the ADF's (the ADF's own "
        "bound of its source comes on top): float to float rounding, fp16/fp8/fp4 half a "
        "quantum of each 8^3 leaf (at most half width x voxel / (2^bits - 1): 4.6e-5, 0.012, 0.2 "
        "voxel at half width 3), fpn the tolerance (default half the ADF's absolute "
        "bound, so 1.5x that bound of the source in all). Written atomically. IN and OUT "
        "may be frame patterns (fluid.####.adf, fluid.%04d.adf, fluid.$F4.adf; quote "
        "them).",
        "adf export"};
    std::string in, out, codec = "float";
    vdb::ExportOptions options;
    vdb::NanoOptions nano;
    app.add_option("IN", in, "input .adf file")->required();
    app.add_option("OUT", out, "output .vdb or .nvdb file")->required();
    app.add_option("--half-width", options.halfWidthVoxels, "narrow band half width, voxels")
        ->capture_default_str();
    app.add_option("--voxel-size", options.voxelSize,
                   "voxel size, world units (default: the source's transform)");
    app.add_option("--grid", options.gridName, "grid name (default: the source's)");
    app.add_option("--codec", codec, ".nvdb: float, fp16, fp8, fp4 or fpn")->capture_default_str();
    app.add_option("--tolerance", nano.tolerance,
                   ".nvdb with fpn: largest error of a stored value, world units (default: half "
                   "the ADF's absolute error bound)");
    FrameFlags frameFlags;
    addFrameFlags(app, frameFlags);
    if (const int code = parse(app, args); code >= 0) return code;
    parseNanoFlags(codec, out, nano);
    // The exported band is several times larger than the ADF it samples (docs/BENCHMARKS.md
    // section 6): 16 bytes per input byte.
    if (isFrameSequence(in, out)) {
        checkOutput(out); // refused once, not once a frame
        return runFrameSequence(
            {"export", 16.0}, in, out, frameFlags,
            [&](const std::string& frameIn, const std::string& frameOut) {
                const Exported e = exportOne(frameIn, frameOut, options, nano);
                return FrameOutcome{"wrote " + frameOut + " (" + e.summary + ")", {}};
            });
    }
    std::cout << exportOne(in, out, options, nano).text << "wrote        " << out << "\n";
    return kOk;
}

} // namespace adf::cli
