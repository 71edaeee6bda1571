// The ray caster on real level sets (issue 13): hits on an OpenVDB sphere lie within the ADF's
// bound of the level set it was built from and agree with OpenVDB's LevelSetRayIntersector, and
// the cell walk has no false misses against its brute-force reference on the real meshes the
// benchmarks use (thin tubes, sharp edges, grazing views). adf_bench_rays counts them on 10^6 rays.

#include "vdb_test_util.h"

#include <adf/adf.h>
#include <adf/openvdb/vdb.h>
#include <render/camera.h>
#include <render/cpu_tracer.h>
#include <render/reference_trace.h>
#include <render/trace_setup.h>

#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/RayIntersector.h>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

// The false-miss count in CI form: the bench meshes at a small resolution (thin tubes:
// knot1; sharp edges: fandisk; the armadillo's fingers and ears), five views each (a grazing one
// among them), 2 * 10^5 rays against the brute-force reference; adf_bench_rays --misses runs the
// 10^6 of the issue at the bench's resolution.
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
