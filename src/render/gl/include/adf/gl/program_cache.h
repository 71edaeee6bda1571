#pragma once

#include <adf/gl/shader_sources.h>
#include <adf/trace/render_settings.h>

#include <epoxy/gl.h>

#include <map>
#include <string>

namespace adf::render {

/// @brief Compile and link a program from assembled stages.
/// @throw GpuError with the compiler's log, file names in place of source-string numbers
[[nodiscard]] GLuint buildProgram(const ShaderSource& vertex, const ShaderSource& fragment);

/// @brief Compile and link a compute program. @throw GpuError as buildProgram
[[nodiscard]] GLuint buildComputeProgram(const ShaderSource& compute);

/// @brief The ray caster's programs, one per effect set, compiled on first use and kept.
/// @note Needs a current context; destroy it while the context is still current.
class ProgramCache {
public:
    ProgramCache() = default;
    ~ProgramCache();
    ProgramCache(const ProgramCache&) = delete;
    ProgramCache& operator=(const ProgramCache&) = delete;

    /// The program for @p effects. @throw GpuError if it does not compile
    [[nodiscard]] GLuint program(Effects effects);
    /// The compute variant of the ray caster for @p effects (colour only; for measurements).
    [[nodiscard]] GLuint computeProgram(Effects effects);
    /// The fragment source compiled (or to be compiled) for @p effects.
    [[nodiscard]] static ShaderSource fragmentSource(Effects effects);
    /// The compute source for @p effects.
    [[nodiscard]] static ShaderSource computeSource(Effects effects);
    /// Programs compiled so far.
    [[nodiscard]] std::size_t size() const { return mPrograms.size(); }
    /// Is the program of @p effects compiled already?
    [[nodiscard]] bool contains(Effects effects) const { return mPrograms.count(effects) != 0; }

private:
    std::map<Effects, GLuint> mPrograms;
    std::map<Effects, GLuint> mComputePrograms;
};

} // namespace adf::render
