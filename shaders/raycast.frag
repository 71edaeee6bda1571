// shaders/raycast.frag: the ray caster as a fragment program over a full-screen triangle (the
// paper's way); raycast_trace.glsl walks the ray and shades the pixel.

layout(location = 0) out vec4 outColor;
#if defined(ADF_EFFECT_AOVS)
layout(location = 1) out float outDepth;  // world distance from the eye
layout(location = 2) out vec4 outNormal;  // xyz: shading normal
layout(location = 3) out ivec2 outInfo;   // x: cell level (-1 miss), y: iterations
#endif

void main() {
    AdfPixel px = adf_tracePixel(gl_FragCoord.xy);
#if !defined(ADF_EFFECT_AOVS)
    if (!px.write) discard; // the caller's framebuffer shows through a miss
#endif
    // Offscreen (AOVs) a miss is written too: colour 0, depth +inf, normal 0, level -1 and the
    // iterations it took, so the targets need no clearing.
    outColor = px.color;
    gl_FragDepth = px.windowDepth;
#if defined(ADF_EFFECT_AOVS)
    outDepth = px.hit ? px.t * adfFrame.frameSize : uintBitsToFloat(0x7F800000u);
    outNormal = vec4(px.normal, 0.0);
    outInfo = ivec2(px.level, px.iterations);
#endif
}
