// Accuracy against cost on real meshes without the head-to-head benchmarks: the sweep of
// sweep.h on each resolution of one mesh. scripts/bench.sh uses it
// for the small resolutions of the scaling table; adf_bench_vdb runs the same sweep on the inputs
// it benchmarks, so their band extension is paid once.
//
//   adf_sweep_vdb --mesh armadillo.off --res 64,128 [--errors 2,1,0.5] [--modes complete]
//                 [--runs 3] [--build-threads 2] [--scaling-threads 1] [--frame 512] [--gl]
//                 [--depths -1,-2,-3] [--no-measure] [--csv sweep.csv]
//                 [--memory-csv memory.csv] [--scaling-csv scaling.csv]

#include "sweep.h"

#ifdef ADF_BENCH_HAVE_GL
#include <adf/gl/gl_context.h>
#endif

#include <cstdio>

using namespace adf;
using namespace adf::bench;

int main(int argc, char** argv) {
    try {
        std::string mesh, csv, memoryCsv, scalingCsv;
        std::vector<int> resolutions{128};
        SweepOptions opt;
        for (int i = 1; i < argc; ++i) {
            const std::string k = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw InputError(k + " needs a value");
                return argv[++i];
            };
            if (parseSweepOption(argc, argv, i, opt)) continue;
            if (k == "--mesh") {
                mesh = value();
            } else if (k == "--res") {
                resolutions.clear();
                for (const auto& s : splitList(value())) resolutions.push_back(std::stoi(s));
            } else if (k == "--frame") {
                opt.frame = std::stoi(value());
            } else if (k == "--gl") {
                opt.gl = true;
            } else if (k == "--csv") {
                csv = value();
            } else if (k == "--memory-csv") {
                memoryCsv = value();
            } else if (k == "--scaling-csv") {
                scalingCsv = value();
            } else {
                throw InputError("unknown option " + k);
            }
        }
        if (mesh.empty()) throw InputError("--mesh is required");
        auto sweep = openCsv(csv, kSweepHeader);
        auto memory = openCsv(memoryCsv, kMemoryHeader);
        auto scaling = openCsv(scalingCsv, kSweepHeader);
        const SweepOutputs out{sweep.get(), memory.get(), scaling.get()};
#ifdef ADF_BENCH_HAVE_GL
        std::unique_ptr<render::OffscreenContext> gl;
        if (opt.gl && opt.frame > 0 && opt.measure) {
            try {
                gl = std::make_unique<render::OffscreenContext>();
            } catch (const std::exception& e) {
                std::fprintf(stderr, "adf_sweep_vdb: no GL frame times (%s)\n", e.what());
            }
        }
        opt.gl = gl != nullptr;
#else
        opt.gl = false;
#endif
        for (int res : resolutions) {
            std::fprintf(stderr, "adf_sweep_vdb: %s at %d voxels\n", mesh.c_str(), res);
            const Input in = loadInput(mesh, res);
            std::fprintf(stderr, "  level set %.2f s, extension %.2f s, domain %.0f voxels\n",
                         in.meshSeconds, in.imported.extendSeconds,
                         in.imported.frame().size / in.voxelSize);
            runSweep(in, opt, out);
        }
        return 0;
    } catch (const InputError& e) {
        std::fprintf(stderr, "adf_sweep_vdb: error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "adf_sweep_vdb: error: %s\n", e.what());
        return 3;
    }
}
