// The false-miss count of the cell walk (certified stepping) on the bench meshes: every
// pixel ray of several views, grazing ones included, traced by the CPU tracer (the float fast
// path, the GL ray caster's arithmetic) and by its brute-force reference (render::referenceHit,
// tests/reference: small steps, a fresh cell search at every step, exact per-cell roots in
// double), counted as render::countFalseMisses does. The walk promises 0, here on >= 10^6 rays;
// tests/openvdb runs the same count on 2 * 10^5 rays at a small resolution.
//
//   adf_false_misses --meshes DIR [--res 128] [--frame 256] [--step 0.25]
//                    [--names armadillo,knot1,fandisk,ChineseDragon-10kv]
// --step: the reference's step as a fraction of the finest cell. Prints one line a view and a
// total; exits 1 if any false miss was found.

#include "reference/reference_trace.h"

#include <adf/adf.h>
#include <adf/openvdb/level_set.h>
#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/trace_setup.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

using namespace adf;
using namespace adf::render;

namespace {

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

/// The preset views and one grazing view in the plane a quarter below the top of the surface box.
std::vector<std::pair<std::string, Camera>> views(const Adf& adf) {
    const Box box = surfaceBox(adf);
    std::vector<std::pair<std::string, Camera>> v;
    for (const char* name : {"front", "side", "top", "iso"})
        v.emplace_back(name, cameraFor(box, parseView(name)));
    Camera graze;
    const double lift = 0.25 * box.size().y;
    graze.eye = Vec3(box.center().x, box.max.y - lift, box.center().z + 2.5 * box.size().z);
    graze.target = Vec3(box.center().x, box.max.y - lift, box.center().z);
    v.emplace_back("grazing", graze);
    return v;
}

} // namespace

int main(int argc, char** argv) {
    std::string dir;
    std::vector<std::string> names{"armadillo", "knot1", "fandisk", "ChineseDragon-10kv"};
    int res = 128, frame = 256;
    double step = 0.25;
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string k = argv[i];
            if (i + 1 >= argc) throw InputError("adf_false_misses: " + k + " needs a value");
            const std::string v = argv[++i];
            if (k == "--meshes")
                dir = v;
            else if (k == "--names")
                names = split(v);
            else if (k == "--res")
                res = std::stoi(v);
            else if (k == "--frame")
                frame = std::stoi(v);
            else if (k == "--step")
                step = std::stod(v);
            else
                throw InputError("adf_false_misses: unknown option " + k);
        }
        if (dir.empty()) throw InputError("adf_false_misses: --meshes DIR is required");
        if (!(step > 0.0 && step <= 1.0)) throw InputError("adf_false_misses: --step is in (0, 1]");
        std::uint64_t rays = 0, refHits = 0, falseMisses = 0, extra = 0;
        const auto t0 = std::chrono::steady_clock::now();
        for (const std::string& name : names) {
            vdb::MeshOptions mo;
            mo.resolution = res;
            const vdb::ImportedField in = vdb::importMesh(dir + "/" + name + ".off", mo);
            BuildOptions o;
            o.mode = Mode::Superficial;
            o.maxError = 0.5 * in.source.voxelSize;
            o.maxDepth = 0;
            const Adf adf = buildAdf(*in.field, o);
            CpuTracer tracer(adf);
            const double finest = std::ldexp(1.0, -adf.depth);
            for (const auto& [view, cam] : views(adf)) {
                const TraceSetup s = traceSetup(adf, tracer.range(), cam, {}, frame, frame, false);
                const MissCount m = countFalseMisses(tracer, s, step * finest, 1e-5);
                std::printf("%s@%d %-8s depth %2d: %8llu rays, %8llu reference hits, %8llu tracer "
                            "hits, %llu false misses, %llu extra hits, max |dt| %.2g finest "
                            "cells\n",
                            name.c_str(), res, view.c_str(), adf.depth, (unsigned long long)m.rays,
                            (unsigned long long)m.referenceHits, (unsigned long long)m.tracerHits,
                            (unsigned long long)m.falseMisses, (unsigned long long)m.extraHits,
                            m.maxDepthDiffUnit / finest);
                std::fflush(stdout);
                rays += m.rays, refHits += m.referenceHits;
                falseMisses += m.falseMisses, extra += m.extraHits;
            }
        }
        const double sec =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("total: %llu rays, %llu reference hits, %llu false misses, %llu extra hits "
                    "(%.0f s)\n",
                    (unsigned long long)rays, (unsigned long long)refHits,
                    (unsigned long long)falseMisses, (unsigned long long)extra, sec);
        return falseMisses == 0 ? 0 : 1;
    } catch (const InputError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "adf_false_misses: error: %s\n", e.what());
        return 3;
    }
}
