// shaders/raycast.comp: the ray caster as a compute program, one invocation per pixel in 8x8
// tiles, colour only, to measure against the fragment program (raycast.frag). The walk and the
// shading are the same code (raycast_trace.glsl).

layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = 0) uniform writeonly image2D uColorImage;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, ivec2(uResolution)))) return;
    AdfPixel px = adf_tracePixel(vec2(p) + 0.5);
    imageStore(uColorImage, p, px.write ? px.color : vec4(0.0));
}
