#pragma once

#include <string>

namespace adf {

/// @brief An output file that appears complete or not at all: write to tempPath(), then commit()
/// renames it onto the final path. Destroyed uncommitted, it removes the temporary file. The
/// temporary is "<path>.tmp-<pid>-<n>" in the same folder; a writer killed before it could remove
/// its own leaves it behind, and the next AtomicFile of the same path removes those whose pid
/// names no process.
/// @throw InputError (constructor) if @p path names an existing folder
class AtomicFile {
public:
    explicit AtomicFile(std::string path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    [[nodiscard]] const std::string& tempPath() const { return mTemp; }
    [[nodiscard]] const std::string& path() const { return mPath; }
    /// @throw IoError if the rename fails
    void commit();

private:
    std::string mPath;
    std::string mTemp;
    bool mCommitted = false;
};

/// @brief True if @p a and @p b name the same existing file (used to refuse overwriting an input).
[[nodiscard]] bool sameFile(const std::string& a, const std::string& b);

} // namespace adf
