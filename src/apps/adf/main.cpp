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

Failure describeException(const std::exception_ptr& error) {
    try {
        std::rethrow_exception(error);
    } catch (const UsageError& e) {
        return {kUsage, e.what()};
    } catch (const std::invalid_argument& e) { // adf::InputError
        return {kBadInput, e.what()};
    } catch (const adf::FormatError& e) {
        return {kBadInput, e.what()};
    } catch (const adf::IoError& e) {
        return {kBadInput, e.what()};
    } catch (const std::bad_alloc&) {
        return {kInternal, "out of memory"};
    } catch (const std::exception& e) {
        return {kInternal, std::string("internal error: ") + e.what()};
    } catch (...) {
        return {kInternal, "internal error: an unknown exception"};
    }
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
    } catch (...) {
        endProgress();
        const Failure f = describeException(std::current_exception());
        std::cerr << prefix << f.message << '\n';
        if (f.code == kUsage) std::cerr << "(see 'adf " << name << " --help')\n";
        return f.code;
    }
}
