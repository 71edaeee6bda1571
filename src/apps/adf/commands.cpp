// The table of adf subcommands. A new subcommand: write cmd_<name>.cpp defining
// `int run<Name>(const std::vector<std::string>&)`, declare it here and add one row.

#include "cli.h"

namespace adf::cli {

int runBuild(const std::vector<std::string>& args);
int runInfo(const std::vector<std::string>& args);

const std::vector<Command>& commands() {
    static const std::vector<Command> table = {
        {"build", "build an ADF of an analytic shape (sphere, box, torus, plate, capsule)", runBuild},
        {"info", "print what an .adf file holds: cells per level, bytes, bound, timings", runInfo},
    };
    return table;
}

} // namespace adf::cli
