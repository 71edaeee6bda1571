// Frame patterns, ranges and plans (frame_sequence.h). A pattern is split once into folder, the
// file name's prefix and suffix around the token, and the padding; formatting and matching are
// then the two directions of one rule: `digits == path-of(number(digits))`, so every file the glob
// finds is the one path() writes for its frame, and no two files map to one frame.

#include <adf/io/frame_sequence.h>

#include <adf/core/error.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <set>
#include <sys/stat.h>
#include <system_error>

namespace adf {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kMaxFrame = 999999999;
constexpr std::size_t kMaxFrames = 1000000;

bool isDigit(char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
}
bool isAlnum(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}

/// A token found in a path: where it starts, how long it is, and its padding.
struct Token {
    std::size_t begin = 0, size = 0;
    int padding = 0;
};

/// The padding written after a token (`$F4`, `%04d`), at most 2 digits; -1 if more.
int paddingOf(const std::string& digits) {
    if (digits.empty()) return 0;
    if (digits.size() > 2) return -1;
    return std::stoi(digits);
}

/// Every frame token of @p path, in order; printf conversions other than %d / %0Nd are refused.
std::vector<Token> findTokens(const std::string& path) {
    std::vector<Token> tokens;
    for (std::size_t i = 0; i < path.size();) {
        const char c = path[i];
        if (c == '#') {
            std::size_t j = i;
            while (j < path.size() && path[j] == '#') ++j;
            tokens.push_back({i, j - i, int(j - i)});
            i = j;
        } else if (c == '%') {
            if (i + 1 < path.size() && path[i + 1] == '%') { // printf's literal percent sign
                i += 2;
                continue;
            }
            std::size_t j = i + 1;
            while (j < path.size() && isDigit(path[j])) ++j;
            if (j >= path.size() || path[j] != 'd') { // not a conversion: a literal '%'
                ++i;
                continue;
            }
            const std::string digits = path.substr(i + 1, j - i - 1);
            const int padding = digits.empty() ? 0 : paddingOf(digits.substr(1));
            if ((!digits.empty() && (digits.size() < 2 || digits[0] != '0')) || padding < 0)
                throw InputError("frame pattern '" + path + "': '" + path.substr(i, j + 1 - i) +
                                 "' pads with spaces or is too wide; write %d or %04d");
            tokens.push_back({i, j + 1 - i, padding});
            i = j + 1;
        } else if (c == '$' && i + 1 < path.size() &&
                   (path[i + 1] == 'F' ||
                    (path[i + 1] == '{' && i + 2 < path.size() && path[i + 2] == 'F'))) {
            const bool braced = path[i + 1] == '{';
            std::size_t j = i + (braced ? 3 : 2);
            const std::size_t digitsBegin = j;
            while (j < path.size() && isDigit(path[j])) ++j;
            const std::string digits = path.substr(digitsBegin, j - digitsBegin);
            if (braced ? (j < path.size() && path[j] == '}')
                       : (j >= path.size() || !isAlnum(path[j]))) {
                const int padding = paddingOf(digits);
                if (padding < 0)
                    throw InputError("frame pattern '" + path + "': padding of '" +
                                     path.substr(i, j - i) + "' is over 99 digits");
                if (braced) ++j;
                tokens.push_back({i, j - i, padding});
                i = j;
            } else {
                ++i; // $FF, $FPS...: another variable, left as written
            }
        } else {
            ++i;
        }
    }
    return tokens;
}

std::string folderOf(const std::string& path) {
    const std::size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string frameDigits(std::int64_t frame, int padding) {
    std::string digits = std::to_string(frame);
    if (int(digits.size()) < padding) digits.insert(0, std::size_t(padding) - digits.size(), '0');
    return digits;
}

/// A key identifying the file @p path names, for the overwrite check: its device and inode when it
/// exists (links and hard links included), else its absolute path with links resolved.
std::string fileKey(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0)
        return std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(fs::absolute(path, ec), ec);
    return ec ? fs::path(path).lexically_normal().string() : canonical.string();
}

} // namespace

std::optional<FramePattern> FramePattern::parse(const std::string& path) {
    const std::vector<Token> tokens = findTokens(path);
    if (tokens.empty()) return std::nullopt;
    if (tokens.size() > 1)
        throw InputError("frame pattern '" + path + "' holds " + std::to_string(tokens.size()) +
                         " frame tokens ('" + path.substr(tokens[0].begin, tokens[0].size) +
                         "', '" + path.substr(tokens[1].begin, tokens[1].size) +
                         "'); write one, in the file name");
    const Token& t = tokens.front();
    FramePattern p;
    p.mText = path;
    p.mFolder = folderOf(path);
    if (t.begin < p.mFolder.size())
        throw InputError("frame pattern '" + path + "': the frame token '" +
                         path.substr(t.begin, t.size) +
                         "' is in a folder name; put it in the file name");
    p.mPrefix = path.substr(p.mFolder.size(), t.begin - p.mFolder.size());
    p.mSuffix = path.substr(t.begin + t.size);
    p.mToken = path.substr(t.begin, t.size);
    p.mPadding = t.padding;
    // In a printf pattern, %% is a literal percent sign.
    if (p.mToken[0] == '%')
        for (std::string* part : {&p.mFolder, &p.mPrefix, &p.mSuffix})
            for (std::size_t i = part->find("%%"); i != std::string::npos;
                 i = part->find("%%", i + 1))
                part->erase(i, 1);
    return p;
}

bool FramePattern::operator==(const FramePattern& other) const {
    return mFolder == other.mFolder && mPrefix == other.mPrefix && mSuffix == other.mSuffix &&
           std::max(mPadding, 1) == std::max(other.mPadding, 1);
}

std::string FramePattern::path(std::int64_t frame) const {
    return mFolder + mPrefix + frameDigits(frame, mPadding) + mSuffix;
}

std::optional<std::int64_t> FramePattern::match(const std::string& name) const {
    if (name.size() <= mPrefix.size() + mSuffix.size()) return std::nullopt;
    if (name.compare(0, mPrefix.size(), mPrefix) != 0) return std::nullopt;
    if (name.compare(name.size() - mSuffix.size(), mSuffix.size(), mSuffix) != 0)
        return std::nullopt;
    const std::string digits =
        name.substr(mPrefix.size(), name.size() - mPrefix.size() - mSuffix.size());
    if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), isDigit))
        return std::nullopt;
    const std::int64_t frame = std::stoll(digits);
    if (frameDigits(frame, mPadding) != digits) return std::nullopt;
    return frame;
}

std::vector<std::int64_t> FramePattern::existingFrames() const {
    const fs::path folder = mFolder.empty() ? fs::path(".") : fs::path(mFolder);
    std::error_code ec;
    fs::directory_iterator it(folder, ec);
    if (ec)
        throw IoError("frame pattern '" + mText + "': cannot list the folder '" + folder.string() +
                      "': " + ec.message());
    std::vector<std::int64_t> frames;
    for (; it != fs::directory_iterator(); it.increment(ec)) {
        if (ec)
            throw IoError("frame pattern '" + mText + "': listing '" + folder.string() +
                          "' failed: " + ec.message());
        std::error_code typeError;
        if (!it->is_regular_file(typeError)) continue; // follows links, as opening the file would
        if (const auto frame = match(it->path().filename().string())) frames.push_back(*frame);
    }
    std::sort(frames.begin(), frames.end());
    return frames;
}

bool isFramePattern(const std::string& path) {
    if (!FramePattern::parse(path)) return false;
    std::error_code ec;
    return !fs::is_regular_file(path, ec);
}

std::vector<std::int64_t> parseFrameRange(const std::string& spec) {
    const auto bad = [&](const std::string& why) {
        return InputError("frame range '" + spec + "': " + why +
                          "; expected frames such as 1-240, 1-240x2 or 1,5,10-20");
    };
    const auto number = [&](const std::string& text) {
        if (text.empty() || text.size() > 9 || !std::all_of(text.begin(), text.end(), isDigit))
            throw bad("'" + text + "' is not a frame number from 0 to " +
                      std::to_string(kMaxFrame));
        return std::stoll(text);
    };
    std::set<std::int64_t> frames;
    std::size_t begin = 0;
    while (true) {
        const std::size_t comma = spec.find(',', begin);
        const std::string part =
            spec.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
        const std::size_t dash = part.find('-');
        const std::size_t x = part.find('x', dash == std::string::npos ? 0 : dash);
        std::int64_t first = 0, last = 0, step = 1;
        if (dash == std::string::npos) {
            if (x != std::string::npos) throw bad("a step (x) needs a range such as 1-240x2");
            first = last = number(part);
        } else {
            first = number(part.substr(0, dash));
            last = number(
                part.substr(dash + 1, x == std::string::npos ? std::string::npos : x - dash - 1));
            if (x != std::string::npos) step = number(part.substr(x + 1));
            if (last < first) throw bad("'" + part + "' goes down");
            if (step < 1) throw bad("the step of '" + part + "' is below 1");
        }
        if (std::size_t((last - first) / step) + frames.size() >= kMaxFrames)
            throw bad("more than " + std::to_string(kMaxFrames) + " frames");
        for (std::int64_t f = first; f <= last; f += step) frames.insert(f);
        if (comma == std::string::npos) break;
        begin = comma + 1;
    }
    return {frames.begin(), frames.end()};
}

bool isUpToDate(const std::string& input, const std::string& output) {
    std::error_code ec;
    const auto out = fs::last_write_time(output, ec);
    if (ec) return false;
    const auto in = fs::last_write_time(input, ec);
    return !ec && in <= out;
}

std::vector<PlannedFrame> planFrames(const std::string& inputPattern,
                                     const std::string& outputPattern,
                                     const std::optional<std::vector<std::int64_t>>& frames) {
    const std::optional<FramePattern> in = FramePattern::parse(inputPattern);
    if (!in)
        throw InputError("'" + inputPattern +
                         "' holds no frame token (####, %04d or $F4) to make a sequence of");
    std::optional<FramePattern> out;
    if (!outputPattern.empty()) {
        out = FramePattern::parse(outputPattern);
        if (!out)
            throw InputError("the output '" + outputPattern +
                             "' holds no frame token, but the input '" + inputPattern +
                             "' is a sequence: every frame would overwrite the same file; write "
                             "the frame into the output too (####, %04d or $F4)");
        if (*in == *out)
            throw InputError("the output pattern '" + outputPattern + "' names the input files '" +
                             inputPattern + "'; refusing to overwrite them");
    }
    std::vector<std::int64_t> list = frames ? *frames : in->existingFrames();
    if (list.empty())
        throw InputError(frames ? "frame pattern '" + inputPattern + "': no frames given"
                                : "no file matches the frame pattern '" + inputPattern + "'");
    std::set<std::string> inputs;
    std::vector<PlannedFrame> plan;
    plan.reserve(list.size());
    for (const std::int64_t f : list) {
        if (f < 0 || f > kMaxFrame)
            throw InputError("frame " + std::to_string(f) + " is outside 0.." +
                             std::to_string(kMaxFrame));
        PlannedFrame p;
        p.frame = f;
        p.input = in->path(f);
        if (out) p.output = out->path(f);
        inputs.insert(fileKey(p.input));
        plan.push_back(std::move(p));
    }
    for (PlannedFrame& p : plan) {
        if (p.output.empty()) continue;
        if (inputs.count(fileKey(p.output)))
            throw InputError("frame " + std::to_string(p.frame) + ": the output '" + p.output +
                             "' is one of the input files; refusing to overwrite it");
        p.upToDate = isUpToDate(p.input, p.output);
    }
    return plan;
}

int chooseFrameJobs(int cores, std::size_t frames, double largestInputBytes,
                    double bytesPerInputByte, double availableBytes) {
    double jobs = double(
        std::min<std::size_t>(std::size_t(std::max(cores, 1)), std::max<std::size_t>(frames, 1)));
    if (availableBytes > 0.0) {
        const double perFrame = 256.0 * 1024 * 1024 + bytesPerInputByte * largestInputBytes;
        jobs = std::min(jobs, std::floor(0.8 * availableBytes / perFrame));
    }
    return std::max(1, int(jobs));
}

} // namespace adf
