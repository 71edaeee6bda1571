#pragma once

// Shared plumbing of the `adf` subcommands: exit codes, error reporting, terminal progress.

#include <adf/core/progress.h>
#include <adf/pack/pack.h>

#include <exception>
#include <string>
#include <vector>

namespace adf::cli {

/// Exit codes of every adf program.
enum Exit : int { kOk = 0, kUsage = 1, kBadInput = 2, kInternal = 3, kCheckFailed = 4 };

/// Thrown for bad command-line usage (unknown flag, missing argument): exit code 1.
struct UsageError : std::exception {
    explicit UsageError(std::string m) : message(std::move(m)) {}
    const char* what() const noexcept override { return message.c_str(); }
    std::string message;
};

/// A subcommand: name, one-line summary, and its entry point (args exclude the program and
/// subcommand names). It returns an exit code or throws; main() turns exceptions into messages.
struct Command {
    const char* name;
    const char* summary;
    int (*run)(const std::vector<std::string>& args);
};

/// Every subcommand, in the order `adf --help` lists them. Each lives in cmd_<name>.cpp.
const std::vector<Command>& commands();

/// What an exception means for the user: the exit code (1 UsageError, 2 InputError / FormatError
/// / IoError, 3 anything else) and the message to print after "adf <command>: error: ".
struct Failure {
    int code;
    std::string message;
};
/// @brief Classify @p error (the one main() and the frame runner catch); never throws.
[[nodiscard]] Failure describeException(const std::exception_ptr& error);

/// A progress line on stderr when stderr is a terminal; silent otherwise.
[[nodiscard]] ProgressFn terminalProgress(const std::string& command);
/// Ends the progress line (if one was drawn).
void endProgress();

} // namespace adf::cli

namespace CLI {
class App;
}

namespace adf::cli {

/// Parse @p args with @p app. Returns -1 to go on, or the exit code to return now (0 after
/// --help, 1 after a usage error, whose message was printed).
[[nodiscard]] int parse(CLI::App& app, const std::vector<std::string>& args);

/// Add `--voxel-bits` (BuildOptions::voxelBits) to @p app, the one spelling of every build command.
void addVoxelBitsOption(CLI::App& app, int& voxelBits);

/// Add `--normals stored|field` (PackOptions::normals) to @p app, the one spelling of every build
/// command; a name other than those is a usage error.
void addNormalSourceOption(CLI::App& app, NormalSource& normals);

} // namespace adf::cli
