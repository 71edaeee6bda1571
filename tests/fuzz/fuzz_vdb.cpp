// libFuzzer harness of the VDB reader: the bytes go to a temporary .vdb file (OpenVDB reads
// files), which the preflight checks; with ADF_FUZZ_VDB_IMPORT=1, what passes it is then imported
// as importLevelSet does (through OpenVDB's own reader). Any bytes must import or throw
// FormatError / InputError.

#include "detail.h"

#include <adf/core/error.h>
#include <adf/openvdb/level_set.h>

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

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string& path = scratchPath();
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) std::abort();
    try {
        adf::vdb::detail::preflightVdb(path, "fuzz.vdb");
#if ADF_FUZZ_VDB_IMPORT
        (void)adf::vdb::importLevelSet(path);
#endif
    } catch (const adf::FormatError&) {
    } catch (const adf::InputError&) {
    }
    return 0;
}
