// Ray-caster programs per effect set: a scene compiles only the effects it uses, each set once.

#include <adf/gl/program_cache.h>

#include <adf/core/error.h>

#include <cstring>
#include <string>

namespace adf::render {

namespace {

std::string infoLog(GLuint object, bool program) {
    GLint length = 0;
    if (program)
        glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
    else
        glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::string log(std::size_t(length > 0 ? length : 1), '\0');
    if (program)
        glGetProgramInfoLog(object, length, nullptr, log.data());
    else
        glGetShaderInfoLog(object, length, nullptr, log.data());
    log.resize(std::strlen(log.c_str()));
    return log;
}

GLuint compile(GLenum stage, const ShaderSource& source) {
    GLuint shader = glCreateShader(stage);
    if (!shader) throw GpuError("glCreateShader failed (is an OpenGL context current?)");
    const char* text = source.text.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        const std::string log = mapShaderLog(infoLog(shader, false), source.files);
        glDeleteShader(shader);
        const char* kind = stage == GL_VERTEX_SHADER    ? "vertex"
                           : stage == GL_COMPUTE_SHADER ? "compute"
                                                        : "fragment";
        throw GpuError(std::string("GLSL ") + kind + " shader does not compile:\n" + log);
    }
    return shader;
}

/// @throw GpuError "<what> does not link:" and the log, whose source-string numbers name the
///        files of @p last (the program's last stage), after deleting @p program
void requireLinked(GLuint program, const ShaderSource& last, const char* what) {
    GLint ok = GL_FALSE;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok) return;
    const std::string log = mapShaderLog(infoLog(program, true), last.files);
    glDeleteProgram(program);
    throw GpuError(std::string(what) + " does not link:\n" + log);
}

} // namespace

GLuint buildProgram(const ShaderSource& vertex, const ShaderSource& fragment) {
    const GLuint vs = compile(GL_VERTEX_SHADER, vertex);
    GLuint fs = 0;
    try {
        fs = compile(GL_FRAGMENT_SHADER, fragment);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    const GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    requireLinked(program, fragment, "GLSL program");
    return program;
}

GLuint buildComputeProgram(const ShaderSource& compute) {
    const GLuint cs = compile(GL_COMPUTE_SHADER, compute);
    const GLuint program = glCreateProgram();
    glAttachShader(program, cs);
    glLinkProgram(program);
    glDeleteShader(cs);
    requireLinked(program, compute, "GLSL compute program");
    return program;
}

ProgramCache::~ProgramCache() {
    for (auto& [effects, program] : mPrograms) glDeleteProgram(program);
    for (auto& [effects, program] : mComputePrograms) glDeleteProgram(program);
}

ShaderSource ProgramCache::computeSource(Effects effects) {
    return assembleShader(raycastComputeParts(), effects,
                          (effects & kEffectMorph) ? "#define ADF_VOLUMES 2\n" : "");
}

GLuint ProgramCache::computeProgram(Effects effects) {
    auto it = mComputePrograms.find(effects);
    if (it != mComputePrograms.end()) return it->second;
    const GLuint p = buildComputeProgram(computeSource(effects));
    mComputePrograms.emplace(effects, p);
    return p;
}

ShaderSource ProgramCache::fragmentSource(Effects effects) {
    return assembleShader(raycastFragmentParts(), effects,
                          (effects & kEffectMorph) ? "#define ADF_VOLUMES 2\n" : "");
}

GLuint ProgramCache::program(Effects effects) {
    auto it = mPrograms.find(effects);
    if (it != mPrograms.end()) return it->second;
    const GLuint p =
        buildProgram(assembleShader(raycastVertexParts(), effects), fragmentSource(effects));
    mPrograms.emplace(effects, p);
    return p;
}

} // namespace adf::render
