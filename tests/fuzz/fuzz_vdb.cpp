// libFuzzer harness of the VDB reader: the bytes go to a temporary .vdb file (OpenVDB reads
// files), read as importLevelSet reads it (readGridFile: preflight, then OpenVDB's own reader) and
// validated as a level set. Any bytes must read or throw FormatError / InputError.

#include "detail.h"

#include <adf/core/error.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace {

/// One file per fuzzing process, rewritten at each input, removed at exit.
const std::string& scratchPath() {
    static const std::string path = [] {
        const char* dir = std::getenv("TMPDIR");
        std::string p = std::string(dir && *dir ? dir : "/tmp") + "/adf_fuzz_XXXXXX.vdb";
        const int fd = mkstemps(p.data(), 4);
        if (fd < 0) std::abort();
        close(fd);
        std::atexit([] { std::remove(scratchPath().c_str()); });
        return p;
    }();
    return path;
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    openvdb::initialize();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string& path = scratchPath();
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) std::abort();
    try {
        (void)adf::vdb::detail::asFloatLevelSet(
            adf::vdb::detail::readGridFile(path, "", "fuzz.vdb"), "fuzz.vdb");
    } catch (const adf::FormatError&) {
    } catch (const adf::InputError&) {
    }
    return 0;
}
