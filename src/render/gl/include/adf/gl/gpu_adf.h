#pragma once

#include <adf/trace/render_settings.h>

#include <adf/pack/packed_adf.h>

#include <epoxy/gl.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace adf::render {

/// @brief A packed ADF on the GPU (paper section 3): the voxel texture as a one-channel float
/// texture with GL_LINEAR filtering, the normal texture in the same texel layout as GL_RG8_SNORM
/// (octahedral), both 2D array textures of a layer a texel plane z (the shader gathers a cell's
/// corners 4 at a time), and the cell and offset tables of the perfect hash as shader storage
/// buffers, all in the layout of shaders/include/adf/gpu/layout.h.
/// @note Needs a current context; destroy it while that context is still current.
class GpuAdf {
public:
    /// Upload @p adf. @throw GpuError if a texture exceeds GL_MAX_TEXTURE_SIZE a layer side or
    /// GL_MAX_ARRAY_TEXTURE_LAYERS layers, a table
    /// exceeds GL_MAX_SHADER_STORAGE_BLOCK_SIZE, or the upload fails (out of memory)
    explicit GpuAdf(const Adf& adf);
    ~GpuAdf();
    GpuAdf(const GpuAdf&) = delete;
    GpuAdf& operator=(const GpuAdf&) = delete;

    /// Bind what @p effects need as volume @p volume (0, or 1 for the second ADF of a morph) of
    /// @p program (which must be in use) and set its uAdf[volume] uniforms. The normal texture is
    /// bound only for smooth normals of an ADF that stores them (not for kEffectCellNormals, nor
    /// for the volume that kEffectFieldNormals or kEffectFieldNormalsB marks distance-only).
    /// @return the names of the bindings made, e.g. {"cells0", "offsets0", "decode0", "voxels0",
    /// "normals0"}
    std::vector<std::string> bind(GLuint program, int volume, Effects effects) const;

    /// Put the cell walk's empty-space entry of each slot of @p adf's cell table (@p entries, one
    /// a slot: empty_space.h's emptyLevels for the frame's isovalue) into bits 8-23 of the slot's
    /// flags on the GPU (layout.h's adf_gpuFlags, in place of the surface and capped bits,
    /// which no shader reads), so that the walk's search reads it with the leaf bits. @p adf is
    /// the ADF this was made from. @throw InputError if @p entries is not one a slot
    void setEmptyLevels(const Adf& adf, const std::vector<std::uint16_t>& entries);

    /// Bytes uploaded (textures and buffers).
    [[nodiscard]] std::uint64_t bytes() const { return mBytes; }

private:
    GLuint mVoxels = 0, mNormals = 0, mCells = 0, mOffsets = 0, mDecode = 0;
    float mMaxCode = 1.f; // adf_voxelMaxCode of the voxel texture
    std::uint32_t mSeed0 = 0, mSeed1 = 0, mCellCount = 0, mOffsetCount = 0;
    bool mRootLeaf = false; // the root has no children (Adf::hashView's)
    std::array<std::uint32_t, 3> mBlockDim{0, 0, 0};
    gpu::AdfDivisor mCellDiv{}, mOffsetDiv{}; // Adf::hashView's, made once
    gpu::BlockGrid mBlocks;                   // the divisions by blockDim[0] and blockDim[1]
    std::uint64_t mBytes = 0;
};

} // namespace adf::render
