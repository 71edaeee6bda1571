// Upload of a packed ADF (Bastos & Celes 2008, section 3): textures and hash tables as packed by
// the core, nothing re-laid out, so the shader reads what adf::Query reads; only bits 8-23 of the
// cell table's flags hold the walk's empty-space entries on the GPU (setEmptyLevels).

#include <adf/gl/gpu_adf.h>

#include <adf/gl/gl_context.h>

#include <adf/core/error.h>
#include <adf/gpu/ray_cell.h>

#include <string>

namespace adf::render {

namespace {

/// A texture of the block tiling (layout.h), uploaded as a 2D array of dim[2] layers of dim[0] x
/// dim[1] texels: the same memory as a 3D texture, but textureGather, which reads the 4 texels of a
/// bilinear footprint in one call, takes 2D arrays and not 3D textures (common_query.glsl).
GLuint makeLayeredTexture(GLenum internalFormat, GLenum format, GLenum type, const void* data,
                          const std::array<std::uint32_t, 3>& dim) {
    GLuint tex = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D_ARRAY, tex);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_BASE_LEVEL, 0);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1); // rows of 2-byte normals need not fill words
    glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GLint(internalFormat), GLsizei(dim[0]), GLsizei(dim[1]),
                 GLsizei(dim[2]), 0, format, type, data);
    glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
    return tex;
}

/// @p adf's cell table as the GPU holds it: the empty-space entry @p entry(i) in slot i's flags
/// (layout.h's adf_gpuFlags).
template <typename Entry> std::vector<gpu::AdfCell> cellsWithEntries(const Adf& adf, Entry entry) {
    std::vector<gpu::AdfCell> cells(adf.cells);
    for (std::size_t i = 0; i < cells.size(); ++i)
        cells[i].flags = gpu::adf_gpuFlags(cells[i].flags, std::uint32_t(entry(i)));
    return cells;
}

GLuint makeBuffer(const void* data, std::size_t bytes) {
    GLuint buf = 0;
    glGenBuffers(1, &buf);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, buf);
    // A zero-sized store cannot be bound; every ADF has at least one cell and offset anyway.
    glBufferData(GL_SHADER_STORAGE_BUFFER, GLsizeiptr(bytes > 0 ? bytes : 4), data, GL_STATIC_DRAW);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    return buf;
}

void setUniform(GLuint program, const std::string& name, GLuint v) {
    const GLint loc = glGetUniformLocation(program, name.c_str());
    if (loc >= 0) glProgramUniform1ui(program, loc, v);
}

} // namespace

GpuAdf::GpuAdf(const Adf& adf) {
    if (adf.cells.empty() || adf.offsets.empty() || adf.voxels.empty())
        throw InputError("GpuAdf: the ADF is empty (no cells or voxels)");
    const auto dim = adf.texDim();
    const std::size_t texels = std::size_t(dim[0]) * dim[1] * dim[2];
    if (adf.voxels.size() != texels || (adf.hasNormalTexture() && adf.normals.size() != texels))
        throw InputError("GpuAdf: voxel or normal texture size does not match the block dims");
    while (glGetError() != GL_NO_ERROR) {
    }
    GLint maxSide = 0, maxLayers = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSide);
    glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &maxLayers);
    if (dim[0] > std::uint32_t(maxSide) || dim[1] > std::uint32_t(maxSide) ||
        dim[2] > std::uint32_t(maxLayers))
        throw GpuError("GpuAdf: the voxel texture is " + std::to_string(dim[0]) + "x" +
                       std::to_string(dim[1]) + "x" + std::to_string(dim[2]) +
                       " texels; this GPU allows layers of " + std::to_string(maxSide) + "x" +
                       std::to_string(maxSide) + " and " + std::to_string(maxLayers) + " of them");
    GLint64 maxBlock = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxBlock);
    if (GLint64(adf.cellBytes()) > maxBlock || GLint64(adf.hashBytes()) > maxBlock)
        throw GpuError("GpuAdf: the cell table is " + std::to_string(adf.cellBytes()) +
                       " bytes; this GPU allows shader storage blocks of " +
                       std::to_string(maxBlock));
    // Voxels as the file holds them: codes in unsigned normalized textures, filtered as codes and
    // decoded per block by the shader (common_query.glsl), or floats.
    if (adf.voxelBits == int(ADF_VOXEL_BITS_FLOAT)) {
        mVoxels = makeLayeredTexture(GL_R32F, GL_RED, GL_FLOAT, adf.voxels.data(), dim);
    } else {
        std::vector<std::uint16_t> codes = adf.voxelCodes();
        if (adf.voxelBits == int(ADF_VOXEL_BITS_16)) {
            mVoxels = makeLayeredTexture(GL_R16, GL_RED, GL_UNSIGNED_SHORT, codes.data(), dim);
        } else {
            const std::vector<std::uint8_t> bytes(codes.begin(), codes.end());
            mVoxels = makeLayeredTexture(GL_R8, GL_RED, GL_UNSIGNED_BYTE, bytes.data(), dim);
        }
    }
    mMaxCode = float(gpu::adf_voxelMaxCode(std::uint32_t(adf.voxelBits)));
    const std::vector<gpu::AdfBlockDecode> decode = adf.blockDecodes();
    mDecode = makeBuffer(decode.data(), decode.size() * sizeof(gpu::AdfBlockDecode));
    // Octahedral normals (layout.h): two signed bytes a texel, gathered and decoded per corner,
    // never filtered.
    // A distance-only ADF has none: the shader takes its normals from the voxels.
    if (adf.hasNormalTexture())
        mNormals = makeLayeredTexture(GL_RG8_SNORM, GL_RG, GL_BYTE, adf.normals.data(), dim);
    // Until setEmptyLevels says otherwise, every slot has nothing to skip: a walk is then right,
    // only slower.
    mCells = makeBuffer(cellsWithEntries(adf, [](std::size_t) { return ADF_NO_SKIP; }).data(),
                        adf.cellBytes());
    mOffsets = makeBuffer(adf.offsets.data(), adf.hashBytes());
    mSeed0 = adf.seed0;
    mSeed1 = adf.seed1;
    mCellCount = std::uint32_t(adf.cells.size());
    mOffsetCount = std::uint32_t(adf.offsets.size());
    mBlockDim = adf.blockDim;
    const gpu::AdfHashView view = adf.hashView();
    mRootLeaf = view.rootLeaf;
    mCellDiv = view.cellDiv;
    mOffsetDiv = view.offsetDiv;
    mBlocks = gpu::BlockGrid(adf.blockDim.data());
    mBytes =
        adf.totalBytes() + (adf.decode.empty() ? decode.size() * sizeof(gpu::AdfBlockDecode) : 0);
    try {
        checkGl("GpuAdf: uploading the ADF");
    } catch (...) {
        glDeleteTextures(1, &mVoxels);
        glDeleteTextures(1, &mNormals);
        glDeleteBuffers(1, &mCells);
        glDeleteBuffers(1, &mOffsets);
        glDeleteBuffers(1, &mDecode);
        throw;
    }
}

void GpuAdf::setEmptyLevels(const Adf& adf, const std::vector<std::uint16_t>& entries) {
    if (entries.size() != adf.cells.size() || adf.cells.size() != mCellCount)
        throw InputError("GpuAdf::setEmptyLevels: " + std::to_string(entries.size()) +
                         " entries for " + std::to_string(mCellCount) + " slots");
    const auto cells = cellsWithEntries(adf, [&](std::size_t i) { return entries[i]; });
    glNamedBufferSubData(mCells, 0, GLsizeiptr(adf.cellBytes()), cells.data());
    checkGl("GpuAdf: uploading the empty-space entries");
}

GpuAdf::~GpuAdf() {
    glDeleteTextures(1, &mVoxels);
    glDeleteTextures(1, &mNormals);
    glDeleteBuffers(1, &mCells);
    glDeleteBuffers(1, &mOffsets);
    glDeleteBuffers(1, &mDecode);
}

std::vector<std::string> GpuAdf::bind(GLuint program, int volume, Effects effects) const {
    const std::string v = std::to_string(volume);
    const GLuint base = GLuint(2 * volume);
    std::vector<std::string> bound = {"cells" + v, "offsets" + v, "decode" + v, "voxels" + v};
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, base, mCells);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, base + 1, mOffsets);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, GLuint(4 + volume), mDecode);
    glBindTextureUnit(base, mVoxels);
    const Effects fromVoxels = volume == 0 ? kEffectFieldNormals : kEffectFieldNormalsB;
    if (!(effects & (kEffectCellNormals | fromVoxels)) && mNormals) {
        glBindTextureUnit(base + 1, mNormals);
        bound.push_back("normals" + v);
    } else {
        glBindTextureUnit(base + 1, 0);
    }
    const std::string u = "uAdf[" + v + "].";
    setUniform(program, u + "seed0", mSeed0);
    setUniform(program, u + "seed1", mSeed1);
    setUniform(program, u + "cellCount", mCellCount);
    setUniform(program, u + "offsetCount", mOffsetCount);
    setUniform(program, u + "rootLeaf", mRootLeaf ? 1u : 0u);
    const auto setDivisor = [&](const std::string& name, const gpu::AdfDivisor& q) {
        setUniform(program, u + name + ".d", q.d);
        setUniform(program, u + name + ".magic", q.magic);
        setUniform(program, u + name + ".shift1", q.shift1);
        setUniform(program, u + name + ".shift2", q.shift2);
    };
    setDivisor("cellDiv", mCellDiv);
    setDivisor("offsetDiv", mOffsetDiv);
    setDivisor("blockDivX", mBlocks.x);
    setDivisor("blockDivY", mBlocks.y);
    GLint loc = glGetUniformLocation(program, (u + "maxCode").c_str());
    if (loc >= 0) glProgramUniform1f(program, loc, mMaxCode);
    loc = glGetUniformLocation(program, (u + "blockDim").c_str());
    if (loc >= 0) glProgramUniform3ui(program, loc, mBlockDim[0], mBlockDim[1], mBlockDim[2]);
    loc = glGetUniformLocation(program, (u + "invTexDim").c_str());
    if (loc >= 0)
        glProgramUniform3f(program, loc, 1.f / float(3 * mBlockDim[0]),
                           1.f / float(3 * mBlockDim[1]), 1.f / float(3 * mBlockDim[2]));
    return bound;
}

} // namespace adf::render
