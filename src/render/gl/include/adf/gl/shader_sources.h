#pragma once

#include <adf/trace/render_settings.h>

#include <string>
#include <vector>

namespace adf::render {

namespace detail {
/// One shader file embedded at build time (cmake/AdfEmbedShaders.cmake).
struct EmbeddedShader {
    const char* name; ///< file name: "layout.h", "shading.h", "common_query.glsl", "raycast.frag"
    const char* text; ///< its whole text
};
/// Every embedded file (generated source).
const std::vector<EmbeddedShader>& embeddedShaders();
/// The parts of one program, in order, as src/render/gl/CMakeLists.txt lists them.
struct ProgramParts {
    const char* program; ///< "raycast.vert", "raycast.frag", "raycast.comp"
    std::vector<std::string> parts;
};
/// Every program (generated source).
const std::vector<ProgramParts>& programParts();
} // namespace detail

/// @brief The text of an embedded shader file. @throw GpuError if no file has that name
[[nodiscard]] const char* shaderText(const std::string& name);

/// @brief One program stage assembled the way it is compiled.
struct ShaderSource {
    std::string text;               ///< the whole source handed to glShaderSource
    std::vector<std::string> files; ///< files[n] is the file of GLSL source-string number n
};

/// @brief Assemble a stage: "#version 450 core", the effect #defines, then for each of
/// @p parts "#line L N" and the file's text, so that compiler messages name source string N (and,
/// for drivers that report string 0 whatever #line says, such as Mesa, line L = N * 100000 + 1).
/// @param extraDefines  further `#define` lines (e.g. "#define ADF_VOLUMES 2\n")
[[nodiscard]] ShaderSource assembleShader(const std::vector<std::string>& parts, Effects effects,
                                          const std::string& extraDefines = {});

/// @brief One part of a stage given by its text rather than by an embedded file's name (for
/// programs outside the renderer, such as the benchmarks' peers, which read files at run time).
struct ShaderPart {
    std::string name; ///< what compiler messages call it, e.g. "PNanoVDB.h"
    std::string text; ///< its whole text
};

/// @brief Assemble a stage as assembleShader does: "#version 450 core", @p defines (whole
/// `#define` lines), then "#line L N" and the text of each of @p parts.
[[nodiscard]] ShaderSource assembleShaderParts(const std::vector<ShaderPart>& parts,
                                               const std::string& defines = {});

/// @brief The files of a program's stage, in order (src/render/gl/CMakeLists.txt lists them).
/// @throw GpuError if this build has no program of that name
[[nodiscard]] const std::vector<std::string>& shaderProgramParts(const std::string& program);
/// @brief The files of the ray caster's stages, in order.
[[nodiscard]] const std::vector<std::string>& raycastVertexParts();
[[nodiscard]] const std::vector<std::string>& raycastFragmentParts();
[[nodiscard]] const std::vector<std::string>& raycastComputeParts();

/// @brief Rewrite a GLSL info log so that source strings become file names and lines
/// ("4:12(3): error" or Mesa's "0:400012(3): error" -> "raycast.frag:12(3): error"; NVIDIA's
/// "4(12) : error" likewise).
[[nodiscard]] std::string mapShaderLog(const std::string& log,
                                       const std::vector<std::string>& files);

} // namespace adf::render
