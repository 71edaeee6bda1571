// Effect sets of the ray caster: the #define lines that select, at compile time, the code a scene
// uses (MISSION.md, "simulate only the effects a scene calls for").

#include <adf/trace/render_settings.h>

#include <adf/core/error.h>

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
    {kEffectRootCells, "root-cells", "ADF_EFFECT_ROOT_CELLS"},
    {kEffectFieldNormals, "field-normals", "ADF_EFFECT_FIELD_NORMALS"},
    {kEffectFieldNormalsB, "field-normals-b", "ADF_EFFECT_FIELD_NORMALS_B"},
};

/// "a, b or c"
std::string alternatives(const std::vector<std::string>& names) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i)
        out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
    return out;
}

/// The mode whose name (names[i], i = the enum value) is @p name.
template <class Mode>
Mode parseMode(const std::vector<std::string>& names, const std::string& name,
               const std::string& what) {
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return Mode(i);
    throw InputError(what + " is '" + name + "'; expected " + alternatives(names));
}

} // namespace

// Listed in the order of the enums' values.
const std::vector<std::string>& normalModeNames() {
    static const std::vector<std::string> names = {"smooth", "cell"};
    return names;
}

const std::vector<std::string>& colorModeNames() {
    static const std::vector<std::string> names = {"shade", "level", "iterations"};
    return names;
}

const std::vector<std::string>& backendNames() {
    static const std::vector<std::string> names = {"gl", "cpu"};
    return names;
}

const char* normalModeName(NormalMode mode) {
    return normalModeNames().at(std::size_t(mode)).c_str();
}

const char* colorModeName(ColorMode mode) {
    return colorModeNames().at(std::size_t(mode)).c_str();
}

NormalMode parseNormalMode(const std::string& name, const std::string& what) {
    return parseMode<NormalMode>(normalModeNames(), name, what);
}

ColorMode parseColorMode(const std::string& name, const std::string& what) {
    return parseMode<ColorMode>(colorModeNames(), name, what);
}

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
