// The CPU reference ray caster against the analytic truth, and its hard cases (paper section 4):
// hit depths within tolerance + error bound, grazing rays, cameras inside, isovalues beyond the
// ADF, a level-12+ ADF and one far from the origin.

#include "render_test_util.h"

#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/render_settings.h>
#include <adf/trace/scene.h>
#include <adf/trace/trace_setup.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

using namespace adf;
using namespace adf::render;
using adf::test::Shape;
using ::testing::HasSubstr;

namespace {

/// World tolerance of a frame.
double tolWorld(const TraceSetup& s) {
    return s.toleranceUnit * s.frameSize;
}

/// Check every pixel of a CPU render against an exact intersection function:
/// - a hit lies within tol + bound of the true surface (|true distance| at the hit point);
/// - on rays that meet the surface head-on (|cos| > 0.5) the depth is within (tol + bound) / cos;
/// - rays that pass the surface by more than tol + bound miss, rays that go deeper than that hit.
template <typename Exact, typename Sdf>
void checkAgainstTruth(const Adf& adf, const Camera& cam, const RenderSettings& settings, int size,
                       double iso, Exact exact, Sdf sdf, const char* what) {
    CpuTracer tracer(adf);
    const Image img = tracer.render(cam, settings, size, size);
    const TraceSetup s = traceSetup(adf, tracer.range(), cam, settings, size, size, true);
    const double slack = tolWorld(s) + adf.bound.absolute * 1.0001 + 1e-9;
    int hits = 0, checkedDepth = 0;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const std::size_t i = std::size_t(y) * size + x;
            const Vec3 dir = glm::normalize(s.pixelDirection(x, y));
            double t = 0.0;
            const bool truth = exact(cam.eye, dir, t);
            if (img.isHit(i)) {
                ++hits;
                const Vec3 p = cam.eye + double(img.depth[i]) * dir;
                ASSERT_LE(std::abs(sdf(p) - iso), slack * 1.01)
                    << what << ": pixel " << x << "," << y << " hit off the surface";
                if (truth) {
                    const Vec3 n =
                        glm::normalize(Vec3(sdf(p + Vec3(1e-6, 0, 0)) - sdf(p - Vec3(1e-6, 0, 0)),
                                            sdf(p + Vec3(0, 1e-6, 0)) - sdf(p - Vec3(0, 1e-6, 0)),
                                            sdf(p + Vec3(0, 0, 1e-6)) - sdf(p - Vec3(0, 0, 1e-6))));
                    const double c = std::abs(glm::dot(n, dir));
                    if (c > 0.5) {
                        ++checkedDepth;
                        ASSERT_NEAR(img.depth[i], t, slack / c * 1.01)
                            << what << ": pixel " << x << "," << y;
                    }
                }
            } else {
                // A miss: the ray must not pass deeper than slack inside the surface. Sample it.
                double deepest = 1e300;
                for (int k = 0; k <= 400; ++k) {
                    const double tt = glm::length(cam.target - cam.eye) * 2.0 * k / 400.0;
                    deepest = std::min(deepest, sdf(cam.eye + tt * dir) - iso);
                }
                ASSERT_GT(deepest, -slack * 1.5 - 2.0 * s.frameSize / 400.0)
                    << what << ": pixel " << x << "," << y << " missed a surface it crosses";
            }
        }
    EXPECT_GT(hits, size * size / 10) << what;
    EXPECT_GT(checkedDepth, hits / 3) << what;
}

} // namespace

TEST(CpuTracer, SphereHitsMatchTheExactIntersection) {
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    const auto sphereSdf = [](const Vec3& p) { return glm::length(p) - test::kSphereRadius; };
    for (View v : {View::Front, View::Iso}) {
        const Camera cam = cameraFor(surfaceBox(adf), v);
        checkAgainstTruth(
            adf, cam, {}, 48, 0.0,
            [](const Vec3& o, const Vec3& d, double& t) {
                return test::raySphere(o, d, Vec3(0.0), test::kSphereRadius, t);
            },
            sphereSdf, "complete sphere");
    }
}

TEST(CpuTracer, SuperficialSphereHitsMatchTheExactIntersection) {
    const Adf& adf = test::testAdf(Shape::SphereSuperficial);
    const Camera cam = cameraFor(surfaceBox(adf), View::Iso);
    checkAgainstTruth(
        adf, cam, {}, 48, 0.0,
        [](const Vec3& o, const Vec3& d, double& t) {
            return test::raySphere(o, d, Vec3(0.0), test::kSphereRadius, t);
        },
        [](const Vec3& p) { return glm::length(p) - test::kSphereRadius; }, "superficial sphere");
}

TEST(CpuTracer, BoxHitsMatchTheExactIntersection) {
    const Adf& adf = test::testAdf(Shape::BoxComplete);
    const Camera cam = cameraFor(surfaceBox(adf), View::Iso);
    RenderSettings cell;
    cell.normals = NormalMode::Cell;
    for (const RenderSettings& s : {RenderSettings{}, cell})
        checkAgainstTruth(
            adf, cam, s, 48, 0.0,
            [](const Vec3& o, const Vec3& d, double& t) {
                return test::rayBox(o, d, test::boxHalf(), t);
            },
            [](const Vec3& p) { return test::boxSdf(p, test::boxHalf()); }, "box");
}

TEST(CpuTracer, OffsetSurfaceIsTheGrownSphere) {
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    const Camera cam = cameraFor(adf.frame.box(), View::Front);
    RenderSettings s;
    s.isovalue = 0.2;
    checkAgainstTruth(
        adf, cam, s, 48, 0.2,
        [](const Vec3& o, const Vec3& d, double& t) {
            return test::raySphere(o, d, Vec3(0.0), test::kSphereRadius + 0.2, t);
        },
        [](const Vec3& p) { return glm::length(p) - test::kSphereRadius; }, "offset sphere");
}

TEST(CpuTracer, FarFromTheOriginRendersLikeAtTheOrigin) {
    const Adf& adf = test::testAdf(Shape::Far);
    const Vec3 c = test::farCenter();
    const Camera cam = cameraFor(surfaceBox(adf), View::Iso);
    checkAgainstTruth(
        adf, cam, {}, 40, 0.0,
        [c](const Vec3& o, const Vec3& d, double& t) {
            return test::raySphere(o, d, c, test::kSphereRadius, t);
        },
        [c](const Vec3& p) { return glm::length(p - c) - test::kSphereRadius; }, "far sphere");
}

TEST(CpuTracer, LodCapLimitsTheHitLevel) {
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    ASSERT_GE(adf.depth, 4);
    CpuTracer tracer(adf);
    const Camera cam = cameraFor(surfaceBox(adf), View::Front);
    RenderSettings s;
    s.maxLevel = 3;
    s.color = ColorMode::Level;
    const Image img = tracer.render(cam, s, 32, 32);
    int hits = 0, maxLevel = -1;
    for (std::size_t i = 0; i < img.pixelCount(); ++i)
        if (img.isHit(i)) ++hits, maxLevel = std::max(maxLevel, img.level[i]);
    EXPECT_GT(hits, 100);
    EXPECT_LE(maxLevel, 3);
    const Image full = tracer.render(cam, {}, 32, 32);
    int fullMax = -1;
    for (std::size_t i = 0; i < full.pixelCount(); ++i) fullMax = std::max(fullMax, full.level[i]);
    EXPECT_GT(fullMax, 3);
}

TEST(CpuTracer, IsovalueBeyondTheAdfIsAClearError) {
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    CpuTracer tracer(adf);
    RenderSettings s;
    s.isovalue = 50.0;
    const Camera cam = cameraFor(surfaceBox(adf), View::Front);
    try {
        (void)tracer.render(cam, s, 8, 8);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("isovalue 50 is outside the distances this ADF holds"));
    }
    s.isovalue = -50.0;
    EXPECT_THROW((void)tracer.render(cam, s, 8, 8), InputError);
    s.isovalue.reset();
    s.toleranceWorld = adf.bound.absolute * 0.5;
    if (adf.bound.absolute > 0.0) {
        EXPECT_THROW((void)tracer.render(cam, s, 8, 8), InputError);
    }
}

TEST(CpuTracer, BadArgumentsAreClearErrors) {
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    CpuTracer tracer(adf);
    Camera cam = cameraFor(surfaceBox(adf), View::Front);
    EXPECT_THROW((void)tracer.render(cam, {}, 0, 8), InputError);
    RenderSettings s;
    s.maxIterations = 0;
    EXPECT_THROW((void)tracer.render(cam, s, 8, 8), InputError);
    s = {};
    s.maxLevel = -2;
    EXPECT_THROW((void)tracer.render(cam, s, 8, 8), InputError);
    cam.target = cam.eye;
    EXPECT_THROW((void)tracer.render(cam, {}, 8, 8), InputError);
    EXPECT_THROW((void)parseCamera("1,2,3"), InputError);
    EXPECT_THROW((void)parseCamera("0,0,5,0,0,0,0,1,0,200"), InputError);
    EXPECT_THROW((void)parseCamera("0,0,5,0,0,0,0,0,1,x"), InputError);
    EXPECT_THROW((void)parseView("behind"), InputError);
    const Camera c = parseCamera("0,0,5,0,0,0,0,1,0,30");
    EXPECT_EQ(c.fovYDegrees, 30.0);
    EXPECT_EQ(c.eye.z, 5.0);
}

TEST(CpuTracer, GrazingRaysStopAtTheIterationCap) {
    const Adf& adf = test::testAdf(Shape::BoxComplete);
    CpuTracer tracer(adf);
    // A camera in the plane of the box's top face: rays graze it.
    Camera cam;
    cam.eye = Vec3(0.0, test::boxHalf().y, 3.0);
    cam.target = Vec3(0.0, test::boxHalf().y, 0.0);
    RenderSettings s;
    s.maxIterations = 24;
    const Image img = tracer.render(cam, s, 32, 32);
    int capped = 0;
    for (std::size_t i = 0; i < img.pixelCount(); ++i) {
        ASSERT_LE(img.iterations[i], 24);
        if (img.iterations[i] == 24 && !img.isHit(i)) ++capped;
    }
    // The lower half of the image sees the front face head-on: no holes there.
    for (int y = 20; y < 28; ++y)
        for (int x = 12; x < 20; ++x)
            EXPECT_TRUE(img.isHit(std::size_t(y) * 32 + x)) << x << "," << y;
    (void)capped;
}

TEST(CpuTracer, CameraInsideTheBoxSeesTheSurface) {
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    CpuTracer tracer(adf);
    Camera cam;
    cam.eye = Vec3(0.0, 0.0, 1.2); // inside the root cube, outside the sphere
    cam.target = Vec3(0.0);
    cam.fovYDegrees = 60.0;
    const Image img = tracer.render(cam, {}, 24, 24);
    const std::size_t centre = 12 * 24 + 12;
    ASSERT_TRUE(img.isHit(centre));
    EXPECT_NEAR(img.depth[centre], 0.2, 0.02);
}

TEST(CpuTracer, CameraInsideTheSolidHitsAtTheEye) {
    // Documented result: a ray that starts inside the solid hits at once, at depth 0.
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    CpuTracer tracer(adf);
    Camera cam;
    cam.eye = Vec3(0.1, 0.0, 0.2);
    cam.target = Vec3(0.0, 0.0, -1.0);
    const Image img = tracer.render(cam, {}, 16, 16);
    for (std::size_t i = 0; i < img.pixelCount(); ++i) {
        ASSERT_TRUE(img.isHit(i));
        EXPECT_EQ(img.depth[i], 0.f);
        EXPECT_EQ(img.iterations[i], 1);
    }
}

TEST(CpuTracer, DeepAdfRendersPastLevel12) {
    const Adf& adf = test::testAdf(Shape::Deep);
    ASSERT_GE(adf.depth, 12);
    CpuTracer tracer(adf);
    const Camera cam = cameraFor(surfaceBox(adf), View::Front);
    const Image img = tracer.render(cam, {}, 32, 32);
    int hits = 0, maxLevel = 0;
    for (std::size_t i = 0; i < img.pixelCount(); ++i)
        if (img.isHit(i)) ++hits, maxLevel = std::max(maxLevel, img.level[i]);
    EXPECT_GT(hits, 200);
    EXPECT_GE(maxLevel, 12);
    const std::size_t centre = 16 * 32 + 16;
    ASSERT_TRUE(img.isHit(centre));
    const double dist = glm::length(cam.eye);
    EXPECT_NEAR(img.depth[centre], dist - 0.004, 2e-4);
}

// Coherence (resuming the cell search from the last level) is a speed-up only: the frame is the
// same bit for bit with it off, on a deep ADF where the search spans many levels.
TEST(CpuTracer, CoherenceChangesNothingButTheSearch) {
    const Adf& adf = test::testAdf(Shape::Deep);
    const Camera cam = cameraFor(surfaceBox(adf), View::Iso);
    CpuTracer coherent(adf), naive(adf);
    naive.setCoherent(false);
    const Image a = coherent.render(cam, {}, 40, 40);
    const Image b = naive.render(cam, {}, 40, 40);
    int hits = 0;
    for (std::size_t i = 0; i < a.pixelCount(); ++i) {
        ASSERT_EQ(a.isHit(i), b.isHit(i)) << "pixel " << i;
        hits += a.isHit(i);
        EXPECT_EQ(a.depth[i], b.depth[i]) << "pixel " << i;
        EXPECT_EQ(a.level[i], b.level[i]) << "pixel " << i;
        EXPECT_EQ(a.iterations[i], b.iterations[i]) << "pixel " << i;
    }
    EXPECT_GT(hits, 100);
    EXPECT_EQ(a.rgba, b.rgba);
}

// A distance-only ADF (no normal texture) renders the same hits as the ADF with stored normals
// (same tree, same voxels: depth, level and iterations bit for bit) and shades them from its
// voxels (normals.h's adf_blockNormal): the normals differ from the stored ones by a few degrees
// on the test torus (the stored ones are the source's own normals, these a cell-wide difference
// of the reconstruction), so the colours by a few levels; cell normals read no normal texture and
// are identical. A morph whose second ADF is the distance-only one renders as well.
TEST(CpuTracer, DistanceOnlyAdfHitsTheSameAndShadesFromItsVoxels) {
    const Adf& stored = test::testAdf(Shape::Torus);
    const Adf& bare = test::testAdf(Shape::TorusField);
    ASSERT_TRUE(stored.hasNormalTexture());
    ASSERT_FALSE(bare.hasNormalTexture());
    const Camera cam = cameraFor(surfaceBox(stored), View::Iso);
    const int size = 96;
    for (NormalMode mode : {NormalMode::Smooth, NormalMode::Cell}) {
        RenderSettings settings;
        settings.normals = mode;
        const Image a = CpuTracer(stored).render(cam, settings, size, size);
        const Image b = CpuTracer(bare).render(cam, settings, size, size);
        int hits = 0, within8 = 0, worstColor = 0;
        double sum = 0.0, worst = 0.0;
        for (std::size_t i = 0; i < a.pixelCount(); ++i) {
            ASSERT_EQ(a.isHit(i), b.isHit(i)) << "pixel " << i;
            ASSERT_EQ(a.depth[i], b.depth[i]) << "pixel " << i;
            ASSERT_EQ(a.level[i], b.level[i]) << "pixel " << i;
            ASSERT_EQ(a.iterations[i], b.iterations[i]) << "pixel " << i;
            if (!a.isHit(i)) continue;
            ++hits;
            const Vec3 na(a.normal[3 * i], a.normal[3 * i + 1], a.normal[3 * i + 2]);
            const Vec3 nb(b.normal[3 * i], b.normal[3 * i + 1], b.normal[3 * i + 2]);
            EXPECT_NEAR(glm::length(nb), 1.0, 1e-5) << "pixel " << i;
            const double angle =
                std::acos(
                    std::clamp(glm::dot(na, nb) / glm::length(na) / glm::length(nb), -1.0, 1.0)) *
                180.0 / M_PI;
            sum += angle;
            worst = std::max(worst, angle);
            int m = 0;
            for (int k = 0; k < 4; ++k)
                m = std::max(m, std::abs(int(a.rgba[4 * i + k]) - int(b.rgba[4 * i + k])));
            worstColor = std::max(worstColor, m);
            within8 += m <= 8;
        }
        ASSERT_GT(hits, size * size / 10);
        if (mode == NormalMode::Cell) {
            EXPECT_EQ(a.rgba, b.rgba) << "cell normals do not read the normal texture";
            continue;
        }
        RecordProperty("mean_degrees", std::to_string(sum / hits));
        RecordProperty("max_degrees", std::to_string(worst));
        RecordProperty("max_colour", std::to_string(worstColor));
        EXPECT_LT(sum / hits, 2.0) << "mean degrees between stored and field normals";
        EXPECT_LT(worst, 12.0) << "largest degrees between stored and field normals";
        EXPECT_GE(double(within8) / hits, 0.99) << "hits whose colour is within 8/255";
    }
    // A morph towards the distance-only torus: B's normals from its voxels, the hits those of the
    // morph towards the stored one.
    RenderSettings morph;
    morph.morphT = 0.5;
    CpuTracer toStored(test::testAdf(Shape::SphereComplete)),
        toBare(test::testAdf(Shape::SphereComplete));
    toStored.setMorph(stored);
    toBare.setMorph(bare);
    const Image ms = toStored.render(cam, morph, 48, 48);
    const Image mb = toBare.render(cam, morph, 48, 48);
    EXPECT_EQ(ms.depth, mb.depth);
    EXPECT_GT(std::count_if(mb.level.begin(), mb.level.end(), [](int l) { return l >= 0; }), 100);
}

TEST(Effects, DefinesNameEveryEnabledEffectAndNoOther) {
    EXPECT_EQ(effectDefines(0), "");
    EXPECT_EQ(effectDefines(kEffectLod | kEffectOffset),
              "#define ADF_EFFECT_OFFSET 1\n#define ADF_EFFECT_LOD 1\n");
    EXPECT_EQ(effectList(kEffectLod | kEffectCellNormals), "lod+cell-normals");
    EXPECT_EQ(effectList(0), "none");
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    RenderSettings s;
    EXPECT_EQ(effectsFor(adf, s, false), 0u);
    s.isovalue = 0.1;
    s.maxLevel = 2;
    s.normals = NormalMode::Cell;
    s.color = ColorMode::Level;
    EXPECT_EQ(effectsFor(adf, s, true),
              kEffectOffset | kEffectLod | kEffectCellNormals | kEffectLevelColor | kEffectAovs);
    s = {};
    s.maxLevel = adf.depth; // a cap at the depth changes nothing: no LOD code
    EXPECT_EQ(effectsFor(adf, s, false), 0u);
    EXPECT_EQ(effectsFor(test::testAdf(Shape::SphereSuperficial), {}, false), kEffectScaledStep);
}

TEST(CpuMorph, SphereToBoxHitsTheInterpolatedField) {
    const Adf& a = test::testAdf(Shape::SphereComplete);
    const Adf& b = test::testAdf(Shape::BoxComplete);
    CpuTracer tracer(a);
    tracer.setMorph(b);
    const auto truth = [](const Vec3& p, double t) {
        return (1.0 - t) * (glm::length(p) - test::kSphereRadius) +
               t * test::boxSdf(p, test::boxHalf());
    };
    const Camera cam = cameraFor(surfaceBox(a), View::Iso);
    const int size = 40;
    for (double t : {0.25, 0.5, 0.75}) {
        const test::MorphPixels m = test::checkMorphPixels(tracer, a, b, cam, t, size, truth,
                                                           /*reach=*/8.0, /*steps=*/400);
        EXPECT_EQ(m.offSurface, 0) << "t " << t << ": hits off the interpolated field";
        EXPECT_EQ(m.crossed, 0) << "t " << t << ": misses whose ray crosses it";
        EXPECT_GT(m.hits, size * size / 10);
    }
}

TEST(CpuMorph, BadMorphsAreClearErrors) {
    const Adf& a = test::testAdf(Shape::SphereComplete);
    CpuTracer tracer(a);
    RenderSettings s;
    s.morphT = 0.5;
    const Camera cam = cameraFor(surfaceBox(a), View::Iso);
    EXPECT_THROW((void)tracer.render(cam, s, 8, 8), InputError) << "no second ADF";
    tracer.setMorph(test::testAdf(Shape::BoxComplete));
    s.morphT = 1.5;
    try {
        (void)tracer.render(cam, s, 8, 8);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("outside [0, 1]"));
    }
}

TEST(CpuMorph, FitToAScalesBOntoA) {
    const Adf& a = test::testAdf(Shape::SphereComplete);
    const Adf& far = test::testAdf(Shape::Far); // the same sphere, 2e5 away
    const MorphFrame f = morphFrame(a, far, true);
    EXPECT_NEAR(f.distanceScale, 1.0, 1e-6);
    const Vec3 uB = Vec3(0.5) * f.scale + f.offset; // A's cube centre lands on B's sphere centre
    const Vec3 worldB = far.frame.toWorld(uB);
    EXPECT_NEAR(glm::length(worldB - test::farCenter()), 0.0, 0.05);
    const MorphFrame same = morphFrame(a, a, false);
    EXPECT_DOUBLE_EQ(same.scale, 1.0);
    EXPECT_DOUBLE_EQ(same.offset.x, 0.0);
}

TEST(CpuTracer, DirectionalLightLightsTheSideItComesFrom) {
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    const Camera cam = cameraFor(adf.frame.box(), View::Front);
    CpuTracer tracer(adf);
    RenderSettings s;
    const TraceSetup setup = traceSetup(adf, tracer.range(), cam, s, 48, 48, false);
    const Vec3 right = glm::normalize(setup.right);
    auto brightness = [&](const Vec3& toLight, bool rightHalf) {
        RenderSettings lit;
        lit.toLight = toLight;
        const Image img = tracer.render(cam, lit, 48, 48);
        double sum = 0;
        for (int y = 0; y < 48; ++y)
            for (int x = rightHalf ? 24 : 0; x < (rightHalf ? 48 : 24); ++x) {
                const std::size_t i = std::size_t(y) * 48 + std::size_t(x);
                if (img.isHit(i))
                    sum += img.rgba[4 * i] + img.rgba[4 * i + 1] + img.rgba[4 * i + 2];
            }
        return sum;
    };
    EXPECT_GT(brightness(right, true), 1.5 * brightness(right, false));
    EXPECT_GT(brightness(-right, false), 1.5 * brightness(-right, true));
    RenderSettings bad;
    bad.toLight = Vec3(0.0);
    EXPECT_THROW((void)tracer.render(cam, bad, 8, 8), InputError);
}

TEST(Scene, ParsesVolumesCameraAndOnlyTheEffectsNamed) {
    const Scene s = parseScene(R"({"volumes": ["a.adf"], "image": {"width": 64, "height": 32},
        "camera": {"view": "top", "fov": 30}, "effects": {"lod": 3, "normals": "cell"}})",
                               "s.json", "/data");
    EXPECT_EQ(s.volumeA, "/data/a.adf");
    EXPECT_FALSE(s.volumeB);
    EXPECT_EQ(s.width, 64);
    EXPECT_EQ(s.height, 32);
    EXPECT_EQ(s.view, View::Top);
    EXPECT_EQ(s.fovYDegrees, 30.0);
    EXPECT_EQ(s.settings.maxLevel, 3);
    EXPECT_EQ(s.settings.normals, NormalMode::Cell);
    EXPECT_FALSE(s.settings.isovalue);
    EXPECT_FALSE(s.settings.morphT);
    EXPECT_FALSE(s.settings.toLight) << "without 'light' the light rides with the camera";
    const Scene lit =
        parseScene(R"({"volumes": ["a.adf"], "light": {"direction": [1, 2, 3]}})", "l.json", "");
    ASSERT_TRUE(lit.settings.toLight);
    EXPECT_EQ(lit.settings.toLight->z, 3.0);
    const Adf& adf = test::testAdf(Shape::SphereComplete);
    ASSERT_GT(adf.depth, 3);
    EXPECT_EQ(effectsFor(adf, s.settings, false), kEffectLod | kEffectCellNormals)
        << "no morph, offset or colour code in this scene's program";

    const Scene m = parseScene(R"({"volumes": ["a.adf", "/abs/b.adf"],
        "camera": {"eye": [0, 0, 5], "target": [0, 0, 0]},
        "effects": {"morph": {"t": 0.25, "fit": true, "frames": 8}}})",
                               "m.json", "dir");
    EXPECT_EQ(m.volumeA, "dir/a.adf");
    EXPECT_EQ(*m.volumeB, "/abs/b.adf");
    ASSERT_TRUE(m.camera);
    EXPECT_EQ(m.camera->eye.z, 5.0);
    EXPECT_EQ(*m.settings.morphT, 0.25);
    EXPECT_TRUE(m.fitMorph);
    EXPECT_EQ(m.morphFrames, 8);
    // the second ADF's search may stop at its root (render_settings.h)
    EXPECT_EQ(effectsFor(adf, m.settings, false), kEffectMorph | kEffectRootCells);
}

TEST(Scene, BadScenesNameTheKeyOrFile) {
    const auto error = [](const std::string& text) {
        try {
            (void)parseScene(text, "bad.json", "");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_THAT(error(R"({"volumes": ["a.adf"], "colour": 1})"), HasSubstr("unknown key 'colour'"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf"], "effects": {"shadow": true}})"),
                HasSubstr("unknown key 'effects.shadow'"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf"], "effects": {"shadows": {"softness": -1}}})"),
                HasSubstr("'effects.shadows.softness' must be in (0, 1000]"));
    EXPECT_THAT(error(R"({"image": {"width": 4}})"), HasSubstr("'volumes' is missing"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf", "b.adf"], "effects": {"morph": {"t": 1.5}}})"),
                HasSubstr("'effects.morph.t' is 1.5"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf"], "effects": {"morph": {"t": 0.5}}})"),
                HasSubstr("needs two 'volumes'"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf", "b.adf"]})"), HasSubstr("no 'effects.morph'"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf"], "effects": {"normals": "flat"}})"),
                HasSubstr("'effects.normals' is 'flat'"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf"], "image": {"width": "wide"}})"),
                HasSubstr("'image.width' must be an integer"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf"], "camera": {"view": "behind"}})"),
                HasSubstr("'camera.view'"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf"], "light": {"direction": [0, 0, 0]}})"),
                HasSubstr("'light.direction' must not be zero"));
    EXPECT_THAT(error(R"({"volumes": ["a.adf"], "light": {"colour": [1, 1, 1]}})"),
                HasSubstr("unknown key 'light.colour'"));
    EXPECT_THAT(error("{not json"), HasSubstr("is not valid JSON"));
    try {
        (void)loadScene("/nonexistent/scene.json");
        FAIL();
    } catch (const IoError& e) {
        EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scene.json"));
    }
    const std::string dir = std::string(ADF_TEST_OUTPUT_DIR);
    std::filesystem::create_directories(dir);
    {
        std::ofstream f(dir + "/missing_volume.json");
        f << R"({"volumes": ["nowhere.adf"]})";
    }
    try {
        (void)loadScene(dir + "/missing_volume.json");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("nowhere.adf does not exist"));
    }
}

namespace {

/// Pixels of @p with that are darker than in @p without by more than @p by (of 255, summed over
/// RGB), and pixels brighter by more than 3 (rounding); both over the hits of @p without.
struct Darkening {
    int darker = 0, brighter = 0, hits = 0;
};

Darkening darkening(const Image& without, const Image& with, int by) {
    Darkening d;
    for (std::size_t i = 0; i < without.pixelCount(); ++i) {
        if (!without.isHit(i)) continue;
        ++d.hits;
        int a = 0, b = 0;
        for (int k = 0; k < 3; ++k) a += without.rgba[4 * i + k], b += with.rgba[4 * i + k];
        if (a - b > by) ++d.darker;
        if (b - a > 3) ++d.brighter;
    }
    return d;
}

} // namespace

// Soft shadows: a light along the torus's plane, from +x, is blocked by the near side of the ring
// where it would reach the far side's inner face; shadows only ever darken; the hits and depths do
// not change.
TEST(SoftShadows, TheRingShadowsItsFarSideAndNothingBrightens) {
    const Adf& adf = test::testAdf(Shape::Torus);
    CpuTracer tracer(adf);
    const Camera cam = cameraFor(surfaceBox(adf), View::Iso);
    RenderSettings plain;
    plain.toLight = Vec3(1.0, 0.0, 0.2);
    RenderSettings shadowed = plain;
    shadowed.shadows = SoftShadows{};
    const Image a = tracer.render(cam, plain, 96, 96), b = tracer.render(cam, shadowed, 96, 96);
    const Darkening d = darkening(a, b, 60);
    EXPECT_EQ(d.brighter, 0);
    EXPECT_GT(d.darker, d.hits / 50) << d.hits << " hits";
    EXPECT_EQ(a.depth, b.depth);
    // the shadow lies on the far (-x) side only: no pixel of the lit +x half is in full shadow
    const TraceSetup s = traceSetup(adf, tracer.range(), cam, shadowed, 96, 96, true);
    EXPECT_EQ(s.effects & kEffectSoftShadows, kEffectSoftShadows);
    int farSide = 0;
    for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 96; ++x) {
            const std::size_t i = std::size_t(y) * 96 + std::size_t(x);
            if (!a.isHit(i)) continue;
            int da = 0;
            for (int k = 0; k < 3; ++k) da += a.rgba[4 * i + k] - b.rgba[4 * i + k];
            if (da <= 60) continue;
            const Vec3 p = cam.eye + double(a.depth[i]) * glm::normalize(s.pixelDirection(x, y));
            farSide += p.x < 0.2;
        }
    EXPECT_GT(farSide, d.darker * 9 / 10);
}

// Ambient occlusion darkens the torus's hole (where the ring is near along the normal) more than
// its outer rim, and never brightens.
TEST(AmbientOcclusion, TheHoleIsDarkerThanTheRim) {
    const Adf& adf = test::testAdf(Shape::Torus);
    CpuTracer tracer(adf);
    const Camera cam = cameraFor(surfaceBox(adf), View::Iso);
    RenderSettings occluded;
    occluded.ao = AmbientOcclusion{8, 0.7}; // beyond the hole's radius: the ring across is near
    const Image a = tracer.render(cam, {}, 96, 96), b = tracer.render(cam, occluded, 96, 96);
    const Darkening d = darkening(a, b, 6);
    EXPECT_EQ(d.brighter, 0);
    EXPECT_GT(d.darker, d.hits / 20);
    EXPECT_EQ(a.depth, b.depth);
    // darkening by distance from the axis: the inner half of the ring loses more than the outer
    const TraceSetup s = traceSetup(adf, tracer.range(), cam, occluded, 96, 96, true);
    double inner = 0, outer = 0;
    int nInner = 0, nOuter = 0;
    for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 96; ++x) {
            const std::size_t i = std::size_t(y) * 96 + std::size_t(x);
            if (!a.isHit(i)) continue;
            const Vec3 p = cam.eye + double(a.depth[i]) * glm::normalize(s.pixelDirection(x, y));
            int da = 0;
            for (int k = 0; k < 3; ++k) da += a.rgba[4 * i + k] - b.rgba[4 * i + k];
            const double r = std::hypot(p.x, p.y);
            if (r < 0.55) inner += da, ++nInner;
            if (r > 0.85) outer += da, ++nOuter;
        }
    ASSERT_GT(nInner, 50);
    ASSERT_GT(nOuter, 50);
    EXPECT_GT(inner / nInner, 2.0 * outer / nOuter);
}

TEST(SoftShadows, BadSettingsAndMorphsAreClearErrors) {
    const Adf& adf = test::testAdf(Shape::Torus);
    CpuTracer tracer(adf);
    const Camera cam = cameraFor(surfaceBox(adf), View::Iso);
    RenderSettings s;
    s.shadows = SoftShadows{0.0};
    EXPECT_THROW((void)tracer.render(cam, s, 8, 8), InputError);
    s = {};
    s.ao = AmbientOcclusion{0, 0.0};
    EXPECT_THROW((void)tracer.render(cam, s, 8, 8), InputError);
    s.ao = AmbientOcclusion{4, -1.0};
    EXPECT_THROW((void)tracer.render(cam, s, 8, 8), InputError);
    tracer.setMorph(test::testAdf(Shape::SphereComplete));
    s = {};
    s.morphT = 0.5;
    s.shadows = SoftShadows{};
    try {
        (void)tracer.render(cam, s, 8, 8);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("not implemented for morphs"));
    }
    const Scene scene = parseScene(
        R"({"volumes": ["a.adf"], "effects": {"shadows": {"softness": 4}, "ao": true}})", "s", "");
    ASSERT_TRUE(scene.settings.shadows && scene.settings.ao);
    EXPECT_EQ(scene.settings.shadows->softness, 4.0);
    EXPECT_EQ(scene.settings.ao->samples, 5);
    EXPECT_EQ(effectsFor(adf, scene.settings, false), kEffectSoftShadows | kEffectAo);
    EXPECT_THROW(
        (void)parseScene(R"({"volumes": ["a.adf"], "effects": {"ao": {"steps": 3}}})", "s", ""),
        InputError);
}
