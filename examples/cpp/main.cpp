// examples/cpp: build an ADF of an analytic torus with adf::core and, with adf::openvdb, one of an
// OpenVDB level-set sphere; query both and check the error against the bound the builder
// reports; with adf::trace, ray-cast the torus on the CPU into the PNG named by argv[1], if any.
// Exits 1 if a query misses its bound, 2 on an error. See CMakeLists.txt to build it.
#include <adf/adf.h>

#ifdef ADF_EXAMPLE_HAVE_OPENVDB
#include <adf/openvdb/vdb.h>

#include <openvdb/tools/LevelSetSphere.h>
#endif

#ifdef ADF_EXAMPLE_HAVE_TRACE
#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/image.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

namespace {

/// Build @p field into a packed ADF, print its size and bound, and check it at a few points
/// against the field itself into @p adf. Returns false if a point misses the bound.
bool buildAndCheck(const char* name, const adf::DistanceField& field, adf::Mode mode,
                   adf::Adf& adf) {
    adf::BuildOptions options;
    options.mode = mode;
    options.maxError = 5e-3; // world units
    options.maxDepth = 7;
    adf = adf::buildAdf(field, options);

    std::printf("%s: %s ADF, %llu cells, depth %d, %.1f KiB; max error %.0e, bound %.2e (%s)\n",
                name, adf::modeName(adf.options.mode),
                static_cast<unsigned long long>(adf.cellCount), adf.depth,
                double(adf.totalBytes()) / 1024.0, options.maxError, adf.bound.absolute,
                adf.bound.exact ? "exact" : "sampled");

    // Points near the surface, where a superficial ADF holds its absolute bound too.
    const adf::Box box = field.bounds();
    const adf::Vec3 centre = 0.5 * (box.min + box.max);
    adf::Query query(adf);
    const auto exact = field.sampler();
    double worst = 0.0;
    for (int i = 0; i < 64; ++i) {
        const double t = 2.0 * 3.14159265358979 * i / 64.0;
        adf::Vec3 p = centre + 0.5 * (box.max - box.min) * adf::Vec3(std::cos(t), std::sin(t), 0.3);
        // Project onto the surface along the gradient of the exact field.
        for (int step = 0; step < 8; ++step) {
            const double d = exact->distance(p);
            const double h = 1e-4;
            const adf::Vec3 g((exact->distance(p + adf::Vec3(h, 0, 0)) - d) / h,
                              (exact->distance(p + adf::Vec3(0, h, 0)) - d) / h,
                              (exact->distance(p + adf::Vec3(0, 0, h)) - d) / h);
            p -= d * g / std::max(1e-12, g.x * g.x + g.y * g.y + g.z * g.z);
        }
        worst = std::max(worst, std::abs(query.distance(p) - exact->distance(p)));
    }
    const bool ok = worst <= adf.bound.absolute * (1.0 + 1e-9) + 1e-12;
    std::printf("%s: 64 points on the surface, worst error %.2e: %s\n", name, worst,
                ok ? "within the bound" : "MISSES THE BOUND");
    return ok;
}

} // namespace

int main(int argc, char** argv) {
    try {
        std::printf("adf %s\n", ADF_EXAMPLE_VERSION);
        bool ok = true;
        adf::Adf torusAdf;
        const auto torus = adf::makeTorus(adf::Vec3(0.0), 0.35, 0.1, 0.05);
        ok &= buildAndCheck("torus", *torus, adf::Mode::Complete, torusAdf);

#ifdef ADF_EXAMPLE_HAVE_OPENVDB
        adf::vdb::initializeOpenVdb();
        // A sphere of radius 1 in voxels of 0.05: a narrow-band level set, extended over the
        // ADF's domain by the plugin (sparsely: the band, a far lattice); the ADF is exact with
        // respect to that field.
        const auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
            1.0f, openvdb::Vec3f(0.0f), 0.05f, 3.0f);
        const adf::vdb::ImportedField sphere = adf::vdb::levelSetField(grid, {}, "example");
        std::printf("sphere: %llu band voxels extended by %llu far nodes in %.2f s\n",
                    static_cast<unsigned long long>(sphere.bandVoxels),
                    static_cast<unsigned long long>(sphere.farNodes), sphere.extendSeconds);
        adf::Adf sphereAdf;
        ok &= buildAndCheck("sphere", *sphere.field, adf::Mode::Superficial, sphereAdf);
#else
        std::printf("sphere: skipped (this adf was installed without adf::openvdb)\n");
#endif

#ifdef ADF_EXAMPLE_HAVE_TRACE
        if (argc > 1) {
            const int side = 128;
            const adf::render::Camera camera =
                adf::render::cameraFor(adf::render::surfaceBox(torusAdf), adf::render::View::Iso);
            const adf::render::Image image =
                adf::render::CpuTracer(torusAdf).render(camera, {}, side, side);
            std::size_t hits = 0;
            for (std::size_t i = 0; i < image.pixelCount(); ++i) hits += image.isHit(i) ? 1 : 0;
            adf::render::writePng(image, argv[1]);
            std::printf("torus: %dx%d CPU render, %zu pixels on the surface, written to %s\n", side,
                        side, hits, argv[1]);
            ok &= hits > 0;
        }
#else
        (void)argc;
        (void)argv;
#endif
        return ok ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "adf_example: error: %s\n", e.what());
        return 2;
    }
}
