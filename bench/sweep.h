#pragma once

// Accuracy against cost on one input, shared by adf_sweep_vdb and
// adf_bench_vdb (which runs it on the input it has already extended, so the costly band extension
// is paid once per input). For each mode, max error and thread count: the median of several
// builds split by stage, cells, bytes by part, the error achieved against the source (max and RMS
// in the narrow band and uniform over the domain, with the worst ratio to the claimed bound),
// single-thread query speed and the frame times of the project's tracers; once per input, the
// memory of the peers (OpenVDB band and extended grids, their NanoVDB buffers, dense grids).
// With depth offsets, the same columns for ADFs whose max depth is capped below the default
// (rows tagged "depth", at the tightest error swept): what a coarser finest cell costs.
// Method: Bastos & Celes 2008 (top-down build section 2, packing section 3, sphere tracing 4).

#include "bench_common.h"

#include <adf/openvdb/check.h>

#include <nanovdb/util/OpenToNanoVDB.h>

#include <tbb/global_control.h>

#ifdef ADF_BENCH_HAVE_TRACE
#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#endif
#ifdef ADF_BENCH_HAVE_GL
#include <adf/gl/gl_renderer.h>
#endif

#include <cstdio>
#include <memory>
#include <sstream>

namespace adf::bench {

/// @brief What runSweep measures.
struct SweepOptions {
    std::vector<double> errorsVoxels{2, 1, 0.5, 0.25, 0.1};
    std::vector<double> completeErrorsVoxels; ///< complete ADFs only; empty = errorsVoxels
    std::vector<Mode> modes{Mode::Complete, Mode::Superficial};
    int threads = 2;                 ///< threads of the sweep's builds and CPU frames
    std::vector<int> scalingThreads; ///< extra thread counts of the builds at scalingError
    double scalingError = 0.5;       ///< max error (voxels) of the scaling rows
    int runs = 3;                    ///< builds per point (median)
    std::size_t errorPoints = 1000000;
    int frame = 512;               ///< frame side of the frame times; 0 = none
    bool gl = false;               ///< a GL context is current: also GL frame times
    bool measure = true;           ///< error, query and frame columns
    std::vector<int> depthOffsets; ///< max depths (below the default) of the depth rows
};

/// @brief Where runSweep writes (null = nowhere).
struct SweepOutputs {
    std::ofstream* sweep = nullptr;
    std::ofstream* memory = nullptr;
    std::ofstream* scaling = nullptr;
};

inline const char* kSweepHeader =
    "tag,mesh,res,voxel,mode,max_error_vox,max_depth,threads,runs,build_s,extend_s,"
    "subdivide_s,normals_s,pack_s,hash_s,cells,depth,tex_x,tex_y,tex_z,voxel_bytes,"
    "normal_bytes,cell_bytes,hash_bytes,total_bytes,bound_abs_vox,bound_rel,band_max_vox,"
    "band_rms_vox,domain_max_vox,domain_rms_vox,worst_ratio,violations,error_points,"
    "query_mqps_1t,cpu_frame_ms,cpu_frame_threads,gl_frame_ms,gl_wall_ms,frame,mean_iter,"
    "hit_fraction";

inline const char* kMemoryHeader =
    "mesh,res,voxel,band_active,extended_active,vdb_band_bytes,vdb_extended_bytes,"
    "nano_band_bytes,nano_extended_bytes,dense_bbox_bytes,dense_cube_bytes,mesh_s,extend_s,cpu";

/// @brief Appends to @p path, writing @p header first when the file is new or empty.
inline std::unique_ptr<std::ofstream> openCsv(const std::string& path, const char* header) {
    if (path.empty()) return nullptr;
    std::error_code ec;
    const bool fresh = !std::filesystem::exists(path, ec) || std::filesystem::file_size(path) == 0;
    auto f = std::make_unique<std::ofstream>(path, std::ios::app);
    if (!*f) throw IoError("cannot write " + path);
    if (fresh) *f << header << '\n';
    return f;
}

/// @brief Comma-separated items of @p s.
inline std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream in(s);
    std::string item;
    while (std::getline(in, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

namespace detail {

struct ErrorStats {
    double bandMax = 0, bandRms = 0, domainMax = 0, domainRms = 0, worstRatio = 0;
    std::uint64_t violations = 0;
};

/// |ADF - source| at @p pts, in parallel; the source is the extended field the ADF was built from.
inline void measureError(const Adf& adf, const DistanceField& field, double voxel,
                         const std::vector<double>& pts, double& maxErr, double& rms,
                         double& worstRatio, std::uint64_t& violations) {
    const std::size_t n = pts.size() / 3;
    std::vector<double> err(n), ratio(n);
    parallelChunks(n, 4096, [&](std::size_t b, std::size_t e) {
        auto s = field.sampler();
        Query q(adf);
        for (std::size_t i = b; i < e; ++i) {
            const Vec3 p(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
            const double want = s->distance(p);
            err[i] = std::abs(q.distance(p) - want);
            // the allowance of `adf check`: the claimed bound plus float rounding of the voxels
            const double allow =
                vdb::claimedBound(adf, want) + 1e-5 * voxel + 1e-6 * std::abs(want);
            ratio[i] = err[i] / allow;
        }
    });
    double sum2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
        maxErr = std::max(maxErr, err[i]);
        sum2 += err[i] * err[i];
        worstRatio = std::max(worstRatio, ratio[i]);
        if (!(ratio[i] <= 1.0)) ++violations;
    }
    rms = n ? std::sqrt(sum2 / double(n)) : 0.0;
}

/// Median seconds of one single-thread pass of coherent queries over @p pts.
inline double querySeconds(const Adf& adf, const std::vector<double>& pts, int repeats) {
    std::vector<double> times;
    volatile double sink = 0;
    for (int r = 0; r < repeats; ++r) {
        Query q(adf);
        double acc = 0;
        const auto t0 = Clock::now();
        for (std::size_t i = 0; i < pts.size(); i += 3)
            acc += q.distance(Vec3(pts[i], pts[i + 1], pts[i + 2]));
        times.push_back(secondsSince(t0));
        sink = sink + acc;
    }
    return median(times);
}

inline void writeMemory(std::ofstream& csv, const Input& in) {
    const auto nanoBand = nanovdb::openToNanoVDB(*in.band);
    const auto nanoExt = nanovdb::openToNanoVDB(*in.extended);
    const openvdb::Coord dim = in.band->evalActiveVoxelBoundingBox().dim();
    const double cube = in.imported.frame().size / in.voxelSize;
    const double cubeBytes = std::pow(cube + 1.0, 3.0) * 4.0;
    csv << in.name << ',' << in.resolution << ',' << in.voxelSize << ','
        << in.band->activeVoxelCount() << ',' << in.extended->activeVoxelCount() << ','
        << in.band->memUsage() << ',' << in.extended->memUsage() << ',' << nanoBand.size() << ','
        << nanoExt.size() << ',' << std::uint64_t(dim.x()) * dim.y() * dim.z() * 4ull << ','
        << std::uint64_t(cubeBytes) << ',' << in.meshSeconds << ',' << in.imported.extendSeconds
        << ",\"" << machine().cpu << "\"\n";
    csv.flush();
}

struct Timed {
    Adf adf;
    double total = 0, subdivide = 0, normals = 0, pack = 0, hash = 0;
};

/// Median of @p runs builds with @p threads threads, stage by stage.
inline Timed timedBuilds(const Input& in, const BuildOptions& o, int threads, int runs) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    std::vector<double> total, sub, nor, pack, hash;
    Timed t;
    for (int r = 0; r < runs; ++r) {
        const auto t0 = Clock::now();
        t.adf = buildAdf(in.field(), o);
        total.push_back(secondsSince(t0));
        sub.push_back(t.adf.timings.subdivide);
        nor.push_back(t.adf.timings.normals);
        pack.push_back(t.adf.timings.pack);
        hash.push_back(t.adf.timings.hash);
    }
    t.total = median(total), t.subdivide = median(sub), t.normals = median(nor);
    t.pack = median(pack), t.hash = median(hash);
    return t;
}

} // namespace detail

/// @brief Run the sweep on @p in (see the file comment), appending rows to @p out.
inline void runSweep(const Input& in, const SweepOptions& opt, const SweepOutputs& out) {
    using namespace detail;
    const double vs = in.voxelSize;
    if (out.memory && opt.measure) writeMemory(*out.memory, in);
    std::vector<double> band, domain;
    if (opt.measure) {
        band = bandPoints(in, opt.errorPoints, 11);
        domain = boxPoints(in.imported.frame().box(), opt.errorPoints, 12);
    }
    auto row = [&](std::ofstream& csv, const char* tag, Mode mode, double ev, int maxDepth,
                   int threads, int runs, const Timed& t, const ErrorStats& es, double qs,
                   double cpuMs, double glMs, double glWall, double meanIter, double hitFrac) {
        const Adf& adf = t.adf;
        const auto dim = adf.texDim();
        csv << tag << ',' << in.name << ',' << in.resolution << ',' << vs << ',' << modeName(mode)
            << ',' << ev << ',' << maxDepth << ',' << threads << ',' << runs << ',' << t.total
            << ',' << in.imported.extendSeconds << ',' << t.subdivide << ',' << t.normals << ','
            << t.pack << ',' << t.hash << ',' << adf.cellCount << ',' << adf.depth << ',' << dim[0]
            << ',' << dim[1] << ',' << dim[2] << ',' << adf.voxelBytes() << ',' << adf.normalBytes()
            << ',' << adf.cellBytes() << ',' << adf.hashBytes() << ',' << adf.totalBytes() << ','
            << adf.bound.absolute / vs << ',' << adf.bound.relative << ',' << es.bandMax / vs << ','
            << es.bandRms / vs << ',' << es.domainMax / vs << ',' << es.domainRms / vs << ','
            << es.worstRatio << ',' << es.violations << ',' << (opt.measure ? opt.errorPoints : 0)
            << ',' << (qs > 0 ? double(opt.errorPoints) / qs / 1e6 : 0.0) << ',' << cpuMs << ','
            << threads << ',' << glMs << ',' << glWall << ',' << opt.frame << ',' << meanIter << ','
            << hitFrac << '\n';
        csv.flush();
    };
    // One ADF: timed builds, then the error, query and frame columns; a row tagged @p tag.
    auto measureOne = [&](const char* tag, Mode mode, double ev, const BuildOptions& o) {
        const Timed t = timedBuilds(in, o, opt.threads, opt.runs);
        const Adf& adf = t.adf;
        ErrorStats es;
        double qs = 0, cpuMs = 0, glMs = 0, glWall = 0, meanIter = 0, hitFrac = 0;
        if (opt.measure) {
            tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                                   std::size_t(opt.threads));
            measureError(adf, in.field(), vs, band, es.bandMax, es.bandRms, es.worstRatio,
                         es.violations);
            measureError(adf, in.field(), vs, domain, es.domainMax, es.domainRms, es.worstRatio,
                         es.violations);
            qs = querySeconds(adf, band, 3);
        }
#ifdef ADF_BENCH_HAVE_TRACE
        if (opt.measure && opt.frame > 0) {
            tbb::global_control gc(tbb::global_control::max_allowed_parallelism,
                                   std::size_t(opt.threads));
            const render::Camera cam =
                render::cameraFor(render::surfaceBox(adf), render::View::Front, 1.0);
            const render::CpuTracer tracer(adf);
            std::vector<double> times;
            render::Image img;
            for (int r = 0; r < 3; ++r) {
                const auto t0 = Clock::now();
                img = tracer.render(cam, {}, opt.frame, opt.frame);
                times.push_back(secondsSince(t0));
            }
            cpuMs = 1e3 * median(times);
            std::uint64_t hits = 0, iters = 0;
            for (std::size_t i = 0; i < img.pixelCount(); ++i)
                hits += img.isHit(i), iters += std::uint64_t(img.iterations[i]);
            meanIter = double(iters) / double(img.pixelCount());
            hitFrac = double(hits) / double(img.pixelCount());
#ifdef ADF_BENCH_HAVE_GL
            if (opt.gl) {
                render::GlRenderer renderer(adf);
                (void)renderer.render(cam, {}, opt.frame, opt.frame); // shader JIT, upload
                std::vector<double> gpu, wall;
                for (int r = 0; r < 3; ++r) {
                    const auto t0 = Clock::now();
                    (void)renderer.render(cam, {}, opt.frame, opt.frame);
                    wall.push_back(secondsSince(t0));
                    gpu.push_back(renderer.lastGpuMilliseconds());
                }
                glMs = median(gpu);
                glWall = 1e3 * median(wall);
            }
#endif
        }
#endif
        std::fprintf(stderr,
                     "  %s %s e=%.3g vox, depth %d, %d thr: build %.3f s, %llu cells, %.2f MiB, "
                     "band max %.3g vox, worst/bound %.3f\n",
                     in.label().c_str(), modeName(mode), ev, o.maxDepth, opt.threads, t.total,
                     (unsigned long long)adf.cellCount, double(adf.totalBytes()) / 1048576.0,
                     es.bandMax / vs, es.worstRatio);
        if (out.sweep)
            row(*out.sweep, tag, mode, ev, o.maxDepth, opt.threads, opt.runs, t, es, qs, cpuMs,
                glMs, glWall, meanIter, hitFrac);
        return t;
    };
    for (Mode mode : opt.modes) {
        const std::vector<double>& errors =
            mode == Mode::Complete && !opt.completeErrorsVoxels.empty() ? opt.completeErrorsVoxels
                                                                        : opt.errorsVoxels;
        for (double ev : errors) {
            const BuildOptions o = optionsFor(in, mode, ev);
            const Timed t = measureOne("sweep", mode, ev, o);
            if (out.scaling && ev == opt.scalingError) {
                row(*out.scaling, "scaling", mode, ev, o.maxDepth, opt.threads, opt.runs, t, {}, 0,
                    0, 0, 0, 0, 0);
                for (int threads : opt.scalingThreads) {
                    if (threads == opt.threads) continue;
                    const Timed ts = timedBuilds(in, o, threads, opt.runs);
                    std::fprintf(stderr, "  %s %s e=%.3g vox, %d thr: build %.3f s\n",
                                 in.label().c_str(), modeName(mode), ev, threads, ts.total);
                    row(*out.scaling, "scaling", mode, ev, o.maxDepth, threads, opt.runs, ts, {}, 0,
                        0, 0, 0, 0, 0);
                }
            }
        }
        // Max depth below the finest-cell-one-voxel default, at the mode's tightest error (so a
        // depth row costs no more than that error's row): leaves at the cap that miss the error
        // are kept, and the bound the ADF claims grows to the worst of them.
        if (errors.empty()) continue;
        const double ev = *std::min_element(errors.begin(), errors.end());
        for (int offset : opt.depthOffsets) {
            BuildOptions o = optionsFor(in, mode, ev);
            o.maxDepth += offset;
            if (o.maxDepth >= 1) (void)measureOne("depth", mode, ev, o);
        }
    }
}

/// @brief Parse one sweep option at argv[i] (advancing i past its value). @return false if
/// argv[i] is not a sweep option.
inline bool parseSweepOption(int argc, char** argv, int& i, SweepOptions& o) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw InputError(k + " needs a value");
        return argv[++i];
    };
    if (k == "--errors") {
        o.errorsVoxels.clear();
        for (const auto& s : splitList(value())) o.errorsVoxels.push_back(std::stod(s));
    } else if (k == "--complete-errors") {
        o.completeErrorsVoxels.clear();
        for (const auto& s : splitList(value())) o.completeErrorsVoxels.push_back(std::stod(s));
    } else if (k == "--modes") {
        o.modes.clear();
        for (const auto& s : splitList(value())) {
            if (s != "complete" && s != "superficial")
                throw InputError("--modes: expected complete or superficial, found " + s);
            o.modes.push_back(s == "complete" ? Mode::Complete : Mode::Superficial);
        }
    } else if (k == "--build-threads") {
        o.threads = std::stoi(value());
    } else if (k == "--scaling-threads") {
        o.scalingThreads.clear();
        for (const auto& s : splitList(value())) o.scalingThreads.push_back(std::stoi(s));
    } else if (k == "--scaling-error") {
        o.scalingError = std::stod(value());
    } else if (k == "--runs") {
        o.runs = std::max(1, std::stoi(value()));
    } else if (k == "--error-points") {
        o.errorPoints = std::size_t(std::stoull(value()));
    } else if (k == "--depths") {
        o.depthOffsets.clear();
        for (const auto& x : splitList(value())) {
            o.depthOffsets.push_back(std::stoi(x));
            if (o.depthOffsets.back() >= 0)
                throw InputError("--depths: expected offsets below the default depth (-1, -2, "
                                 "...), found " +
                                 x);
        }
    } else if (k == "--no-measure") {
        o.measure = false;
    } else {
        return false;
    }
    return true;
}

} // namespace adf::bench
