// The GL ray caster's peers: sphere tracing (Hart 1996) as the ray caster does
// it (Bastos & Celes 2008, section 4), over a dense 3D texture or a NanoVDB grid (Museth 2021,
// read through PNanoVDB.h). The programs are assembled like the ray caster's: "#version 450
// core", the defines, then "#line"-tagged parts; the renderer's embedded common_ray.glsl and
// shading.h give the same rays and the same shading, and the peers' own files (bench/shaders/)
// and PNanoVDB.h are read at run time from the paths CMake found (ADF_BENCH_SHADER_DIR,
// ADF_BENCH_PNANOVDB_H).

#include "gl_peers.h"

#include <algorithm>

#include <adf/core/error.h>
#include <adf/gl/gl_context.h>
#include <adf/gl/gl_renderer.h>
#include <adf/gl/program_cache.h>
#include <adf/gl/shader_sources.h>

#include <fstream>
#include <limits>
#include <sstream>

namespace adf::bench {

namespace {

std::string readText(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw IoError("GlPeerTracer: cannot read shader file " + path);
    std::ostringstream os;
    os << f.rdbuf();
    return os.str();
}

/// A part read from disk: bench/shaders/<name>, or PNanoVDB.h from the NanoVDB headers.
render::ShaderPart diskPart(const std::string& name) {
    if (name == "PNanoVDB.h") return {name, readText(ADF_BENCH_PNANOVDB_H)};
    return {name, readText(std::string(ADF_BENCH_SHADER_DIR) + "/" + name)};
}

GLint uniformLocation(GLuint program, const char* name) {
    const GLint loc = glGetUniformLocation(program, name);
    if (loc < 0)
        throw GpuError(std::string("GlPeerTracer: the peer program has no uniform ") + name);
    return loc;
}

GLint glInteger(GLenum what) {
    GLint v = 0;
    glGetIntegerv(what, &v);
    return v;
}

/// Throw unless a current context has OpenGL 4.5 (the peers need 4.30 for storage buffers; the
/// shared ray code is written for 4.50 like the ray caster).
void requireGl45() {
    if (!glGetString(GL_VERSION)) throw GpuError("GlPeerTracer: no OpenGL context is current");
    const GLint version = glInteger(GL_MAJOR_VERSION) * 10 + glInteger(GL_MINOR_VERSION);
    if (version < 45)
        throw GpuError("GlPeerTracer: OpenGL 4.5 is needed, the context has " +
                       std::to_string(version / 10) + "." + std::to_string(version % 10));
}

} // namespace

GlPeerTracer::GlPeerTracer(const DenseField& field) {
    requireGl45();
    const int n = field.nodes;
    const std::size_t count = std::size_t(n) * std::size_t(n) * std::size_t(n);
    if (n < 2 || field.values.size() != count)
        throw InputError("GlPeerTracer: a dense field of " + std::to_string(n) +
                         " nodes a side needs " + std::to_string(count) + " values, it has " +
                         std::to_string(field.values.size()));
    const GLint maxSide = glInteger(GL_MAX_3D_TEXTURE_SIZE);
    if (n > maxSide)
        throw GpuCapacityError("GlPeerTracer: a dense texture of " + std::to_string(n) +
                               " texels a side exceeds GL_MAX_3D_TEXTURE_SIZE (" +
                               std::to_string(maxSide) + ")");
    try {
        glGenTextures(1, &mTexture);
        glBindTexture(GL_TEXTURE_3D, mTexture);
        glTexStorage3D(GL_TEXTURE_3D, 1, GL_R32F, n, n, n);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, n, n, n, GL_RED, GL_FLOAT, field.values.data());
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
            glTexParameteri(GL_TEXTURE_3D, wrap, GL_CLAMP_TO_EDGE);
        glBindTexture(GL_TEXTURE_3D, 0);
        render::checkGl("GlPeerTracer: uploading the dense texture (out of memory?)");
        mBytes = count * sizeof(float);
        build({"peer_dense.glsl"}, "");
        // Node i (unit point i / (n - 1)) is the centre of texel i, (i + 0.5) / n.
        const double cells = double(n - 1);
        glProgramUniform1f(mProgram, uniformLocation(mProgram, "uDenseScale"), float(cells / n));
        glProgramUniform1f(mProgram, uniformLocation(mProgram, "uDenseOffset"), float(0.5 / n));
        glProgramUniform1f(mProgram, uniformLocation(mProgram, "uNormalStep"), float(1.0 / cells));
    } catch (...) {
        release();
        throw;
    }
}

GlPeerTracer::GlPeerTracer(const NanoField& field) {
    requireGl45();
    if (!field.data || field.bytes == 0)
        throw InputError("GlPeerTracer: the NanoVDB grid's buffer is empty");
    if (!(field.indexPerUnit > 0.0))
        throw InputError("GlPeerTracer: indexPerUnit must be positive");
    const auto maxBlock = std::uint64_t(glInteger(GL_MAX_SHADER_STORAGE_BLOCK_SIZE));
    if (field.bytes > maxBlock || field.bytes >= (std::uint64_t(1) << 32))
        throw GpuCapacityError("GlPeerTracer: a NanoVDB buffer of " + std::to_string(field.bytes) +
                               " bytes exceeds GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" +
                               std::to_string(maxBlock) +
                               " bytes) or PNanoVDB's 32-bit addressing");
    try {
        glGenBuffers(1, &mBuffer);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, mBuffer);
        glBufferStorage(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(field.bytes), field.data, 0);
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
        render::checkGl("GlPeerTracer: uploading the NanoVDB buffer (out of memory?)");
        mBytes = field.bytes;
        build({"peer_pnanovdb_buffer.glsl", "PNanoVDB.h", "peer_pnanovdb.glsl"},
              "#define PNANOVDB_GLSL 1\n");
        const Vec3& o = field.indexOrigin;
        glProgramUniform3f(mProgram, uniformLocation(mProgram, "uIndexOffset"), float(o.x),
                           float(o.y), float(o.z));
        glProgramUniform1f(mProgram, uniformLocation(mProgram, "uIndexScale"),
                           float(field.indexPerUnit));
        glProgramUniform1f(mProgram, uniformLocation(mProgram, "uNormalStep"),
                           float(1.0 / field.indexPerUnit));
    } catch (...) {
        release();
        throw;
    }
}

void GlPeerTracer::build(const std::vector<std::string>& fieldParts, const std::string& defines) {
    std::vector<render::ShaderPart> parts = {
        {"common_ray.glsl", render::shaderText("common_ray.glsl")},
        {"shading.h", render::shaderText("shading.h")}};
    for (const std::string& name : fieldParts) parts.push_back(diskPart(name));
    parts.push_back(diskPart("peer_trace.frag"));
    const render::ShaderSource vertex = render::assembleShader(render::raycastVertexParts(), 0);
    mProgram = render::buildProgram(vertex, render::assembleShaderParts(parts, defines));
    glGenVertexArrays(1, &mVao);
    glGenQueries(1, &mQuery);
}

GlPeerTracer::~GlPeerTracer() {
    release();
}

void GlPeerTracer::release() {
    releaseTargets();
    if (mProgram) glDeleteProgram(mProgram);
    if (mTexture) glDeleteTextures(1, &mTexture);
    if (mBuffer) glDeleteBuffers(1, &mBuffer);
    if (mVao) glDeleteVertexArrays(1, &mVao);
    if (mQuery) glDeleteQueries(1, &mQuery);
    mProgram = mTexture = mBuffer = mVao = mQuery = 0;
}

void GlPeerTracer::releaseTargets() {
    if (!mFbo) return;
    glDeleteFramebuffers(1, &mFbo);
    const GLuint tex[] = {mColor, mDepth, mIterations};
    glDeleteTextures(3, tex);
    mFbo = 0;
}

void GlPeerTracer::ensureTargets(int width, int height) {
    if (mFbo && width == mTargetWidth && height == mTargetHeight) return;
    releaseTargets();
    mColor = render::detail::makeTarget(GL_RGBA8, width, height);
    mDepth = render::detail::makeTarget(GL_R32F, width, height);
    mIterations = render::detail::makeTarget(GL_R32I, width, height);
    glGenFramebuffers(1, &mFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, mFbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, mColor, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, mDepth, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, mIterations, 0);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        releaseTargets();
        throw GpuError("GlPeerTracer: the offscreen framebuffer is incomplete (status 0x" +
                       std::to_string(status) + ")");
    }
    mTargetWidth = width;
    mTargetHeight = height;
    render::checkGl("GlPeerTracer: creating the framebuffer");
}

render::Image GlPeerTracer::render(const render::TraceSetup& s) {
    render::Image image;
    render(s, image);
    return image;
}

void GlPeerTracer::render(const render::TraceSetup& s, render::Image& image) {
    ensureTargets(s.width, s.height);
    glBindFramebuffer(GL_FRAMEBUFFER, mFbo);
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, buffers);
    glViewport(0, 0, s.width, s.height);
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST); // every pixel is written, misses included
    glUseProgram(mProgram);
    render::setFrameUniforms(mProgram, s);
    if (mTexture) glBindTextureUnit(0, mTexture);
    if (mBuffer) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, mBuffer);
    mLastGpuMs = render::detail::drawFullScreenTimed(mVao, mQuery);

    image.reshape(s.width, s.height);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    render::detail::readTarget(GL_COLOR_ATTACHMENT0, GL_RGBA, GL_UNSIGNED_BYTE, s.width, s.height,
                               4, image.rgba.data(), mReadScratch);
    render::detail::readTarget(GL_COLOR_ATTACHMENT1, GL_RED, GL_FLOAT, s.width, s.height, 1,
                               image.depth.data(), mReadScratch);
    render::detail::readTarget(GL_COLOR_ATTACHMENT2, GL_RED_INTEGER, GL_INT, s.width, s.height, 1,
                               image.iterations.data(), mReadScratch);
    for (std::size_t i = 0; i < image.pixelCount(); ++i)
        image.level[i] = image.depth[i] < std::numeric_limits<float>::infinity() ? 0 : -1;
    std::fill(image.normal.begin(), image.normal.end(), 0.f);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glUseProgram(0);
    render::checkGl("GlPeerTracer: drawing and reading the frame back");
}

} // namespace adf::bench
