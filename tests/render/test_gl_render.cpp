// The OpenGL ray caster on an EGL offscreen context (llvmpipe in CI): against the CPU reference
// tracer, against golden images, on the hard cases, and its programs per effect set. A missing
// context is a failure, never a skip.

#include "render_test_util.h"

#include <adf/gl/gl_context.h>
#include <adf/gl/gl_renderer.h>
#include <adf/gl/program_cache.h>
#include <adf/gl/shader_sources.h>
#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>

#include <adf/gpu/layout.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <memory>

using namespace adf;
using namespace adf::render;
using adf::test::Shape;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

/// One context for the whole test program (creating one is slow on llvmpipe).
OffscreenContext& context() {
    // Two llvmpipe threads unless the caller chose (the test machines have 2 shared cores).
    ::setenv("LP_NUM_THREADS", "2", 0);
    static std::unique_ptr<OffscreenContext> ctx = std::make_unique<OffscreenContext>();
    ctx->makeCurrent();
    return *ctx;
}

/// One renderer per ADF, kept (the upload and the shader JIT are the slow parts).
GlRenderer& renderer(Shape shape) {
    context();
    static std::map<Shape, std::unique_ptr<GlRenderer>> cache;
    auto& r = cache[shape];
    if (!r) r = std::make_unique<GlRenderer>(test::testAdf(shape));
    return *r;
}

struct Agreement {
    double maskAgree = 0.0;    ///< fraction of pixels where both hit or both miss
    double depthOk = 0.0;      ///< fraction of common hits with |depth difference| <= tol + bound
    double maxDepthDiff = 0.0; ///< over common hits, world units
    double colorWithin = 0.0;  ///< fraction of common hits with colour within 4/255
    int maxColorDiff = 0;
    std::size_t commonHits = 0;
};

Agreement compare(const Image& gl, const Image& cpu, double depthTolerance) {
    Agreement a;
    std::size_t same = 0, depthOk = 0, colorOk = 0;
    for (std::size_t i = 0; i < gl.pixelCount(); ++i) {
        if (gl.isHit(i) == cpu.isHit(i)) ++same;
        if (!(gl.isHit(i) && cpu.isHit(i))) continue;
        ++a.commonHits;
        const double dd = std::abs(double(gl.depth[i]) - double(cpu.depth[i]));
        a.maxDepthDiff = std::max(a.maxDepthDiff, dd);
        if (dd <= depthTolerance) ++depthOk;
        int m = 0;
        for (int k = 0; k < 4; ++k)
            m = std::max(m, std::abs(int(gl.rgba[4 * i + k]) - int(cpu.rgba[4 * i + k])));
        a.maxColorDiff = std::max(a.maxColorDiff, m);
        if (m <= 4) ++colorOk;
    }
    const double n = double(gl.pixelCount());
    a.maskAgree = double(same) / n;
    a.depthOk = a.commonHits ? double(depthOk) / double(a.commonHits) : 1.0;
    a.colorWithin = a.commonHits ? double(colorOk) / double(a.commonHits) : 1.0;
    return a;
}

struct Case {
    const char* name;
    Shape shape;
    View view;
    RenderSettings settings;
};

RenderSettings with(void (*edit)(RenderSettings&)) {
    RenderSettings s;
    edit(s);
    return s;
}

std::vector<Case> agreementCases() {
    return {
        {"sphere_smooth", Shape::SphereComplete, View::Iso, {}},
        {"sphere_superficial", Shape::SphereSuperficial, View::Iso, {}},
        {"box_cell_normals", Shape::BoxComplete, View::Iso,
         with([](RenderSettings& s) { s.normals = NormalMode::Cell; })},
        {"torus_offset", Shape::Torus, View::Iso,
         with([](RenderSettings& s) { s.isovalue = 0.08; })},
        {"torus_lod", Shape::Torus, View::Front, with([](RenderSettings& s) {
             s.maxLevel = 3;
             s.color = ColorMode::Level;
         })},
        {"far_sphere", Shape::Far, View::Front, {}},
        {"deep_sphere", Shape::Deep, View::Front, {}},
        {"root_only", Shape::RootOnly, View::Iso, {}},
        {"torus_distance_only", Shape::TorusField, View::Iso, {}},
        {"root_only_distance_only", Shape::RootOnlyField, View::Iso, {}},
    };
}

} // namespace

TEST(GlContext, OffscreenContextIsOpenGl45) {
    const std::string d = context().describe();
    EXPECT_THAT(d, HasSubstr("4.")) << d;
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    EXPECT_GE(major * 10 + minor, 45) << d;
}

TEST(GlVsCpu, HitMasksDepthsAndShadingAgree) {
    for (const Case& c : agreementCases()) {
        const Adf& adf = test::testAdf(c.shape);
        if (c.shape == Shape::RootOnly || c.shape == Shape::RootOnlyField) {
            ASSERT_NE(adf.rootFlags & ADF_CELL_LEAF, 0u) << "the root is not a leaf";
        }
        const Camera cam = cameraFor(surfaceBox(adf), c.view);
        const int size = 96;
        const Image gl = renderer(c.shape).render(cam, c.settings, size, size);
        const Image cpu = CpuTracer(adf).render(cam, c.settings, size, size);
        const TraceSetup s = traceSetup(adf, voxelRange(adf), cam, c.settings, size, size, true);
        const double tol = s.toleranceUnit * s.frameSize + adf.bound.absolute;
        const Agreement a = compare(gl, cpu, tol);
        std::printf("[ agree    ] %-20s mask %.4f  depth<=tol+bound %.4f (max %.3g, tol+bound %.3g)"
                    "  colour<=4 %.4f (max %d)  hits %zu\n",
                    c.name, a.maskAgree, a.depthOk, a.maxDepthDiff, tol, a.colorWithin,
                    a.maxColorDiff, a.commonHits);
        EXPECT_GE(a.maskAgree, 0.995) << c.name;
        EXPECT_GT(a.commonHits, std::size_t(size * size / 20)) << c.name;
        EXPECT_GE(a.depthOk, 0.995) << c.name;
        EXPECT_GE(a.colorWithin, 0.99) << c.name;
    }
}

/// The unit sphere at the origin in the box [-1.3, 2.3]^3, off its centre, so that the root's
/// corners differ and its trilinear function has a zero set of its own.
class OffCentreSphere final : public DistanceField {
public:
    Box bounds() const override { return {Vec3(-1.3), Vec3(2.3)}; }
    std::string describe() const override { return "off-centre sphere"; }
    std::unique_ptr<FieldSampler> sampler() const override { return mSphere->sampler(); }

private:
    std::unique_ptr<DistanceField> mSphere = makeSphere(Vec3(0.0), 1.0, 0.3);
};

// With a LOD cap of 0 every search stops at the root, whose corners lie 2 texels apart in block 0
// (layout.h), so the program reads them by texelFetch (ADF_EFFECT_ROOT_CELLS) where it gathers
// the adjacent corners of every other cell; read as adjacent texels, they would be the root's
// trilinear function at its corner and midpoints, a zero set elsewhere. Isovalue halfway between
// the smallest and the largest root corner, so that the root cell alone draws a surface.
TEST(GlVsCpu, ALodCapOfZeroReadsTheRootsOwnCorners) {
    BuildOptions o;
    o.mode = Mode::Complete;
    o.maxDepth = 4;
    o.samplesPerAxis = 3;
    const Adf adf = buildAdf(OffCentreSphere(), o);
    ASSERT_GT(adf.depth, 0);
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int k = 0; k < 3; k += 2)
        for (int j = 0; j < 3; j += 2)
            for (int i = 0; i < 3; i += 2) {
                lo = std::min(lo, adf.voxels[adf.blockTexel(0, i, j, k)]);
                hi = std::max(hi, adf.voxels[adf.blockTexel(0, i, j, k)]);
            }
    ASSERT_GT(hi - lo, 1.0f);
    RenderSettings s;
    s.maxLevel = 0;
    s.isovalue = 0.5 * (double(lo) + double(hi));
    ASSERT_NE(effectsFor(adf, s, true) & kEffectRootCells, 0u);
    const Camera cam = cameraFor(adf.frame.box(), View::Iso);
    context();
    GlRenderer gl(adf);
    const Image g = gl.render(cam, s, 64, 64);
    const Image c = CpuTracer(adf).render(cam, s, 64, 64);
    const TraceSetup setup = traceSetup(adf, voxelRange(adf), cam, s, 64, 64, true);
    const Agreement a = compare(g, c, 1e-4 * setup.frameSize);
    EXPECT_GT(a.commonHits, g.pixelCount() / 10);
    EXPECT_GE(a.maskAgree, 0.995);
    EXPECT_GE(a.depthOk, 0.995) << "max depth difference " << a.maxDepthDiff;
    EXPECT_GE(a.colorWithin, 0.99)
        << "the root's smooth normals (max difference " << a.maxColorDiff << ")";
    for (std::size_t i = 0; i < g.pixelCount(); ++i) {
        if (g.isHit(i)) {
            ASSERT_EQ(g.level[i], 0) << "pixel " << i;
        }
    }
}

// The heat map counts cells visited. Where a ray passes a cell edge or corner to rounding, one
// tracer may take a zero-length step through a neighbour that the other does not (the GPU's
// float arithmetic fuses and rounds differently), so counts may differ by a few; colours follow.
TEST(GlVsCpu, IterationHeatMapCoversMissesToo) {
    const Adf& adf = test::testAdf(Shape::Torus);
    RenderSettings s;
    s.color = ColorMode::Iterations;
    const Camera cam = cameraFor(surfaceBox(adf), View::Front);
    const Image gl = renderer(Shape::Torus).render(cam, s, 64, 64);
    const Image cpu = CpuTracer(adf).render(cam, s, 64, 64);
    const test::ImageDiff d = test::compareRgba(gl.rgba, cpu.rgba, 4);
    EXPECT_GE(d.withinFraction, 0.97);
    EXPECT_EQ(gl.rgba[3], 255) << "a miss in the heat map is opaque";
    std::size_t same = 0;
    for (std::size_t i = 0; i < gl.pixelCount(); ++i) {
        same += gl.iterations[i] == cpu.iterations[i];
        EXPECT_LE(std::abs(gl.iterations[i] - cpu.iterations[i]), 4) << "pixel " << i;
    }
    EXPECT_GE(double(same) / double(gl.pixelCount()), 0.95);
}

// An offscreen frame writes every pixel of every AOV, misses included (the renderer clears
// nothing), so a frame into a reused image leaves nothing of the last one: after a frame of the
// torus, a frame looking away from it is all misses, each with the miss values of Image and the
// iterations the CPU tracer counts for it.
TEST(GlRenderer, EveryPixelIsWrittenSoAFrameKeepsNothingOfTheLast) {
    const Adf& adf = test::testAdf(Shape::Torus);
    GlRenderer& r = renderer(Shape::Torus);
    const Camera front = cameraFor(surfaceBox(adf), View::Front);
    Image img;
    r.render(front, {}, 48, 48, img);
    std::size_t hits = 0;
    for (std::size_t i = 0; i < img.pixelCount(); ++i) hits += img.isHit(i);
    ASSERT_GT(hits, img.pixelCount() / 10);
    Camera away = front;
    away.target = front.eye + (front.eye - front.target); // the torus is behind the eye
    r.render(away, {}, 48, 48, img);
    const Image cpu = CpuTracer(adf).render(away, {}, 48, 48);
    for (std::size_t i = 0; i < img.pixelCount(); ++i) {
        ASSERT_FALSE(img.isHit(i)) << "pixel " << i;
        ASSERT_EQ(img.level[i], -1) << "pixel " << i;
        ASSERT_EQ(img.depth[i], std::numeric_limits<float>::infinity()) << "pixel " << i;
        for (int c = 0; c < 3; ++c) ASSERT_EQ(img.normal[3 * i + std::size_t(c)], 0.f) << i;
        for (int c = 0; c < 4; ++c) ASSERT_EQ(img.rgba[4 * i + std::size_t(c)], 0) << i;
        ASSERT_EQ(img.iterations[i], cpu.iterations[i]) << "pixel " << i;
    }
}

TEST(GlGolden, EffectsMatchTheirGoldenImages) {
    struct G {
        const char* name;
        Shape shape;
        View view;
        RenderSettings settings;
    };
    const std::vector<G> goldens = {
        {"torus_smooth", Shape::Torus, View::Iso, {}},
        {"torus_cell_normals", Shape::Torus, View::Iso,
         with([](RenderSettings& s) { s.normals = NormalMode::Cell; })},
        {"torus_levels", Shape::Torus, View::Iso,
         with([](RenderSettings& s) { s.color = ColorMode::Level; })},
        {"torus_offset", Shape::Torus, View::Iso,
         with([](RenderSettings& s) { s.isovalue = 0.1; })},
        {"torus_lod2", Shape::Torus, View::Iso, with([](RenderSettings& s) {
             s.maxLevel = 2;
             s.normals = NormalMode::Cell;
         })},
        {"torus_lod4", Shape::Torus, View::Iso, with([](RenderSettings& s) {
             s.maxLevel = 4;
             s.normals = NormalMode::Cell;
         })},
        {"torus_iterations", Shape::Torus, View::Front,
         with([](RenderSettings& s) { s.color = ColorMode::Iterations; })},
        {"sphere_superficial", Shape::SphereSuperficial, View::Iso, {}},
        {"box_cell_normals", Shape::BoxComplete, View::Iso,
         with([](RenderSettings& s) { s.normals = NormalMode::Cell; })},
    };
    for (const G& g : goldens) {
        const Adf& adf = test::testAdf(g.shape);
        const Camera cam = cameraFor(surfaceBox(adf), g.view);
        const Image img = renderer(g.shape).render(cam, g.settings, 256, 256);
        const std::string msg = test::checkGolden(img, g.name);
        EXPECT_EQ(msg, "") << msg;
    }
}

TEST(GlHardCases, CameraInsideTheSolidHitsAtTheEye) {
    Camera cam;
    cam.eye = Vec3(0.1, 0.0, 0.2);
    cam.target = Vec3(0.0, 0.0, -1.0);
    const Image img = renderer(Shape::SphereComplete).render(cam, {}, 16, 16);
    for (std::size_t i = 0; i < img.pixelCount(); ++i) {
        ASSERT_TRUE(img.isHit(i));
        EXPECT_EQ(img.depth[i], 0.f);
    }
}

TEST(GlHardCases, CameraInsideTheBoxSeesTheSurface) {
    Camera cam;
    cam.eye = Vec3(0.0, 0.0, 1.2);
    cam.target = Vec3(0.0);
    cam.fovYDegrees = 60.0;
    const Image img = renderer(Shape::SphereComplete).render(cam, {}, 24, 24);
    const std::size_t centre = 12 * 24 + 12;
    ASSERT_TRUE(img.isHit(centre));
    EXPECT_NEAR(img.depth[centre], 0.2, 0.02);
}

TEST(GlHardCases, GrazingRaysTerminateAtTheCap) {
    const Adf& adf = test::testAdf(Shape::BoxComplete);
    Camera cam;
    cam.eye = Vec3(0.0, test::boxHalf().y, 3.0);
    cam.target = Vec3(0.0, test::boxHalf().y, 0.0);
    RenderSettings s;
    s.maxIterations = 24;
    const Image img = renderer(Shape::BoxComplete).render(cam, s, 32, 32);
    for (std::size_t i = 0; i < img.pixelCount(); ++i) ASSERT_LE(img.iterations[i], 24);
    for (int y = 20; y < 28; ++y)
        for (int x = 12; x < 20; ++x)
            EXPECT_TRUE(img.isHit(std::size_t(y) * 32 + x)) << x << "," << y;
    (void)adf;
}

TEST(GlHardCases, IsovalueBeyondTheAdfIsAClearError) {
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    RenderSettings s;
    s.isovalue = 100.0;
    EXPECT_THROW((void)renderer(Shape::SphereComplete)
                     .render(cameraFor(surfaceBox(adf), View::Front), s, 8, 8),
                 InputError);
}

TEST(GlHardCases, DeepAdfRendersPastLevel12) {
    const Adf& adf = test::testAdf(Shape::Deep);
    const Image img =
        renderer(Shape::Deep).render(cameraFor(surfaceBox(adf), View::Front), {}, 32, 32);
    int maxLevel = -1;
    for (std::size_t i = 0; i < img.pixelCount(); ++i) maxLevel = std::max(maxLevel, img.level[i]);
    EXPECT_GE(maxLevel, 12);
}

TEST(GlPrograms, OnlyTheEffectsInUseAreCompiledAndBound) {
    GlRenderer& r = renderer(Shape::Torus);
    const Adf& adf = test::testAdf(Shape::Torus);
    const Camera cam = cameraFor(surfaceBox(adf), View::Front);
    (void)r.render(cam, {}, 8, 8);
    const std::size_t before = r.programs().size();
    EXPECT_EQ(r.lastEffects(), kEffectAovs);
    EXPECT_EQ(r.lastBindings(), (std::vector<std::string>{"cells0", "offsets0", "decode0",
                                                          "voxels0", "normals0", "emptyLevels"}));
    (void)r.render(cam, {}, 8, 8);
    EXPECT_EQ(r.programs().size(), before) << "the program of an effect set is cached";
    RenderSettings cell;
    cell.normals = NormalMode::Cell;
    (void)r.render(cam, cell, 8, 8);
    EXPECT_EQ(r.lastBindings(),
              (std::vector<std::string>{"cells0", "offsets0", "decode0", "voxels0", "emptyLevels"}))
        << "cell normals bind no normal texture";
    EXPECT_TRUE(r.programs().contains(kEffectAovs | kEffectCellNormals));

    // The plain program carries no code of the effects it does not use.
    const std::string plain = ProgramCache::fragmentSource(0).text;
    EXPECT_THAT(plain, Not(HasSubstr("#define ADF_EFFECT_")));
    const std::string lod = ProgramCache::fragmentSource(kEffectLod).text;
    EXPECT_THAT(lod, HasSubstr("#define ADF_EFFECT_LOD 1\n"));
    // Every effect's code sits behind its #if: compiling without it drops its uniforms.
    const GLuint p0 = r.programs().program(0);
    EXPECT_EQ(glGetUniformLocation(p0, "uAdfMaxLevel"), -1);
    EXPECT_EQ(glGetUniformLocation(p0, "uIsovalue"), -1);
    EXPECT_EQ(glGetUniformLocation(p0, "uStepScale"), -1);
    EXPECT_EQ(glGetUniformLocation(p0, "uShadowSoftness"), -1);
    EXPECT_EQ(glGetUniformLocation(p0, "uAoStep"), -1);
    const GLuint p1 =
        r.programs().program(kEffectLod | kEffectOffset | kEffectSoftShadows | kEffectAo);
    EXPECT_NE(glGetUniformLocation(p1, "uAdfMaxLevel"), -1);
    EXPECT_NE(glGetUniformLocation(p1, "uIsovalue"), -1);
    EXPECT_NE(glGetUniformLocation(p1, "uShadowSoftness"), -1);
    EXPECT_NE(glGetUniformLocation(p1, "uAoStep"), -1);
    // The cell walk needs no step scale: only a morph of superficial ADFs sphere-traces with it.
    EXPECT_EQ(glGetUniformLocation(r.programs().program(kEffectScaledStep), "uStepScale"), -1);
    EXPECT_NE(
        glGetUniformLocation(r.programs().program(kEffectMorph | kEffectScaledStep), "uStepScale"),
        -1);
    const GLuint pc = r.programs().program(kEffectCellNormals);
    EXPECT_EQ(glGetUniformLocation(pc, "adfNormals0"), -1);
    EXPECT_NE(glGetUniformLocation(p0, "adfNormals0"), -1);

    // A distance-only ADF shades from its voxels: no normal texture in the program or bound.
    GlRenderer& field = renderer(Shape::TorusField);
    (void)field.render(cam, {}, 8, 8);
    EXPECT_EQ(field.lastEffects(), kEffectAovs | kEffectFieldNormals);
    EXPECT_EQ(field.lastBindings(),
              (std::vector<std::string>{"cells0", "offsets0", "decode0", "voxels0", "emptyLevels"}))
        << "a distance-only ADF binds no normal texture";
    EXPECT_EQ(glGetUniformLocation(field.programs().program(kEffectFieldNormals), "adfNormals0"),
              -1);
    (void)field.render(cam, cell, 8, 8);
    EXPECT_EQ(field.lastEffects(), kEffectAovs | kEffectCellNormals) << "cell normals as before";
}

// The shader's slot is layout.h's AdfCell: where the driver has 64-bit integers (llvmpipe does;
// common_query.glsl), the identifier's two words as one little-endian 64-bit key.
TEST(GlPrograms, CellStructMatchesTheSharedLayout) {
    const GLuint p = renderer(Shape::Torus).programs().program(0);
    const bool key64 =
        glGetProgramResourceIndex(p, GL_BUFFER_VARIABLE, "adfCells0[0].key") != GL_INVALID_INDEX;
    EXPECT_TRUE(key64 || !epoxy_has_gl_extension("GL_ARB_gpu_shader_int64"))
        << "the driver has 64-bit integers, the shader does not read them";
    static_assert(offsetof(gpu::AdfCell, keyHi) == offsetof(gpu::AdfCell, keyLo) + 4);
    struct Member {
        const char* name;
        std::size_t offset;
        std::size_t stride;
    };
    constexpr std::size_t cell = sizeof(gpu::AdfCell), decode = sizeof(gpu::AdfBlockDecode);
    std::vector<Member> members = {
        {"adfCells0[0].block", offsetof(gpu::AdfCell, block), cell},
        {"adfCells0[0].flags", offsetof(gpu::AdfCell, flags), cell},
        // The blocks' decodes (layout.h's AdfBlockDecode), read beside the voxel codes.
        {"adfDecode0[0].offset", offsetof(gpu::AdfBlockDecode, offset), decode},
        {"adfDecode0[0].step", offsetof(gpu::AdfBlockDecode, step), decode}};
    if (key64) {
        members.push_back({"adfCells0[0].key", offsetof(gpu::AdfCell, keyLo), cell});
    } else {
        members.push_back({"adfCells0[0].keyLo", offsetof(gpu::AdfCell, keyLo), cell});
        members.push_back({"adfCells0[0].keyHi", offsetof(gpu::AdfCell, keyHi), cell});
    }
    const GLenum props[] = {GL_OFFSET, GL_TOP_LEVEL_ARRAY_STRIDE};
    for (const auto& m : members) {
        const GLuint index = glGetProgramResourceIndex(p, GL_BUFFER_VARIABLE, m.name);
        ASSERT_NE(index, GL_INVALID_INDEX) << m.name;
        GLint values[2] = {-1, -1};
        glGetProgramResourceiv(p, GL_BUFFER_VARIABLE, index, 2, props, 2, nullptr, values);
        EXPECT_EQ(values[0], GLint(m.offset)) << m.name;
        EXPECT_EQ(values[1], GLint(m.stride)) << m.name;
    }
}

TEST(GlPrograms, CompileErrorsNameTheFileAndLine) {
    context();
    ShaderSource vs = assembleShader(raycastVertexParts(), 0);
    ShaderSource fs;
    fs.text = "#version 450 core\n#line 100001 1\nvoid main() {\n  undefined_thing = 1;\n}\n";
    fs.files = {"<preamble>", "broken.frag"};
    try {
        (void)buildProgram(vs, fs);
        FAIL() << "expected GpuError";
    } catch (const GpuError& e) {
        EXPECT_THAT(e.what(), HasSubstr("broken.frag")) << e.what();
        EXPECT_THAT(e.what(), Not(HasSubstr("100002"))) << e.what();
    }
}

TEST(GlTiming, TimerQueriesReportFrameTimes) {
    const Adf& adf = test::testAdf(Shape::Torus);
    GlRenderer& r = renderer(Shape::Torus);
    (void)r.render(cameraFor(surfaceBox(adf), View::Iso), {}, 64, 64);
    EXPECT_GT(r.lastGpuMilliseconds(), 0.0);
}

// A GPU time longer than the frame it timed, or not positive, is no time (llvmpipe's timer
// queries can return either): only the rest is printed.
TEST(GlTiming, OnlyTimesWithinTheFramesWallTimeAreTrusted) {
    EXPECT_EQ(trustedGpuMilliseconds(2.5, 10.0, false), 2.5);
    EXPECT_EQ(trustedGpuMilliseconds(10.0, 10.0, false), 10.0);
    EXPECT_FALSE(trustedGpuMilliseconds(3102952.88, 58.7, false).has_value());
    EXPECT_FALSE(trustedGpuMilliseconds(12.0, 10.0, false).has_value());
    EXPECT_FALSE(trustedGpuMilliseconds(0.0, 10.0, false).has_value());
    EXPECT_FALSE(trustedGpuMilliseconds(-1.0, 10.0, false).has_value());
    EXPECT_FALSE(
        trustedGpuMilliseconds(std::numeric_limits<double>::quiet_NaN(), 10.0, false).has_value());
    EXPECT_FALSE(
        trustedGpuMilliseconds(std::numeric_limits<double>::infinity(), 10.0, false).has_value());
    EXPECT_EQ(gpuTimeText(3102952.88, 58.7, false), kGpuTimeUnavailable);
    EXPECT_EQ(gpuTimeText(2.5, 10.0, false), "GL timer query 2.50 ms");
    EXPECT_EQ(gpuTimeText(0.0041, 10.0, false), "GL timer query 0.0041 ms");
    // A software rasteriser's queries are no GPU's: never printed as one.
    EXPECT_FALSE(trustedGpuMilliseconds(2.5, 10.0, true).has_value());
    EXPECT_EQ(gpuTimeText(2.5, 10.0, true), kGpuTimeUnavailable);
    // This driver's frames: a time they print is within the frame's wall time; llvmpipe (the
    // tests' driver) prints none.
    const Adf& adf = test::testAdf(Shape::Torus);
    GlRenderer& r = renderer(Shape::Torus);
    for (int frame = 0; frame < 3; ++frame) {
        (void)r.render(cameraFor(surfaceBox(adf), View::Iso), {}, 64, 64);
        if (const auto ms = r.lastTrustedGpuMilliseconds()) {
            EXPECT_LE(*ms, r.lastWallMilliseconds() * 1.01 + 0.05) << "frame " << frame;
        }
        if (describeCurrentContext().find("llvmpipe") != std::string::npos) {
            EXPECT_TRUE(r.softwareRasterizer());
            EXPECT_FALSE(r.lastTrustedGpuMilliseconds().has_value());
        }
    }
}

namespace {

/// The sphere ADF with the box ADF as its morph target.
GlRenderer& morphRenderer() {
    context();
    static std::unique_ptr<GlRenderer> r;
    if (!r) {
        r = std::make_unique<GlRenderer>(test::testAdf(Shape::SphereComplete));
        r->setMorph(test::testAdf(Shape::BoxComplete));
    }
    return *r;
}

} // namespace

TEST(GlMorph, EndsRenderTheTwoVolumesAlone) {
    const Adf& a = test::testAdf(Shape::SphereComplete);
    const Camera cam = cameraFor(surfaceBox(a), View::Iso);
    const int size = 96;
    // The same hit tolerance for all (a morph's default is the larger of both ADFs').
    RenderSettings plain;
    plain.toleranceWorld =
        1.5 * std::max(a.bound.absolute, test::testAdf(Shape::BoxComplete).bound.absolute);
    for (double t : {0.0, 1.0}) {
        RenderSettings s = plain;
        s.morphT = t;
        const Image morph = morphRenderer().render(cam, s, size, size);
        const Image alone = renderer(t == 0.0 ? Shape::SphereComplete : Shape::BoxComplete)
                                .render(cam, plain, size, size);
        const Agreement ag = compare(morph, alone, 2.0 * (a.bound.absolute + 0.03));
        std::printf("[ morph    ] t=%.0f vs alone: mask %.4f colour<=4 %.4f (max %d)\n", t,
                    ag.maskAgree, ag.colorWithin, ag.maxColorDiff);
        EXPECT_GE(ag.maskAgree, 0.995) << "t " << t;
        // The morph's rays start at the union of both cubes, so they reach the surface by other
        // steps and stop elsewhere within the tolerance: on the box's sharp edges the normal
        // then differs. Elsewhere the colour is the same.
        EXPECT_GE(ag.colorWithin, 0.95) << "t " << t;
        if (ag.colorWithin < 0.95) {
            writePng(morph, std::string(ADF_TEST_OUTPUT_DIR) + "/morph_t" + std::to_string(int(t)) +
                                ".png");
            writePng(alone, std::string(ADF_TEST_OUTPUT_DIR) + "/alone_t" + std::to_string(int(t)) +
                                ".png");
        }
    }
    EXPECT_EQ(morphRenderer().lastBindings(),
              (std::vector<std::string>{"cells0", "offsets0", "decode0", "voxels0", "normals0",
                                        "cells1", "offsets1", "decode1", "voxels1", "normals1"}));
}

TEST(GlMorph, HalfwayAgreesWithTheCpuTracer) {
    const Adf& a = test::testAdf(Shape::SphereComplete);
    CpuTracer cpu(a);
    cpu.setMorph(test::testAdf(Shape::BoxComplete));
    for (NormalMode normals : {NormalMode::Smooth, NormalMode::Cell}) {
        RenderSettings s;
        s.morphT = 0.5;
        s.normals = normals;
        const Camera cam = cameraFor(surfaceBox(a), View::Iso);
        const Image gl = morphRenderer().render(cam, s, 96, 96);
        const Image ref = cpu.render(cam, s, 96, 96);
        const TraceSetup setup = traceSetup(a, cpu.range(), cam, s, 96, 96, true, cpu.morph());
        const double tol = setup.toleranceUnit * setup.frameSize + a.bound.absolute;
        const Agreement ag = compare(gl, ref, tol);
        std::printf("[ morph    ] t=0.5 GL vs CPU: mask %.4f depth<=tol+bound %.4f (max %.3g) "
                    "colour<=4 %.4f (max %d)\n",
                    ag.maskAgree, ag.depthOk, ag.maxDepthDiff, ag.colorWithin, ag.maxColorDiff);
        EXPECT_GE(ag.maskAgree, 0.995);
        EXPECT_GE(ag.depthOk, 0.995);
        EXPECT_GE(ag.colorWithin, 0.99);
    }
}

TEST(GlBoundsCheck, GoodAdfsAreUnchangedAndBadReadsDrawMagenta) {
    const Adf& good = test::testAdf(Shape::SphereComplete);
    const Camera cam = cameraFor(surfaceBox(good), View::Front);
    RenderSettings checked;
    checked.boundsCheck = true;
    const Image plain = renderer(Shape::SphereComplete).render(cam, {}, 48, 48);
    const Image withCheck = renderer(Shape::SphereComplete).render(cam, checked, 48, 48);
    EXPECT_EQ(plain.rgba, withCheck.rgba);
    EXPECT_THAT(ProgramCache::fragmentSource(kEffectBoundsCheck).text,
                HasSubstr("#define ADF_BOUNDS_CHECK 1\n"));

    // Damage every cell's block pointer: the shader must not read outside the texture.
    Adf bad = good;
    for (auto& cell : bad.cells)
        if (!gpu::adf_isEmptySlot(cell)) cell.block = 0xFFFFFFF0u;
    context();
    GlRenderer r(bad);
    const Image img = r.render(cam, checked, 48, 48);
    std::size_t magenta = 0;
    for (std::size_t i = 0; i < img.pixelCount(); ++i)
        magenta += img.rgba[4 * i] == 255 && img.rgba[4 * i + 1] == 0 && img.rgba[4 * i + 2] == 255;
    EXPECT_GT(magenta, img.pixelCount() / 4);
}

TEST(GlCompute, ComputeVariantDrawsTheSameColours) {
    const Adf& adf = test::testAdf(Shape::Torus);
    const Camera cam = cameraFor(surfaceBox(adf), View::Iso);
    for (const RenderSettings& s :
         {RenderSettings{}, with([](RenderSettings& r) { r.color = ColorMode::Iterations; })}) {
        const Image frag = renderer(Shape::Torus).render(cam, s, 72, 56);
        const Image comp = renderer(Shape::Torus).renderCompute(cam, s, 72, 56);
        const test::ImageDiff d = test::compareRgba(frag.rgba, comp.rgba, 1);
        EXPECT_GE(d.withinFraction, 0.999);
        EXPECT_LE(d.maxDiff, 4);
    }
}

// Exact hits on the GPU: every hit the GL ray caster writes lies within the ADF's
// bound of the true surface, plus float rounding (the unit-cube march and the depth AOV's).
TEST(GlExactHits, AnalyticShapesHitWithinTheBound) {
    struct C {
        const char* name;
        Shape shape;
        double (*sdf)(const Vec3&);
    };
    const C cases[] = {
        {"sphere", Shape::SphereComplete,
         [](const Vec3& p) { return glm::length(p) - test::kSphereRadius; }},
        {"superficial sphere", Shape::SphereSuperficial,
         [](const Vec3& p) { return glm::length(p) - test::kSphereRadius; }},
        {"box", Shape::BoxComplete, [](const Vec3& p) { return test::boxSdf(p, test::boxHalf()); }},
    };
    for (const C& c : cases)
        for (View v : {View::Front, View::Iso}) {
            const Adf& adf = test::testAdf(c.shape);
            const Camera cam = cameraFor(surfaceBox(adf), v);
            const Image img = renderer(c.shape).render(cam, {}, 96, 96);
            const TraceSetup s = traceSetup(adf, voxelRange(adf), cam, {}, 96, 96, true);
            int hits = 0;
            double worst = 0.0;
            for (int y = 0; y < 96; ++y)
                for (int x = 0; x < 96; ++x) {
                    const std::size_t i = std::size_t(y) * 96 + std::size_t(x);
                    if (!img.isHit(i)) continue;
                    ++hits;
                    const Vec3 dir = glm::normalize(s.pixelDirection(x, y));
                    const double depth = img.depth[i];
                    const double e = std::abs(c.sdf(cam.eye + depth * dir));
                    worst = std::max(worst, e);
                    const double rounding =
                        (8.0 * adf.frame.size + 2.0 * depth) * std::ldexp(1.0, -23);
                    ASSERT_LE(e, adf.bound.absolute + rounding)
                        << c.name << " view " << int(v) << " pixel " << x << "," << y;
                }
            std::printf("[ exact    ] %-18s view %d: %d hits, max |sdf| %.3g (bound %.3g)\n",
                        c.name, int(v), hits, worst, adf.bound.absolute);
            EXPECT_GT(hits, 96 * 96 / 10) << c.name;
        }
}

// Soft shadows and ambient occlusion on the GPU agree with the CPU tracer's.
TEST(GlEffects, SoftShadowsAndOcclusionAgreeWithTheCpuTracer) {
    const Adf& adf = test::testAdf(Shape::Torus);
    const Camera cam = cameraFor(surfaceBox(adf), View::Iso);
    RenderSettings s;
    s.toLight = Vec3(1.0, 0.0, 0.2);
    s.shadows = SoftShadows{};
    s.ao = AmbientOcclusion{6, 0.7};
    const Image gl = renderer(Shape::Torus).render(cam, s, 96, 96);
    const Image cpu = CpuTracer(adf).render(cam, s, 96, 96);
    EXPECT_EQ(renderer(Shape::Torus).lastEffects() & (kEffectSoftShadows | kEffectAo),
              kEffectSoftShadows | kEffectAo);
    const Agreement a = compare(gl, cpu, 1e-4);
    std::printf("[ effects  ] shadows+ao GL vs CPU: mask %.4f colour<=4 %.4f (max %d)\n",
                a.maskAgree, a.colorWithin, a.maxColorDiff);
    EXPECT_GE(a.maskAgree, 0.999);
    EXPECT_GE(a.colorWithin, 0.98);
    RenderSettings plain;
    plain.toLight = s.toLight;
    const Image without = renderer(Shape::Torus).render(cam, plain, 96, 96);
    int darker = 0;
    for (std::size_t i = 0; i < gl.pixelCount(); ++i)
        if (gl.isHit(i) && int(without.rgba[4 * i]) - int(gl.rgba[4 * i]) > 20) ++darker;
    EXPECT_GT(darker, 100) << "the effects darken the torus";
    // the effects' queries resume from the root of an ADF whose root is a leaf
    const Adf& plane = test::testAdf(Shape::RootOnly);
    const Camera planeCam = cameraFor(surfaceBox(plane), View::Iso);
    const Agreement p = compare(renderer(Shape::RootOnly).render(planeCam, s, 64, 64),
                                CpuTracer(plane).render(planeCam, s, 64, 64), 1e-4);
    EXPECT_GE(p.maskAgree, 0.999);
    EXPECT_GE(p.colorWithin, 0.98) << "max colour difference " << p.maxColorDiff;
}
