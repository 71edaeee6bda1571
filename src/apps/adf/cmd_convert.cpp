// adf convert: a VDB or NanoVDB level set or a mesh to an ADF (or a mesh to a VDB level
// set, or a VDB level set to a NanoVDB file).

#include "cli.h"
#include "frames.h"
#include "nano_flags.h"

#include <adf/adf.h>
#include <adf/io/file_extension.h>
#include <adf/mesh/mesh_io.h>
#include <adf/openvdb/level_set.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

namespace adf::cli {

namespace {

/// @throw InputError on an output extension not understood
void checkOutputFormat(const std::string& out) {
    const std::string e = lowerExtension(out);
    if (e != ".adf" && e != ".vdb" && e != ".nvdb")
        throw InputError("unknown output format '" +
                         std::filesystem::path(out).extension().string() + "' of " + out +
                         "; expected .adf (an ADF), .vdb (a mesh's level set) or .nvdb (a .vdb "
                         "level set as NanoVDB)");
}

/// What OUT is, from its extension and the input's.
enum class Output { Adf, MeshLevelSet, NanoVdb };

/// @throw InputError as checkOutputFormat, or if @p in cannot be made into that format
Output outputKind(const std::string& in, const std::string& out) {
    checkOutputFormat(out);
    const std::string e = lowerExtension(out);
    if (e == ".adf") return Output::Adf;
    if (e == ".vdb") {
        if (isMeshPath(in)) return Output::MeshLevelSet;
        throw InputError("a .vdb output is made from a mesh; convert " + in +
                         " to .adf and write a level set of it with `adf export`");
    }
    if (vdb::isVdbPath(in) || vdb::isNanoVdbPath(in)) return Output::NanoVdb;
    throw InputError("a .nvdb output is made from a .vdb level set; convert " + in +
                     " to .vdb first");
}

/// One conversion: the ADF (none for a mesh made into a .vdb level set), what was written in a few
/// words ("(1234 triangles, voxel 0.01)"), and the frame's outcome ("wrote OUT " + detail).
struct Converted {
    std::optional<vdb::ConvertResult> result;
    std::string detail;
    FrameOutcome outcome;
};

Converted convertOne(const std::string& in, const std::string& out,
                     const vdb::ConvertOptions& options, const vdb::NanoOptions& nano,
                     const ProgressFn& progress) {
    if (!std::filesystem::exists(in)) throw IoError("cannot open '" + in + "': no such file");
    if (sameFile(in, out))
        throw InputError("the output " + out + " is the input; refusing to overwrite it");
    Converted c;
    std::ostringstream detail;
    const Output kind = outputKind(in, out);
    if (kind == Output::NanoVdb) {
        const vdb::NanoReport r = vdb::levelSetToNanoVdb(in, out, options.gridName, nano);
        detail << "(grid '" << r.grid.gridName << "', " << vdb::nanoCodecName(r.codec)
               << ", values within " << r.quantisationWorld << " of the source's, " << r.gridBytes
               << " bytes)";
    } else if (kind == Output::MeshLevelSet) {
        const vdb::MeshReport r = vdb::meshToLevelSet(in, out, options.mesh);
        if (!r.isClosed() && r.sign == vdb::MeshSign::Flood)
            c.outcome.warnings.push_back(vdb::openMeshFloodWarning(in, r));
        detail << "(" << r.triangles << " triangles, voxel " << r.voxelSize << ", sign "
               << vdb::meshSignName(r.sign) << ")";
    } else {
        c.result = vdb::convertFile(in, options, progress);
        c.outcome.warnings = c.result->warnings;
        const Adf& adf = c.result->adf;
        saveAdf(adf, out);
        detail << "(" << modeName(adf.options.mode) << ", " << adf.cellCount
               << " cells, error bound " << adf.bound.absolute << ", "
               << adf.timings.total() + c.result->loadSeconds << " s)";
    }
    c.detail = detail.str();
    c.outcome.summary = "wrote " + out + " " + c.detail;
    return c;
}

/// The command line of `adf convert`, as parsed.
struct ConvertArgs {
    std::string in, out, grid, mode = "superficial", extend = "fast-sweeping";
    vdb::ConvertOptions options;
    bool json = false;
    std::string sign = "auto";
    bool unsignedField = false;
    std::string codec = "float";
    vdb::NanoOptions nano;
    FrameFlags frameFlags;
};

/// Declare the options of `adf convert` on @p app, each bound to its field of @p a.
void addConvertOptions(CLI::App& app, ConvertArgs& a) {
    vdb::ConvertOptions& options = a.options;
    options.build.maxDepth = 0;
    app.add_option("IN", a.in, "input .vdb or .nvdb level set, or mesh")->required();
    app.add_option("OUT", a.out,
                   "output .adf file (or .vdb for a mesh's level set, .nvdb for a .vdb's)")
        ->required();
    app.add_option("--grid", a.grid,
                   "grid to read from a .vdb or .nvdb (default: its only level set)");
    app.add_option("--mode", a.mode, "complete or superficial")->capture_default_str();
    app.add_option("--max-error", options.build.maxError,
                   "absolute error bound, world units (default: half a source voxel)");
    app.add_option("--relative", options.build.relative,
                   "superficial: relative discard rule (paper: 0.1)")
        ->capture_default_str();
    app.add_option("--max-depth", options.build.maxDepth,
                   "levels below the root (default: the finest cell is one source voxel)");
    app.add_option("--isovalue", options.build.isovalue,
                   "iso-surface refined by a superficial ADF, world units")
        ->capture_default_str();
    app.add_option(
           "--resolution", options.mesh.resolution,
           "meshes: voxels along the longest side of the bounding box (the domain "
           "is a power of two of voxels: 244 fits a 256^3 cube, 256 needs 512^3; up to 4096)")
        ->capture_default_str();
    app.add_option("--voxel-size", options.mesh.voxelSize,
                   "meshes: voxel size in world units (overrides --resolution)");
    app.add_option("--extend", a.extend,
                   "band extension: fast-sweeping, exact (slower, exact distances to the zero "
                   "iso-surface) or none (refuses a domain beyond the band)")
        ->capture_default_str();
    app.add_option("--sweeps", options.extend.sweeps, "fast-sweeping: iterations")
        ->capture_default_str();
    app.add_option("--far-spacing", options.extend.farSpacing,
                   "fast-sweeping: voxels between far-field nodes, a power of two (1 sweeps "
                   "every voxel; 0 = automatic: at least 2, at most 128 nodes along the cube)")
        ->capture_default_str();
    auto* signOpt =
        app.add_option("--sign", a.sign,
                       "meshes: how inside is told from outside: winding (generalised winding "
                       "numbers: open meshes, holes, soups), flood (OpenVDB's flood fill: closed "
                       "meshes only) or auto (winding unless the mesh is closed)")
            ->capture_default_str();
    app.add_flag("--unsigned", a.unsignedField,
                 "meshes: the unsigned distance, for surfaces with no inside; drawn at a positive "
                 "isovalue, a shell (--isovalue, default one voxel)")
        ->excludes(signOpt);
    app.add_flag("--crack-free,!--no-crack-free", options.build.crackFree,
                 "constrain T-junctions so the distance is continuous across every face; "
                 "--no-crack-free: the paper's reconstruction, which jumps by up to the bound "
                 "where cells of different sizes meet")
        ->capture_default_str();
    addVoxelBitsOption(app, options.build.voxelBits);
    addNormalSourceOption(app, options.pack.normals);
    app.add_option("--codec", a.codec, ".nvdb outputs: float, fp16, fp8, fp4 or fpn")
        ->capture_default_str();
    app.add_option("--tolerance", a.nano.tolerance,
                   ".nvdb outputs with fpn: largest error of a stored value, world units "
                   "(default: a quarter voxel)");
    app.add_flag("--json", a.json, "print the statistics as JSON (single files)");
    addFrameFlags(app, a.frameFlags);
}

/// Turn the parsed names (--mode, --grid, --codec, --sign, --extend) into a.options and a.nano.
/// @throw UsageError on a bad mode or extension method; InputError on a bad sign, or a sign given
///        for an input that is no mesh
void resolveConvertOptions(const CLI::App& app, ConvertArgs& a) {
    vdb::ConvertOptions& options = a.options;
    if (a.mode != "complete" && a.mode != "superficial")
        throw UsageError("--mode must be complete or superficial, got '" + a.mode + "'");
    options.build.mode = a.mode == "complete" ? Mode::Complete : Mode::Superficial;
    options.gridName = a.grid;
    parseNanoFlags(a.codec, a.out, a.nano);
    try {
        options.mesh.sign = a.unsignedField ? vdb::MeshSign::Unsigned : vdb::parseMeshSign(a.sign);
    } catch (const InputError& e) {
        throw InputError(std::string("--sign: ") + e.what());
    }
    if ((app.count("--sign") || a.unsignedField) && !isMeshPath(a.in))
        throw InputError("--sign and --unsigned are for mesh inputs, not " + a.in);
    try {
        options.extend.method = vdb::parseExtendMethod(a.extend);
    } catch (const InputError& e) {
        throw UsageError(std::string("--extend: ") + e.what());
    }
}

/// Print what one file's conversion made: the ADF's statistics (text or JSON), how its input was
/// signed and extended, and where it went.
void printConversion(const Converted& c, const std::string& out, bool json) {
    if (!c.result) {
        std::cout << "wrote        " << out << " " << c.detail << '\n';
        return;
    }
    if (json) {
        std::cout << infoJson(c.result->adf);
        return;
    }
    std::cout << infoText(c.result->adf);
    const vdb::MeshReport& mesh = c.result->mesh;
    if (mesh.isMesh)
        std::cout << "sign         " << vdb::meshSignName(mesh.sign) << " ("
                  << (mesh.isClosed() ? "closed mesh" : "mesh not closed") << ": "
                  << mesh.boundaryEdges << " boundary edges, " << mesh.nonManifoldEdges
                  << " non-manifold edges)\n";
    std::cout << "extension    " << vdb::extendMethodName(c.result->method) << " in "
              << c.result->adf.timings.extend << " s (load " << c.result->loadSeconds << " s)\n";
    std::cout << "wrote        " << out << "\n";
}

} // namespace

int runConvert(const std::vector<std::string>& args) {
    CLI::App app{"Convert a VDB level set (.vdb), a NanoVDB level set (.nvdb: float, double, Fp4, "
                 "Fp8, Fp16 or FpN values, checksum and structure verified) or a mesh (.off "
                 ".obj .stl .ply; open ones signed by winding numbers, see --sign) into an ADF "
                 "(OUT ending in .adf). Narrow bands are extended over "
                 "the whole domain first (--extend), so the ADF is never built from clamped "
                 "values. With a mesh and an OUT ending in .vdb, write the mesh's narrow-band "
                 "level set instead; with a .vdb and an OUT ending in .nvdb, write the level set "
                 "as NanoVDB (--codec; fpn's default tolerance is a quarter voxel). IN and OUT "
                 "may be frame "
                 "patterns (fluid.####.vdb, fluid.%04d.vdb, fluid.$F4.vdb; quote them): every "
                 "frame is converted, several at once (see --frames, --force, --jobs).",
                 "adf convert"};
    ConvertArgs a;
    addConvertOptions(app, a);
    if (const int code = parse(app, args); code >= 0) return code;
    resolveConvertOptions(app, a);
    if (isFrameSequence(a.in, a.out)) {
        checkOutputFormat(a.out); // refused once, not once a frame
        if (a.json) throw UsageError("--json prints one file's statistics, not a sequence's");
        return runFrameSequence(
            {"convert"}, a.in, a.out, a.frameFlags,
            [&](const std::string& frameIn, const std::string& frameOut) {
                return convertOne(frameIn, frameOut, a.options, a.nano, {}).outcome;
            });
    }

    const Converted c = convertOne(a.in, a.out, a.options, a.nano, terminalProgress("convert"));
    endProgress();
    for (const auto& w : c.outcome.warnings) std::cerr << "adf convert: warning: " << w << '\n';
    printConversion(c, a.out, a.json);
    return kOk;
}

} // namespace adf::cli
