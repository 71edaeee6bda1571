#pragma once

// What a render asks for, and the compile-time effect set that follows from it. The effect set is
// what the GL renderer compiles (one `#define ADF_EFFECT_...` line per enabled effect, every
// disabled effect removed by `#if`) and what the CPU tracer mirrors at run time.

#include <adf/core/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace adf::render {

/// @brief Which normal the shading uses.
enum class NormalMode : std::uint8_t {
    Smooth, ///< the precomputed normal texture (paper section 4.3), trilinearly filtered
    Cell    ///< the gradient of the hit cell's trilinear reconstruction (shows the C1 seams)
};

/// @brief What the colour of a hit pixel shows.
enum class ColorMode : std::uint8_t {
    Shade,     ///< Phong shading of a neutral material
    Level,     ///< Phong shading tinted by the hit cell's octree level (paper Fig. 1b)
    Iterations ///< a heat map of the sphere-tracing iterations (misses included)
};

/// @brief The names of the normal modes ("smooth", "cell") and colour modes ("shade", "level",
/// "iterations"), as scene files, the command lines and Python spell them.
[[nodiscard]] const std::vector<std::string>& normalModeNames();
[[nodiscard]] const std::vector<std::string>& colorModeNames();
/// @brief The renderers a caller picks by name: "gl" (the OpenGL ray caster, in builds that have
/// it) and "cpu" (CpuTracer), as the command lines and Python spell them.
[[nodiscard]] const std::vector<std::string>& backendNames();
[[nodiscard]] const char* normalModeName(NormalMode mode);
[[nodiscard]] const char* colorModeName(ColorMode mode);
/// @brief The mode of name @p name.
/// @throw InputError "<what> is '<name>'; expected smooth or cell" (or shade, level or iterations)
[[nodiscard]] NormalMode parseNormalMode(const std::string& name, const std::string& what);
[[nodiscard]] ColorMode parseColorMode(const std::string& name, const std::string& what);

/// @brief Soft shadows: from each hit a shadow ray is sphere-traced through the ADF towards the
/// light, and the light is dimmed by the penumbra term min(k d / t) over its steps (Quilez 2010:
/// d the distance at ray parameter t), 0 where the ray meets the surface.
struct SoftShadows {
    double softness = 8.0; ///< k: larger is harder (a sharper penumbra); > 0
};

/// @brief Ambient occlusion: the distance sampled at a few heights along the normal; where it is
/// less than the height, something is near, and the ambient light is dimmed.
struct AmbientOcclusion {
    int samples = 5;          ///< heights radius * i / samples, i = 1..samples (1..16)
    double radiusWorld = 0.0; ///< the highest sample, world units; 0 = 5% of the surface box's
                              ///< longest side
};

/// @brief The per-render choices of the user.
struct RenderSettings {
    /// Iso-surface to draw in world units (offset surfaces, paper Fig. 7); none = the ADF's
    /// build isovalue.
    std::optional<double> isovalue;
    int maxLevel = -1; ///< LOD cap (paper Fig. 8): deepest level used, -1 = none
    NormalMode normals = NormalMode::Smooth;
    ColorMode color = ColorMode::Shade;
    int maxIterations = 128;     ///< cells a ray may visit (morphs: sphere-tracing steps); a ray
                                 ///< that reaches the cap is a miss
    double toleranceWorld = 0.0; ///< hit tolerance of morphs and shadow rays, world units; 0 =
                                 ///< automatic (see traceSetup)
    /// World direction towards a directional light; none = a light attached to the camera (above
    /// and to the right of the eye).
    std::optional<Vec3> toLight;
    /// Morph (paper section 5): draw (1 - t) dA + t dB for this t in [0, 1]; needs a second ADF
    /// (CpuTracer::setMorph, GlRenderer::setMorph). None = the first ADF alone.
    std::optional<double> morphT;
    bool boundsCheck = false;           ///< compile ADF_BOUNDS_CHECK: bad reads draw magenta
    std::optional<SoftShadows> shadows; ///< soft shadows; none = off (no code compiled)
    std::optional<AmbientOcclusion> ao; ///< ambient occlusion; none = off (no code compiled)
};

/// @brief One effect that can be compiled into the ray caster. A scene that does not use an
/// effect does not compile its code, bind its textures or pay for it per pixel.
enum Effect : std::uint32_t {
    kEffectOffset = 1u << 0,         ///< ADF_EFFECT_OFFSET: draw the isovalue uIsovalue, not 0
    kEffectLod = 1u << 1,            ///< ADF_EFFECT_LOD: cap the octree search at uMaxLevel
    kEffectLevelColor = 1u << 2,     ///< ADF_EFFECT_LEVEL_COLOR: tint by cell level
    kEffectIterationColor = 1u << 3, ///< ADF_EFFECT_ITERATION_COLOR: heat map of iterations
    kEffectCellNormals = 1u << 4,    ///< ADF_EFFECT_CELL_NORMALS: cell gradients, no normal texture
    kEffectScaledStep = 1u << 5,     ///< ADF_EFFECT_SCALED_STEP: superficial ADFs step by
                                     ///< (1 - relative) * distance (paper section 4.2)
    kEffectAovs = 1u << 6,           ///< ADF_EFFECT_AOVS: write depth, normal, level, iterations
    kEffectMorph = 1u << 7,          ///< ADF_EFFECT_MORPH: interpolate the distances and normals
                                     ///< of two ADFs (paper section 5)
    kEffectBoundsCheck = 1u << 8,    ///< ADF_BOUNDS_CHECK: range-check every buffer read; a pixel
                                     ///< whose ray read out of range draws magenta (debugging)
    kEffectSoftShadows = 1u << 9,   ///< ADF_EFFECT_SOFT_SHADOWS: a shadow ray per hit (SoftShadows)
    kEffectAo = 1u << 10,           ///< ADF_EFFECT_AO: ambient occlusion (AmbientOcclusion)
    kEffectRootCells = 1u << 11,    ///< ADF_EFFECT_ROOT_CELLS: a search may stop at the root (a LOD
                                    ///< cap of 0, a root with no children, a morph's second ADF),
                                    ///< whose corners lie 2 texels apart; else the GL ray caster
                                    ///< reads every cell's corners as adjacent texels (set by
                                    ///< effectsFor; the CPU tracer needs no such bit)
    kEffectFieldNormals = 1u << 12, ///< ADF_EFFECT_FIELD_NORMALS: smooth normals of a
                                    ///< distance-only ADF, from its voxels (set by effectsFor)
    kEffectFieldNormalsB = 1u << 13, ///< ADF_EFFECT_FIELD_NORMALS_B: the same for a morph's B
                                     ///< (set by traceSetup)
};

/// @brief A set of Effect bits.
using Effects = std::uint32_t;

/// @brief The name of every effect bit, in bit order ("offset", "lod", ...).
[[nodiscard]] const char* effectName(Effect effect);

/// @brief The `#define` lines for @p effects, one `#define ADF_EFFECT_<NAME> 1` per set bit, in
/// bit order. Disabled effects get no line, so `#if defined(...)` removes their code.
[[nodiscard]] std::string effectDefines(Effects effects);

/// @brief A short readable list of @p effects ("offset+lod", "none").
[[nodiscard]] std::string effectList(Effects effects);

} // namespace adf::render
