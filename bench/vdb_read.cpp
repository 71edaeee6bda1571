// What the VDB preflight costs: the time to walk a file (detail::preflightVdb) against OpenVDB's
// own read of its grid, and the whole of readGridFile (preflight, metadata, read), the median of
// several runs each. Usage: adf_vdb_read FILE.vdb [RUNS] ; or adf_vdb_read --make FILE.vdb VOXELS
// to write a sphere level set VOXELS across (voxel 1, half width 3) first.

#include "detail.h"

#include <openvdb/io/File.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

namespace {

double medianSeconds(int runs, const std::function<void()>& f) {
    std::vector<double> t;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    openvdb::initialize();
    if (argc == 4 && std::string(argv[1]) == "--make") {
        const float r = 0.5f * std::strtof(argv[3], nullptr);
        auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(r, openvdb::Vec3f(0.f),
                                                                          1.f, 3.f);
        g->setName("sphere");
        openvdb::io::File(argv[2]).write({g});
        std::printf("wrote %s: %llu active voxels\n", argv[2],
                    static_cast<unsigned long long>(g->activeVoxelCount()));
        return 0;
    }
    if (argc < 2) {
        std::fprintf(stderr, "usage: adf_vdb_read FILE.vdb [RUNS] | --make FILE.vdb VOXELS\n");
        return 1;
    }
    const std::string path = argv[1];
    const int runs = argc > 2 ? std::atoi(argv[2]) : 5;
    const double preflight =
        medianSeconds(runs, [&] { (void)adf::vdb::detail::preflightVdb(path, "f.vdb"); });
    const double openvdb = medianSeconds(runs, [&] {
        openvdb::io::File f(path);
        f.open(false);
        (void)f.readGrid(f.beginName().gridName());
    });
    const double guarded =
        medianSeconds(runs, [&] { (void)adf::vdb::detail::readGridFile(path, "", "f.vdb"); });
    std::printf("%s: preflight %.4f s, OpenVDB's read %.4f s (preflight = %.0f%% of it), "
                "readGridFile %.4f s; median of %d\n",
                path.c_str(), preflight, openvdb, 100.0 * preflight / openvdb, guarded, runs);
    return 0;
}
