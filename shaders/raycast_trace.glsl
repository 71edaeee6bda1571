// shaders/raycast_trace.glsl: sphere tracing of a packed ADF (Bastos & Celes 2008, section 4 and the
// appendix; Hart 1996). One call per pixel (raycast.frag: a fragment of a full-screen triangle;
// raycast.comp: a compute invocation): the ray enters at the
// ADF's root cube, each step queries the octree with coherence (resuming from the last level),
// reconstructs the distance by the texture unit's trilinear filter and steps by it minus the
// isovalue (by (1 - relative) times it for superficial ADFs). A ray hits when that distance falls
// below the tolerance (greater than the error bound), and is discarded when it leaves the cube or
// spends the iteration cap. src/render/cpu_tracer.cpp is the same algorithm on the CPU.
//
// The camera uniforms and the ray-box test are common_ray.glsl's.
//
// Effects (compile-time, from render_settings.h): ADF_EFFECT_OFFSET, ADF_EFFECT_LOD,
// ADF_EFFECT_LEVEL_COLOR, ADF_EFFECT_ITERATION_COLOR, ADF_EFFECT_CELL_NORMALS,
// ADF_EFFECT_SCALED_STEP, ADF_EFFECT_AOVS, ADF_EFFECT_MORPH, and ADF_BOUNDS_CHECK (every buffer
// read range-checked; a pixel whose ray read out of range draws magenta). A disabled effect has
// no code and no uniform.

uniform float uNear, uFar; // clip planes of the depth buffer, unit-cube units
#if defined(ADF_EFFECT_OFFSET)
uniform float uIsovalue;   // world units
#endif
#if defined(ADF_EFFECT_SCALED_STEP)
uniform float uStepScale;  // 1 - relative error of the superficial ADF
#endif
#if defined(ADF_EFFECT_MORPH)
// Morph (paper section 5): f = (1 - t) dA + t dB. Volume 1 is B; a point u of A's unit cube is
// u * uMorphScale + uMorphOffset in B's, and B's distances times uMorphDistanceScale are A's.
uniform float uMorphT;
uniform float uMorphScale;
uniform vec3 uMorphOffset;
uniform float uMorphDistanceScale;
uniform float uFrameSizeB; // world side of B's root cube
uniform vec3 uBoxMin, uBoxMax; // the union of both cubes, A's unit coordinates
#endif


#if defined(ADF_EFFECT_MORPH)
/// Distance of volume @p v at unit point @p u of its cube, world units; outside the cube, the
/// distance at the nearest cube point grown by the way out (the CPU's sampleVolume).
float adf_volumeDistance(int v, inout int level, vec3 u, float size, out AdfLocated cell) {
    vec3 inside = clamp(u, vec3(0.0), vec3(1.0));
    cell = adf_locate(v, level, inside);
    return adf_distance(v, cell) + length(u - inside) * size;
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
    vec3 dir = adf_rayDirection(fragCoord);
#if defined(ADF_EFFECT_OFFSET)
    float iso = uIsovalue;
#else
    float iso = 0.0;
#endif
#if defined(ADF_EFFECT_SCALED_STEP)
    float stepScale = uStepScale;
#else
    float stepScale = 1.0;
#endif

    bool hit = false;
    int iterations = 0;
    float t = 0.0;
    int level = 1; // the paper's start level; the search clamps it to the LOD cap
    AdfLocated cell;
    float tNear, tFar;
#if defined(ADF_EFFECT_MORPH)
    int levelB = 1;
    AdfLocated cellB;
    vec3 boxMin = uBoxMin, boxMax = uBoxMax;
#else
    vec3 boxMin = vec3(0.0), boxMax = vec3(1.0);
#endif
    if (adf_intersectBox(uEye, dir, boxMin, boxMax, tNear, tFar)) {
        t = max(tNear, 0.0);
        for (int it = 0; it < uMaxIterations; ++it) {
            vec3 p = uEye + t * dir;
#if defined(ADF_EFFECT_MORPH)
            float dA = adf_volumeDistance(0, level, p, uFrameSize, cell);
            float dB = adf_volumeDistance(1, levelB, p * uMorphScale + uMorphOffset, uFrameSizeB,
                                          cellB);
            float f = (1.0 - uMorphT) * dA + uMorphT * uMorphDistanceScale * dB;
#else
            cell = adf_locate(0, level, p);
            float f = adf_distance(0, cell);
#endif
            float d = (f - iso) * uInvFrameSize;
            iterations = it + 1;
            if (d < uTolerance) {
                hit = true;
                break;
            }
            t += stepScale * d;
            if (t > tFar) break;
        }
    }

    vec3 rgb = vec3(0.0);
    float alpha = 0.0;
    vec3 n = vec3(0.0);
    int hitLevel = cell.level;
    if (hit) {
#if defined(ADF_EFFECT_MORPH)
        n = (1.0 - uMorphT) * adf_volumeNormal(0, cell, uFrameSize) +
            uMorphT * adf_volumeNormal(1, cellB, uFrameSizeB);
        if (uMorphT >= 0.5) hitLevel = cellB.level;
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
        rgb = adf_phong(base, n, -dir, uToLight);
        alpha = 1.0;
    }
#if defined(ADF_EFFECT_ITERATION_COLOR)
    rgb = adf_heatColor(float(iterations) / float(uMaxIterations));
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
        float zEye = max(t * dot(dir, uForward), uNear); // a hit at the eye sits on the near plane
        float ndcZ = (uFar + uNear) / (uFar - uNear) - 2.0 * uFar * uNear / ((uFar - uNear) * zEye);
        px.windowDepth = clamp(0.5 * ndcZ + 0.5, 0.0, 1.0);
    }
    px.t = t;
    px.normal = n;
    px.level = hit ? hitLevel : -1;
    px.iterations = iterations;
    return px;
}
