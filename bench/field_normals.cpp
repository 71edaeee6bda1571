// Shading without a normal texture: how a distance-only ADF (NormalSource::Field) looks and what
// it costs against the same ADF with its stored normals. Each FILE.adf (stored normals, as `adf
// convert` writes by default) is rendered from each view twice, with its normal texture and
// without it (its twin: the same tree and voxels, the normals left out, what `--normals field`
// packs), by the CPU tracer and, with --gl, the GL ray caster; printed as markdown rows:
//   - the angle between the two normals at every hit pixel (mean, 95th percentile, max, degrees),
//     for the block normal the renderers use (normals.h's adf_blockNormal) and, for comparison,
//     for central differences of the reconstruction at the hit (6 point queries, one finest cell
//     apart), which the renderers do not use;
//   - the colour difference of the two images (largest channel difference, and the share of hit
//     pixels within 2/255 and 8/255);
//   - the frame times, the fastest of --repeat frames, stored and field interleaved;
//   - per hit, the time of the normal alone (CPU: Query::normal with and without the texture, and
//     the central differences).
//
//   adf_field_normals FILE.adf [FILE.adf ...] [--frame 512] [--views front,iso] [--repeat 3]
//                     [--gl] [--png DIR]
//
// A benchmark, not a test (bench/field_normals.sh runs it over meshes).

#include <adf/adf.h>
#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/image.h>
#include <adf/trace/trace_setup.h>
#ifdef ADF_BENCH_HAVE_GL
#include <adf/gl/gl_context.h>
#include <adf/gl/gl_renderer.h>
#endif

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

using namespace adf;
using namespace adf::render;

namespace {

struct Options {
    std::vector<std::string> files;
    int frame = 512;
    std::vector<std::string> views{"front", "iso"};
    int repeat = 3;
    bool gl = false;
    std::string png;
};

double msOf(const std::function<void()>& fn) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Mean, 95th percentile and max of @p v (sorted here).
struct Stats {
    double mean = 0, p95 = 0, max = 0;
};
Stats statsOf(std::vector<double> v) {
    Stats s;
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    for (double x : v) s.mean += x;
    s.mean /= double(v.size());
    s.p95 = v[std::min(v.size() - 1, std::size_t(0.95 * double(v.size())))];
    s.max = v.back();
    return s;
}

double degreesBetween(const Vec3& a, const Vec3& b) {
    const double la = glm::length(a), lb = glm::length(b);
    if (!(la > 0 && lb > 0)) return 0.0;
    return std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0)) * 180.0 / M_PI;
}

Vec3 normalAt(const Image& img, std::size_t i) {
    return {img.normal[3 * i], img.normal[3 * i + 1], img.normal[3 * i + 2]};
}

/// Colour difference over the hit pixels of @p a: largest channel difference, share within 2 and
/// within 8 (of 255).
struct ColorDiff {
    int max = 0;
    double within2 = 0, within8 = 0;
};
ColorDiff colorDiff(const Image& a, const Image& b) {
    ColorDiff d;
    std::size_t hits = 0, w2 = 0, w8 = 0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        if (!a.isHit(i)) continue;
        ++hits;
        int m = 0;
        for (int k = 0; k < 4; ++k)
            m = std::max(m, std::abs(int(a.rgba[4 * i + k]) - int(b.rgba[4 * i + k])));
        d.max = std::max(d.max, m);
        w2 += m <= 2;
        w8 += m <= 8;
    }
    d.within2 = hits ? double(w2) / double(hits) : 1.0;
    d.within8 = hits ? double(w8) / double(hits) : 1.0;
    return d;
}

/// The normal of the reconstruction at world point @p p by central differences @p h apart.
Vec3 centralNormal(Query& q, const Vec3& p, double h) {
    Vec3 g;
    for (int a = 0; a < 3; ++a) {
        Vec3 d(0.0);
        d[a] = h;
        g[a] = q.distance(p + d) - q.distance(p - d);
    }
    const double len = glm::length(g);
    return len > 0 ? g / len : Vec3(0, 0, 1);
}

void report(const Options& o, const std::string& path) {
    const Adf stored = loadAdf(path);
    if (!stored.hasNormalTexture())
        throw InputError("adf_field_normals: " + path +
                         " stores no normals; give the ADF with them (adf convert's default)");
    Adf bare = stored;
    bare.normals.clear();
    bare.normals.shrink_to_fit();
    const std::string name = std::filesystem::path(path).stem().string();
    const double bytesRatio = double(bare.totalBytes()) / double(stored.totalBytes());
#ifdef ADF_BENCH_HAVE_GL
    std::unique_ptr<GlRenderer> glStored, glBare;
    if (o.gl) {
        glStored = std::make_unique<GlRenderer>(stored);
        glBare = std::make_unique<GlRenderer>(bare);
    }
#endif
    const CpuTracer cpuStored(stored), cpuBare(bare);
    const RenderSettings settings;
    for (const std::string& viewName : o.views) {
        const Camera cam = cameraFor(surfaceBox(stored), parseView(viewName), 1.0);
        const int n = o.frame;
        Image a, b;
        double cpuA = 1e300, cpuB = 1e300;
        for (int r = 0; r < o.repeat; ++r) {
            cpuA = std::min(cpuA, msOf([&] { cpuStored.render(cam, settings, n, n, a); }));
            cpuB = std::min(cpuB, msOf([&] { cpuBare.render(cam, settings, n, n, b); }));
        }
        // The hit points (identical in both: same voxels) and their normals three ways.
        const TraceSetup s = traceSetup(stored, cpuStored.range(), cam, settings, n, n, true);
        std::vector<Vec3> points;
        std::vector<double> block, central;
        Query q(stored);
        const double h = stored.frame.cellSize(stored.depth);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(n) + std::size_t(x);
                if (!a.isHit(i)) continue;
                const Vec3 dir = glm::normalize(s.pixelDirection(x, y));
                const Vec3 p = cam.eye + double(a.depth[i]) * dir;
                points.push_back(p);
                block.push_back(degreesBetween(normalAt(a, i), normalAt(b, i)));
                central.push_back(degreesBetween(normalAt(a, i), centralNormal(q, p, h)));
            }
        // The normal alone, per hit, on one thread.
        Query qs(stored), qb(bare), qc(stored);
        Vec3 sink(0.0);
        const double hits = double(std::max<std::size_t>(points.size(), 1));
        const double nsStored = msOf([&] {
                                    for (const Vec3& p : points) sink += qs.normal(p);
                                }) *
                                1e6 / hits;
        const double nsField = msOf([&] {
                                   for (const Vec3& p : points) sink += qb.normal(p);
                               }) *
                               1e6 / hits;
        const double nsCentral = msOf([&] {
                                     for (const Vec3& p : points) sink += centralNormal(qc, p, h);
                                 }) *
                                 1e6 / hits;
        const Stats sb = statsOf(block), sc = statsOf(central);
        const ColorDiff dc = colorDiff(a, b);
        std::printf(
            "| %s | %s | %zu | %.2f / %.2f / %.1f | %.2f / %.2f / %.1f | %d | %.3f | %.3f | "
            "%.1f | %.1f | %.3f | %.0f / %.0f / %.0f |",
            name.c_str(), viewName.c_str(), points.size(), sb.mean, sb.p95, sb.max, sc.mean, sc.p95,
            sc.max, dc.max, dc.within2, dc.within8, cpuA, cpuB, cpuB / cpuA, nsStored, nsField,
            nsCentral);
        if (!o.png.empty()) {
            writePng(a, o.png + "/" + name + "_" + viewName + "_stored_cpu.png");
            writePng(b, o.png + "/" + name + "_" + viewName + "_field_cpu.png");
        }
#ifdef ADF_BENCH_HAVE_GL
        if (o.gl) {
            Image ga, gb;
            glStored->render(cam, settings, n, n, ga); // shader JIT and upload, untimed
            glBare->render(cam, settings, n, n, gb);
            double glA = 1e300, glB = 1e300;
            for (int r = 0; r < o.repeat; ++r) {
                glA = std::min(glA, msOf([&] { glStored->render(cam, settings, n, n, ga); }));
                glB = std::min(glB, msOf([&] { glBare->render(cam, settings, n, n, gb); }));
            }
            const ColorDiff gd = colorDiff(ga, gb), agree = colorDiff(gb, b);
            std::printf(" %.1f | %.1f | %.3f | %d | %d |", glA, glB, glB / glA, gd.max, agree.max);
            if (!o.png.empty()) {
                writePng(ga, o.png + "/" + name + "_" + viewName + "_stored_gl.png");
                writePng(gb, o.png + "/" + name + "_" + viewName + "_field_gl.png");
            }
        }
#endif
        std::printf(" %.3f |\n", bytesRatio);
        if (sink.x == 12345.678) std::printf(" ");
    }
}

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start <= s.size()) {
        const std::size_t end = std::min(s.find(',', start), s.size());
        if (end > start) out.push_back(s.substr(start, end - start));
        start = end + 1;
    }
    return out;
}

} // namespace

int main(int argc, char** argv) {
    Options o;
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string k = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw InputError("adf_field_normals: " + k + " needs a value");
                return argv[++i];
            };
            if (k == "--frame")
                o.frame = std::stoi(value());
            else if (k == "--views")
                o.views = splitList(value());
            else if (k == "--repeat")
                o.repeat = std::max(1, std::stoi(value()));
            else if (k == "--gl")
                o.gl = true;
            else if (k == "--png")
                o.png = value();
            else if (!k.empty() && k[0] == '-')
                throw InputError("adf_field_normals: unknown option " + k);
            else
                o.files.push_back(k);
        }
        if (o.files.empty()) {
            std::fprintf(stderr, "usage: adf_field_normals FILE.adf [...] [--frame 512] "
                                 "[--views front,iso] [--repeat 3] [--gl] [--png DIR]\n");
            return 1;
        }
#ifdef ADF_BENCH_HAVE_GL
        std::unique_ptr<OffscreenContext> context;
        if (o.gl) context = std::make_unique<OffscreenContext>();
#else
        if (o.gl) throw InputError("adf_field_normals: built without the GL ray caster");
#endif
        std::printf("| input | view | hits | block normal vs stored: mean / p95 / max deg | "
                    "central differences vs stored: mean / p95 / max deg | colour max diff | "
                    "within 2/255 | within 8/255 | CPU stored ms | CPU field ms | CPU field / "
                    "stored | normal ns: stored / field / central |%s bytes field / stored |\n",
                    o.gl ? " GL stored ms | GL field ms | GL field / stored | GL colour max diff | "
                           "GL vs CPU field max diff |"
                         : "");
        std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|%s---|\n",
                    o.gl ? "---|---|---|---|---|" : "");
        for (const std::string& f : o.files) report(o, f);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "adf_field_normals: error: %s\n", e.what());
        return 2;
    }
    return 0;
}
