// Frame sequences of the `adf` subcommands (frames.h). Frames are independent, so they run side by
// side: an outer TBB arena of `jobs` threads takes one frame each, and each frame runs in an inner
// arena of cores / jobs threads, so the cores are shared without oversubscription and at most
// `jobs` frames hold their memory at once. Failures are caught per frame and turned into the exit
// code main() would give them (describeException), so one bad frame costs only itself.

#include "frames.h"

#include "cli.h"

#include <adf/core/error.h>
#include <adf/core/memory.h>
#include <adf/core/threads.h>
#include <adf/io/frame_sequence.h>

#include <CLI/CLI.hpp>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>

namespace adf::cli {

namespace fs = std::filesystem;

void addFrameFlags(CLI::App& app, FrameFlags& flags, bool withFrames) {
    if (withFrames)
        app.add_option("--frames", flags.frames,
                       "frames of a sequence: 1-240, 1-240x2 (every second), 1,5,10-20 (default: "
                       "every input file the pattern matches)");
    app.add_flag("--force", flags.force,
                 "sequences: redo frames whose output exists and is not older than its input");
    app.add_option("--jobs", flags.jobs,
                   "sequences: frames at once (default: as many as cores and memory allow; each "
                   "gets cores / jobs threads)");
}

bool isFrameSequence(const std::string& input, const std::string& output) {
    return isFramePattern(input) || FramePattern::parse(output).has_value();
}

int runFrameSequence(const FrameRun& run, const std::string& inputPattern,
                     const std::string& outputPattern, const FrameFlags& flags,
                     const FrameJob& job) {
    std::optional<std::vector<std::int64_t>> frames;
    if (!flags.frames.empty()) frames = parseFrameRange(flags.frames);
    if (flags.jobs < 0) throw UsageError("--jobs must be >= 1 (or 0 for automatic)");
    const std::vector<PlannedFrame> plan = planFrames(inputPattern, outputPattern, frames);

    const fs::path folder = fs::path(plan.front().output).parent_path();
    std::error_code ec;
    if (!folder.empty() && !fs::is_directory(folder, ec)) {
        fs::create_directories(folder, ec);
        if (ec)
            throw IoError("cannot make the output folder '" + folder.string() +
                          "': " + ec.message());
    }

    std::vector<std::size_t> todo;
    double largest = 0.0;
    for (std::size_t i = 0; i < plan.size(); ++i) {
        if (plan[i].upToDate && !flags.force) continue;
        todo.push_back(i);
        std::error_code sizeError;
        const auto bytes = fs::file_size(plan[i].input, sizeError);
        if (!sizeError) largest = std::max(largest, double(bytes));
    }
    const int cores = defaultThreadCount();
    int jobs = flags.jobs > 0 ? flags.jobs
                              : chooseFrameJobs(cores, todo.size(), largest, run.bytesPerInputByte,
                                                double(availableMemoryBytes()));
    if (run.maxJobs > 0) jobs = std::min(jobs, run.maxJobs);
    jobs = std::max(1, std::min(jobs, int(std::min<std::size_t>(todo.size(), 4096))));
    const int threadsPerFrame = std::max(1, cores / jobs);

    const std::string prefix = "adf " + run.command + ": ";
    const ProgressFn progress = terminalProgress(run.command);
    std::mutex mutex; // guards the counters, stdout, stderr and the progress line
    std::size_t done = 0, written = 0, skipped = 0;
    std::vector<std::int64_t> failed;
    int worst = kOk;
    const auto report = [&](const PlannedFrame& p, const std::string& line,
                            const std::vector<std::string>& warnings, int code) {
        std::lock_guard<std::mutex> lock(mutex);
        endProgress();
        const std::string frame = "frame " + std::to_string(p.frame) + ": ";
        for (const auto& w : warnings)
            std::fprintf(stderr, "%swarning: %s%s\n", prefix.c_str(), frame.c_str(), w.c_str());
        if (code == kOk) {
            std::printf("%s%s\n", frame.c_str(), line.c_str());
            std::fflush(stdout);
        } else {
            std::fprintf(stderr, "%serror: %s%s\n", prefix.c_str(), frame.c_str(), line.c_str());
            failed.push_back(p.frame);
            worst = std::max(worst, code);
        }
        ++done;
        if (progress)
            progress(("frames " + std::to_string(done) + "/" + std::to_string(plan.size())).c_str(),
                     double(done) / double(plan.size()));
    };

    for (const PlannedFrame& p : plan)
        if (p.upToDate && !flags.force) {
            report(p, "skipped, " + p.output + " is up to date (--force to redo)", {}, kOk);
            ++skipped;
        }

    const auto runOne = [&](const PlannedFrame& p) {
        try {
            std::error_code existsError;
            if (!fs::exists(p.input, existsError))
                throw IoError("cannot open '" + p.input + "': no such file");
            const FrameOutcome outcome =
                withThreadLimit(threadsPerFrame, [&] { return job(p.input, p.output); });
            report(p, outcome.summary, outcome.warnings, kOk);
            std::lock_guard<std::mutex> lock(mutex);
            ++written;
        } catch (...) {
            const Failure f = describeException(std::current_exception());
            report(p, f.message, {}, f.code == kUsage ? kBadInput : f.code);
        }
    };
    if (jobs == 1) {
        for (const std::size_t i : todo) runOne(plan[i]); // on this thread (an OpenGL context)
    } else {
        tbb::task_arena frameArena(jobs);
        frameArena.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, todo.size(), 1),
                [&](const tbb::blocked_range<std::size_t>& r) {
                    for (std::size_t k = r.begin(); k != r.end(); ++k) runOne(plan[todo[k]]);
                },
                tbb::simple_partitioner());
        });
    }
    endProgress();

    std::sort(failed.begin(), failed.end());
    std::string summary = prefix + std::to_string(plan.size()) +
                          " frames: " + std::to_string(written) + " written, " +
                          std::to_string(skipped) + " up to date, " +
                          std::to_string(failed.size()) + " failed";
    for (std::size_t i = 0; i < failed.size() && i < 20; ++i)
        summary += (i ? ", " : " (") + std::to_string(failed[i]);
    if (!failed.empty()) summary += failed.size() > 20 ? ", ...)" : ")";
    std::printf("%s (%d at once, %d thread%s each)\n", summary.c_str(), jobs, threadsPerFrame,
                threadsPerFrame == 1 ? "" : "s");
    return worst;
}

} // namespace adf::cli
