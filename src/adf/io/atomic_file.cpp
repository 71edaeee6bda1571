#include <adf/io/atomic_file.h>

#include <adf/core/error.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>

namespace adf {

namespace {

std::atomic<unsigned> gCounter{0};

/// Temporary files are named "<output>.tmp-<pid>-<n>", <pid> the writer's.
const std::string kTempInfix = ".tmp-";

/// Removes the temporary files of @p path left by writers that were killed before they could
/// commit or remove them: those whose writer's pid names no process. (A pid reused since by an
/// unrelated process keeps its file until that process ends too.)
void removeStaleTemps(const std::string& path) {
    namespace fs = std::filesystem;
    const fs::path out(path);
    const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
    const std::string prefix = out.filename().string() + kTempInfix;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.compare(0, prefix.size(), prefix) != 0) continue;
        const std::string rest = name.substr(prefix.size()); // "<pid>-<n>"
        const std::size_t dash = rest.find('-');
        if (dash == 0 || dash == std::string::npos ||
            rest.find_first_not_of("0123456789-") != std::string::npos)
            continue;
        const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
        if (pid <= 0 || pid == long(::getpid())) continue;
        std::error_code ignored; // another writer may remove it first
        if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH) fs::remove(it->path(), ignored);
    }
}

} // namespace

AtomicFile::AtomicFile(std::string path) : mPath(std::move(path)) {
    if (mPath.empty()) throw InputError("output path is empty");
    struct stat st {};
    if (::stat(mPath.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
        throw InputError("output path '" + mPath + "' is a folder");
    removeStaleTemps(mPath);
    mTemp = mPath + kTempInfix + std::to_string(::getpid()) + "-" + std::to_string(gCounter++);
}

AtomicFile::~AtomicFile() {
    if (!mCommitted) std::remove(mTemp.c_str());
}

void AtomicFile::commit() {
    if (std::rename(mTemp.c_str(), mPath.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(mTemp.c_str());
        throw IoError("cannot write '" + mPath + "': " + why);
    }
    mCommitted = true;
}

bool sameFile(const std::string& a, const std::string& b) {
    struct stat sa {
    }, sb{};
    if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

} // namespace adf
