#pragma once

// The GL ray caster's peers in adf_bench_vdb: the same sphere tracing in a
// fragment shader (bench/shaders/peer_trace.frag) over the level set held another way, on the
// same rays, hit tolerance and iteration cap (a render::TraceSetup of the ADF), so that frame
// times compare the field's representation and nothing else:
//
// - dense: the extended grid resampled into a dense R32F GL_TEXTURE_3D over the ADF's root cube,
//   filtered by the texture unit (GL_LINEAR);
// - NanoVDB: a NanoVDB float grid's buffer in a shader storage buffer, read through PNanoVDB.h
//   (GLSL mode) with a read accessor and trilinear interpolation by hand.
//
// No OpenVDB type crosses this header: bench_vdb.cpp resamples and converts the grids.

#include <adf/core/error.h>
#include <adf/core/types.h>
#include <adf/trace/image.h>
#include <adf/trace/trace_setup.h>

#include <epoxy/gl.h>

#include <cstdint>
#include <string>
#include <vector>

namespace adf::bench {

/// @brief The field does not fit the context's limits (GL_MAX_3D_TEXTURE_SIZE,
/// GL_MAX_SHADER_STORAGE_BLOCK_SIZE): that peer cannot run here, unlike a GL failure.
class GpuCapacityError : public GpuError {
public:
    using GpuError::GpuError;
};

/// @brief A field sampled at the nodes of a regular lattice spanning the ADF's root cube:
/// node (i, j, k) sits at unit-cube point (i, j, k) / (nodes - 1).
struct DenseField {
    int nodes = 0;             ///< samples along each axis (>= 2)
    std::vector<float> values; ///< nodes^3 world distances, x fastest, then y, then z
};

/// @brief A NanoVDB float grid, as the bytes of its buffer (one grid at byte 0, as
/// nanovdb::openToNanoVDB writes it), and where the ADF's root cube sits in its index space:
/// unit-cube point u is index point u * indexPerUnit + indexOrigin (voxel centres at integers).
struct NanoField {
    const void* data = nullptr; ///< GridHandle::data()
    std::uint64_t bytes = 0;    ///< GridHandle::size()
    Vec3 indexOrigin{0.0};      ///< index coordinates of the root cube's origin corner
    double indexPerUnit = 1.0;  ///< root-cube side / voxel size
};

/// @brief One peer of the GL ray caster: its field on the GPU, its program and its render
/// targets (colour RGBA8, depth R32F, iterations R32I).
/// @note Needs a current OpenGL 4.5 context; destroy it while that context is still current.
class GlPeerTracer {
public:
    /// Upload @p field as a @p field.nodes^3 GL_R32F 3D texture with GL_LINEAR filtering and
    /// build the dense program.
    /// @throw InputError if the field is malformed; GpuCapacityError if the texture exceeds
    ///        GL_MAX_3D_TEXTURE_SIZE; GpuError if the upload fails or a shader does not compile
    ///        or link (with the GL info log); IoError if a shader file cannot be read
    explicit GlPeerTracer(const DenseField& field);
    /// Upload @p field's buffer as a shader storage buffer and build the PNanoVDB program.
    /// @throw InputError if the buffer is empty; GpuCapacityError if it exceeds
    ///        GL_MAX_SHADER_STORAGE_BLOCK_SIZE or 4 GiB (PNanoVDB's 32-bit addressing in GLSL);
    ///        GpuError as for the dense field; IoError if PNanoVDB.h or a shader file is missing
    explicit GlPeerTracer(const NanoField& field);
    ~GlPeerTracer();
    GlPeerTracer(const GlPeerTracer&) = delete;
    GlPeerTracer& operator=(const GlPeerTracer&) = delete;

    /// Trace the rays of @p setup (render::traceSetup of the ADF, for its camera and image size)
    /// and read back colour, depth (world distance, +inf on a miss), iterations and the hit mask
    /// (Image::level 0 on a hit, -1 on a miss); the normal stays zero.
    /// @throw GpuError on GL failures
    [[nodiscard]] render::Image render(const render::TraceSetup& setup);
    /// The same into @p image, whose arrays are kept when they have the frame's size already (as
    /// GlRenderer's render into an image: frames of a benchmark allocate nothing).
    void render(const render::TraceSetup& setup, render::Image& image);

    /// GPU time of the last frame's draw from a GL_TIME_ELAPSED timer query, milliseconds (on
    /// llvmpipe it covers only part of the work; see GlRenderer::lastGpuMilliseconds).
    [[nodiscard]] double lastGpuMilliseconds() const { return mLastGpuMs; }
    /// Bytes of the field on the GPU (the texture or the buffer).
    [[nodiscard]] std::uint64_t bytes() const { return mBytes; }

private:
    void build(const std::vector<std::string>& fieldParts, const std::string& defines);
    void ensureTargets(int width, int height);
    void releaseTargets();
    void release(); ///< every GL object (the destructor, or a constructor that fails)

    GLuint mProgram = 0, mTexture = 0, mBuffer = 0, mVao = 0, mQuery = 0;
    std::vector<unsigned char> mReadScratch; ///< render::detail::readTarget's rows
    GLuint mFbo = 0, mColor = 0, mDepth = 0, mIterations = 0;
    int mTargetWidth = 0, mTargetHeight = 0;
    std::uint64_t mBytes = 0;
    double mLastGpuMs = 0.0;
};

} // namespace adf::bench
