// adf info: what an .adf file holds.

#include "cli.h"

#include <adf/adf.h>

#include <CLI/CLI.hpp>

#include <iostream>

namespace adf::cli {

int runInfo(const std::vector<std::string>& args) {
    CLI::App app{"Print what an .adf file holds: cells per level, bytes per part, texture "
                 "dimensions, replication ratio, the claimed error bound and where it holds, "
                 "build timings.",
                 "adf info"};
    std::string file;
    bool json = false;
    app.add_option("file", file, ".adf file")->required();
    app.add_flag("--json", json, "print one JSON object");
    if (const int code = parse(app, args); code >= 0) return code;
    const Adf adf = loadAdf(file);
    std::cout << (json ? infoJson(adf) : infoText(adf));
    return kOk;
}

} // namespace adf::cli
