// adf head to head with OpenVDB and NanoVDB on the same level set, as
// Google Benchmark programs registered per input:
//
// - BM_Query/<mesh>@<res>/<set>/<method>/threads:<t>: one pass of distance queries over N world
//   points (set band: random points in the narrow band; box: uniform in the band's bounding box;
//   path: coherent paths of 256 evenly spaced points, as a ray marcher asks). Methods: adf
//   (adf::queryBatch: coherent linear search, Bastos & Celes 2008 section 3.4), adf-naive (the same
//   loop with coherence off), openvdb-{band,extended} (tools::BoxSampler through a cached
//   accessor), nanovdb-{band,extended} (nanovdb::SampleFromVoxels order 1 through its accessor).
//   "band" is the narrow-band level set users hold; "extended" is the plugin's extension of it
//   over the ADF domain, i.e. the field the ADF reproduces within its bound.
// - BM_Rays/<mesh>@<res>/<view>/<method>/threads:<t>: one frame of W x W primary rays. Methods:
//   adf-cpu (the project's CPU tracer: the certified cell walk with exact hits, smooth normals and
//   every AOV filled), adf-cpu-naive (the same with coherence off: every cell search from the
//   root), openvdb-lsri (tools::LevelSetRayIntersector, hit point and normal), nanovdb-zc
//   (nanovdb::ZeroCrossing, normal by central differences), all on the same camera rays. What a
//   method builds once per volume (adf's tracer, OpenVDB's intersector) is built before the timing.
// - BM_Frame/<mesh>@<res>/<view>/<method>/<W>x<H>: one frame of a GL sphere tracer (W x W, or
//   each --gl-sizes), wall clock of draw and read-back, the GL timer query's median as a counter
//   (--gl, where an OpenGL 4.5 context exists; llvmpipe here), after --gl-warmup untimed frames.
//   Methods: adf-gl (the project's ray caster, GlRenderer::render) and its peers (gl_peers.h), the
//   same sphere tracing on the same rays, tolerance and iteration cap: dense-gl (the extended grid
//   resampled into a dense R32F 3D texture over the ADF's domain, GL_LINEAR), pnanovdb-gl (the band
//   grid's NanoVDB in a storage buffer, read through PNanoVDB.h, trilinear by hand) and
//   pnanovdb-extended-gl (the same on the extended grid).
//
// Set-up (level set, extension, build, point sets, reference values, hit masks) is untimed.
//
// With --csv, the input first goes through the accuracy/cost sweep of sweep.h (same options as
// adf_sweep_vdb), so its band extension is paid once.
//
//   adf_bench_vdb --mesh armadillo.off --res 128 [--points 10000000] [--frame 512]
//                 [--threads 1,2] [--views front,iso] [--sets band,box,path] [--gl]
//                 [--gl-png DIR (last GL frames, DIR/<mesh>@<res>_<view>_<method>.png)]
//                 [--gl-only (BM_Frame only: no point sets, no CPU rays; bench/gpu.sh)]
//                 [--gl-sizes 512x512,1920x1080] [--gl-frames 3] [--gl-warmup 1]
//                 [--csv sweep.csv --memory-csv memory.csv --scaling-csv scaling.csv
//                  sweep options] [benchmark flags]

#include "sweep.h"

#include <nanovdb/util/HDDA.h>
#include <nanovdb/util/OpenToNanoVDB.h>
#include <nanovdb/util/Ray.h>
#include <nanovdb/util/SampleFromVoxels.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/RayIntersector.h>

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>
#include <tbb/global_control.h>

#ifdef ADF_BENCH_HAVE_TRACE
#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/trace_setup.h>
#endif
#ifdef ADF_BENCH_HAVE_GL
#include "gl_peers.h"

#include <adf/gl/gl_context.h>
#include <adf/gl/gl_renderer.h>
#endif

#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <sstream>

using namespace adf;
using namespace adf::bench;

namespace {

struct Options {
    std::vector<std::string> meshes;
    std::vector<int> resolutions{128};
    std::size_t points = 10000000;
    int frame = 512;
    std::vector<int> threads{1, 2};
    std::vector<std::string> views{"front", "iso"};
    std::vector<std::string> sets{"band", "box", "path"};
    bool gl = false;
    bool glOnly = false;                      ///< no point queries, no CPU rays
    std::vector<std::pair<int, int>> glSizes; ///< GL frame sizes (empty: frame x frame)
    int glFrames = 3;                         ///< timed GL frames per benchmark
    int glWarmup = 1;                         ///< untimed GL frames first (shader JIT, upload)
    std::string glPng; ///< folder for each GL method's last frame (empty: none)
    SweepOptions sweep;
    SweepOutputs sweepOut;
};

using NanoHandle = nanovdb::GridHandle<nanovdb::HostBuffer>;

/// One named point set with the extended field's value at every point (the reference).
struct PointSet {
    std::string name;
    std::vector<double> pts;
    std::vector<double> want;
    double probesCoherent = 0, probesNaive = 0; ///< hash probes per query, sequential
};

/// What one ray caster found for a frame: hit mask and world distance along the ray.
struct TraceFrame {
    std::vector<std::uint8_t> hit;
    std::vector<float> t;
};

struct Setup {
    Input in;
    Adf adf;
    NanoHandle nanoBand, nanoExt;
    std::vector<PointSet> sets;
    std::vector<double> out;
};

std::vector<std::unique_ptr<Setup>> gSetups;

const nanovdb::FloatGrid& nanoGrid(const NanoHandle& h) {
    const nanovdb::FloatGrid* g = h.grid<float>();
    if (!g) throw std::logic_error("adf_bench_vdb: NanoVDB handle holds no float grid");
    return *g;
}

// ---------------------------------------------------------------------------------------------
// Point queries. Every method writes out[i] for every point, in TBB chunks of 1024 (the grain of
// adf::queryBatch), one accessor / Query per chunk.

using QueryFn = void (*)(const Setup&, const std::vector<double>&, std::vector<double>&);

void adfBatch(const Setup& s, const std::vector<double>& p, std::vector<double>& out) {
    queryBatch(s.adf, QueryKind::Distance, p.data(), p.size() / 3, out.data());
}

void adfNaive(const Setup& s, const std::vector<double>& p, std::vector<double>& out) {
    parallelChunks(p.size() / 3, 1024, [&](std::size_t b, std::size_t e) {
        Query q(s.adf);
        q.setCoherent(false);
        for (std::size_t i = b; i < e; ++i)
            out[i] = q.distance(Vec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
    });
}

void vdbSample(const openvdb::FloatGrid& grid, const std::vector<double>& p,
               std::vector<double>& out) {
    const openvdb::math::Transform& xf = grid.transform();
    parallelChunks(p.size() / 3, 1024, [&](std::size_t b, std::size_t e) {
        auto acc = grid.getConstAccessor();
        for (std::size_t i = b; i < e; ++i) {
            const openvdb::Vec3d ip =
                xf.worldToIndex(openvdb::Vec3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
            out[i] = double(openvdb::tools::BoxSampler::sample(acc, ip));
        }
    });
}

void vdbBand(const Setup& s, const std::vector<double>& p, std::vector<double>& out) {
    vdbSample(*s.in.band, p, out);
}

void vdbExt(const Setup& s, const std::vector<double>& p, std::vector<double>& out) {
    vdbSample(*s.in.extended, p, out);
}

void nanoSample(const nanovdb::FloatGrid& grid, const std::vector<double>& p,
                std::vector<double>& out) {
    parallelChunks(p.size() / 3, 1024, [&](std::size_t b, std::size_t e) {
        auto acc = grid.getAccessor();
        auto sampler = nanovdb::createSampler<1>(acc);
        for (std::size_t i = b; i < e; ++i) {
            const nanovdb::Vec3d ip =
                grid.worldToIndex(nanovdb::Vec3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]));
            out[i] = double(sampler(ip));
        }
    });
}

void nanoBand(const Setup& s, const std::vector<double>& p, std::vector<double>& out) {
    nanoSample(nanoGrid(s.nanoBand), p, out);
}

void nanoExt(const Setup& s, const std::vector<double>& p, std::vector<double>& out) {
    nanoSample(nanoGrid(s.nanoExt), p, out);
}

void queryBenchmark(benchmark::State& state, Setup* s, const PointSet* set, QueryFn fn, int threads,
                    bool isAdf, bool naive) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    s->out.assign(set->want.size(), 0.0);
    for (auto _ : state) {
        fn(*s, set->pts, s->out);
        benchmark::ClobberMemory();
    }
    const std::size_t n = set->want.size();
    double maxDev = 0;
    for (std::size_t i = 0; i < n; ++i)
        maxDev = std::max(maxDev, std::abs(s->out[i] - set->want[i]));
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
    state.counters["points"] = double(n);
    state.counters["max_dev_vox"] = maxDev / s->in.voxelSize;
    if (isAdf) state.counters["probes_per_query"] = naive ? set->probesNaive : set->probesCoherent;
}

// ---------------------------------------------------------------------------------------------
// Ray casting. The rays of every method are those of the project's tracer (traceSetup): the same
// eye and pixel directions, carried to world space.

#ifdef ADF_BENCH_HAVE_TRACE
struct RayJob {
    Setup* s = nullptr;
    // What each method builds once per volume, outside the timed frame: the adf tracers (their
    // value range, sublevel boxes and empty-level table) and OpenVDB's intersector (its bounding
    // box and accessors, copied per task).
    std::unique_ptr<render::CpuTracer> tracer, naiveTracer;
    std::unique_ptr<openvdb::tools::LevelSetRayIntersector<openvdb::FloatGrid>> lsri;
    render::Camera camera;
    render::TraceSetup setup;
    Vec3 eyeWorld{0.0};
    std::map<std::string, TraceFrame> frames; ///< one untimed frame per method, for the hit masks
    // each method's output, which its frames write again (made before timing, as for a renderer
    // that draws one frame after another): the project's tracer's image, the peers' hits
    render::Image image;
    std::map<std::string, TraceFrame> out;

    [[nodiscard]] Vec3 dir(int x, int y) const {
        return glm::normalize(setup.pixelDirection(x, y));
    }
};

std::vector<std::unique_ptr<RayJob>> gRayJobs;

/// The hit mask and depths of a frame of the project's tracer (untimed).
TraceFrame hitsOf(const render::Image& img) {
    TraceFrame f;
    f.hit.resize(img.pixelCount());
    f.t.resize(img.pixelCount());
    for (std::size_t i = 0; i < img.pixelCount(); ++i) {
        f.hit[i] = img.isHit(i);
        f.t[i] = img.depth[i];
    }
    return f;
}

// A frame of each method, into its output of the last frame (every pixel written): the project's
// tracer into RayJob::image (every AOV, the colour shaded), the peers into @p out (hit and depth).
// Making the outputs is not timed: for none of them.
void adfFrame(RayJob& j, int w, TraceFrame&) {
    j.tracer->render(j.camera, {}, w, w, j.image);
}

void adfNaiveFrame(RayJob& j, int w, TraceFrame&) {
    j.naiveTracer->render(j.camera, {}, w, w, j.image);
}

void vdbFrame(RayJob& j, int w, TraceFrame& f) {
    using Ray = openvdb::math::Ray<double>;
    const auto& proto = *j.lsri;
    parallelChunks(std::size_t(w), 1, [&](std::size_t b, std::size_t e) {
        auto lsri = proto; // not thread-safe: one copy per task
        const openvdb::Vec3d eye(j.eyeWorld.x, j.eyeWorld.y, j.eyeWorld.z);
        for (std::size_t y = b; y < e; ++y)
            for (int x = 0; x < w; ++x) {
                const Vec3 d = j.dir(x, int(y));
                const Ray ray(eye, openvdb::Vec3d(d.x, d.y, d.z));
                openvdb::Vec3d xyz, n;
                double t = 0;
                const std::size_t i = y * std::size_t(w) + std::size_t(x);
                const bool hit = lsri.intersectsWS(ray, xyz, n, t);
                f.hit[i] = hit;
                f.t[i] = hit ? float(t) : 0.f;
            }
    });
}

void nanoFrame(RayJob& j, int w, TraceFrame& f) {
    using Ray = nanovdb::Ray<float>;
    const nanovdb::FloatGrid& grid = nanoGrid(j.s->nanoBand);
    const float vs = float(grid.voxelSize()[0]);
    parallelChunks(std::size_t(w), 1, [&](std::size_t b, std::size_t e) {
        auto acc = grid.getAccessor();
        const nanovdb::Vec3f eye(float(j.eyeWorld.x), float(j.eyeWorld.y), float(j.eyeWorld.z));
        for (std::size_t y = b; y < e; ++y)
            for (int x = 0; x < w; ++x) {
                const Vec3 d = j.dir(x, int(y));
                Ray iRay = Ray(eye, nanovdb::Vec3f(float(d.x), float(d.y), float(d.z)))
                               .worldToIndexF(grid);
                nanovdb::Coord ijk;
                float v = 0, t = 0;
                const std::size_t i = y * std::size_t(w) + std::size_t(x);
                f.hit[i] = 0;
                f.t[i] = 0.f;
                if (nanovdb::ZeroCrossing(iRay, acc, ijk, v, t)) {
                    // shading normal by central differences, as a renderer would
                    const float gx =
                        acc.getValue(ijk.offsetBy(1, 0, 0)) - acc.getValue(ijk.offsetBy(-1, 0, 0));
                    const float gy =
                        acc.getValue(ijk.offsetBy(0, 1, 0)) - acc.getValue(ijk.offsetBy(0, -1, 0));
                    const float gz =
                        acc.getValue(ijk.offsetBy(0, 0, 1)) - acc.getValue(ijk.offsetBy(0, 0, -1));
                    benchmark::DoNotOptimize(gx + gy + gz);
                    f.hit[i] = 1, f.t[i] = t * vs;
                }
            }
    });
}

using FrameFn = void (*)(RayJob&, int, TraceFrame&);

void rayBenchmark(benchmark::State& state, RayJob* j, const std::string method, FrameFn fn, int w,
                  int threads) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    TraceFrame& out = j->out.at(method);
    for (auto _ : state) {
        fn(*j, w, out);
        benchmark::ClobberMemory();
    }
    const TraceFrame& f = j->frames.at(method);
    const TraceFrame& ref = j->frames.at("adf-cpu");
    std::uint64_t hits = 0, agree = 0, both = 0;
    std::vector<double> dt;
    for (std::size_t i = 0; i < f.hit.size(); ++i) {
        hits += f.hit[i];
        agree += f.hit[i] == ref.hit[i];
        if (f.hit[i] && ref.hit[i]) ++both, dt.push_back(std::abs(double(f.t[i]) - ref.t[i]));
    }
    const double n = double(f.hit.size());
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(f.hit.size()));
    state.counters["hit_fraction"] = double(hits) / n;
    state.counters["agree_with_adf"] = double(agree) / n;
    state.counters["depth_diff_med_vox"] = median(dt) / j->s->in.voxelSize;
}
#endif

#ifdef ADF_BENCH_HAVE_GL
std::unique_ptr<render::OffscreenContext> gGl;
std::vector<std::unique_ptr<render::GlRenderer>> gRenderers;
std::vector<std::unique_ptr<GlPeerTracer>> gPeers;
std::string gGlPng;

/// One view of one input for the GL tracers: the ray caster's frame set-up, whose rays,
/// tolerance and iteration cap the peers trace too, and its frame (the reference hit mask).
struct GlJob {
    Setup* s = nullptr;
    std::string label; ///< <mesh>@<res>_<view>, for image files
    render::Camera camera;
    render::TraceSetup setup;
    render::Image adf; ///< adf-gl's frame (untimed)
    std::uint64_t adfBytes = 0;
};

std::vector<std::unique_ptr<GlJob>> gGlJobs;

/// The extended grid sampled at the nodes of the ADF's domain cube, one node per source voxel
/// (the cube's side is a whole number of voxels, chooseFrame), by tools::BoxSampler: exact at
/// the voxels, so the texture's trilinear filter gives back the field the ADF was built from.
DenseField denseField(const Input& in, const Frame& frame) {
    const double cells = std::round(frame.size / in.voxelSize);
    if (!(cells >= 1.0 && std::abs(cells * in.voxelSize - frame.size) < 1e-6 * frame.size))
        throw std::logic_error("adf_bench_vdb: the ADF's domain is not a whole number of voxels");
    DenseField f;
    f.nodes = int(cells) + 1;
    const std::size_t n = std::size_t(f.nodes);
    // The texture and its staging copy both live in host memory under llvmpipe, beside the
    // extended grid and its NanoVDB: above 2 GiB a 512-voxel input would not fit in 23 GB.
    const double gib = double(n * n * n) * sizeof(float) / double(1u << 30);
    if (gib > 2.0)
        throw GpuCapacityError("a dense texture of " + std::to_string(n) + "^3 floats (" +
                               std::to_string(gib).substr(0, 4) +
                               " GiB) is more than this benchmark allocates (2 GiB)");
    f.values.resize(n * n * n);
    const openvdb::FloatGrid& grid = *in.extended;
    const double h = frame.size / cells;
    parallelChunks(n, 1, [&](std::size_t b, std::size_t e) {
        auto acc = grid.getConstAccessor();
        for (std::size_t k = b; k < e; ++k)
            for (std::size_t j = 0; j < n; ++j)
                for (std::size_t i = 0; i < n; ++i) {
                    const Vec3 w = frame.origin + Vec3(double(i), double(j), double(k)) * h;
                    const openvdb::Vec3d ip = grid.worldToIndex(openvdb::Vec3d(w.x, w.y, w.z));
                    f.values[(k * n + j) * n + i] = openvdb::tools::BoxSampler::sample(acc, ip);
                }
    });
    return f;
}

/// A NanoVDB grid with the ADF's domain cube in its index space.
NanoField nanoField(const NanoHandle& h, const Frame& frame) {
    const nanovdb::FloatGrid& g = nanoGrid(h);
    const nanovdb::Vec3d o =
        g.worldToIndex(nanovdb::Vec3d(frame.origin.x, frame.origin.y, frame.origin.z));
    NanoField f;
    f.data = h.data();
    f.bytes = h.size();
    f.indexOrigin = Vec3(o[0], o[1], o[2]);
    f.indexPerUnit = frame.size / g.voxelSize()[0];
    return f;
}

/// One GL frame, timed: rendered into the image (whose arrays each frame reuses) and the GL timer
/// query's milliseconds returned.
using GlFrameFn = std::function<double(render::Image&)>;

// Manual time = wall-clock time of a whole frame (draw, then read-back of its targets, which
// waits for the frame like glFinish): llvmpipe's GL_TIME_ELAPSED covers only part of its work,
// so the timer query is a counter. Each method's image is made before timing and rewritten by
// every frame (as the CPU methods' outputs). adf-gl reads back every AOV (32 bytes a pixel), the
// peers colour, depth and iterations (12 bytes a pixel).
void glBenchmark(benchmark::State& state, const GlJob* j, const std::string method, GlFrameFn frame,
                 std::uint64_t bytes, int warmup) {
    render::Image img;
    for (int i = 0; i < std::max(warmup, 1); ++i) (void)frame(img); // shader JIT and upload
    std::vector<double> gpu, wall;
    for (auto _ : state) {
        const auto t0 = Clock::now();
        const double gpuMs = frame(img);
        wall.push_back(secondsSince(t0));
        state.SetIterationTime(wall.back());
        gpu.push_back(gpuMs);
    }
    const render::Image& ref = j->adf;
    std::uint64_t hits = 0, agree = 0, steps = 0;
    std::vector<double> dt;
    for (std::size_t i = 0; i < img.pixelCount(); ++i) {
        const bool hit = img.isHit(i), refHit = ref.isHit(i);
        hits += hit;
        agree += hit == refHit;
        if (hit) steps += std::uint64_t(img.iterations[i]);
        if (hit && refHit) dt.push_back(std::abs(double(img.depth[i]) - ref.depth[i]));
    }
    const double n = double(img.pixelCount());
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(img.pixelCount()));
    state.counters["gpu_timer_ms"] = median(gpu);
    state.counters["wall_ms_median"] = 1e3 * median(wall);
    state.counters["hit_fraction"] = double(hits) / n;
    state.counters["agree_with_adf"] = double(agree) / n;
    state.counters["depth_diff_med_vox"] = median(dt) / j->s->in.voxelSize;
    state.counters["steps_per_hit"] = hits ? double(steps) / double(hits) : 0.0;
    state.counters["gpu_bytes"] = double(bytes);
    if (!gGlPng.empty()) render::writePng(img, gGlPng + "/" + j->label + "_" + method + ".png");
}

/// The peers of one input, built once for all its views; a peer the context cannot hold (a
/// buffer above GL_MAX_SHADER_STORAGE_BLOCK_SIZE, say) is left out with a message, any other
/// failure (a shader that does not compile) ends the run.
std::vector<std::pair<std::string, GlPeerTracer*>> makePeers(const Setup& s) {
    std::vector<std::pair<std::string, GlPeerTracer*>> peers;
    auto add = [&](const char* name, auto&& make) {
        try {
            gPeers.push_back(make());
            peers.emplace_back(name, gPeers.back().get());
        } catch (const GpuCapacityError& e) {
            std::fprintf(stderr, "adf_bench_vdb: no %s frames for %s (%s)\n", name,
                         s.in.label().c_str(), e.what());
        }
    };
    const Frame& frame = s.adf.frame;
    add("dense-gl", [&] { return std::make_unique<GlPeerTracer>(denseField(s.in, frame)); });
    add("pnanovdb-gl",
        [&] { return std::make_unique<GlPeerTracer>(nanoField(s.nanoBand, frame)); });
    add("pnanovdb-extended-gl",
        [&] { return std::make_unique<GlPeerTracer>(nanoField(s.nanoExt, frame)); });
    return peers;
}

void registerGl(Setup* sp, const render::Camera& camera, const std::string& view, int w, int h,
                const Options& o, const std::vector<std::pair<std::string, GlPeerTracer*>>& peers) {
    gRenderers.push_back(std::make_unique<render::GlRenderer>(sp->adf));
    render::GlRenderer* r = gRenderers.back().get();
    auto j = std::make_unique<GlJob>();
    j->s = sp;
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    j->label = sp->in.label() + "_" + view + "_" + size;
    j->camera = camera;
    j->setup = render::traceSetup(sp->adf, r->range(), j->camera, {}, w, h, true);
    j->adf = r->render(j->camera, {}, w, h);
    j->adfBytes = r->gpuBytes();
    GlJob* jp = j.get();
    gGlJobs.push_back(std::move(j));
    const std::string prefix = "BM_Frame/" + sp->in.label() + "/" + view + "/";
    auto add = [&](const std::string& method, GlFrameFn fn, std::uint64_t bytes) {
        benchmark::RegisterBenchmark((prefix + method + "/" + size).c_str(), glBenchmark, jp,
                                     method, std::move(fn), bytes, o.glWarmup)
            ->Iterations(o.glFrames)
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
    };
    add(
        "adf-gl",
        [r, jp, w, h](render::Image& img) {
            r->render(jp->camera, {}, w, h, img);
            return r->lastGpuMilliseconds();
        },
        jp->adfBytes);
    for (const auto& [name, peer] : peers)
        add(
            name,
            [peer, jp](render::Image& img) {
                peer->render(jp->setup, img);
                return peer->lastGpuMilliseconds();
            },
            peer->bytes());
}
#endif

void registerInput(const Options& o, const std::string& mesh, int res) {
    auto s = std::make_unique<Setup>();
    std::fprintf(stderr, "adf_bench_vdb: %s at %d voxels: level set, extension, ADF...\n",
                 mesh.c_str(), res);
    s->in = loadInput(mesh, res);
    std::fprintf(stderr, "  level set %.2f s, extension %.2f s, domain %.0f voxels\n",
                 s->in.meshSeconds, s->in.imported.extendSeconds,
                 s->in.imported.frame().size / s->in.voxelSize);
    if (o.sweepOut.sweep || o.sweepOut.scaling) {
        SweepOptions so = o.sweep;
        so.frame = o.frame;
#ifdef ADF_BENCH_HAVE_GL
        so.gl = gGl != nullptr;
#endif
        runSweep(s->in, so, o.sweepOut);
    }
    s->adf = buildAdf(s->in.field(), optionsFor(s->in, Mode::Superficial, 0.5));
    s->nanoBand = nanovdb::openToNanoVDB(*s->in.band);
    s->nanoExt = nanovdb::openToNanoVDB(*s->in.extended);
    const Box box = s->in.bandBox();
    for (const std::string& name : o.sets) {
        PointSet set;
        set.name = name;
        set.pts = name == "band"  ? bandPoints(s->in, o.points, 1)
                  : name == "box" ? boxPoints(box, o.points, 2)
                                  : pathPoints(box, o.points, 3);
        set.want.resize(o.points);
        vdbExt(*s, set.pts, set.want);
        // probes per query of a sequential (single Query) pass, coherent and naive
        for (bool coherent : {true, false}) {
            Query q(s->adf);
            q.setCoherent(coherent);
            const std::size_t m = std::min<std::size_t>(o.points, 1000000);
            for (std::size_t i = 0; i < m; ++i)
                (void)q.distance(Vec3(set.pts[3 * i], set.pts[3 * i + 1], set.pts[3 * i + 2]));
            (coherent ? set.probesCoherent : set.probesNaive) = double(q.probes()) / double(m);
        }
        s->sets.push_back(std::move(set));
    }
    Setup* sp = s.get();
    const std::string label = s->in.label();
    const struct {
        const char* name;
        QueryFn fn;
        bool isAdf, naive;
    } methods[] = {
        {"adf", adfBatch, true, false},           {"adf-naive", adfNaive, true, true},
        {"openvdb-band", vdbBand, false, false},  {"openvdb-extended", vdbExt, false, false},
        {"nanovdb-band", nanoBand, false, false}, {"nanovdb-extended", nanoExt, false, false}};
    for (const PointSet& set : sp->sets)
        for (int t : o.threads)
            for (const auto& m : methods) {
                if (m.naive && set.name == "box") continue; // coherence matters along paths
                const std::string name = "BM_Query/" + label + "/" + set.name + "/" + m.name +
                                         "/threads:" + std::to_string(t);
                benchmark::RegisterBenchmark(name.c_str(), queryBenchmark, sp, &set, m.fn, t,
                                             m.isAdf, m.naive)
                    ->Iterations(1)
                    ->UseRealTime()
                    ->Unit(benchmark::kMillisecond);
            }
#ifdef ADF_BENCH_HAVE_TRACE
    if (o.frame > 0) {
        const render::ValueRange range = render::voxelRange(sp->adf);
#ifdef ADF_BENCH_HAVE_GL
        std::vector<std::pair<std::string, GlPeerTracer*>> peers;
        bool peersMade = false;
#endif
        for (const std::string& view : o.views) {
            auto j = std::make_unique<RayJob>();
            j->s = sp;
            j->camera =
                render::cameraFor(render::surfaceBox(sp->adf), render::parseView(view), 1.0);
            j->setup = render::traceSetup(sp->adf, range, j->camera, {}, o.frame, o.frame, false);
            j->eyeWorld = sp->adf.frame.toWorld(j->setup.eye);
            j->tracer = std::make_unique<render::CpuTracer>(sp->adf);
            j->naiveTracer = std::make_unique<render::CpuTracer>(sp->adf);
            j->naiveTracer->setCoherent(false);
            j->lsri = std::make_unique<openvdb::tools::LevelSetRayIntersector<openvdb::FloatGrid>>(
                *sp->in.band);
            const struct {
                const char* name;
                FrameFn fn;
                bool isAdf;
            } tracers[] = {{"adf-cpu", adfFrame, true},
                           {"adf-cpu-naive", adfNaiveFrame, true},
                           {"openvdb-lsri", vdbFrame, false},
                           {"nanovdb-zc", nanoFrame, false}};
            if (!o.glOnly)
                for (const auto& tr : tracers) {
                    TraceFrame& out = j->out[tr.name];
                    out.hit.resize(std::size_t(o.frame) * std::size_t(o.frame));
                    out.t.resize(out.hit.size());
                    tr.fn(*j, o.frame, out);
                    j->frames[tr.name] = tr.isAdf ? hitsOf(j->image) : out;
                }
            RayJob* jp = j.get();
            for (int t : o.glOnly ? std::vector<int>{} : o.threads)
                for (const auto& tr : tracers) {
                    const std::string name = "BM_Rays/" + label + "/" + view + "/" + tr.name +
                                             "/threads:" + std::to_string(t);
                    benchmark::RegisterBenchmark(name.c_str(), rayBenchmark, jp,
                                                 std::string(tr.name), tr.fn, o.frame, t)
                        ->Iterations(1)
                        ->UseRealTime()
                        ->Unit(benchmark::kMillisecond);
                }
#ifdef ADF_BENCH_HAVE_GL
            if (gGl) {
                if (!peersMade) {
                    peers = makePeers(*sp);
                    peersMade = true;
                }
                for (const auto& [w, h] : o.glSizes)
                    registerGl(sp, j->camera, view, w, h, o, peers);
            }
#endif
            gRayJobs.push_back(std::move(j));
        }
    }
#endif
    gSetups.push_back(std::move(s));
}

} // namespace

int main(int argc, char** argv) {
    // Our options first; the rest goes to Google Benchmark.
    Options o;
    std::vector<char*> rest{argv[0]};
    std::unique_ptr<std::ofstream> sweepCsv, memoryCsv, scalingCsv;
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string k = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw InputError("adf_bench_vdb: " + k + " needs a value");
                return argv[++i];
            };
            if (k == "--mesh") {
                o.meshes.push_back(value());
            } else if (k == "--res") {
                o.resolutions.clear();
                for (const auto& s : splitList(value())) o.resolutions.push_back(std::stoi(s));
            } else if (k == "--points") {
                o.points = std::size_t(std::stoull(value()));
            } else if (k == "--frame") {
                o.frame = std::stoi(value());
            } else if (k == "--threads") {
                o.threads.clear();
                for (const auto& s : splitList(value())) o.threads.push_back(std::stoi(s));
            } else if (k == "--views") {
                o.views = splitList(value());
            } else if (k == "--sets") {
                o.sets = splitList(value());
            } else if (k == "--gl") {
                o.gl = true;
            } else if (k == "--gl-only") {
                o.glOnly = true;
            } else if (k == "--gl-sizes") {
                for (const auto& s : splitList(value())) {
                    const auto x = s.find('x');
                    int w = 0, h = 0;
                    if (x != std::string::npos) {
                        w = std::atoi(s.substr(0, x).c_str());
                        h = std::atoi(s.substr(x + 1).c_str());
                    }
                    if (w < 1 || h < 1 || w > 16384 || h > 16384)
                        throw InputError("adf_bench_vdb: --gl-sizes wants WxH (1..16384), not '" +
                                         s + "'");
                    o.glSizes.emplace_back(w, h);
                }
            } else if (k == "--gl-frames" || k == "--gl-warmup") {
                const int n = std::atoi(value().c_str());
                if (n < 1) throw InputError("adf_bench_vdb: " + k + " wants a count >= 1");
                (k == "--gl-frames" ? o.glFrames : o.glWarmup) = n;
            } else if (k == "--gl-png") {
                o.glPng = value();
            } else if (k == "--csv") {
                sweepCsv = openCsv(value(), kSweepHeader);
            } else if (k == "--memory-csv") {
                memoryCsv = openCsv(value(), kMemoryHeader);
            } else if (k == "--scaling-csv") {
                scalingCsv = openCsv(value(), kSweepHeader);
            } else if (parseSweepOption(argc, argv, i, o.sweep)) {
                continue;
            } else {
                rest.push_back(argv[i]);
            }
        }
        if (o.meshes.empty()) throw InputError("adf_bench_vdb: --mesh is required");
        if (o.glOnly) {
            o.gl = true;
            o.sets.clear();
            if (sweepCsv || memoryCsv || scalingCsv)
                throw InputError("adf_bench_vdb: --gl-only runs no sweep (no --csv)");
        }
        if (o.glSizes.empty()) o.glSizes.emplace_back(o.frame, o.frame);
        o.sweepOut = {sweepCsv.get(), memoryCsv.get(), scalingCsv.get()};
        const Machine m = machine();
        benchmark::AddCustomContext("cpu_model", m.cpu);
        benchmark::AddCustomContext("compiler", m.compiler);
        benchmark::AddCustomContext("points", std::to_string(o.points));
        benchmark::AddCustomContext("frame", std::to_string(o.frame));
#ifdef ADF_BENCH_HAVE_GL
        if (o.gl && o.frame > 0) {
            try {
                gGl = std::make_unique<render::OffscreenContext>();
                benchmark::AddCustomContext("gl", gGl->describe());
                for (const auto& [key, name] : {std::pair{"gl_vendor", GL_VENDOR},
                                                {"gl_renderer", GL_RENDERER},
                                                {"gl_version", GL_VERSION}}) {
                    const auto* v = reinterpret_cast<const char*>(glGetString(name));
                    benchmark::AddCustomContext(key, v ? v : "?");
                }
                gGlPng = o.glPng;
                if (!gGlPng.empty()) std::filesystem::create_directories(gGlPng);
            } catch (const std::exception& e) {
                if (o.glOnly) throw; // nothing else to measure
                std::fprintf(stderr, "adf_bench_vdb: no GL frame times (%s)\n", e.what());
            }
        }
#endif
        for (const std::string& mesh : o.meshes)
            for (int res : o.resolutions) registerInput(o, mesh, res);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "adf_bench_vdb: error: %s\n", e.what());
        return dynamic_cast<const InputError*>(&e) ? 2 : 3;
    }
    int n = int(rest.size());
    benchmark::Initialize(&n, rest.data());
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
#ifdef ADF_BENCH_HAVE_GL
    gPeers.clear(); // GL objects, before the context goes
    gRenderers.clear();
    gGlJobs.clear();
    gGl.reset();
#endif
    return 0;
}
