#pragma once

/// @file frame_sequence.h
/// @brief Frame sequences on disk: paths with a frame token, frame ranges, and the plan of which
/// input frame becomes which output file. Used by every `adf` command that converts files (convert,
/// export, render) and by Python (adf.frame_sequence, adf.distributed), so they agree on what a
/// pattern means.
///
/// A frame token is one of the ways Houdini and Nuke users write a frame number in a file name:
/// - `####`: the frame padded with zeros to as many digits as there are `#` (`#` alone: no
///   padding);
/// - `%04d`, `%d`: printf's (only `%d` and `%0Nd`; `%%` is a literal percent sign);
/// - `$F4`, `$F`, `${F4}`, `${F}`: Houdini's (`$F` alone: no padding).
/// A frame wider than the padding is written in full (12345 for `####`), never cut. Frames are
/// whole numbers from 0 to 999999999. A path holds at most one token, in its file name.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace adf {

/// @brief A path with one frame token, as the user wrote it.
class FramePattern {
public:
    /// @brief The pattern of @p path, or nothing if @p path holds no frame token.
    /// @throw InputError if it holds two tokens, a token in a folder name, or a printf conversion
    ///        other than %d and %0Nd (the message names the path and the token)
    [[nodiscard]] static std::optional<FramePattern> parse(const std::string& path);

    /// @brief The path of @p frame (the token replaced by the frame number, padded).
    [[nodiscard]] std::string path(std::int64_t frame) const;
    /// @brief The frame whose path() is the file name @p name (no folder), if any: the digits must
    /// be exactly what path() writes (no extra leading zeros).
    [[nodiscard]] std::optional<std::int64_t> match(const std::string& name) const;
    /// @brief Frames whose path() names an existing file, in increasing order (a listing of the
    /// pattern's folder: the glob of the pattern).
    /// @throw IoError if the folder cannot be listed
    [[nodiscard]] std::vector<std::int64_t> existingFrames() const;

    /// @brief True if both name the same file for every frame (`a.####.vdb`, `a.%04d.vdb`).
    [[nodiscard]] bool operator==(const FramePattern& other) const;

    [[nodiscard]] const std::string& text() const { return mText; }   ///< as given
    [[nodiscard]] int padding() const { return mPadding; }            ///< 0 or 1: none
    [[nodiscard]] const std::string& token() const { return mToken; } ///< "####", "%04d", "$F4"

private:
    std::string mText, mFolder, mPrefix, mSuffix, mToken; // mPrefix / mSuffix: in the file name
    int mPadding = 0;
};

/// @brief True if @p path holds a frame token (see FramePattern) and is not itself an existing
/// file: a file really named `take#2.vdb` is that file, not a pattern.
/// @throw InputError as FramePattern::parse
[[nodiscard]] bool isFramePattern(const std::string& path);

/// @brief The frames of a range such as `1-240`, `1-240x2` (every second frame), `7` or a comma
/// list of those (`1-10,20,30-40x5`), increasing and without repeats.
/// @throw InputError (naming @p spec) on anything else, a descending range, a step < 1, or more
///        than 1,000,000 frames
[[nodiscard]] std::vector<std::int64_t> parseFrameRange(const std::string& spec);

/// @brief True if @p output exists and its input is not newer (make's rule): a frame to skip.
[[nodiscard]] bool isUpToDate(const std::string& input, const std::string& output);

/// @brief One frame of a plan: its number, input file, output file (empty when the plan has no
/// output pattern), and whether the output is already up to date (isUpToDate).
struct PlannedFrame {
    std::int64_t frame = 0;
    std::string input;
    std::string output;
    bool upToDate = false;
};

/// @brief Which input frame becomes which output file.
/// @param inputPattern   a path with a frame token
/// @param outputPattern  a path with a frame token, or empty for a plan of inputs only
/// @param frames         the frames to take (parseFrameRange); none = every frame whose input
///                       exists (FramePattern::existingFrames). A frame given whose input does not
///                       exist stays in the plan: working on it fails, for that frame only.
/// @throw InputError if the input pattern has no token, the output pattern has none, the two are
///        the same pattern, an output would be one of the inputs (never overwritten), or no input
///        file matches (without @p frames); IoError if the input folder cannot be listed
[[nodiscard]] std::vector<PlannedFrame>
planFrames(const std::string& inputPattern, const std::string& outputPattern,
           const std::optional<std::vector<std::int64_t>>& frames = std::nullopt);

/// @brief Frames to work on at once when the user does not say: as many as there are @p cores and
/// @p frames, but no more than fit in 80% of @p availableBytes (0 = unknown: no limit) at
/// 256 MiB + @p bytesPerInputByte x @p largestInputBytes each; at least 1. Each frame then gets
/// cores / jobs threads. Frames are independent, so running them side by side scales better than
/// one frame's parallel loops; memory is what limits it (a conversion at thousands of voxels
/// peaks at gigabytes, docs/BENCHMARKS.md section 6).
[[nodiscard]] int chooseFrameJobs(int cores, std::size_t frames, double largestInputBytes,
                                  double bytesPerInputByte, double availableBytes);

} // namespace adf
