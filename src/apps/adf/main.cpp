// adf: the command-line program. Each subcommand lives in cmd_<name>.cpp; this file dispatches
// and turns every exception into one clear line on stderr and an exit code (1 usage, 2 bad input,
// 3 internal).

#include "cli.h"

#include <adf/core/error.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <unistd.h>
#include <vector>

namespace adf::cli {

namespace {
bool gProgressDrawn = false;
}

ProgressFn terminalProgress(const std::string& command) {
    if (!isatty(STDERR_FILENO)) return {};
    return [command](const char* stage, double fraction) {
        std::fprintf(stderr, "\r\033[Kadf %s: %s %3d%%", command.c_str(), stage,
                     int(fraction * 100.0 + 0.5));
        std::fflush(stderr);
        gProgressDrawn = true;
    };
}

void endProgress() {
    if (gProgressDrawn) std::fputs("\r\033[K", stderr);
    gProgressDrawn = false;
}

} // namespace adf::cli

namespace {

void printUsage(std::FILE* out) {
    std::fputs("usage: adf <command> [options]\n\ncommands:\n", out);
    for (const auto& c : adf::cli::commands()) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
    std::fputs("\nRun 'adf <command> --help' for a command's options.\n", out);
}

} // namespace

int main(int argc, char** argv) {
    using namespace adf::cli;
    if (argc < 2) {
        printUsage(stderr);
        return kUsage;
    }
    const std::string name = argv[1];
    if (name == "--help" || name == "-h" || name == "help") {
        printUsage(stdout);
        return kOk;
    }
    const Command* command = nullptr;
    for (const auto& c : commands())
        if (name == c.name) command = &c;
    if (!command) {
        std::fprintf(stderr, "adf: error: unknown command '%s'\n", name.c_str());
        printUsage(stderr);
        return kUsage;
    }
    const std::vector<std::string> args(argv + 2, argv + argc);
    const std::string prefix = "adf " + name + ": error: ";
    try {
        return command->run(args);
    } catch (const UsageError& e) {
        endProgress();
        std::cerr << prefix << e.what() << "\n(see 'adf " << name << " --help')\n";
        return kUsage;
    } catch (const std::invalid_argument& e) { // adf::InputError
        endProgress();
        std::cerr << prefix << e.what() << '\n';
        return kBadInput;
    } catch (const adf::FormatError& e) {
        endProgress();
        std::cerr << prefix << e.what() << '\n';
        return kBadInput;
    } catch (const adf::IoError& e) {
        endProgress();
        std::cerr << prefix << e.what() << '\n';
        return kBadInput;
    } catch (const std::bad_alloc&) {
        endProgress();
        std::cerr << prefix << "out of memory\n";
        return kInternal;
    } catch (const std::exception& e) {
        endProgress();
        std::cerr << prefix << "internal error: " << e.what() << '\n';
        return kInternal;
    }
}
