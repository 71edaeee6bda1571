// The OpenGL ray caster (Bastos & Celes 2008, section 4): per frame, the CPU prepares the rays in
// the ADF's unit cube (trace_setup.cpp), picks the program of the frame's effect set and draws
// one full-screen triangle, whose fragments walk their rays (shaders/raycast_trace.glsl, called by
// shaders/raycast.frag).

#include <adf/gl/gl_renderer.h>

#include <adf/gl/gl_context.h>

#include <adf/core/error.h>

#include <adf/gpu/ray_cell.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>

namespace adf::render {

namespace {

void set1f(GLuint p, const char* name, double v) {
    const GLint loc = glGetUniformLocation(p, name);
    if (loc >= 0) glProgramUniform1f(p, loc, float(v));
}
void set1i(GLuint p, const char* name, int v) {
    const GLint loc = glGetUniformLocation(p, name);
    if (loc >= 0) glProgramUniform1i(p, loc, v);
}
void set2f(GLuint p, const char* name, double x, double y) {
    const GLint loc = glGetUniformLocation(p, name);
    if (loc >= 0) glProgramUniform2f(p, loc, float(x), float(y));
}
void set3f(GLuint p, const char* name, const Vec3& v) {
    const GLint loc = glGetUniformLocation(p, name);
    if (loc >= 0) glProgramUniform3f(p, loc, float(v.x), float(v.y), float(v.z));
}

} // namespace

std::optional<double> trustedGpuMilliseconds(double gpuMs, double wallMs, bool software) {
    if (software) return std::nullopt;
    // The wall time brackets the query (taken before the draw is submitted, read after
    // glFinish), so on a driver whose timer works the GPU time is at most the wall time; the
    // slack covers the two clocks' rounding only. !(a > 0) also rejects NaN.
    constexpr double kSlackMs = 0.05, kSlackFraction = 0.01;
    if (!(gpuMs > 0.0) || !std::isfinite(gpuMs) || !std::isfinite(wallMs)) return std::nullopt;
    if (gpuMs > wallMs * (1.0 + kSlackFraction) + kSlackMs) return std::nullopt;
    return gpuMs;
}

std::string gpuTimeText(double gpuMs, double wallMs, bool software) {
    const std::optional<double> ms = trustedGpuMilliseconds(gpuMs, wallMs, software);
    if (!ms) return kGpuTimeUnavailable;
    // Two significant digits at least, so that a time under 5 us does not print as 0.00.
    char text[64];
    std::snprintf(text, sizeof text,
                  *ms >= 0.1 ? "GL timer query %.2f ms" : "GL timer query %.2g ms", *ms);
    return text;
}

bool isSoftwareRasterizer() {
    const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    if (!name) return false;
    for (const char* cpu : {"llvmpipe", "softpipe", "swrast", "lavapipe", "SwiftShader"})
        if (std::strstr(name, cpu)) return true;
    return false;
}

namespace detail {

double drawFullScreenTimed(GLuint vao, GLuint query) {
    glBindVertexArray(vao);
    glBeginQuery(GL_TIME_ELAPSED, query);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glEndQuery(GL_TIME_ELAPSED);
    glBindVertexArray(0);
    GLuint64 ns = 0;
    glGetQueryObjectui64v(query, GL_QUERY_RESULT, &ns);
    return double(ns) * 1e-6;
}

GLuint makeTarget(GLenum format, int w, int h) {
    GLuint tex = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexStorage2D(GL_TEXTURE_2D, 1, format, w, h);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, 0);
    return tex;
}

} // namespace detail

using detail::makeTarget;
using detail::readTarget;

void setFrameUniforms(GLuint p, const TraceSetup& s) {
    set3f(p, "uEye", s.eye);
    set3f(p, "uForward", s.forward);
    set3f(p, "uRight", s.right);
    set3f(p, "uUp", s.up);
    set3f(p, "uToLight", s.toLight);
    set2f(p, "uResolution", s.width, s.height);
    set1f(p, "uTolerance", s.toleranceUnit);
    set1f(p, "uInvFrameSize", 1.0 / s.frameSize);
    set1f(p, "uFrameSize", s.frameSize);
    set1i(p, "uMaxIterations", s.maxIterations);
    set1f(p, "uNear", s.nearUnit);
    set1f(p, "uFar", s.farUnit);
}

GlRenderer::GlRenderer(const Adf& adf) : mAdf(&adf), mRange(voxelRange(adf)) {
    if (!glGetString(GL_VERSION)) throw GpuError("GlRenderer: no OpenGL context is current");
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 45)
        throw GpuError("GlRenderer: OpenGL 4.5 is needed, the context has " +
                       std::to_string(major) + "." + std::to_string(minor));
    mSoftware = isSoftwareRasterizer();
    mGpu = std::make_unique<GpuAdf>(adf);
    glGenVertexArrays(1, &mVao);
    glGenQueries(1, &mQuery);
}

void GlRenderer::setMorph(const Adf& b, bool fitToA) {
    mMorph.frame = morphFrame(*mAdf, b, fitToA);
    mGpuB = std::make_unique<GpuAdf>(b);
    mMorph.adf = &b;
    mMorph.range = voxelRange(b);
}

GlRenderer::~GlRenderer() {
    releaseTargets();
    if (mComputeTarget) glDeleteTextures(1, &mComputeTarget);
    glDeleteVertexArrays(1, &mVao);
    glDeleteQueries(1, &mQuery);
}

void GlRenderer::releaseTargets() {
    if (!mFbo) return;
    glDeleteFramebuffers(1, &mFbo);
    const GLuint tex[] = {mColor, mDepthAov, mNormalAov, mInfoAov};
    glDeleteTextures(4, tex);
    glDeleteRenderbuffers(1, &mDepthBuffer);
    mFbo = 0;
}

void GlRenderer::ensureTargets(int width, int height) {
    if (mFbo && width == mTargetWidth && height == mTargetHeight) return;
    releaseTargets();
    mColor = makeTarget(GL_RGBA8, width, height);
    mDepthAov = makeTarget(GL_R32F, width, height);
    mNormalAov = makeTarget(GL_RGBA32F, width, height);
    mInfoAov = makeTarget(GL_RG32I, width, height);
    glGenRenderbuffers(1, &mDepthBuffer);
    glBindRenderbuffer(GL_RENDERBUFFER, mDepthBuffer);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    glGenFramebuffers(1, &mFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, mFbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, mColor, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, mDepthAov, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, mNormalAov, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT3, GL_TEXTURE_2D, mInfoAov, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, mDepthBuffer);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        releaseTargets();
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        throw GpuError("GlRenderer: the offscreen framebuffer is incomplete (status 0x" +
                       std::to_string(status) + ")");
    }
    mTargetWidth = width;
    mTargetHeight = height;
    checkGl("GlRenderer: creating the framebuffer");
}

void GlRenderer::setUniforms(GLuint p, const TraceSetup& s) {
    glUseProgram(p);
    mLastBindings = mGpu->bind(p, 0, s.effects);
    if (s.effects & kEffectMorph) {
        if (!mGpuB) throw InputError("GlRenderer: a morph needs setMorph first");
        for (auto& b : mGpuB->bind(p, 1, s.effects)) mLastBindings.push_back(b);
        set1f(p, "uMorphT", s.morphT);
        set1f(p, "uMorphScale", s.morph.scale);
        set3f(p, "uMorphOffset", s.morph.offset);
        set1f(p, "uMorphDistanceScale", s.morph.distanceScale);
        set1f(p, "uFrameSizeB", s.frameSizeB);
    }
    if (!(s.effects & kEffectMorph)) bindEmptyLevels(s);
    set3f(p, "uBoxMin", s.boxMin);
    set3f(p, "uBoxMax", s.boxMax);
    mLastEffects = s.effects;
    setFrameUniforms(p, s);
    if (s.effects & kEffectOffset) set1f(p, "uIsovalue", s.isovalue);
    if (s.effects & kEffectScaledStep) set1f(p, "uStepScale", s.stepScale);
    if (s.effects & kEffectLod) set1i(p, "uAdfMaxLevel", s.maxLevel);
    if (s.effects & kEffectSoftShadows) {
        set1f(p, "uShadowSoftness", s.shadowSoftness);
        set1f(p, "uShadowStart", s.shadowStartUnit);
    }
    if (s.effects & kEffectAo) {
        set1i(p, "uAoSamples", s.aoSamples);
        set1f(p, "uAoStep", s.aoStepUnit);
    }
}

void GlRenderer::bindEmptyLevels(const TraceSetup& s) {
    const auto levels = mEmpty.get(mRange.subtrees, (s.effects & kEffectOffset) ? s.isovalue : 0.0);
    if (levels != mEmptyUploaded) {
        mGpu->setEmptyLevels(*mAdf, *levels);
        mEmptyUploaded = levels;
    }
    mLastBindings.push_back("emptyLevels");
}

void GlRenderer::drawFrame(const TraceSetup& s) {
    const GLuint p = mPrograms.program(s.effects);
    setUniforms(p, s);
    glViewport(0, 0, s.width, s.height);
    glDisable(GL_BLEND);
    // Into the caller's framebuffer the frame is depth-tested (misses drawn in the iteration heat
    // map sit at depth 1); offscreen (AOVs) every pixel is written once and nothing is there to
    // test against.
    if (s.effects & kEffectAovs) {
        glDisable(GL_DEPTH_TEST);
    } else {
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LEQUAL);
    }
    const auto start = std::chrono::steady_clock::now();
    mLastGpuMs = detail::drawFullScreenTimed(mVao, mQuery);
    glFinish();
    mLastWallMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    checkGl("GlRenderer: drawing");
}

Image GlRenderer::render(const Camera& camera, const RenderSettings& settings, int width,
                         int height) {
    Image image;
    render(camera, settings, width, height, image);
    return image;
}

void GlRenderer::render(const Camera& camera, const RenderSettings& settings, int width, int height,
                        Image& image) {
    const TraceSetup s = traceSetup(*mAdf, mRange, camera, settings, width, height, true, mMorph);
    ensureTargets(width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, mFbo);
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                              GL_COLOR_ATTACHMENT3};
    glDrawBuffers(4, buffers);
    drawFrame(s); // writes every pixel of every target, misses included: nothing to clear

    // Each AOV straight into its array: the normal's xyz of its RGBA target, the level and the
    // iterations from the two channels of the info target.
    image.reshape(width, height);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    auto& scratch = mReadScratch;
    readTarget(GL_COLOR_ATTACHMENT0, GL_RGBA, GL_UNSIGNED_BYTE, width, height, 4, image.rgba.data(),
               scratch);
    readTarget(GL_COLOR_ATTACHMENT1, GL_RED, GL_FLOAT, width, height, 1, image.depth.data(),
               scratch);
    readTarget(GL_COLOR_ATTACHMENT2, GL_RGB, GL_FLOAT, width, height, 3, image.normal.data(),
               scratch);
    readTarget(GL_COLOR_ATTACHMENT3, GL_RED_INTEGER, GL_INT, width, height, 1, image.level.data(),
               scratch);
    readTarget(GL_COLOR_ATTACHMENT3, GL_GREEN_INTEGER, GL_INT, width, height, 1,
               image.iterations.data(), scratch);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    checkGl("GlRenderer: reading the frame back");
}

Image GlRenderer::renderCompute(const Camera& camera, const RenderSettings& settings, int width,
                                int height) {
    const TraceSetup s = traceSetup(*mAdf, mRange, camera, settings, width, height, false, mMorph);
    if (!mComputeTarget || mComputeWidth != width || mComputeHeight != height) {
        if (mComputeTarget) glDeleteTextures(1, &mComputeTarget);
        mComputeTarget = makeTarget(GL_RGBA8, width, height);
        mComputeWidth = width;
        mComputeHeight = height;
    }
    const GLuint p = mPrograms.computeProgram(s.effects);
    setUniforms(p, s);
    glBindImageTexture(0, mComputeTarget, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    const auto start = std::chrono::steady_clock::now();
    glBeginQuery(GL_TIME_ELAPSED, mQuery);
    glDispatchCompute(GLuint((width + 7) / 8), GLuint((height + 7) / 8), 1);
    glEndQuery(GL_TIME_ELAPSED);
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    GLuint64 ns = 0;
    glGetQueryObjectui64v(mQuery, GL_QUERY_RESULT, &ns);
    glFinish();
    mLastWallMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    mLastGpuMs = double(ns) * 1e-6;
    Image image;
    image.resize(width, height);
    std::vector<std::uint8_t> raw(image.rgba.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(mComputeTarget, 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(raw.size()),
                      raw.data());
    const std::size_t row = std::size_t(width) * 4;
    for (int y = 0; y < height; ++y)
        std::memcpy(image.rgba.data() + std::size_t(height - 1 - y) * row,
                    raw.data() + std::size_t(y) * row, row);
    checkGl("GlRenderer: compute ray casting");
    return image;
}

void GlRenderer::draw(const Camera& camera, const RenderSettings& settings, int width, int height) {
    const TraceSetup s = traceSetup(*mAdf, mRange, camera, settings, width, height, false, mMorph);
    drawFrame(s);
}

} // namespace adf::render
