// The ray caster on real level sets: hits on an OpenVDB sphere lie within the ADF's
// bound of the level set it was built from and agree with OpenVDB's LevelSetRayIntersector, and
// the cell walk has no false misses against its brute-force reference on the real meshes the
// benchmarks use (thin tubes, sharp edges, grazing views). adf_bench_rays counts them on 10^6 rays.
// The hard case of depth 15 from a VDB level set is here too: its last check renders.

#include "reference/reference_trace.h"
#include "vdb_test_util.h"

#include <adf/adf.h>
#include <adf/openvdb/check.h>
#include <adf/openvdb/vdb.h>
#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/trace_setup.h>

#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetPlatonic.h>
#include <openvdb/tools/RayIntersector.h>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace adf;
using namespace adf::render;
using namespace adf::test;

namespace {

/// The default conversion of `adf convert`: superficial, bound half a voxel, the finest cell one
/// voxel.
Adf convertDefault(const vdb::ImportedField& in) {
    BuildOptions o;
    o.mode = Mode::Superficial;
    o.maxError = 0.5 * in.source.voxelSize;
    o.maxDepth = 0;
    Adf adf = buildAdf(*in.field, o);
    adf.source = in.source;
    return adf;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

/// Cameras of a false-miss count: the presets, and a grazing one in the plane of the top of the
/// surface box, looking along it.
std::vector<Camera> missCameras(const Adf& adf) {
    const Box box = surfaceBox(adf);
    std::vector<Camera> cams;
    for (View v : {View::Front, View::Side, View::Top, View::Iso})
        cams.push_back(cameraFor(box, v));
    Camera graze;
    const double lift = 0.25 * box.size().y; // through the upper part: long tangent runs
    graze.eye = Vec3(box.center().x, box.max.y - lift, box.center().z + 2.5 * box.size().z);
    graze.target = Vec3(box.center().x, box.max.y - lift, box.center().z);
    cams.push_back(graze);
    return cams;
}

} // namespace

// A sphere level set made by OpenVDB (radius 30 voxels), converted with the defaults, rendered in
// three views: every hit is within the ADF's bound of the level set's own trilinear field (the
// field the bound is proven against), and on the rays both hit, within the bound (along the ray,
// over the cosine) of LevelSetRayIntersector's zero crossing.
TEST(VdbHits, SphereHitsWithinTheBoundAndAgreeWithLevelSetRayIntersector) {
    const float voxel = 0.1f, radius = 3.0f;
    const auto grid = sphere(radius, voxel, "sphere", 3.f);
    const vdb::ImportedField in = vdb::levelSetField(grid, {}, "sphere");
    const Adf adf = convertDefault(in);
    ASSERT_TRUE(adf.bound.exact);
    const double bound = adf.bound.absolute;
    CpuTracer tracer(adf);
    openvdb::tools::LevelSetRayIntersector<openvdb::FloatGrid> lsri(*grid);
    const auto acc = grid->getConstAccessor();
    const openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler>
        sampler(acc, grid->transform());
    const double rounding = 8.0 * std::ldexp(1.0, -23) * adf.frame.size;
    int hits = 0, both = 0;
    double maxField = 0.0, maxAlong = 0.0;
    std::vector<double> trueDist, lsriDiff;
    for (View v : {View::Front, View::Iso, View::Top}) {
        const Camera cam = cameraFor(surfaceBox(adf), v);
        const TraceSetup s = traceSetup(adf, tracer.range(), cam, {}, 96, 96, true);
        for (int y = 0; y < 96; ++y)
            for (int x = 0; x < 96; ++x) {
                const Vec3 dir = glm::normalize(s.pixelDirection(x, y));
                const RayHit h = tracer.trace(s, s.eye, dir);
                const Vec3 eyeW = adf.frame.toWorld(s.eye);
                openvdb::math::Ray<double> ray(openvdb::Vec3d(eyeW.x, eyeW.y, eyeW.z),
                                               openvdb::Vec3d(dir.x, dir.y, dir.z));
                openvdb::Vec3d xyz;
                double tv = 0.0;
                const bool vh = lsri.intersectsWS(ray, xyz, tv);
                if (!h.hit) continue;
                ++hits;
                const Vec3 p = adf.frame.toWorld(h.point);
                const double field = sampler.wsSample(openvdb::Vec3d(p.x, p.y, p.z));
                maxField = std::max(maxField, std::abs(field));
                ASSERT_LE(std::abs(field), bound + rounding)
                    << "pixel " << x << "," << y << " view " << int(v);
                trueDist.push_back((glm::length(p) - radius) / voxel);
                if (!vh) continue;
                ++both;
                // cosine between the ray and the sphere's normal at the hit
                const double c = std::abs(glm::dot(glm::normalize(p), dir));
                if (c < 0.3) continue;
                const double dt = std::abs(h.tUnit * adf.frame.size - tv);
                lsriDiff.push_back(dt / voxel);
                maxAlong = std::max(maxAlong, dt * c);
                EXPECT_LE(dt * c, bound + rounding)
                    << "pixel " << x << "," << y << " view " << int(v) << ": adf t "
                    << h.tUnit * adf.frame.size << ", LevelSetRayIntersector t " << tv;
            }
    }
    std::printf("[ figures  ] sphere r=%g voxels, bound %.3g voxel: %d hits, |field| max %.3g "
                "voxel, true distance median %.3g max %.3g voxel; vs LevelSetRayIntersector on %d "
                "rays: |dt| median %.3g voxel, max |dt cos| %.3g voxel\n",
                radius / voxel, bound / voxel, hits, maxField / voxel, median(trueDist),
                trueDist.empty()
                    ? 0.0
                    : std::max(std::abs(*std::min_element(trueDist.begin(), trueDist.end())),
                               *std::max_element(trueDist.begin(), trueDist.end())),
                both, median(lsriDiff), maxAlong / voxel);
    EXPECT_GT(hits, 3 * 96 * 96 / 4 / 2);
    EXPECT_GT(both, hits * 9 / 10);
}

// The false-miss count in CI form: the bench meshes at a small resolution (thin tubes: knot1;
// sharp edges: fandisk; the armadillo's fingers and ears), five views each (a grazing one among
// them), 2 * 10^5 rays against the brute-force reference; adf_bench_rays --misses counts 10^6 rays
// at the bench's resolution.
TEST(CertifiedStepping, NoFalseMissesOnTheBenchMeshes) {
    std::uint64_t rays = 0, refHits = 0, falseMisses = 0, extra = 0;
    for (const char* mesh : {"knot1.off", "fandisk.off", "armadillo.off"}) {
        vdb::MeshOptions mo;
        mo.resolution = 48;
        const vdb::ImportedField in = vdb::importMesh(kMeshes + "/" + mesh, mo);
        const Adf adf = convertDefault(in);
        CpuTracer tracer(adf);
        const double finest = std::ldexp(1.0, -adf.depth);
        for (const Camera& cam : missCameras(adf)) {
            const TraceSetup s = traceSetup(adf, tracer.range(), cam, {}, 116, 116, false);
            const MissCount m = countFalseMisses(tracer, s, finest / 4.0, 1e-5);
            rays += m.rays, refHits += m.referenceHits;
            falseMisses += m.falseMisses, extra += m.extraHits;
            EXPECT_EQ(m.falseMisses, 0u) << mesh;
            EXPECT_EQ(m.extraHits, 0u) << mesh;
        }
    }
    std::printf("[ figures  ] %llu rays, %llu reference hits, %llu false misses, %llu extra hits\n",
                (unsigned long long)rays, (unsigned long long)refHits,
                (unsigned long long)falseMisses, (unsigned long long)extra);
    EXPECT_GE(rays, 200000u);
    EXPECT_GT(refHits, rays / 10);
}

// Depth 15 from a VDB level set (hard case): one level set holding a sphere (radius 10
// voxels) and a cube (20 voxels a side) 24000 voxels apart along x, 18000 along y and 12000 along
// z, written to a file and converted as `adf convert` does (vdb::convertFile, its defaults: bound
// half a voxel, finest cell one voxel). The domain cube is then 2^15 voxels and the cube's edges
// need cells of one voxel: depth 15. What a user relies on: the ADF is 15 levels deep and reads
// back from its file so; every active voxel of the source is within the claimed bound after the
// round trip; queries near both blobs are within the bound of OpenVDB's BoxSampler on the source,
// and between them within the bound of the true distance; `adf check` passes; the CPU tracer sees
// both blobs, every hit on the source's surface within the bound.
TEST(HardCase, Depth15FromVdbLevelSet) {
    TempDir dir;
    vdb::initializeOpenVdb();
    const float vs = 0.05f;
    const openvdb::Vec3f sphereAt = openvdb::Vec3f(12000.f, 9000.f, -6000.f) * vs;
    const openvdb::Vec3f cubeAt = openvdb::Vec3f(-12000.f, -9000.f, 6000.f) * vs;
    const float radius = 10.f * vs;
    auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, sphereAt, vs, 3.f);
    grid->tree().merge(
        openvdb::tools::createLevelSetCube<openvdb::FloatGrid>(20.f * vs, cubeAt, vs, 3.f)->tree());
    grid->setName("blobs");
    writeVdb(dir.file("blobs.vdb"), {grid});

    vdb::ConvertOptions options;
    options.build.maxDepth = 0; // `adf convert`'s default: down to one voxel
    const vdb::ConvertResult r = vdb::convertFile(dir.file("blobs.vdb"), options);
    saveAdf(r.adf, dir.file("blobs.adf"));
    const Adf adf = loadAdf(dir.file("blobs.adf"));
    EXPECT_EQ(adf.options.maxDepth, 15);
    EXPECT_EQ(adf.depth, 15);
    EXPECT_DOUBLE_EQ(adf.frame.size, 32768.0 * vs);
    EXPECT_DOUBLE_EQ(adf.frame.cellSize(15), double(vs));
    ASSERT_TRUE(adf.bound.exact);

    // Round trip: every active voxel of the source.
    vdb::ExportReport report;
    const openvdb::FloatGrid::Ptr out = vdb::toLevelSet(adf, {}, &report);
    const VoxelCheck voxels = checkEveryActiveVoxel(*grid, *out, adf);
    EXPECT_EQ(voxels.beyond, 0u) << "of " << voxels.voxels << " active voxels";
    EXPECT_EQ(voxels.wrongSign, 0u);
    EXPECT_EQ(voxels.voxels, grid->activeVoxelCount());

    // Queries near both blobs: points within half a voxel of band voxels at least 2 voxels inside
    // the band (all 8 neighbours are band voxels), against BoxSampler on the source.
    std::vector<openvdb::Coord> band[2];
    const float inner = grid->background() - 2.f * vs;
    for (auto it = grid->tree().cbeginValueOn(); it; ++it)
        if (std::abs(*it) < inner) band[it.getCoord().x() < 0 ? 1 : 0].push_back(it.getCoord());
    const openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> source(*grid);
    std::mt19937_64 rng(15);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    Query q(adf);
    for (int blob = 0; blob < 2; ++blob) {
        ASSERT_GT(band[blob].size(), 1000u) << "blob " << blob;
        int bad = 0;
        double worst = 0.0;
        for (int n = 0; n < 20000; ++n) {
            const openvdb::Coord c = band[blob][std::size_t(rng() % band[blob].size())];
            const openvdb::Vec3d w =
                grid->indexToWorld(openvdb::Vec3d(c.x() + u(rng), c.y() + u(rng), c.z() + u(rng)));
            const double want = source.wsSample(w);
            const double err = std::abs(q.distance(Vec3(w[0], w[1], w[2])) - want);
            worst = std::max(worst, err);
            if (err > vdb::claimedBound(adf, want) + slack(vs, want) && bad++ < 5)
                ADD_FAILURE() << "blob " << blob << ", point " << w << ": ADF off BoxSampler by "
                              << err;
        }
        EXPECT_EQ(bad, 0) << "blob " << blob;
        std::printf("[ figures  ] depth 15, blob %d: max |ADF - BoxSampler| %.3g voxel\n", blob,
                    worst / vs);
    }
    // The sphere's centre and the midpoint between the blobs (~15000 voxels from both), against
    // the true distance to the sphere (the nearer blob there: the cube lies 14990 voxels away).
    const Vec3 centre(sphereAt.x(), sphereAt.y(), sphereAt.z());
    const double inside = q.distance(centre);
    EXPECT_NEAR(inside, -radius, vdb::claimedBound(adf, -radius) + 0.5 * vs);
    const Vec3 between(0.5 * (sphereAt.x() + cubeAt.x()), 0.5 * (sphereAt.y() + cubeAt.y()),
                       0.5 * (sphereAt.z() + cubeAt.z()));
    const double truth = glm::length(between - centre) - radius;
    EXPECT_NEAR(q.distance(between), truth, vdb::claimedBound(adf, truth));

    // `adf check`: the recorded source re-imported and sampled in the whole domain.
    const vdb::ImportedField again = vdb::reimportSource(adf);
    const vdb::CheckReport check = vdb::checkAdf(adf, *again.field, {20000, 3});
    EXPECT_TRUE(check.passed()) << check.text();

    // The CPU tracer, a camera 40 voxels from each blob: both seen, every hit on the source's
    // surface within the bound, in cells of the finest levels.
    CpuTracer tracer(adf);
    const double rounding = 8.0 * std::ldexp(1.0, -23) * adf.frame.size;
    const auto acc = grid->getConstAccessor();
    const openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler>
        onSource(acc, grid->transform());
    int maxLevel = 0;
    for (const openvdb::Vec3f& at : {sphereAt, cubeAt}) {
        Camera cam;
        cam.target = Vec3(at.x(), at.y(), at.z());
        cam.eye = cam.target + glm::normalize(Vec3(0.3, 0.4, 1.0)) * (40.0 * vs);
        const TraceSetup setup = traceSetup(adf, tracer.range(), cam, {}, 48, 48, false);
        int hits = 0, off = 0;
        double worst = 0.0;
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 48; ++x) {
                const RayHit h =
                    tracer.trace(setup, setup.eye, glm::normalize(setup.pixelDirection(x, y)));
                if (!h.hit) continue;
                ++hits;
                maxLevel = std::max(maxLevel, h.level);
                const Vec3 p = adf.frame.toWorld(h.point);
                const double field = std::abs(onSource.wsSample(openvdb::Vec3d(p.x, p.y, p.z)));
                worst = std::max(worst, field);
                if (field > adf.bound.absolute + rounding && off++ < 5)
                    ADD_FAILURE() << "blob at " << at << ", pixel " << x << "," << y
                                  << ": the source is " << field << " at the hit";
            }
        EXPECT_GT(hits, 48 * 48 / 5) << "blob at " << at;
        EXPECT_EQ(off, 0) << "blob at " << at;
        std::printf("[ figures  ] depth 15, blob at %s: %d hits of 48^2, |source| at hits max "
                    "%.3g voxel\n",
                    at.str().c_str(), hits, worst / vs);
    }
    EXPECT_GE(maxLevel, 14); // 48^2 rays need not meet the few leaves of level 15

    std::printf("[ figures  ] depth 15: %llu band voxels, %llu cells, max round-trip error %.3g "
                "voxel, deepest level hit %d; export %.3g s\n",
                (unsigned long long)voxels.voxels, (unsigned long long)adf.cellCount,
                voxels.maxError / vs, maxLevel, report.seconds);
}
