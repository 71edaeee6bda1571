// The brute-force reference of the CPU and GL cell walk: small steps and a fresh cell
// search at every step, exact per-cell roots (ray_cell.h's cubic, in double). It shares the
// tracer's per-cell cubic and its root isolation, which tests/render check against dense sampling
// of the trilinear function on their own; what it does not share is everything a false miss could
// come from: the Lipschitz skip, the face nudge, the coherent search and the float arithmetic.

#include "reference/reference_trace.h"

#include <adf/query/query.h>

#include <adf/gpu/ray_cell.h>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

namespace adf::render {

double referenceHit(const Adf& adf, const TraceSetup& s, const Vec3& origin, const Vec3& direction,
                    double stepUnit) {
    double tNear = 0.0, tFar = 0.0;
    if (!intersectUnitCube(origin, direction, tNear, tFar)) return -1.0;
    const int cap = (s.effects & kEffectLod) ? s.maxLevel : -1;
    Query query(adf, cap);
    query.setCoherent(false);
    const double iso = (s.effects & kEffectOffset) ? s.isovalue : 0.0;
    constexpr double kGap = 1e-9; // past a cell's exit: far below the finest cell (2^-20)
    for (double t = std::max(tNear, 0.0); t < tFar;) {
        const Vec3 u = origin + t * direction;
        const Query::Cell cell = query.locate(u);
        float raw[8];
        query.corners(cell, raw);
        const gpu::AdfCorners<double> c{raw[0], raw[1], raw[2], raw[3],
                                        raw[4], raw[5], raw[6], raw[7]};
        const double n = double(std::uint32_t(1) << cell.level);
        const Vec3 coord(cell.coord[0], cell.coord[1], cell.coord[2]);
        const Vec3 p = glm::clamp(u * n - coord, Vec3(0.0), Vec3(1.0));
        const double sExit =
            std::min({gpu::adf_axisExit(p.x, direction.x), gpu::adf_axisExit(p.y, direction.y),
                      gpu::adf_axisExit(p.z, direction.z)});
        const double sStep = std::min(sExit, stepUnit * n);
        const auto g =
            gpu::adf_rayCubic(c, p.x, p.y, p.z, direction.x, direction.y, direction.z, iso);
        const double root = gpu::adf_firstRoot(g, sStep);
        if (root >= 0.0) return t + root / n;
        t += sStep / n + (sStep < stepUnit * n ? kGap : 0.0);
    }
    return -1.0;
}

MissCount countFalseMisses(const CpuTracer& tracer, const TraceSetup& s, double stepUnit,
                           double slackUnit) {
    std::atomic<std::uint64_t> refHits{0}, hits{0}, falseMisses{0}, extra{0};
    double maxDiff = 0.0;
    std::mutex m;
    tbb::parallel_for(tbb::blocked_range<int>(0, s.height), [&](const tbb::blocked_range<int>& r) {
        std::uint64_t rh = 0, th = 0, fm = 0, ex = 0;
        double md = 0.0;
        for (int y = r.begin(); y != r.end(); ++y)
            for (int x = 0; x < s.width; ++x) {
                const Vec3 dir = glm::normalize(s.pixelDirection(x, y));
                const double ref = referenceHit(tracer.adf(), s, s.eye, dir, stepUnit);
                const RayHit hit = tracer.trace(s, s.eye, dir);
                rh += ref >= 0.0;
                th += hit.hit;
                if (ref >= 0.0 && (!hit.hit || hit.tUnit > ref + slackUnit)) ++fm;
                if (hit.hit && (ref < 0.0 || hit.tUnit < ref - slackUnit)) ++ex;
                if (ref >= 0.0 && hit.hit) md = std::max(md, std::abs(hit.tUnit - ref));
            }
        refHits += rh, hits += th, falseMisses += fm, extra += ex;
        const std::lock_guard<std::mutex> lock(m);
        maxDiff = std::max(maxDiff, md);
    });
    MissCount c;
    c.rays = std::uint64_t(s.width) * std::uint64_t(s.height);
    c.referenceHits = refHits;
    c.tracerHits = hits;
    c.falseMisses = falseMisses;
    c.extraHits = extra;
    c.maxDepthDiffUnit = maxDiff;
    return c;
}

} // namespace adf::render
