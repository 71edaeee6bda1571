// adf build: an ADF of an analytic shape, the demo that needs no input file.

#include "cli.h"

#include <adf/adf.h>
#include <adf/io/file_extension.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>

namespace adf::cli {

int runBuild(const std::vector<std::string>& args) {
    CLI::App app{"Build an ADF of an analytic shape and print its statistics.", "adf build"};
    std::string shape = "torus", out, mode = "superficial";
    BuildOptions options;
    options.maxDepth = 8;
    double maxError = 0.0;
    bool json = false;
    app.add_option("shape", shape, "sphere, box, torus, plate or capsule")->capture_default_str();
    app.add_option("-o,--output", out, "write the ADF to this .adf file");
    app.add_option("--mode", mode, "complete or superficial")->capture_default_str();
    app.add_option("--max-error", maxError, "absolute error bound, world units (0: side/1000)");
    app.add_option("--relative", options.relative, "superficial: relative discard rule")
        ->capture_default_str();
    app.add_option("--max-depth", options.maxDepth, "levels below the root")->capture_default_str();
    app.add_option("--isovalue", options.isovalue, "iso-surface refined by a superficial ADF");
    app.add_option("--samples", options.samplesPerAxis, "check points per cell side (odd)")
        ->capture_default_str();
    app.add_flag("--crack-free,!--no-crack-free", options.crackFree,
                 "constrain T-junctions so the distance is continuous across every face; "
                 "--no-crack-free: the paper's reconstruction, which jumps by up to the bound "
                 "where cells of different sizes meet")
        ->capture_default_str();
    addVoxelBitsOption(app, options.voxelBits);
    PackOptions pack;
    addNormalSourceOption(app, pack.normals);
    app.add_flag("--json", json, "print the statistics as JSON");
    if (const int code = parse(app, args); code >= 0) return code;
    if (mode != "complete" && mode != "superficial")
        throw UsageError("--mode must be complete or superficial, got '" + mode + "'");
    options.mode = mode == "complete" ? Mode::Complete : Mode::Superficial;
    options.maxError = maxError;
    if (!out.empty()) {
        if (lowerExtension(out) != ".adf")
            throw InputError("unknown output format '" +
                             std::filesystem::path(out).extension().string() + "' of " + out +
                             "; expected .adf");
    }

    const auto field = makeShape(shape);
    Adf adf = buildAdf(*field, options, terminalProgress("build"), pack);
    endProgress();
    if (!out.empty()) saveAdf(adf, out);
    std::cout << (json ? infoJson(adf) : infoText(adf));
    if (!out.empty() && !json) std::cout << "wrote        " << out << "\n";
    return kOk;
}

} // namespace adf::cli
