// shaders/include/adf/gpu/layout.h
//
// The packed ADF layout and its addressing, described once for C++17 and GLSL 4.50. The CPU query
// (src/adf/query) and the ray caster's shaders include this file, so both address cells and voxels
// with the same functions and cannot drift apart. Only what both languages share is used:
// `u`-suffixed #defines, scalar structs and pure functions on uint.
//
// The shared headers, by topic (GLSL has no #include: src/render/gl/CMakeLists.txt lists them,
// in this order, before the GLSL parts of each program; C++ includes what it uses):
//   layout.h       this file: the format's constants, the cell flags (on the CPU and on the GPU),
//                  AdfCell, cell keys, division by a constant, voxel-block and corner addressing,
//                  and the portable subset (ADF_FN, ADF_OUT, ADF_INOUT) the others use
//   hash.h         the perfect spatial hash: mixing, the slot of a key, the accessors of a volume
//   cell_search.h  the linear search with coherence over the hash (adf_search, adf_searchNear)
//   normals.h      decoding of the packed octahedral normals
//   ray_cell.h     one cell of a ray's walk; shading.h the shading of a hit
//   ray_walk.h     a ray's walk (cells, a morph's, shadow and occlusion rays) over hooks
//
// Method: Bastos & Celes 2008, "GPU-Accelerated Adaptively Sampled Distance Fields", section 3.
//
// Packed arrays (little-endian):
//
//   cells[m]     AdfCell, the cell table of the perfect spatial hash (one probe, no collisions).
//                It holds one slot per cell that has children, keyed by that cell and describing
//                its 8 children: their voxel block and which of them are leaves. A cell exists
//                where its parent's slot does (the tree is full: a cell with children has all 8);
//                the root always exists and has block 0. So the table has one slot per voxel block
//                but the root's, an eighth of the cells, and a search still needs one probe a
//                level (adf_search).
//   offsets[r]   uint, the offset table of the perfect spatial hash.
//   voxels       a 3D texture of texDim = 3 * blockDim texels, x fastest (on the GPU a 2D
//                array texture of texDim[2] layers, the same memory: GpuAdf). Every group of 8
//                sibling cells stores its 27 shared corner samples as one 3x3x3 block; block 0
//                holds the root cell, whose 2x2x2 corners are stretched over a 3x3x3 block (the
//                middle texels are the root's own trilinear interpolation, so hardware filtering
//                of the block reproduces the root's trilinear reconstruction exactly).
//                A texel is a code of ADF_VOXEL_BITS_8 or _16 bits (GL_R8 / GL_R16, unsigned
//                normalized) or, with ADF_VOXEL_BITS_FLOAT, the distance itself (GL_R32F).
//                A code n of block b decodes to adf_decodeVoxel(decode[b].offset, decode[b].step,
//                n): the decode is affine and constant over the block, so the texture unit may
//                filter the codes and decode the filtered value (trilinear weights sum to 1).
//   decode[b]    AdfBlockDecode, one per block (padding blocks included): the block's offset
//                and step in world units. Float textures have offset 0 and step 1. The builder
//                makes every step a power of two shared by all blocks of one level and every
//                offset a multiple of it (src/adf/build/quantize.h), so decoding is exact in
//                float arithmetic and the blocks of one level decode a shared sample alike.
//   normals      16-bit words, the same texel layout as voxels: smooth unit normals in
//                octahedral coordinates (Cigolle et al. 2014, "oct16"), bits 0-7 u and 8-15 v as
//                signed normalized bytes (value / 127, -127..127; GL_RG8_SNORM). Half the 4 bytes
//                of RGB10_A2 and a quantisation error of at most about 0.5 degree (the encoder
//                picks the best of the 4 nearest codes). Octahedral coordinates do not filter
//                across the octahedron's folds, so the 8 corners of a cell are decoded and then
//                interpolated (normals.h's adf_octNormal, common_query.glsl and adf::Query alike).
//                A distance-only ADF (ADF_NORMALS_NONE) has no normal texture: its smooth normal
//                at a point of a cell is the trilinear interpolation, over the cell, of the
//                voxel slopes at the cell's 8 corners within the cell's own block (the
//                derivative of the parabola through the block's 3 texels on each axis line:
//                normals.h's adf_blockNormal): no extra search, continuous inside a block.
//
// Cell keys (paper eq. 1): the level-l cell containing p in the unit cube [0,1)^3 has the 3D key
//   k = 2^l + floor(2^l p), each component in [2^l, 2^(l+1)),
// so keys of different levels never coincide and the level is the position of k's highest bit.
// With ADF_MAX_LEVEL = 20 a component needs 21 bits; the cell identifier is the whole 63-bit key
// (x | y << 21 | z << 42) split into two words, so identifiers stay unique at every depth (32-bit
// identifiers, as in the paper, are not enough past level 9).
// The file is GLSL too, where clang-format would split #defines with backslash continuations
// and reflow the one-line functions the shaders read as a table.
// clang-format off
#ifndef ADF_GPU_LAYOUT_H
#define ADF_GPU_LAYOUT_H

#ifdef __cplusplus
#include <cstddef>
#define ADF_FN inline
// out and inout parameters: references in C++, qualifiers in GLSL
#define ADF_OUT(T) T&
#define ADF_INOUT(T) T&
// inlined even where the compiler would not (the cell search of the ray casters' inner loop)
#if defined(__GNUC__)
#define ADF_FN_INLINE __attribute__((always_inline)) inline
#else
#define ADF_FN_INLINE inline
#endif
namespace adf::gpu {
using uint = unsigned int;
#else
#define ADF_FN
#define ADF_FN_INLINE
#define ADF_OUT(T) out T
#define ADF_INOUT(T) inout T
#endif

#define ADF_FORMAT_VERSION 6u   // the .adf version written; bump on any change to its bytes
#define ADF_MAX_LEVEL 20u       // deepest level a packed ADF may hold (root = level 0)
#define ADF_KEY_BITS 21u        // bits of one key component: ADF_MAX_LEVEL + 1
#define ADF_BLOCK_SIDE 3u       // texels along one side of a voxel block
#define ADF_MAX_TEXTURE_SIDE 2048u // no side of the voxel texture exceeds this: GL 4.5's least
                                   // GL_MAX_ARRAY_TEXTURE_LAYERS (GpuAdf's layers are its z)

// The flags of one cell (the builder's OctreeCell::flags, adf::PackedCell::flags, adf_childFlags)
#define ADF_CELL_LEAF 1u        // bit 0: the cell has no children
#define ADF_CELL_SURFACE 2u     // bit 1: the cell may intersect the iso-surface it was built for
#define ADF_CELL_CAPPED 4u      // bit 2: a leaf at the depth cap that did not meet the error policy
// AdfCell.flags as packed, written to .adf files and read on the CPU (adf::Adf::cells): the same
// three bits for each child o (o = dx | dy << 1 | dz << 2), and the level
#define ADF_CHILD_LEAF_SHIFT 0u     // bits 0-7: child o is a leaf
#define ADF_CHILD_SURFACE_SHIFT 8u  // bits 8-15: child o may intersect the iso-surface
#define ADF_CHILD_CAPPED_SHIFT 16u  // bits 16-23: child o is a capped leaf
#define ADF_CELL_LEVEL_SHIFT 24u    // bits 24-28: the level of the slot's cell (its children's - 1)
#define ADF_CELL_LEVEL_MASK 31u
// AdfCell.flags as the GPU holds them (GpuAdf::setEmptyLevels, adf_gpuFlags): bits 0-7 and 24-28
// as above, and in bits 8-23, in place of the surface and capped bits (which no shader reads), the
// cell walk's empty-space entry of the slot for the frame's isovalue (empty_space.h, ray_cell.h's
// adf_skipLevel), which the search hands over with the leaf bits (adf_searchFrom's flags).
#define ADF_GPU_EMPTY_SHIFT 8u      // bits 8-23 on the GPU: the slot's empty-space entry
#define ADF_GPU_EMPTY_MASK 0xFFFFu  // of 16 bits
#define ADF_ROOT_SLOT 0xFFFFFFFFu   // where adf_search finds the root: it has no slot, its block is 0

// Texel encodings of the voxel texture (adf::Adf::voxelBits)
#define ADF_VOXEL_BITS_8 8u     // GL_R8 codes, 0..255
#define ADF_VOXEL_BITS_16 16u   // GL_R16 codes, 0..65535
#define ADF_VOXEL_BITS_FLOAT 32u // GL_R32F distances

// Encodings of the normal texture (the .adf file's TEXR section says which)
#define ADF_NORMALS_NONE 0u     // none: a distance-only ADF, shaded from its voxels
#define ADF_NORMALS_OCT16 16u   // 16-bit octahedral (GL_RG8_SNORM)

/// The decode of one voxel block (layout.h's decode array). std430: 8 bytes, scalar members.
struct AdfBlockDecode {
    float offset; // world units: what code 0 decodes to
    float step;   // world units per code
};

/// The distance a voxel code @p code of a block decodes to: the one decode formula of the CPU
/// (adf::decodeVoxels) and the shaders (common_query.glsl), which pass the filtered code.
ADF_FN float adf_decodeVoxel(float offset, float step, float code) { return offset + step * code; }

/// The largest code of a texel of @p bits bits (ADF_VOXEL_BITS_*): what GL reads as 1.0 from an
/// unsigned normalized texture; 1 for floats, which are read as they are.
ADF_FN uint adf_voxelMaxCode(uint bits) {
    return bits == ADF_VOXEL_BITS_8 ? 255u : (bits == ADF_VOXEL_BITS_16 ? 65535u : 1u);
}

/// One slot of the cell table: a cell that has children. std430: 16 bytes, scalar members only.
/// An empty slot has keyLo == keyHi == 0, which no cell has (every key component is >= 1).
struct AdfCell {
    uint keyLo; // bits 0-31 of the cell identifier x | y << 21 | z << 42
    uint keyHi; // bits 32-62 of the identifier
    uint block; // index of the voxel block holding the 27 corners of the cell's 8 children
    uint flags; // ADF_CHILD_* bits of the 8 children and the cell's level
};

/// Does slot @p c hold no cell?
ADF_FN bool adf_isEmptySlot(AdfCell c) { return (c.keyLo | c.keyHi) == 0u; }

ADF_FN uint adf_keyLo(uint x, uint y) { return x | (y << 21u); }
ADF_FN uint adf_keyHi(uint y, uint z) { return (y >> 11u) | (z << 10u); }
/// The components of an identifier: the inverse of adf_keyLo / adf_keyHi.
ADF_FN uint adf_keyX(uint keyLo) { return keyLo & 0x1FFFFFu; }
ADF_FN uint adf_keyY(uint keyLo, uint keyHi) { return (keyLo >> 21u) | ((keyHi & 0x3FFu) << 11u); }
ADF_FN uint adf_keyZ(uint keyHi) { return keyHi >> 10u; }
ADF_FN void adf_keyXYZ(uint keyLo, uint keyHi, ADF_OUT(uint) x, ADF_OUT(uint) y, ADF_OUT(uint) z) {
    x = adf_keyX(keyLo);
    y = adf_keyY(keyLo, keyHi);
    z = adf_keyZ(keyHi);
}

/// Division by a constant d (Granlund & Montgomery 1994, "Division by invariant integers using
/// multiplication", figure 4.1): x / d = (t + ((x - t) >> shift1)) >> shift2 with t the high word
/// of magic * x, exact for every 32-bit x, where magic = floor(2^32 (2^l - d) / d) + 1, l =
/// ceil(log2 d), shift1 = min(l, 1), shift2 = max(l - 1, 0) (adf_divisor makes them). Integer
/// division is the dearest step of a probe and of a block's address on a CPU and on a GPU alike;
/// this is two multiplications, a subtraction, an addition and two shifts.
struct AdfDivisor {
    uint d, magic, shift1, shift2;
};

#ifdef __cplusplus
ADF_FN uint adf_mulhi(uint a, uint b) { return uint((unsigned long long)a * b >> 32u); }
/// The constants of division by @p d >= 1.
ADF_FN AdfDivisor adf_divisor(uint d) {
    uint l = 0u;
    while (l < 32u && (1ull << l) < d) ++l;
    const uint magic = uint(((1ull << 32u) * ((1ull << l) - d)) / d + 1u);
    return {d, magic, l < 1u ? l : 1u, l > 1u ? l - 1u : 0u};
}
#else
uint adf_mulhi(uint a, uint b) { uint hi, lo; umulExtended(a, b, hi, lo); return hi; }
#endif

ADF_FN uint adf_div(AdfDivisor q, uint x) {
    uint t = adf_mulhi(q.magic, x);
    return (t + ((x - t) >> q.shift1)) >> q.shift2;
}
ADF_FN uint adf_mod(AdfDivisor q, uint x) { return x - adf_div(q, x) * q.d; }

/// The level of a slot's cell, from AdfCell.flags.
ADF_FN uint adf_cellLevel(uint flags) {
    return (flags >> ADF_CELL_LEVEL_SHIFT) & ADF_CELL_LEVEL_MASK;
}

/// The octant of a cell among its siblings, from its coordinates at its level.
ADF_FN uint adf_octant(uint x, uint y, uint z) { return (x & 1u) | ((y & 1u) << 1u) | ((z & 1u) << 2u); }

/// The ADF_CELL_* flags of child @p octant of a slot whose AdfCell.flags are @p flags.
ADF_FN uint adf_childFlags(uint flags, uint octant) {
    return ((flags >> (ADF_CHILD_LEAF_SHIFT + octant)) & 1u) * ADF_CELL_LEAF |
           ((flags >> (ADF_CHILD_SURFACE_SHIFT + octant)) & 1u) * ADF_CELL_SURFACE |
           ((flags >> (ADF_CHILD_CAPPED_SHIFT + octant)) & 1u) * ADF_CELL_CAPPED;
}

/// The flags of a slot on the GPU: its packed @p flags with the empty-space entry @p emptyEntry
/// (16 bits) in place of the surface and capped bits (ADF_GPU_EMPTY_SHIFT).
ADF_FN uint adf_gpuFlags(uint flags, uint emptyEntry) {
    return (flags & ~(ADF_GPU_EMPTY_MASK << ADF_GPU_EMPTY_SHIFT)) |
           ((emptyEntry & ADF_GPU_EMPTY_MASK) << ADF_GPU_EMPTY_SHIFT);
}
/// The empty-space entry of a slot whose flags on the GPU are @p gpuFlags (adf_gpuFlags).
ADF_FN uint adf_gpuEmptyEntry(uint gpuFlags) { return (gpuFlags >> ADF_GPU_EMPTY_SHIFT) & ADF_GPU_EMPTY_MASK; }

/// Texel origin of voxel block @p block along one axis: blocks are tiled x fastest over a grid of
/// blockDimX * blockDimY * blockDimZ blocks.
ADF_FN uint adf_blockX(uint block, uint blockDimX) { return (block % blockDimX) * ADF_BLOCK_SIDE; }
ADF_FN uint adf_blockY(uint block, uint blockDimX, uint blockDimY) {
    return ((block / blockDimX) % blockDimY) * ADF_BLOCK_SIDE;
}
ADF_FN uint adf_blockZ(uint block, uint blockDimX, uint blockDimY) {
    return (block / (blockDimX * blockDimY)) * ADF_BLOCK_SIDE;
}

/// Where a cell's 8 corners lie in its block, along one axis: corner 0 is texel
/// adf_cornerOffset(level, coord) of the block and corner 1 adf_cornerStride(level) texels further.
/// A cell of level >= 1 uses the half of its parent's 3x3x3 block on the side of its octant
/// (coordinate bit 0); the root's 2x2x2 corners are stretched over the whole block.
ADF_FN uint adf_cornerOffset(uint level, uint coord) { return level == 0u ? 0u : (coord & 1u); }
ADF_FN uint adf_cornerStride(uint level) { return level == 0u ? 2u : 1u; }

/// adf_blockX/Y/Z at once, with the divisions by blockDimX and blockDimY (@p bx, @p by) as
/// AdfDivisors.
ADF_FN void adf_blockOrigin(uint block, AdfDivisor bx, AdfDivisor by, ADF_OUT(uint) x, ADF_OUT(uint) y,
                            ADF_OUT(uint) z) {
    uint yz = adf_div(bx, block);
    x = (block - yz * bx.d) * ADF_BLOCK_SIDE;
    uint zq = adf_div(by, yz);
    y = (yz - zq * by.d) * ADF_BLOCK_SIDE;
    z = zq * ADF_BLOCK_SIDE;
}

#ifdef __cplusplus
/// Index (x fastest) of texel (i, j, k) of voxel block @p block, each in [0, ADF_BLOCK_SIDE), in a
/// texture of blockDim[0] * blockDim[1] * blockDim[2] blocks. GLSL addresses the same texel as
/// ivec3(adf_blockX(...) + i, ...); C++ needs the linear index, which can pass 2^32.
inline std::size_t adf_blockTexel(uint block, uint i, uint j, uint k, const uint* blockDim) {
    const std::size_t x = adf_blockX(block, blockDim[0]) + i;
    const std::size_t y = adf_blockY(block, blockDim[0], blockDim[1]) + j;
    const std::size_t z = adf_blockZ(block, blockDim[0], blockDim[1]) + k;
    return (z * (std::size_t(blockDim[1]) * ADF_BLOCK_SIDE) + y) *
               (std::size_t(blockDim[0]) * ADF_BLOCK_SIDE) + x;
}
/// The block tiling of adf_blockOrigin for the CPU's per-cell reads: the linear index of a
/// block's texel (0, 0, 0) and the strides of y and z.
struct BlockGrid {
    AdfDivisor x{}, y{};            // by blockDim[0], blockDim[1]
    std::size_t row = 0, slice = 0; // texels between rows (y + 1) and slices (z + 1)
    BlockGrid() = default;
    explicit BlockGrid(const uint* blockDim)
        : x(adf_divisor(blockDim[0] ? blockDim[0] : 1u)), y(adf_divisor(blockDim[1] ? blockDim[1] : 1u)),
          row(std::size_t(blockDim[0]) * ADF_BLOCK_SIDE),
          slice(row * std::size_t(blockDim[1]) * ADF_BLOCK_SIDE) {}
    std::size_t origin(uint block) const {
        uint tx = 0, ty = 0, tz = 0;
        adf_blockOrigin(block, x, y, tx, ty, tz);
        return std::size_t(tx) + std::size_t(ty) * row + std::size_t(tz) * slice;
    }
};
/// Index of corner @p corner (dx | dy << 1 | dz << 2) of the level-@p level cell of coordinates
/// @p coord whose corners are in block @p block.
inline std::size_t adf_cornerTexel(uint block, uint level, const uint* coord, uint corner,
                                   const uint* blockDim) {
    const uint s = adf_cornerStride(level);
    return adf_blockTexel(block, adf_cornerOffset(level, coord[0]) + s * (corner & 1u),
                          adf_cornerOffset(level, coord[1]) + s * ((corner >> 1u) & 1u),
                          adf_cornerOffset(level, coord[2]) + s * ((corner >> 2u) & 1u), blockDim);
}
#endif

#ifdef __cplusplus
} // namespace adf::gpu
static_assert(sizeof(adf::gpu::AdfCell) == 16, "AdfCell must match its std430 stride");
static_assert(sizeof(adf::gpu::AdfBlockDecode) == 8, "AdfBlockDecode must match its std430 stride");
static_assert(sizeof(adf::gpu::uint) == 4, "uint must be 32 bits");
#endif

#endif // ADF_GPU_LAYOUT_H
// clang-format on
