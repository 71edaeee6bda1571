// Hard cases of the CPU ray caster that each assert a number (label hardcase): a plate thinner
// than the finest cell seen at grazing angles (hole count), and a morph of two volumes whose
// boxes barely overlap (hits on the morphed field, none where it has no surface).

#include "render_test_util.h"

#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/render_settings.h>
#include <adf/trace/trace_setup.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

using namespace adf;
using namespace adf::render;

namespace {

/// A camera at @p degrees above the plane y = 0, looking at the origin from distance 3 with a
/// narrow field of view (the plate then spans the image's width).
Camera grazingCamera(double degrees) {
    const double a = degrees * M_PI / 180.0;
    Camera cam;
    cam.eye = Vec3(0.3, 3.0 * std::sin(a), 3.0 * std::cos(a));
    cam.target = Vec3(0.0);
    cam.fovYDegrees = 12.0;
    return cam;
}

} // namespace

// A plate half as thick as the finest cell, in the node plane y = 0 of a depth-6 complete ADF (so
// that its samples hold it): seen from 20 down to 1 degree above its plane, every pixel whose
// exact ray meets its top face (away from its rims) is a hit. A hole is such a pixel missed.
TEST(HardCase, PlateThinnerThanACellHasNoHolesAtGrazingViews) {
    BuildOptions o;
    o.mode = Mode::Complete;
    o.maxDepth = 6;
    o.samplesPerAxis = 5;
    const double cell = 2.0 * (0.8 + 0.3) / 64.0; // the frame is about the box plus its margin
    const Vec3 half(0.8, 0.25 * cell, 0.6);
    const auto field = makeBox(Vec3(0.0), half, 0.3);
    const Adf adf = buildAdf(*field, o);
    const double finest = adf.frame.cellSize(adf.depth);
    ASSERT_LT(2.0 * half.y, finest) << "the plate must be thinner than the finest cell";
    CpuTracer tracer(adf);
    const int size = 96;
    for (const double degrees : {20.0, 10.0, 5.0, 2.0, 1.0}) {
        const Camera cam = grazingCamera(degrees);
        const Image img = tracer.render(cam, {}, size, size);
        const TraceSetup s = traceSetup(adf, tracer.range(), cam, {}, size, size, true);
        int onTop = 0, holes = 0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const Vec3 dir = glm::normalize(s.pixelDirection(x, y));
                double t = 0.0;
                if (!test::rayBox(cam.eye, dir, half, t)) continue;
                const Vec3 p = cam.eye + t * dir;
                // The top face, two finest cells in from its rims.
                if (p.y < half.y * 0.999 || std::abs(p.x) > half.x - 2.0 * finest ||
                    std::abs(p.z) > half.z - 2.0 * finest)
                    continue;
                ++onTop;
                if (!img.isHit(std::size_t(y) * size + x)) ++holes;
            }
        std::cout << "[ figures  ] plate " << 2.0 * half.y / finest << " cells thick at " << degrees
                  << " degrees: " << onTop << " pixels on its top face, " << holes << " holes\n";
        EXPECT_GT(onTop, 50) << degrees << " degrees";
        EXPECT_EQ(holes, 0) << degrees << " degrees";
    }
}

// Two unit spheres whose cubes overlap by 0.05: at t = 0.25 and 0.75 every hit lies on the
// morphed field (each volume's distance extended outside its cube as the tracer extends it) and
// no miss crosses it; at t = 0.5 the morphed field has no zero (|p| + |p - c| >= |c| > 2), so no
// pixel is a hit.
TEST(HardCase, MorphOfVolumesWhoseBoxesBarelyOverlap) {
    BuildOptions o;
    o.mode = Mode::Complete;
    o.maxDepth = 6;
    o.samplesPerAxis = 5;
    const auto fa = makeSphere(Vec3(0.0), 1.0, 0.3);
    const Adf a = buildAdf(*fa, o);
    const double overlap = 0.05;
    const Vec3 c(a.frame.box().max.x - a.frame.box().min.x - overlap, 0.0, 0.0);
    const auto fb = makeSphere(c, 1.0, 0.3);
    const Adf b = buildAdf(*fb, o);
    const double gap = a.frame.box().max.x - b.frame.box().min.x;
    ASSERT_GT(gap, 0.0);
    ASSERT_LT(gap, 0.1) << "the cubes must barely overlap";
    // A volume's distance as the tracer extends it beyond its cube.
    auto extended = [](const Adf& v, const Vec3& centre, const Vec3& p) {
        const Box box = v.frame.box();
        const Vec3 q = glm::clamp(p, box.min, box.max);
        return glm::length(q - centre) - 1.0 + glm::length(p - q);
    };
    auto morphed = [&](const Vec3& p, double t) {
        return (1.0 - t) * extended(a, Vec3(0.0), p) + t * extended(b, c, p);
    };
    CpuTracer tracer(a);
    tracer.setMorph(b);
    Camera cam;
    cam.eye = Vec3(0.5 * c.x, 1.5, 6.0);
    cam.target = Vec3(0.5 * c.x, 0.0, 0.0);
    cam.fovYDegrees = 50.0;
    const int size = 48;
    const double reach = 2.0 * glm::length(cam.eye - cam.target);
    for (const double t : {0.25, 0.5, 0.75}) {
        const auto [hits, offSurface, crossed] =
            test::checkMorphPixels(tracer, a, b, cam, t, size, morphed, reach, 800);
        std::cout << "[ figures  ] morph of cubes overlapping by " << gap << ", t " << t << ": "
                  << hits << " hits, " << offSurface << " off the morphed surface, " << crossed
                  << " misses crossing it\n";
        EXPECT_EQ(offSurface, 0) << "t " << t;
        EXPECT_EQ(crossed, 0) << "t " << t;
        if (t == 0.5)
            EXPECT_EQ(hits, 0);
        else
            EXPECT_GT(hits, 30) << "t " << t;
    }
}
