// bench/shaders/peer_trace.frag: the GL ray caster's peers (adf_bench_vdb, BM_Frame/.../dense-gl
// and .../pnanovdb-gl): the same sphere tracing as shaders/raycast_trace.glsl (Hart 1996) over a
// field held another way. The rays, hit tolerance and iteration cap are the ray caster's
// (common_ray.glsl, set by render::setFrameUniforms); the field file before this one defines
// peer_begin() (once per ray) and peer_distance(u) (world distance at unit-cube point u).
//
// A ray enters the ADF's root cube, steps by the field's value (in unit-cube units) until it
// falls below the tolerance (a hit) or the ray leaves the cube or spends the iteration cap (a
// miss). Hits are shaded like the ray caster's (adf_phong of shading.h), with the normal by
// central differences of the field, one lattice spacing (uNormalStep) either side.

uniform float uNormalStep; // unit-cube units: one voxel of the peer's field

layout(location = 0) out vec4 outColor;  // straight alpha; (0, 0, 0, 0) on a miss
layout(location = 1) out float outDepth; // world distance from the eye; +inf on a miss
layout(location = 2) out int outIterations;

void main() {
    adf_beginFrame();
    vec3 dir = adf_rayDirection(gl_FragCoord.xy);
    peer_begin();
    bool hit = false;
    int iterations = 0;
    float t = 0.0;
    float tNear, tFar;
    if (adf_intersectBox(adfFrame.eye, dir, vec3(0.0), vec3(1.0), tNear, tFar)) {
        t = max(tNear, 0.0);
        for (int it = 0; it < adfFrame.maxIterations; ++it) {
            float d = peer_distance(adfFrame.eye + t * dir) * adfFrame.invFrameSize;
            iterations = it + 1;
            if (d < adfFrame.tolerance) {
                hit = true;
                break;
            }
            t += d;
            if (t > tFar) break;
        }
    }
    outIterations = iterations;
    if (!hit) {
        outColor = vec4(0.0);
        outDepth = uintBitsToFloat(0x7F800000u);
        return;
    }
    vec3 p = adfFrame.eye + t * dir;
    vec3 hx = vec3(uNormalStep, 0.0, 0.0), hy = hx.yxz, hz = hx.yzx;
    vec3 n = vec3(peer_distance(p + hx) - peer_distance(p - hx),
                  peer_distance(p + hy) - peer_distance(p - hy),
                  peer_distance(p + hz) - peer_distance(p - hz));
    float len = length(n);
    n = len > 0.0 ? n / len : -dir;
    outColor = vec4(adf_phong(adf_baseColor(), n, -dir, adfFrame.toLight), 1.0);
    outDepth = t * adfFrame.frameSize;
}
