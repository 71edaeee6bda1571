// shaders/raycast_trace.glsl: the ray caster's per-pixel work (Bastos & Celes 2008, section 4 and
// the appendix). One call per pixel (raycast.frag: a fragment of a full-screen triangle;
// raycast.comp: a compute invocation): the ray enters the isovalue's sublevel box (uBoxMin,
// uBoxMax; outside it every cell is certified empty) and walks it cell by cell; each cell search
// resumes from the last cell (the paper's coherence), a cell under an empty ancestor leaves the
// ancestor's cube in one step (its slot's empty-space entry), and any other cell is decided by
// ray_cell.h (whose opening comment proves the steps safe): left in one step when its corners or
// Lipschitz bound certify it empty, else the first root of its cubic along the ray is the hit.
// Hits lie on the reconstruction's zero set (minus the isovalue); a ray that leaves the cube or
// spends the iteration cap (cells visited) is discarded. The CPU tracer
// (src/render/trace/src/cpu_tracer.cpp) walks the same cells with the same per-cell arithmetic.
// Morph frames (two octrees) sphere-trace the interpolated distance instead, with the hit bisected
// onto its zero set (paper section 5; see cpu_tracer.cpp's traceMorph).
//
// The camera uniforms and the ray-box test are common_ray.glsl's.
//
// Effects (compile-time, from render_settings.h): ADF_EFFECT_OFFSET, ADF_EFFECT_LOD,
// ADF_EFFECT_LEVEL_COLOR, ADF_EFFECT_ITERATION_COLOR, ADF_EFFECT_CELL_NORMALS,
// ADF_EFFECT_SCALED_STEP (morphs of superficial ADFs), ADF_EFFECT_AOVS, ADF_EFFECT_MORPH,
// ADF_EFFECT_SOFT_SHADOWS and ADF_EFFECT_AO (soft shadows and ambient occlusion, by distance
// queries from the hit, the CPU's softShadow and ambientOcclusion), ADF_EFFECT_ROOT_CELLS (a
// search may stop at the root, whose corners common_query.glsl then reads 2 texels apart), and
// ADF_BOUNDS_CHECK (every buffer read range-checked; a pixel whose ray read out of range draws
// magenta). A disabled effect has no code and no uniform.

uniform float uNear, uFar; // clip planes of the depth buffer, unit-cube units
#if defined(ADF_EFFECT_OFFSET)
uniform float uIsovalue;   // world units
#endif
#if defined(ADF_EFFECT_MORPH) && defined(ADF_EFFECT_SCALED_STEP)
uniform float uStepScale;  // 1 - relative error of the superficial ADFs of a morph
#endif
#if defined(ADF_EFFECT_MORPH)
// Morph (paper section 5): f = (1 - t) dA + t dB. Volume 1 is B; a point u of A's unit cube is
// u * uMorphScale + uMorphOffset in B's, and B's distances times uMorphDistanceScale are A's.
uniform float uMorphT;
uniform float uMorphScale;
uniform vec3 uMorphOffset;
uniform float uMorphDistanceScale;
uniform float uFrameSizeB; // world side of B's root cube
#endif
#if defined(ADF_EFFECT_SOFT_SHADOWS)
uniform float uShadowSoftness; // the penumbra's k
uniform float uShadowStart;    // the shadow ray's start off the surface, unit-cube units
#endif
#if defined(ADF_EFFECT_AO)
uniform int uAoSamples;  // heights sampled along the normal
uniform float uAoStep;   // between heights, unit-cube units
#endif
// The ray's box, A's unit coordinates (TraceSetup::boxMin): the isovalue's sublevel box within
// the root cube, outside which every cell is certified empty; a morph's is the union of both cubes.
uniform vec3 uBoxMin, uBoxMax;

/// The uniforms above as values of one invocation, copied by adf_beginTrace() before anything
/// reads them, as adfFrame holds the frame's (common_ray.glsl says why: loops read them).
struct AdfTrace {
    vec3 boxMin, boxMax;
#if defined(ADF_EFFECT_OFFSET)
    float isovalue;
#endif
#if defined(ADF_EFFECT_MORPH) && defined(ADF_EFFECT_SCALED_STEP)
    float stepScale;
#endif
#if defined(ADF_EFFECT_MORPH)
    float morphT, morphScale, morphDistanceScale, frameSizeB;
    vec3 morphOffset;
#endif
#if defined(ADF_EFFECT_SOFT_SHADOWS)
    float shadowSoftness, shadowStart;
#endif
#if defined(ADF_EFFECT_AO)
    int aoSamples;
    float aoStep;
#endif
};
AdfTrace adfTrace;

void adf_beginTrace() {
    adfTrace.boxMin = uBoxMin;
    adfTrace.boxMax = uBoxMax;
#if defined(ADF_EFFECT_OFFSET)
    adfTrace.isovalue = uIsovalue;
#endif
#if defined(ADF_EFFECT_MORPH) && defined(ADF_EFFECT_SCALED_STEP)
    adfTrace.stepScale = uStepScale;
#endif
#if defined(ADF_EFFECT_MORPH)
    adfTrace.morphT = uMorphT;
    adfTrace.morphScale = uMorphScale;
    adfTrace.morphDistanceScale = uMorphDistanceScale;
    adfTrace.frameSizeB = uFrameSizeB;
    adfTrace.morphOffset = uMorphOffset;
#endif
#if defined(ADF_EFFECT_SOFT_SHADOWS)
    adfTrace.shadowSoftness = uShadowSoftness;
    adfTrace.shadowStart = uShadowStart;
#endif
#if defined(ADF_EFFECT_AO)
    adfTrace.aoSamples = uAoSamples;
    adfTrace.aoStep = uAoStep;
#endif
}

#if defined(ADF_EFFECT_MORPH)
/// Distance of volume @p v at unit point @p u of its cube, world units; outside the cube, the
/// distance at the nearest cube point grown by the way out (the CPU's sampleVolume).
float adf_volumeDistance(int v, inout int level, vec3 u, float size, out AdfLocated cell) {
    vec3 inside = clamp(u, vec3(0.0), vec3(1.0));
    cell = adf_locate(v, level, inside);
    return adf_distance(v, cell) + length(u - inside) * size;
}

/// f - iso of the morph at ray parameter @p t, unit-cube units, f = (1 - t) dA + t dB; the cells
/// located go to @p cell and @p cellB.
float adf_morphDistance(float t, vec3 dir, float iso, inout int level, inout int levelB,
                        out AdfLocated cell, out AdfLocated cellB) {
    vec3 p = adfFrame.eye + t * dir;
    float dA = adf_volumeDistance(0, level, p, adfFrame.frameSize, cell);
    vec3 pB = p * adfTrace.morphScale + adfTrace.morphOffset;
    float dB = adf_volumeDistance(1, levelB, pB, adfTrace.frameSizeB, cellB);
    float w = adfTrace.morphT; // B's weight
    return ((1.0 - w) * dA + w * adfTrace.morphDistanceScale * dB - iso) * adfFrame.invFrameSize;
}

/// World-space normal of volume @p v, as adf::Query gives it: the unit smooth normal, or the
/// world gradient of the cell's reconstruction.
vec3 adf_volumeNormal(int v, AdfLocated c, float size) {
#if defined(ADF_EFFECT_CELL_NORMALS)
    return adf_cellGradient(v, c) * (float(1u << uint(c.level)) / size);
#else
    vec3 n = adf_smoothNormal(v, c);
    float len = length(n);
    return len > 0.0 ? n / len : vec3(0.0, 0.0, 1.0);
#endif
}
#endif

#if !defined(ADF_EFFECT_MORPH)
/// The walk's empty-space entry (<adf/trace/empty_space.h>) of a slot whose flags the search read
/// (GpuAdf::setEmptyLevels put it in bits 8-23: layout.h's adf_gpuEmptyEntry): bits 0-7 the
/// coarsest level whose ancestor cube is certified empty, or ADF_NO_SKIP; bit 8 + o: child o's
/// corners all exceed the isovalue. Nothing to skip for the root, which has no slot.
uint adf_emptyEntry(uint slot, uint flags) {
    return slot == ADF_ROOT_SLOT ? ADF_NO_SKIP : adf_gpuEmptyEntry(flags);
}

/// The cell walk of ray_cell.h from @p tNear to @p tFar along the unit ray @p o + t @p d (the CPU's
/// walkCells, cell for cell): one step per cell, the search resuming from the last cell
/// (adf_searchNear); a cell whose parent's slot names an empty ancestor leaves that ancestor's cube
/// in one step, any other is decided by its corners. What is left by its exit face is followed by
/// the cell just beyond that face. True on a hit, with @p t its parameter, @p level its cell's
/// level and @p hitSlot, @p hitFixed the slot and the search point that found the cell (for its
/// normal: the hit point is in the cell only to rounding).
///
/// The loops are nested for SIMD: the inner one leaves the cells the empty-level table certifies
/// and stops at a cell to decide by its corners, which the outer one decides. Where the lanes of a
/// group run both sides of a branch (Mesa's llvmpipe runs every branch; a GPU's lanes wait for
/// each other), the corners and the cubic then cost once per cell that needs them, not once per
/// cell: most cells a ray crosses are left by the table (5 in 6 on the bench meshes).
bool adf_walkCells(vec3 o, vec3 d, float tNear, float tFar, float iso, out float t,
                   inout int level, out int iterations, out uint hitSlot, out uvec3 hitFixed) {
    t = max(tNear, 0.0);
    iterations = 0;
    vec3 u = o + t * d;
    // the hit cell's cubic and root bracket, refined after the loop so that the lanes of a group
    // refine together
    AdfCubic g;
    AdfBracket br;
    br.a = -1.0;
    uint slot = ADF_ROOT_SLOT;
    hitSlot = ADF_ROOT_SLOT;
    hitFixed = uvec3(0u);
    // the cube of the last step: its level, coordinates, side, the ray's point in it (cube units)
    // and where the ray leaves it
    int cubeLevel = 0;
    vec3 coord = vec3(0.0), p = vec3(0.0), exits = vec3(0.0);
    float side = 1.0, sExit = 0.0;
    uvec3 f = uvec3(0u);
    bool leave = false; // the last cube was decided empty: leave it before the next search
    bool gone = false;  // the ray left the box or the root cube, or spent the iteration cap
    while (!gone) {
        for (;;) {
            if (leave) {
                t += sExit * side; // sExit / n, exactly
                if (!(t < tFar)) {
                    gone = true;
                    break;
                }
                // the next search point: the face neighbour's (ray_cell.h)
                u = o + t * d;
                bool inside = true;
                for (int a = 0; a < 3; ++a) {
                    u[a] = adf_nextSearch(u[a], coord[a], side, d[a], exits[a] <= sExit);
                    inside = inside && u[a] > 0.0 && u[a] < 1.0;
                }
                if (!inside) { // left the root cube
                    gone = true;
                    break;
                }
            }
            if (iterations >= adfFrame.maxIterations) {
                gone = true;
                break;
            }
            ++iterations;
            uvec3 last = f;
            f = adf_toFixed(u);
            uint flags;
            adf_searchNear(0, f.x, f.y, f.z, last.x, last.y, last.z, ADF_LEVEL_CAP, level, slot,
                           flags);
            // the cube left in this step: the cell, or its empty ancestor; or the cell at once when
            // its corners all exceed the isovalue
            uvec3 cellCoord = f >> uint(int(ADF_MAX_LEVEL) - level);
            uint skip = adf_skipLevel(adf_emptyEntry(slot, flags),
                                      adf_octant(cellCoord.x, cellCoord.y, cellCoord.z), uint(level));
            cubeLevel = skip == ADF_NO_SKIP ? level : int(skip);
            float n = float(1u << uint(cubeLevel)); // cubes per unit side
            side = ldexp(1.0, -cubeLevel);           // 1 / n, exactly
            coord = vec3(f >> uint(int(ADF_MAX_LEVEL) - cubeLevel));
            // the ray in the cube is p + sigma d, sigma in cube sides
            p = clamp((o + t * d) * n - coord, vec3(0.0), vec3(1.0));
            exits = vec3(adf_axisExit(p.x, d.x), adf_axisExit(p.y, d.y), adf_axisExit(p.z, d.z));
            sExit = min(exits.x, min(exits.y, exits.z));
            leave = true;
            if (skip == ADF_NO_SKIP) break; // a cell to decide by its corners
        }
        if (gone) break;
        AdfLocated cell = adf_located(0, slot, level, f, u);
        AdfCorners c = adf_cellCorners(0, cell);
        // all corners above the isovalue: empty; else the Lipschitz test, else the cubic
        float g0 = adf_rayStart(c, p.x, p.y, p.z, iso);
        if (adf_minCorner(c) <= iso &&
            (g0 <= 0.0 || g0 <= adf_rayLipschitz(c, d.x, d.y, d.z) * sExit)) {
            g = adf_rayCubic(c, p.x, p.y, p.z, d.x, d.y, d.z, iso);
            br = adf_firstBracket(g, sExit);
            if (br.a >= 0.0) {
                hitSlot = slot;
                hitFixed = f;
                break;
            }
        }
    }
    if (br.a < 0.0) return false;
    t += ldexp(adf_refineRoot(g, br), -cubeLevel);
    return true;
}
#endif

#if defined(ADF_EFFECT_SOFT_SHADOWS) || defined(ADF_EFFECT_AO)
/// Distance minus the isovalue at unit point @p u, unit-cube units; outside the cube, the
/// distance at the nearest cube point grown by the way out (the CPU's unitDistance).
float adf_unitDistance(inout int level, vec3 u, float iso) {
    vec3 inside = clamp(u, vec3(0.0), vec3(1.0));
    AdfLocated c = adf_locate(0, level, inside);
    return (adf_distance(0, c) - iso) * adfFrame.invFrameSize + length(u - inside);
}
#endif

#if defined(ADF_EFFECT_SOFT_SHADOWS)
/// Light fraction at hit @p p with viewer-facing normal @p n (the CPU's softShadow): a ray
/// sphere-traced from just off the surface towards the light, shaded by the penumbra term.
float adf_softShadow(vec3 p, vec3 n, float iso) {
    vec3 o = p + adfTrace.shadowStart * n;
    float tNear, tFar;
    if (!adf_intersectBox(o, adfFrame.toLight, vec3(0.0), vec3(1.0), tNear, tFar)) return 1.0;
    float shade = 1.0;
    float t = 0.0;
    int level = 1;
    for (int it = 0; it < adfFrame.maxIterations && t < tFar; ++it) {
        float d = adf_unitDistance(level, o + t * adfFrame.toLight, iso);
        if (d < adfFrame.tolerance) return 0.0;
        shade = adf_penumbra(shade, adfTrace.shadowSoftness, d, t + adfTrace.shadowStart);
        t += max(d, adfFrame.tolerance);
    }
    return clamp(shade, 0.0, 1.0);
}
#endif

#if defined(ADF_EFFECT_AO)
/// Ambient fraction at hit @p p with viewer-facing normal @p n (the CPU's ambientOcclusion).
float adf_ambientOcclusion(vec3 p, vec3 n, float iso) {
    float occlusion = 0.0, total = 0.0;
    float radius = adfTrace.aoStep * float(adfTrace.aoSamples);
    int level = 1;
    for (int i = 1; i <= adfTrace.aoSamples; ++i) {
        float h = radius * adf_aoHeight(i, adfTrace.aoSamples);
        float d = adf_unitDistance(level, p + h * n, iso);
        occlusion += adf_aoWeight(i) * max(h - d, 0.0);
        total += adf_aoWeight(i) * h;
    }
    return adf_aoFactor(occlusion, total);
}
#endif

/// What one pixel's ray found, for the stage's main() to write out.
struct AdfPixel {
    bool write;        // false: a miss to discard (the heat map writes misses too)
    bool hit;
    vec4 color;        // straight alpha
    float windowDepth; // depth-buffer value of the hit (1 for misses)
    float t;           // ray parameter at the hit, unit-cube units
    vec3 normal;       // shading normal (0 for misses)
    int level;         // level of the hit cell, -1 for misses
    int iterations;    // queries made
};

/// Trace the ray through the pixel whose centre is @p fragCoord (window coordinates, y up).
AdfPixel adf_tracePixel(vec2 fragCoord) {
    adf_beginFrame();
    adf_beginVolumes();
    adf_beginTrace();
    vec3 dir = adf_rayDirection(fragCoord);
#if defined(ADF_EFFECT_OFFSET)
    float iso = adfTrace.isovalue;
#else
    float iso = 0.0;
#endif
    bool hit = false;
    int iterations = 0;
    float t = 0.0;
    int level = 1; // the paper's start level; the search clamps it to the LOD cap
    AdfLocated cell;
    float tNear, tFar;
#if defined(ADF_EFFECT_MORPH)
#if defined(ADF_EFFECT_SCALED_STEP)
    float stepScale = adfTrace.stepScale;
#else
    float stepScale = 1.0;
#endif
    int levelB = 1;
    AdfLocated cellB;
    if (adf_intersectBox(adfFrame.eye, dir, adfTrace.boxMin, adfTrace.boxMax, tNear, tFar)) {
        // sphere tracing, probing by the distance plus half a tolerance near the surface, and
        // the last step bisected once f reaches the isovalue (the CPU's traceMorph)
        t = max(tNear, 0.0);
        float tOutside = -1.0; // the last t with f > iso
        for (int it = 0; it < adfFrame.maxIterations; ++it) {
            float d = adf_morphDistance(t, dir, iso, level, levelB, cell, cellB);
            iterations = it + 1;
            if (d <= 0.0) {
                if (tOutside >= 0.0) {
                    float lo = tOutside, hi = t;
                    for (int k = 0; k < 24; ++k) {
                        float mid = 0.5 * (lo + hi);
                        if (adf_morphDistance(mid, dir, iso, level, levelB, cell, cellB) > 0.0)
                            lo = mid;
                        else
                            hi = mid;
                    }
                    t = hi;
                    adf_morphDistance(t, dir, iso, level, levelB, cell, cellB);
                }
                hit = true;
                break;
            }
            tOutside = t;
            t += d < adfFrame.tolerance ? d + 0.5 * adfFrame.tolerance : stepScale * d;
            if (t > tFar) break;
        }
    }
    int hitLevel = cell.level;
#else
    uint hitSlot;
    uvec3 hitFixed;
    if (adf_intersectBox(adfFrame.eye, dir, adfTrace.boxMin, adfTrace.boxMax, tNear, tFar))
        hit = adf_walkCells(adfFrame.eye, dir, tNear, tFar, iso, t, level, iterations, hitSlot,
                            hitFixed);
    int hitLevel = level;
    if (hit) // the hit cell, for its normal
        cell = adf_located(0, hitSlot, level, hitFixed, adfFrame.eye + t * dir);
#endif

    vec3 rgb = vec3(0.0);
    float alpha = 0.0;
    vec3 n = vec3(0.0);
    if (hit) {
#if defined(ADF_EFFECT_MORPH)
        n = (1.0 - adfTrace.morphT) * adf_volumeNormal(0, cell, adfFrame.frameSize) +
            adfTrace.morphT * adf_volumeNormal(1, cellB, adfTrace.frameSizeB);
        if (adfTrace.morphT >= 0.5) hitLevel = cellB.level;
#else
        n = adf_normal(0, cell);
#endif
        float len = length(n);
        n = len > 0.0 ? n / len : -dir;
#if defined(ADF_EFFECT_LEVEL_COLOR)
        vec3 base = adf_levelColor(hitLevel);
#else
        vec3 base = adf_baseColor();
#endif
        float shadow = 1.0, ao = 1.0;
#if defined(ADF_EFFECT_SOFT_SHADOWS) || defined(ADF_EFFECT_AO)
        vec3 facing = dot(n, dir) > 0.0 ? -n : n;
        vec3 pHit = adfFrame.eye + t * dir;
#endif
#if defined(ADF_EFFECT_SOFT_SHADOWS)
        shadow = adf_softShadow(pHit, facing, iso);
#endif
#if defined(ADF_EFFECT_AO)
        ao = adf_ambientOcclusion(pHit, facing, iso);
#endif
        rgb = adf_phongLit(base, n, -dir, adfFrame.toLight, shadow, ao);
        alpha = 1.0;
    }
#if defined(ADF_EFFECT_ITERATION_COLOR)
    rgb = adf_heatColor(float(iterations) / float(adfFrame.maxIterations));
    alpha = 1.0;
#endif
#if defined(ADF_BOUNDS_CHECK)
    if (adfBoundsError) {
        rgb = vec3(1.0, 0.0, 1.0);
        alpha = 1.0;
        hit = true;
    }
#endif
    AdfPixel px;
    px.hit = hit;
    px.write = hit;
#if defined(ADF_EFFECT_ITERATION_COLOR)
    px.write = true;
#endif
    px.color = vec4(rgb, alpha);
    px.windowDepth = 1.0;
    if (hit) {
        // a hit at the eye sits on the near plane
        float zEye = max(t * dot(dir, adfFrame.forward), uNear);
        float ndcZ = (uFar + uNear) / (uFar - uNear) - 2.0 * uFar * uNear / ((uFar - uNear) * zEye);
        px.windowDepth = clamp(0.5 * ndcZ + 0.5, 0.0, 1.0);
    }
    px.t = t;
    px.normal = n;
    px.level = hit ? hitLevel : -1;
    px.iterations = iterations;
    return px;
}
