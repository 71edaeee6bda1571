// The CPU reference ray caster. Sphere tracing (Hart 1996) of a packed ADF as in Bastos & Celes
// 2008, section 4: enter at the root cube, query with coherence (adf::Query resumes from the
// level of the last query), step by the reconstructed distance minus the isovalue (scaled by
// 1 - relative for superficial ADFs), hit below the tolerance, give up at the iteration cap or
// when the ray leaves the cube. shaders/raycast.frag does the same steps in the same order; the
// shading is shared through shaders/include/adf/gpu/shading.h.

#include "cpu_tracer.h"

#include <adf/query/query.h>

#include <adf/gpu/shading.h>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace adf::render {

bool intersectBox(const Vec3& origin, const Vec3& direction, const Vec3& boxMin, const Vec3& boxMax,
                  double& tNear, double& tFar) {
    tNear = -std::numeric_limits<double>::infinity();
    tFar = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (direction[a] == 0.0) {
            if (origin[a] < boxMin[a] || origin[a] > boxMax[a]) return false;
            continue;
        }
        const double inv = 1.0 / direction[a];
        double t0 = (boxMin[a] - origin[a]) * inv;
        double t1 = (boxMax[a] - origin[a]) * inv;
        if (t0 > t1) std::swap(t0, t1);
        tNear = std::max(tNear, t0);
        tFar = std::min(tFar, t1);
    }
    return tFar >= std::max(tNear, 0.0);
}

bool intersectUnitCube(const Vec3& origin, const Vec3& direction, double& tNear, double& tFar) {
    return intersectBox(origin, direction, Vec3(0.0), Vec3(1.0), tNear, tFar);
}

CpuTracer::CpuTracer(const Adf& adf) : mAdf(&adf), mRange(voxelRange(adf)) {}

namespace {

/// Distance of one volume at unit point @p u of its cube, world units. Outside the cube (a morph's
/// box is the union of both cubes) the distance at the nearest cube point grows by the way out.
struct Sample {
    Query::Cell cell;
    Vec3 inside{0.0}; // u clamped into the cube
    double distance = 0.0;
};

Sample sampleVolume(Query& query, const Adf& adf, const Vec3& u, bool extend) {
    Sample r;
    r.inside = extend ? glm::clamp(u, Vec3(0.0), Vec3(1.0)) : u;
    r.cell = query.locate(r.inside);
    r.distance = query.filterVoxels(query.texelCoord(r.cell));
    if (extend) r.distance += glm::length(u - r.inside) * adf.frame.size;
    return r;
}

Vec3 volumeNormal(Query& query, const Adf& adf, const Vec3& inside, bool cellNormals) {
    const Vec3 world = adf.frame.toWorld(inside);
    return cellNormals ? query.gradient(world) : query.normal(world);
}

RayHit traceWith(Query& query, Query* queryB, const Adf& adf, const Adf* adfB, const TraceSetup& s,
                 const Vec3& origin, const Vec3& direction) {
    RayHit r;
    double tNear = 0.0, tFar = 0.0;
    if (!intersectBox(origin, direction, s.boxMin, s.boxMax, tNear, tFar)) return r;
    double t = std::max(tNear, 0.0);
    const double iso = (s.effects & kEffectOffset) ? s.isovalue : 0.0;
    const double invSize = 1.0 / s.frameSize;
    const bool morph = (s.effects & kEffectMorph) && queryB && adfB;
    const bool cellNormals = (s.effects & kEffectCellNormals) != 0;
    for (int it = 0; it < s.maxIterations; ++it) {
        const Vec3 p = origin + t * direction;
        const Sample a = sampleVolume(query, adf, p, morph);
        double f = a.distance;
        Sample b;
        if (morph) {
            b = sampleVolume(*queryB, *adfB, p * s.morph.scale + s.morph.offset, true);
            f = (1.0 - s.morphT) * a.distance + s.morphT * s.morph.distanceScale * b.distance;
        }
        const double d = (f - iso) * invSize;
        r.iterations = it + 1;
        if (d < s.toleranceUnit) {
            r.hit = true;
            r.tUnit = t;
            r.point = p;
            r.level = a.cell.level;
            Vec3 n = volumeNormal(query, adf, a.inside, cellNormals);
            if (morph) {
                const Vec3 nb = volumeNormal(*queryB, *adfB, b.inside, cellNormals);
                n = (1.0 - s.morphT) * n + s.morphT * nb;
                if (s.morphT >= 0.5) r.level = b.cell.level;
            }
            const double len = glm::length(n);
            r.normal = len > 0.0 ? n / len : -direction;
            return r;
        }
        t += ((s.effects & kEffectScaledStep) ? s.stepScale : 1.0) * d;
        if (t > tFar) break;
    }
    return r;
}

} // namespace

RayHit CpuTracer::trace(const TraceSetup& setup, const Vec3& origin, const Vec3& direction) const {
    const int cap = (setup.effects & kEffectLod) ? setup.maxLevel : -1;
    Query query(*mAdf, cap);
    query.setCoherent(mCoherent);
    if (mMorph.adf) {
        Query queryB(*mMorph.adf, cap);
        queryB.setCoherent(mCoherent);
        return traceWith(query, &queryB, *mAdf, mMorph.adf, setup, origin, direction);
    }
    return traceWith(query, nullptr, *mAdf, nullptr, setup, origin, direction);
}

void CpuTracer::setMorph(const Adf& b, bool fitToA) {
    mMorph.adf = &b;
    mMorph.range = voxelRange(b);
    mMorph.frame = morphFrame(*mAdf, b, fitToA);
}

Image CpuTracer::render(const Camera& camera, const RenderSettings& settings, int width,
                        int height) const {
    const TraceSetup s = traceSetup(*mAdf, mRange, camera, settings, width, height, true, mMorph);
    Image image;
    image.resize(width, height);
    const glm::vec3 toLight(s.toLight);
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
        const int cap = (s.effects & kEffectLod) ? s.maxLevel : -1;
        Query query(*mAdf, cap);
        query.setCoherent(mCoherent);
        std::unique_ptr<Query> queryB;
        if (mMorph.adf) {
            queryB = std::make_unique<Query>(*mMorph.adf, cap);
            queryB->setCoherent(mCoherent);
        }
        for (int y = rows.begin(); y != rows.end(); ++y)
            for (int x = 0; x < width; ++x) {
                const Vec3 dir = glm::normalize(s.pixelDirection(x, y));
                const RayHit r = traceWith(query, queryB.get(), *mAdf, mMorph.adf, s, s.eye, dir);
                const std::size_t i = std::size_t(y) * std::size_t(width) + std::size_t(x);
                image.iterations[i] = r.iterations;
                glm::vec3 rgb(0.f);
                float alpha = 0.f;
                if (r.hit) {
                    const glm::vec3 n(r.normal);
                    image.depth[i] = float(r.tUnit * s.frameSize);
                    image.normal[3 * i + 0] = n.x;
                    image.normal[3 * i + 1] = n.y;
                    image.normal[3 * i + 2] = n.z;
                    image.level[i] = r.level;
                    const glm::vec3 base = (s.effects & kEffectLevelColor)
                                               ? gpu::adf_levelColor(r.level)
                                               : gpu::adf_baseColor();
                    rgb = gpu::adf_phong(base, n, -glm::vec3(dir), toLight);
                    alpha = 1.f;
                }
                if (s.effects & kEffectIterationColor) {
                    rgb = gpu::adf_heatColor(float(r.iterations) / float(s.maxIterations));
                    alpha = 1.f;
                }
                const float c[4] = {rgb.x, rgb.y, rgb.z, alpha};
                for (int k = 0; k < 4; ++k)
                    image.rgba[4 * i + std::size_t(k)] =
                        std::uint8_t(std::clamp(c[k], 0.f, 1.f) * 255.f + 0.5f);
            }
    });
    return image;
}

} // namespace adf::render
