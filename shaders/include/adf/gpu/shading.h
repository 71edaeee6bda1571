// shaders/include/adf/gpu/shading.h
//
// The ray caster's shading, written once for C++17 (through GLM, in single precision) and GLSL
// 4.50, so the CPU reference tracer and the fragment shader colour a hit with the same arithmetic:
// Phong lighting (paper section 4.1), the level palette (paper Fig. 1b), the iteration heat map
// (paper Fig. 4), and the terms of the soft-shadow and ambient-occlusion effects. Only what both
// languages share is used: float and vec3, GLM's GLSL functions, no arrays, no pow (the specular
// power is taken by repeated squaring).
#ifndef ADF_GPU_SHADING_H
#define ADF_GPU_SHADING_H

#ifdef __cplusplus
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#ifndef ADF_FN
#define ADF_FN inline
#endif
namespace adf::gpu {
using glm::abs;
using glm::clamp;
using glm::dot;
using glm::fract;
using glm::max;
using glm::min;
using glm::mix;
using glm::normalize;
using glm::sqrt;
using glm::vec3;
#else
#ifndef ADF_FN
#define ADF_FN
#endif
#endif

/// HSV (each in [0, 1]) to linear RGB.
ADF_FN vec3 adf_hsv(float h, float s, float v) {
    vec3 k = abs(fract(vec3(h) + vec3(1.0f, 2.0f / 3.0f, 1.0f / 3.0f)) * 6.0f - vec3(3.0f));
    return v * mix(vec3(1.0f), clamp(k - vec3(1.0f), vec3(0.0f), vec3(1.0f)), s);
}

/// The neutral material of ColorMode::Shade.
ADF_FN vec3 adf_baseColor() {
    return vec3(0.80f, 0.76f, 0.70f);
}

/// Material colour of octree level @p level: golden-ratio hues, so neighbouring levels differ.
ADF_FN vec3 adf_levelColor(int level) {
    return adf_hsv(fract(float(level) * 0.618034f + 0.08f), 0.60f, 0.95f);
}

/// Heat map of @p x = iterations / cap in [0, 1]: blue (few) through green and yellow to red (the
/// cap). The square root spreads the common small counts over more hues.
ADF_FN vec3 adf_heatColor(float x) {
    return adf_hsv((1.0f - sqrt(clamp(x, 0.0f, 1.0f))) * 0.66f, 0.90f, 1.0f);
}

/// Phong lighting of @p base: unit normal @p n, unit direction to the viewer @p v and to the
/// light @p l; the light reaches the point by the fraction @p shadow (soft shadows) and the
/// ambient term by @p ao (ambient occlusion), both 1 when the effects are off. The normal is
/// turned to face the viewer (two-sided lighting), so a camera inside the solid still sees shaded
/// surfaces.
ADF_FN vec3 adf_phongLit(vec3 base, vec3 n, vec3 v, vec3 l, float shadow, float ao) {
    vec3 nf = dot(n, v) < 0.0f ? -n : n;
    float diffuse = max(dot(nf, l), 0.0f);
    vec3 h = normalize(l + v);
    float s = max(dot(nf, h), 0.0f);
    float s2 = s * s;
    float s4 = s2 * s2;
    float s8 = s4 * s4;
    float s16 = s8 * s8;
    float s32 = s16 * s16;
    float specular = diffuse > 0.0f ? s32 * s16 : 0.0f; // s^48
    return base * (0.16f * ao + 0.74f * diffuse * shadow) + vec3(0.22f * specular * shadow);
}

/// Phong lighting without shadows or occlusion.
ADF_FN vec3 adf_phong(vec3 base, vec3 n, vec3 v, vec3 l) {
    return adf_phongLit(base, n, v, l, 1.0f, 1.0f);
}

/// One step of a soft-shadow ray (Quilez 2010): the light fraction @p shade so far, the penumbra
/// factor @p k, the distance @p d at ray parameter @p t (same units): the smallest k d / t seen is
/// how far the ray passed from blocking the light, relative to how far it had come.
ADF_FN float adf_penumbra(float shade, float k, float d, float t) {
    return min(shade, k * d / t);
}

/// Ambient occlusion: height @p i (1..@p samples) of the samples along the normal, as a fraction
/// of the radius, and its weight (nearer samples count more: 1 / i).
ADF_FN float adf_aoHeight(int i, int samples) {
    return float(i) / float(samples);
}
ADF_FN float adf_aoWeight(int i) {
    return 1.0f / float(i);
}

/// The ambient fraction from the weighted occlusion @p occlusion = sum of w_i max(h_i - d_i, 0)
/// and @p total = sum of w_i h_i (the occlusion of a point buried in the solid): 1 in the open, 0
/// when every sample is inside.
ADF_FN float adf_aoFactor(float occlusion, float total) {
    return clamp(1.0f - occlusion / total, 0.0f, 1.0f);
}

#ifdef __cplusplus
} // namespace adf::gpu
#endif

#endif // ADF_GPU_SHADING_H
