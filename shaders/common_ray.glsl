// shaders/common_ray.glsl: the camera rays of a frame, shared by the ray caster
// (raycast_trace.glsl) and by the benchmarks' peer tracers (bench/shaders/), so that every tracer
// of a frame casts the same rays with the same hit tolerance and iteration cap. The uniforms are
// set from a TraceSetup by render::setFrameUniforms (gl_renderer.h).
//
// Everything is in the ADF's unit cube: the camera was carried into it on the CPU in double
// precision, so the numbers here are of order 1 wherever the ADF sits in the world.

uniform vec3 uEye;         // unit-cube eye
uniform vec3 uForward;     // unit view direction
uniform vec3 uRight;       // right * tan(fov / 2) * aspect
uniform vec3 uUp;          // up * tan(fov / 2)
uniform vec3 uToLight;     // unit direction to the light
uniform vec2 uResolution;  // image size in pixels
uniform float uTolerance;  // hit tolerance, unit-cube units
uniform float uInvFrameSize; // 1 / world side of the root cube
uniform float uFrameSize;  // world side of the root cube
uniform int uMaxIterations;

/// The frame's uniforms as values of one invocation, copied member by member by adf_beginFrame()
/// before anything reads them; every tracer reads them from here. Mesa's llvmpipe reads a uniform
/// in a fragment shader as a gather, one load a lane, where the code reads it, and the GLSL
/// compiler forwards a plain copy of a uniform back to those reads, into the loops of the walk,
/// the shadow rays and sphere tracing; a struct written member by member is not forwarded. On
/// llvmpipe that saves a large share of the ray caster's shader instructions (docs/BENCHMARKS.md
/// section 10); on a GPU it changes nothing, and it never changes the image.
struct AdfFrame {
    vec3 eye, forward, right, up, toLight;
    vec2 resolution;
    float tolerance, invFrameSize, frameSize;
    int maxIterations;
};
AdfFrame adfFrame;

void adf_beginFrame() {
    adfFrame.eye = uEye;
    adfFrame.forward = uForward;
    adfFrame.right = uRight;
    adfFrame.up = uUp;
    adfFrame.toLight = uToLight;
    adfFrame.resolution = uResolution;
    adfFrame.tolerance = uTolerance;
    adfFrame.invFrameSize = uInvFrameSize;
    adfFrame.frameSize = uFrameSize;
    adfFrame.maxIterations = uMaxIterations;
}

/// Unit direction of the ray through the pixel whose centre is @p fragCoord (window
/// coordinates, y up; TraceSetup::pixelDirection on the CPU).
vec3 adf_rayDirection(vec2 fragCoord) {
    vec2 ndc = fragCoord / adfFrame.resolution * 2.0 - 1.0;
    return normalize(adfFrame.forward + ndc.x * adfFrame.right + ndc.y * adfFrame.up);
}

/// Entry and exit of the ray with a box; false if it misses (the CPU's intersectBox).
bool adf_intersectBox(vec3 o, vec3 d, vec3 lo, vec3 hi, out float tNear, out float tFar) {
    tNear = -3.0e38;
    tFar = 3.0e38;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < lo[a] || o[a] > hi[a]) return false;
            continue;
        }
        float inv = 1.0 / d[a];
        float t0 = (lo[a] - o[a]) * inv;
        float t1 = (hi[a] - o[a]) * inv;
        tNear = max(tNear, min(t0, t1));
        tFar = min(tFar, max(t0, t1));
    }
    return tFar >= max(tNear, 0.0);
}
