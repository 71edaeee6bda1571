#pragma once

// Frame sequences for every `adf` subcommand that turns one file into another: the flags
// (--frames, --force, --jobs) and the runner that expands the patterns (adf/io/frame_sequence.h),
// skips frames already up to date, runs the others in parallel, reports each failure on one line
// and returns the exit code of the whole sequence. A subcommand uses it in two lines:
//
//     addFrameFlags(app, frameFlags);                        // with its other options
//     if (isFrameSequence(in, out))                          // after parsing
//         return runFrameSequence({"convert"}, in, out, frameFlags, convertOneFrame);

#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace adf::cli {

/// The flags of a frame sequence.
struct FrameFlags {
    std::string frames; ///< --frames: a range (parseFrameRange); empty = every input file found
    bool force = false; ///< --force: redo frames whose output is up to date
    int jobs = 0;       ///< --jobs: frames at once; 0 = chooseFrameJobs
};

/// Add --frames (unless @p withFrames is false: `adf render` gives it another meaning too),
/// --force and --jobs to @p app.
void addFrameFlags(CLI::App& app, FrameFlags& flags, bool withFrames = true);

/// True if @p input or @p output holds a frame token (and @p input is not an existing file of that
/// name): the command is to run over a sequence.
/// @throw InputError on a malformed pattern (two tokens, a token in a folder name, %5d)
[[nodiscard]] bool isFrameSequence(const std::string& input, const std::string& output);

/// What one frame's work says: a short summary for its line on stdout ("wrote x.0001.adf (…)"),
/// and warnings, each printed on a line of its own on stderr.
struct FrameOutcome {
    std::string summary;
    std::vector<std::string> warnings;
};

/// One frame's work: read @p input, write @p output (atomically), or throw as the single-file
/// command would. It runs on a worker thread, inside a TBB arena limited to the frame's share of
/// the cores; it must not print (the runner does, one line per frame).
using FrameJob = std::function<FrameOutcome(const std::string& input, const std::string& output)>;

/// How a subcommand's frames are run.
struct FrameRun {
    std::string command; ///< "convert": names the messages and the progress line
    /// Rough peak memory of one frame per byte of its input file, for the default --jobs
    /// (chooseFrameJobs). A conversion's peak memory is a few times its level set in memory
    /// (docs/BENCHMARKS.md section 6), and compressed VDB files are smaller than the grids they
    /// hold: 8.
    double bytesPerInputByte = 8.0;
    int maxJobs = 0; ///< 0: none; 1 for work bound to the calling thread (an OpenGL context)
};

/// Run @p job over the frames of @p inputPattern -> @p outputPattern (planFrames): frames up to
/// date are skipped unless --force, the others run --jobs at a time; a failed frame prints one line
/// ("adf convert: error: frame 17: …") and the others go on. Progress counts frames on a terminal.
/// The output's folder is made if missing. Returns 0 if every frame succeeded or was up to date,
/// else the worst failure's code: 3 if any frame failed internally, else 2 (bad input).
/// @throw InputError / IoError / UsageError before any frame runs (bad patterns or --frames)
int runFrameSequence(const FrameRun& run, const std::string& inputPattern,
                     const std::string& outputPattern, const FrameFlags& flags,
                     const FrameJob& job);

} // namespace adf::cli
