// Effect sets of the ray caster: the #define lines that select, at compile time, the code a scene
// uses (MISSION.md, "simulate only the effects a scene calls for").

#include "render_settings.h"

namespace adf::render {

namespace {

struct EffectInfo {
    Effect bit;
    const char* name;  // for lists and messages
    const char* macro; // the #define of the shader
};

constexpr EffectInfo kEffects[] = {
    {kEffectOffset, "offset", "ADF_EFFECT_OFFSET"},
    {kEffectLod, "lod", "ADF_EFFECT_LOD"},
    {kEffectLevelColor, "level-color", "ADF_EFFECT_LEVEL_COLOR"},
    {kEffectIterationColor, "iteration-color", "ADF_EFFECT_ITERATION_COLOR"},
    {kEffectCellNormals, "cell-normals", "ADF_EFFECT_CELL_NORMALS"},
    {kEffectScaledStep, "scaled-step", "ADF_EFFECT_SCALED_STEP"},
    {kEffectAovs, "aovs", "ADF_EFFECT_AOVS"},
    {kEffectMorph, "morph", "ADF_EFFECT_MORPH"},
    {kEffectBoundsCheck, "bounds-check", "ADF_BOUNDS_CHECK"},
    {kEffectSoftShadows, "soft-shadows", "ADF_EFFECT_SOFT_SHADOWS"},
    {kEffectAo, "ambient-occlusion", "ADF_EFFECT_AO"},
};

} // namespace

const char* effectName(Effect effect) {
    for (const auto& e : kEffects)
        if (e.bit == effect) return e.name;
    return "unknown";
}

std::string effectDefines(Effects effects) {
    std::string out;
    for (const auto& e : kEffects)
        if (effects & e.bit) out += std::string("#define ") + e.macro + " 1\n";
    return out;
}

std::string effectList(Effects effects) {
    std::string out;
    for (const auto& e : kEffects) {
        if (!(effects & e.bit)) continue;
        if (!out.empty()) out += '+';
        out += e.name;
    }
    return out.empty() ? "none" : out;
}

} // namespace adf::render
