// The CPU ray caster, the twin of shaders/raycast_trace.glsl on the same packed arrays through
// adf::Query (the core's mirror of the shader's cell search; Bastos & Celes 2008, sections 3.4 and
// 4). A frame walks each ray cell by cell through the isovalue's sublevel box (empty_space.h;
// outside it every cell is certified empty): the cell search resumes from the last cell (the
// paper's coherence), a cell under an empty ancestor leaves that ancestor's cube in one step, and
// any other cell is decided by the arithmetic of shaders/include/adf/gpu/ray_cell.h, whose
// opening comment proves the steps safe: a cell whose corners or Lipschitz bound certify it empty
// is left in one step, any other has the first root of its cubic found exactly. Hits lie on the
// reconstruction's zero set, not a tolerance in front of it. The arithmetic is float by default
// (the shader's) or double (the reference the tests compare with). Morph frames (two octrees) still
// sphere-trace the interpolated distance (paper section 5), with the hit bisected onto its zero
// set; see traceMorph. The shading is shared with the shader through
// shaders/include/adf/gpu/shading.h.

#include <adf/trace/cpu_tracer.h>

#include <adf/detail/trilinear.h>
#include <adf/query/query.h>

#include <adf/gpu/ray_cell.h>
#include <adf/gpu/shading.h>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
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

/// The shading normal at a hit in @p cell (located, Cell::local set), unit length; -dir if it
/// vanishes. The shader takes it from the same cell (raycast_trace.glsl).
Vec3 hitNormal(const Query& query, const Query::Cell& cell, bool cellNormals, const Vec3& dir) {
    const Vec3 n = cellNormals ? query.gradient(cell) : query.normal(cell);
    const double len = glm::length(n);
    return len > 0.0 ? n / len : -dir;
}

/// 2^-level for every level (a table: a division on the walk's critical path costs more).
template <typename R>
constexpr auto kUnitSide = [] {
    std::array<R, ADF_MAX_LEVEL + 1> side{};
    R v = R(1);
    for (auto& s : side) s = v, v *= R(0.5);
    return side;
}();

/// The cell walk of ray_cell.h in scalar R (float: the shader's arithmetic; double: the
/// reference), over the ray's part in the frame's box (the isovalue's sublevel box, outside which
/// every cell is certified empty; TraceSetup::boxMin). One iteration per cell: locate the cell of
/// the point u; if its parent's slot names an empty ancestor (@p emptyLevels, empty_space.h), that
/// ancestor's cube is the step; else take the cell's corners and decide it (all above the
/// isovalue, or the Lipschitz test; else the cubic's first root). Then step to the exit of what was
/// left and move u across the exit face so that the next search finds the neighbour beyond it.
template <typename R>
RayHit walkCells(Query& query, const TraceSetup& s, const std::uint16_t* emptyLevels,
                 Query::Resume* entry, const Vec3& origin, const Vec3& direction) {
    using V = glm::vec<3, R>;
    RayHit r;
    double tNear = 0.0, tFar = 0.0;
    if (!intersectBox(origin, direction, s.boxMin, s.boxMax, tNear, tFar)) return r;
    const V o(origin), d(direction);
    const R iso = R((s.effects & kEffectOffset) ? s.isovalue : 0.0);
    const R tEnd = R(tFar);
    R t = R(std::max(tNear, 0.0));
    V u = o + t * d;
    for (int it = 0; it < s.maxIterations; ++it) {
        r.iterations = it + 1;
        const std::uint32_t fixed[3] = {detail::toFixed(u.x), detail::toFixed(u.y),
                                        detail::toFixed(u.z)};
        if (it == 0 && entry) query.resumeFrom(*entry); // the last ray's first cell
        const Query::Cell cell = query.find(fixed);
        if (it == 0 && entry) *entry = query.resume();
        // the cube left in this step: the cell, or its empty ancestor
        int level = cell.level;
        std::uint32_t coord[3] = {cell.coord[0], cell.coord[1], cell.coord[2]};
        std::uint32_t skip = ADF_NO_SKIP;
        if (emptyLevels && cell.slot != ADF_ROOT_SLOT)
            skip = gpu::adf_skipLevel(emptyLevels[cell.slot],
                                      gpu::adf_octant(coord[0], coord[1], coord[2]),
                                      std::uint32_t(level));
        if (skip != ADF_NO_SKIP) {
            for (auto& c : coord) c >>= std::uint32_t(level) - skip;
            level = int(skip);
        }
        const R n = R(std::uint32_t(1) << level); // cubes per unit side
        const R side = kUnitSide<R>[level];       // 1 / n, exactly
        const V cube{R(coord[0]), R(coord[1]), R(coord[2])};
        const V p = glm::clamp((o + t * d) * n - cube, V(R(0)), V(R(1)));
        // The ray in the cube is p + sigma d, sigma in cube sides: the unit direction is also the
        // cube-local one.
        const V exits(gpu::adf_axisExit(p.x, d.x), gpu::adf_axisExit(p.y, d.y),
                      gpu::adf_axisExit(p.z, d.z));
        const R sExit = std::min(exits.x, std::min(exits.y, exits.z));
        if (skip == ADF_NO_SKIP) {
            float raw[8];
            query.corners(cell, raw);
            const gpu::AdfCorners<R> c{R(raw[0]), R(raw[1]), R(raw[2]), R(raw[3]),
                                       R(raw[4]), R(raw[5]), R(raw[6]), R(raw[7])};
            // all corners above the isovalue: empty; else the Lipschitz test, else the cubic
            const R g0 = gpu::adf_rayStart(c, p.x, p.y, p.z, iso);
            if (gpu::adf_minCorner(c) <= iso &&
                (g0 <= R(0) || g0 <= gpu::adf_rayLipschitz(c, d.x, d.y, d.z) * sExit)) {
                const gpu::AdfCubic<R> g = gpu::adf_rayCubic(c, p.x, p.y, p.z, d.x, d.y, d.z, iso);
                const gpu::AdfBracket<R> br = gpu::adf_firstBracket(g, sExit);
                if (br.a >= R(0)) {
                    r.hit = true;
                    r.tUnit = double(t) + double(gpu::adf_refineRoot(g, br)) / double(n);
                    r.point = origin + r.tUnit * direction;
                    r.level = cell.level;
                    // the normal in the hit cell (the point is in it, to rounding: clamped)
                    Query::Cell at = cell;
                    for (int a = 0; a < 3; ++a)
                        at.local[a] = detail::cellFraction(r.point[a], cell.level, cell.coord[a]);
                    r.normal =
                        hitNormal(query, at, (s.effects & kEffectCellNormals) != 0, direction);
                    return r;
                }
            }
        }
        t += sExit * side;
        if (!(t < tEnd)) break;
        // The next search point: the face neighbour's (ray_cell.h).
        u = o + t * d;
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
            u[a] = gpu::adf_nextSearch(u[a], cube[a], side, d[a], exits[a] <= sExit);
            inside = inside && u[a] > R(0) && u[a] < R(1);
        }
        if (!inside) break; // left the root cube
    }
    return r;
}

/// A morph frame (paper section 5): sphere tracing of f = (1 - t) dA + t dB. Within the tolerance
/// of the surface it probes forward by the distance plus half a tolerance until f reaches the
/// isovalue, then bisects the last step to the zero crossing (kMorphBisections halvings): hits lie
/// on the interpolated reconstruction's zero set, and a ray that passes the surface within the
/// tolerance without reaching it goes on (and misses), as in the cell walk. The steps are not
/// certified: the two octrees' cells do not nest, and outside its cube a volume's distance is
/// extended by the way out, which is not a cubic along the ray.
constexpr int kMorphBisections = 24;

RayHit traceMorph(Query& query, Query& queryB, const Adf& adf, const Adf& adfB, const TraceSetup& s,
                  const Vec3& origin, const Vec3& direction) {
    RayHit r;
    double tNear = 0.0, tFar = 0.0;
    if (!intersectBox(origin, direction, s.boxMin, s.boxMax, tNear, tFar)) return r;
    const double iso = (s.effects & kEffectOffset) ? s.isovalue : 0.0;
    const bool cellNormals = (s.effects & kEffectCellNormals) != 0;
    Sample a, b;
    // f minus the isovalue at ray parameter t, unit-cube units; a and b hold its samples
    const auto field = [&](double t) {
        const Vec3 p = origin + t * direction;
        a = sampleVolume(query, adf, p, true);
        b = sampleVolume(queryB, adfB, p * s.morph.scale + s.morph.offset, true);
        const double f =
            (1.0 - s.morphT) * a.distance + s.morphT * s.morph.distanceScale * b.distance;
        return (f - iso) / s.frameSize;
    };
    double t = std::max(tNear, 0.0), tOutside = -1.0; // tOutside: the last t with f > iso
    for (int it = 0; it < s.maxIterations; ++it) {
        const double d = field(t);
        r.iterations = it + 1;
        if (d <= 0.0) {
            if (tOutside >= 0.0) {
                double lo = tOutside, hi = t;
                for (int k = 0; k < kMorphBisections; ++k) {
                    const double mid = 0.5 * (lo + hi);
                    (field(mid) > 0.0 ? lo : hi) = mid;
                }
                t = hi;
                (void)field(t);
            }
            r.hit = true;
            r.tUnit = t;
            r.point = origin + t * direction;
            r.level = s.morphT >= 0.5 ? b.cell.level : a.cell.level;
            const Vec3 n = (1.0 - s.morphT) * volumeNormal(query, adf, a.inside, cellNormals) +
                           s.morphT * volumeNormal(queryB, adfB, b.inside, cellNormals);
            const double len = glm::length(n);
            r.normal = len > 0.0 ? n / len : -direction;
            return r;
        }
        tOutside = t;
        t += d < s.toleranceUnit ? d + 0.5 * s.toleranceUnit
                                 : ((s.effects & kEffectScaledStep) ? s.stepScale : 1.0) * d;
        if (t > tFar) break;
    }
    return r;
}

RayHit traceWith(Query& query, Query* queryB, const Adf& adf, const Adf* adfB, const TraceSetup& s,
                 const std::uint16_t* emptyLevels, Query::Resume* entry, TracePrecision precision,
                 const Vec3& origin, const Vec3& direction) {
    if ((s.effects & kEffectMorph) && queryB && adfB)
        return traceMorph(query, *queryB, adf, *adfB, s, origin, direction);
    return precision == TracePrecision::Float
               ? walkCells<float>(query, s, emptyLevels, entry, origin, direction)
               : walkCells<double>(query, s, emptyLevels, entry, origin, direction);
}

/// Distance minus the isovalue at unit point @p u, unit-cube units; outside the cube, the
/// distance at the nearest cube point grown by the way out (as sampleVolume).
double unitDistance(Query& query, const Adf& adf, const TraceSetup& s, double iso, const Vec3& u) {
    const Vec3 inside = glm::clamp(u, Vec3(0.0), Vec3(1.0));
    return (query.distance(adf.frame.toWorld(inside)) - iso) / s.frameSize +
           glm::length(u - inside);
}

/// The soft-shadow effect's light fraction at hit @p p (unit) whose viewer-facing normal is
/// @p n: a ray sphere-traced from just off the surface towards the light, shade by the penumbra
/// term of shading.h, 0 where it meets the surface (within a tolerance), 1 past the root cube.
float softShadow(Query& query, const Adf& adf, const TraceSetup& s, double iso, const Vec3& p,
                 const Vec3& n) {
    const Vec3 o = p + s.shadowStartUnit * n;
    double tNear = 0.0, tFar = 0.0;
    if (!intersectUnitCube(o, s.toLight, tNear, tFar)) return 1.f;
    float shade = 1.f;
    double t = 0.0;
    for (int it = 0; it < s.maxIterations && t < tFar; ++it) {
        const double d = unitDistance(query, adf, s, iso, o + t * s.toLight);
        if (d < s.toleranceUnit) return 0.f;
        shade = gpu::adf_penumbra(shade, float(s.shadowSoftness), float(d),
                                  float(t + s.shadowStartUnit));
        t += std::max(d, s.toleranceUnit);
    }
    return std::clamp(shade, 0.f, 1.f);
}

/// The ambient-occlusion effect's ambient fraction at hit @p p with viewer-facing normal @p n.
float ambientOcclusion(Query& query, const Adf& adf, const TraceSetup& s, double iso, const Vec3& p,
                       const Vec3& n) {
    float occlusion = 0.f, total = 0.f;
    const double radius = s.aoStepUnit * s.aoSamples;
    for (int i = 1; i <= s.aoSamples; ++i) {
        const float h = float(radius) * gpu::adf_aoHeight(i, s.aoSamples);
        const float d = float(unitDistance(query, adf, s, iso, p + double(h) * n));
        occlusion += gpu::adf_aoWeight(i) * std::max(h - d, 0.f);
        total += gpu::adf_aoWeight(i) * h;
    }
    return gpu::adf_aoFactor(occlusion, total);
}

/// @p s with the ray's box the whole root cube (a walk that skips no empty space); morphs as
/// they are.
TraceSetup inCube(TraceSetup s) {
    if (!(s.effects & kEffectMorph)) s.boxMin = Vec3(0.0), s.boxMax = Vec3(1.0);
    return s;
}

} // namespace

RayHit CpuTracer::trace(const TraceSetup& setup, const Vec3& origin, const Vec3& direction) const {
    const int cap = (setup.effects & kEffectLod) ? setup.maxLevel : -1;
    Query query(*mAdf, cap);
    query.setCoherent(mCoherent);
    if (mMorph.adf) {
        Query queryB(*mMorph.adf, cap);
        queryB.setCoherent(mCoherent);
        return traceWith(query, &queryB, *mAdf, mMorph.adf, setup, nullptr, nullptr, mPrecision,
                         origin, direction);
    }
    const auto empty = emptyLevelsFor(setup);
    return traceWith(query, nullptr, *mAdf, nullptr, mSkipEmptySpace ? setup : inCube(setup),
                     empty ? empty->data() : nullptr, nullptr, mPrecision, origin, direction);
}

std::shared_ptr<const EmptyTable> CpuTracer::emptyLevelsFor(const TraceSetup& setup) const {
    if ((setup.effects & kEffectMorph) || !mSkipEmptySpace) return nullptr;
    return mEmpty.get(mRange.subtrees, (setup.effects & kEffectOffset) ? setup.isovalue : 0.0);
}

void CpuTracer::setMorph(const Adf& b, bool fitToA) {
    mMorph.adf = &b;
    mMorph.range = voxelRange(b);
    mMorph.frame = morphFrame(*mAdf, b, fitToA);
}

Image CpuTracer::render(const Camera& camera, const RenderSettings& settings, int width,
                        int height) const {
    Image image;
    render(camera, settings, width, height, image);
    return image;
}

void CpuTracer::render(const Camera& camera, const RenderSettings& settings, int width, int height,
                       Image& image) const {
    TraceSetup s = traceSetup(*mAdf, mRange, camera, settings, width, height, true, mMorph);
    if (!mSkipEmptySpace) s = inCube(s);
    image.reshape(width, height);
    const auto empty = emptyLevelsFor(s);
    const std::uint16_t* emptyLevels = empty ? empty->data() : nullptr;
    const glm::vec3 toLight(s.toLight);
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
        const int cap = (s.effects & kEffectLod) ? s.maxLevel : -1;
        Query query(*mAdf, cap);
        query.setCoherent(mCoherent);
        Query::Resume entry; // each ray's first search resumes from the last ray's first cell
        std::unique_ptr<Query> queryB;
        if (mMorph.adf) {
            queryB = std::make_unique<Query>(*mMorph.adf, cap);
            queryB->setCoherent(mCoherent);
        }
        for (int y = rows.begin(); y != rows.end(); ++y)
            for (int x = 0; x < width; ++x) {
                const Vec3 dir = glm::normalize(s.pixelDirection(x, y));
                const RayHit r = traceWith(query, queryB.get(), *mAdf, mMorph.adf, s, emptyLevels,
                                           &entry, mPrecision, s.eye, dir);
                const std::size_t i = std::size_t(y) * std::size_t(width) + std::size_t(x);
                image.iterations[i] = r.iterations;
                glm::vec3 rgb(0.f);
                float alpha = 0.f;
                // a miss: depth +infinity, normal 0, level -1 (Image)
                const glm::vec3 n = r.hit ? glm::vec3(r.normal) : glm::vec3(0.f);
                image.depth[i] =
                    r.hit ? float(r.tUnit * s.frameSize) : std::numeric_limits<float>::infinity();
                image.normal[3 * i + 0] = n.x;
                image.normal[3 * i + 1] = n.y;
                image.normal[3 * i + 2] = n.z;
                image.level[i] = r.hit ? r.level : -1;
                if (r.hit) {
                    const glm::vec3 base = (s.effects & kEffectLevelColor)
                                               ? gpu::adf_levelColor(r.level)
                                               : gpu::adf_baseColor();
                    float shadow = 1.f, ao = 1.f;
                    if (s.effects & (kEffectSoftShadows | kEffectAo)) {
                        const double iso = (s.effects & kEffectOffset) ? s.isovalue : 0.0;
                        const Vec3 facing = glm::dot(r.normal, dir) > 0.0 ? -r.normal : r.normal;
                        if (s.effects & kEffectSoftShadows)
                            shadow = softShadow(query, *mAdf, s, iso, r.point, facing);
                        if (s.effects & kEffectAo)
                            ao = ambientOcclusion(query, *mAdf, s, iso, r.point, facing);
                    }
                    rgb = gpu::adf_phongLit(base, n, -glm::vec3(dir), toLight, shadow, ao);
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
}

} // namespace adf::render
