#include "cli.h"

#include <CLI/CLI.hpp>

#include <algorithm>

namespace adf::cli {

int parse(CLI::App& app, const std::vector<std::string>& args) {
    std::vector<std::string> reversed(args.rbegin(), args.rend()); // CLI11 takes them reversed
    try {
        app.parse(reversed);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return kUsage;
    }
    return -1;
}

void addVoxelBitsOption(CLI::App& app, int& voxelBits) {
    app.add_option("--voxel-bits", voxelBits,
                   "bits of a stored distance: 16 = the fewest of 16 and 32 (float) with which "
                   "every cell still meets the bound; 8 (or 0) = the fewest of 8, 16 and 32, "
                   "smaller but with more cells and a longer build; 32 = floats")
        ->capture_default_str();
}

void addNormalSourceOption(CLI::App& app, NormalSource& normals) {
    app.add_option_function<std::string>(
           "--normals",
           [&normals](const std::string& name) {
               try {
                   normals = parseNormalSource(name, "--normals");
               } catch (const std::invalid_argument& e) {
                   throw CLI::ValidationError(e.what());
               }
           },
           "stored: a normal texture of the source's smooth normals (2 bytes a texel); field: "
           "none, a distance-only ADF shaded from its voxels (smaller)")
        ->default_str(normalSourceName(normals));
}

} // namespace adf::cli
