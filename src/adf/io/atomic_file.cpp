#include <adf/io/atomic_file.h>

#include <adf/core/error.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>

namespace adf {

namespace {
std::atomic<unsigned> gCounter{0};
}

AtomicFile::AtomicFile(std::string path) : mPath(std::move(path)) {
    if (mPath.empty()) throw InputError("output path is empty");
    struct stat st {};
    if (::stat(mPath.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
        throw InputError("output path '" + mPath + "' is a folder");
    mTemp = mPath + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(gCounter++);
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
