#pragma once

#include <adf/gl/gpu_adf.h>
#include <adf/gl/program_cache.h>
#include <adf/trace/camera.h>
#include <adf/trace/image.h>
#include <adf/trace/render_settings.h>
#include <adf/trace/trace_setup.h>

#include <adf/pack/packed_adf.h>

#include <epoxy/gl.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace adf::render {

/// What is printed in place of a GPU time that trustedGpuMilliseconds rejects.
inline constexpr const char* kGpuTimeUnavailable = "GPU time unavailable on this driver";

/// @brief A frame's GPU time where it can be trusted, the one place that decides it.
/// @param gpuMs   the frame's GL_TIME_ELAPSED timer query, milliseconds
/// @param wallMs  wall-clock time of the same frame from submission to glFinish, milliseconds
/// @param software  the driver rasterises on the CPU (isSoftwareRasterizer())
/// @return @p gpuMs, or nothing where it is not positive or exceeds @p wallMs (plus a small
/// slack for the two clocks' rounding): the GPU cannot spend longer on a frame than the frame
/// took, so such a figure is a driver's, not a time (Mesa's llvmpipe returns both kinds); and
/// nothing on a software rasteriser, which has no GPU to time (llvmpipe's queries also return a
/// few microseconds for a frame of many milliseconds, which no wall clock contradicts).
[[nodiscard]] std::optional<double> trustedGpuMilliseconds(double gpuMs, double wallMs,
                                                           bool software);

/// @brief "GL timer query 1.23 ms" where trustedGpuMilliseconds(@p gpuMs, @p wallMs,
/// @p software) holds a time, else kGpuTimeUnavailable: the text adf render and adf-view print.
[[nodiscard]] std::string gpuTimeText(double gpuMs, double wallMs, bool software);

/// @brief True if the current context's GL_RENDERER is a CPU rasteriser (Mesa's llvmpipe,
/// softpipe or swrast, lavapipe, SwiftShader): its timer queries time no GPU.
[[nodiscard]] bool isSoftwareRasterizer();

namespace detail {
/// A @p width x @p height 2D texture of @p format, one level, nearest filtering: a render target.
[[nodiscard]] GLuint makeTarget(GLenum format, int width, int height);

/// Read @p attachment of the bound framebuffer (@p channels values of @p type a pixel) into
/// @p out (width * height * channels values) with row 0 at the top, as Image holds it (GL's row 0
/// is the bottom one). @p scratch receives the rows as GL returns them; a caller that keeps it
/// (a renderer's frames) allocates nothing once it has grown.
template <typename T>
void readTarget(GLenum attachment, GLenum format, GLenum type, int width, int height, int channels,
                T* out, std::vector<unsigned char>& scratch) {
    const std::size_t row = std::size_t(width) * std::size_t(channels) * sizeof(T);
    scratch.resize(row * std::size_t(height));
    glReadBuffer(attachment);
    glReadPixels(0, 0, width, height, format, type, scratch.data());
    auto* bytes = reinterpret_cast<unsigned char*>(out);
    for (int y = 0; y < height; ++y)
        std::memcpy(bytes + std::size_t(height - 1 - y) * row,
                    scratch.data() + std::size_t(y) * row, row);
}
/// Draw the full-screen triangle of @p vao with the bound program and framebuffer, timed by the
/// GL_TIME_ELAPSED query @p query; returns that time in milliseconds (waits for it).
[[nodiscard]] double drawFullScreenTimed(GLuint vao, GLuint query);
} // namespace detail

/// @brief Set the frame uniforms of shaders/common_ray.glsl (eye, view basis, light, image size,
/// hit tolerance, iteration cap, root-cube size) and the depth-buffer clip planes of @p program
/// from @p setup, so that every program tracing a frame's rays (the ray caster, the benchmarks'
/// peer tracers) gets the same ones. Uniforms @p program does not use are skipped.
void setFrameUniforms(GLuint program, const TraceSetup& setup);

/// @brief The OpenGL ray caster (paper section 4) over one packed ADF: a fragment program per
/// effect set, drawn over a full-screen triangle, either into its own framebuffer with every AOV
/// (render) or into the caller's framebuffer (draw, for the viewer).
/// @note Needs a current OpenGL 4.5 context (OffscreenContext or a window's); destroy it while
/// that context is still current.
class GlRenderer {
public:
    /// Upload @p adf (kept by reference: it must outlive the renderer).
    /// @throw GpuError if there is no current context or the upload fails
    explicit GlRenderer(const Adf& adf);
    ~GlRenderer();
    GlRenderer(const GlRenderer&) = delete;
    GlRenderer& operator=(const GlRenderer&) = delete;

    /// Render a frame offscreen and read back colour, depth, normal, level and iterations.
    /// @throw InputError as traceSetup does; GpuError on GL failures
    [[nodiscard]] Image render(const Camera& camera, const RenderSettings& settings, int width,
                               int height);
    /// The same into @p image, whose arrays are kept when they have the frame's size already (a
    /// sequence's frames reuse them: the read-back allocates nothing). Every AOV of every pixel
    /// is written.
    void render(const Camera& camera, const RenderSettings& settings, int width, int height,
                Image& image);

    /// Render the colour only with the compute variant of the ray caster (raycast.comp, 8x8
    /// tiles), to measure it against the fragment program; lastWallMilliseconds() times it.
    /// @throw InputError as traceSetup does; GpuError on GL failures
    [[nodiscard]] Image renderCompute(const Camera& camera, const RenderSettings& settings,
                                      int width, int height);

    /// Draw a frame (colour and depth only) into the framebuffer bound now, viewport
    /// (0, 0, @p width, @p height). Misses are discarded, so the caller's clear shows through.
    void draw(const Camera& camera, const RenderSettings& settings, int width, int height);

    /// Upload @p b (kept by reference) as the second volume of morphs, drawn in frames whose
    /// RenderSettings::morphT is set; see morphFrame for @p fitToA. @throw GpuError on upload
    void setMorph(const Adf& b, bool fitToA = false);
    [[nodiscard]] const MorphInput& morph() const { return mMorph; }

    /// GPU time of the last render(), renderCompute() or draw(), from a GL_TIME_ELAPSED timer
    /// query, milliseconds, as the driver returned it.
    /// @note Some drivers return figures that are no time: Mesa's llvmpipe under-reports it (its
    /// rasteriser runs after the query is timed) or returns more than the frame's wall time.
    /// Print lastTrustedGpuMilliseconds() instead.
    [[nodiscard]] double lastGpuMilliseconds() const { return mLastGpuMs; }
    /// Wall-clock time of the last frame's draw, from submission to glFinish, milliseconds.
    [[nodiscard]] double lastWallMilliseconds() const { return mLastWallMs; }
    /// The last frame's GPU time where trustedGpuMilliseconds accepts it against the frame's
    /// wall time, else nothing.
    [[nodiscard]] std::optional<double> lastTrustedGpuMilliseconds() const {
        return trustedGpuMilliseconds(mLastGpuMs, mLastWallMs, mSoftware);
    }
    /// The context rasterises on the CPU (isSoftwareRasterizer(), when this was made).
    [[nodiscard]] bool softwareRasterizer() const { return mSoftware; }
    /// Bytes of the ADF on the GPU (GpuAdf::bytes: textures and buffers).
    [[nodiscard]] std::uint64_t gpuBytes() const { return mGpu->bytes(); }
    /// What the last frame bound (see GpuAdf::bind) and the effects it compiled.
    [[nodiscard]] const std::vector<std::string>& lastBindings() const { return mLastBindings; }
    [[nodiscard]] Effects lastEffects() const { return mLastEffects; }
    [[nodiscard]] ProgramCache& programs() { return mPrograms; }
    [[nodiscard]] const ValueRange& range() const { return mRange; }
    [[nodiscard]] const Adf& adf() const { return *mAdf; }

private:
    void drawFrame(const TraceSetup& setup);
    void setUniforms(GLuint program, const TraceSetup& setup);
    /// The cell walk's empty-space entries for the frame's isovalue, in the GPU's cell table
    /// (GpuAdf::setEmptyLevels; uploaded when they change).
    void bindEmptyLevels(const TraceSetup& setup);
    void ensureTargets(int width, int height);
    void releaseTargets();

    const Adf* mAdf;
    ValueRange mRange;
    EmptyLevelsCache mEmpty;
    std::shared_ptr<const EmptyTable> mEmptyUploaded; ///< what the GPU's cell table holds
    std::unique_ptr<GpuAdf> mGpu;
    std::unique_ptr<GpuAdf> mGpuB; ///< the morph's second volume, uploaded only by setMorph
    MorphInput mMorph;
    ProgramCache mPrograms;
    GLuint mVao = 0, mQuery = 0;
    GLuint mFbo = 0, mColor = 0, mDepthAov = 0, mNormalAov = 0, mInfoAov = 0, mDepthBuffer = 0;
    int mTargetWidth = 0, mTargetHeight = 0;
    GLuint mComputeTarget = 0;
    int mComputeWidth = 0, mComputeHeight = 0;
    double mLastGpuMs = 0.0;
    bool mSoftware = false;
    double mLastWallMs = 0.0;
    std::vector<unsigned char> mReadScratch; ///< readTarget's rows, kept across frames
    std::vector<std::string> mLastBindings;
    Effects mLastEffects = 0;
};

} // namespace adf::render
