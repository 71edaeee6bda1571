// Shader assembly: each program is built from "#version 450 core\n", the effect #defines, then
// "#line 1 N" + a file for each part (PLATFORM.md: #version must come first, #line keeps compiler
// messages pointing at the right file and line).

#include <adf/gl/shader_sources.h>

#include <adf/core/error.h>

#include <cctype>

namespace adf::render {

namespace {
constexpr std::size_t kLinesPerFile = 100000;
} // namespace

const char* shaderText(const std::string& name) {
    for (const auto& s : detail::embeddedShaders())
        if (name == s.name) return s.text;
    throw GpuError("shader file '" + name + "' is not embedded in this build");
}

ShaderSource assembleShaderParts(const std::vector<ShaderPart>& parts, const std::string& defines) {
    ShaderSource s;
    s.files.push_back("<preamble>");
    // 64-bit integers where the driver has them (common_query.glsl reads identifiers with them);
    // `enable` leaves a driver without them a warning, and the shader its 32-bit reads
    s.text = "#version 450 core\n#extension GL_ARB_gpu_shader_int64 : enable\n" + defines;
    for (const auto& part : parts) {
        // "#line L N": N is the source-string number; Mesa reports 0 whatever N says, so the line
        // also carries it (file N starts at line N * kLinesPerFile + 1). mapShaderLog undoes both.
        const std::size_t n = s.files.size();
        s.text += "#line " + std::to_string(n * kLinesPerFile + 1) + " " + std::to_string(n) + "\n";
        s.text += part.text;
        s.text += "\n";
        s.files.push_back(part.name);
    }
    return s;
}

ShaderSource assembleShader(const std::vector<std::string>& parts, Effects effects,
                            const std::string& extraDefines) {
    std::vector<ShaderPart> texts;
    texts.reserve(parts.size());
    for (const auto& part : parts) texts.push_back({part, shaderText(part)});
    return assembleShaderParts(texts, effectDefines(effects) + extraDefines);
}

const std::vector<std::string>& shaderProgramParts(const std::string& program) {
    for (const auto& p : detail::programParts())
        if (program == p.program) return p.parts;
    throw GpuError("shader program '" + program + "' is not embedded in this build");
}

const std::vector<std::string>& raycastVertexParts() {
    return shaderProgramParts("raycast.vert");
}

const std::vector<std::string>& raycastFragmentParts() {
    return shaderProgramParts("raycast.frag");
}

const std::vector<std::string>& raycastComputeParts() {
    return shaderProgramParts("raycast.comp");
}

std::string mapShaderLog(const std::string& log, const std::vector<std::string>& files) {
    std::string out;
    std::size_t pos = 0;
    while (pos < log.size()) {
        std::size_t end = log.find('\n', pos);
        if (end == std::string::npos) end = log.size();
        std::string line = log.substr(pos, end - pos);
        // Optional "ERROR: " prefix, then digits followed by ':' or '('.
        std::size_t start = line.rfind("ERROR: ", 0) == 0 ? 7 : 0;
        std::size_t i = start;
        while (i < line.size() && std::isdigit(static_cast<unsigned char>(line[i]))) ++i;
        if (i > start && i < line.size() && (line[i] == ':' || line[i] == '(')) {
            std::size_t n = std::stoul(line.substr(start, i - start));
            std::size_t j = i + 1, k = j;
            while (k < line.size() && std::isdigit(static_cast<unsigned char>(line[k]))) ++k;
            std::string lineNumber = line.substr(j, k - j);
            if (k > j) {
                const std::size_t l = std::stoul(lineNumber);
                if (l > kLinesPerFile) {
                    n = l / kLinesPerFile;
                    lineNumber = std::to_string(l % kLinesPerFile);
                }
            }
            if (n < files.size())
                line = line.substr(0, start) + files[n] + line[i] + lineNumber + line.substr(k);
        }
        out += line;
        out += '\n';
        pos = end + 1;
    }
    return out;
}

} // namespace adf::render
