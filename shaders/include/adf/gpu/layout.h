// shaders/include/adf/gpu/layout.h
//
// The packed ADF layout, described once for C++17 and GLSL 4.50. The CPU query (src/adf/query)
// and the ray caster's shaders include this file, so both address cells and voxels with the same
// functions and cannot drift apart. Only what both languages share is used: `u`-suffixed
// #defines, a scalar struct and pure functions on uint.
//
// Method: Bastos & Celes 2008, "GPU-Accelerated Adaptively Sampled Distance Fields", section 3.
//
// Packed arrays (all little-endian 32-bit words):
//
//   cells[m]     AdfCell, the cell table of the perfect spatial hash (one probe, no collisions).
//   offsets[r]   uint, the offset table of the perfect spatial hash.
//   voxels       float, a 3D texture of texDim = 3 * blockDim texels, x fastest. Every group of 8
//                sibling cells stores its 27 shared corner samples as one 3x3x3 block; block 0
//                holds the root cell, whose 2x2x2 corners are stretched over a 3x3x3 block (the
//                middle texels are the root's own trilinear interpolation, so hardware filtering
//                of the block reproduces the root's trilinear reconstruction exactly).
//   normals      uint, the same texel layout as voxels, smooth unit normals encoded
//                RGB10_A2: bits 0-9 x, 10-19 y, 20-29 z as unsigned normalized (n + 1) / 2,
//                bits 30-31 zero. 10 bits a component (the paper uses 8): the same 4 bytes a GPU
//                pads RGB8 to, with a quantisation step 4x finer, and hardware-filterable.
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
#define ADF_FN inline
namespace adf::gpu {
using uint = unsigned int;
#else
#define ADF_FN
#endif

#define ADF_FORMAT_VERSION 2u   // the .adf version written; bump on any change to its bytes
#define ADF_MAX_LEVEL 20u       // deepest level a packed ADF may hold (root = level 0)
#define ADF_KEY_BITS 21u        // bits of one key component: ADF_MAX_LEVEL + 1
#define ADF_BLOCK_SIDE 3u       // texels along one side of a voxel block
#define ADF_MAX_TEXTURE_SIDE 2048u // no side of the voxel texture exceeds this (GL_MAX_3D_TEXTURE_SIZE)

// AdfCell.flags
#define ADF_CELL_LEAF 1u        // bit 0: the cell has no children
#define ADF_CELL_SURFACE 2u     // bit 1: the cell may intersect the iso-surface it was built for
#define ADF_CELL_CAPPED 4u      // bit 2: a leaf at the depth cap that did not meet the error policy
#define ADF_CELL_LEVEL_SHIFT 8u // bits 8-12: the cell's level
#define ADF_CELL_LEVEL_MASK 31u

/// One slot of the cell table. std430: 16 bytes, scalar members only.
/// An empty slot has keyLo == keyHi == 0, which no cell has (every key component is >= 1).
struct AdfCell {
    uint keyLo; // bits 0-31 of the cell identifier x | y << 21 | z << 42
    uint keyHi; // bits 32-62 of the identifier
    uint block; // index of the voxel block holding the cell's 8 corners (its parent's block)
    uint flags; // ADF_CELL_* bits and the level
};

ADF_FN uint adf_keyLo(uint x, uint y) { return x | (y << 21u); }
ADF_FN uint adf_keyHi(uint y, uint z) { return (y >> 11u) | (z << 10u); }

/// murmur3's 32-bit finaliser: a cheap mixer with full avalanche.
ADF_FN uint adf_mix(uint h) {
    h ^= h >> 16u;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13u;
    h *= 0xC2B2AE35u;
    h ^= h >> 16u;
    return h;
}

/// h0: the cell-table position before displacement, in [0, m).
ADF_FN uint adf_hash0(uint keyLo, uint keyHi, uint seed, uint m) {
    return adf_mix(keyLo ^ adf_mix(keyHi ^ seed)) % m;
}

/// h1: the offset-table entry of the key, in [0, r).
ADF_FN uint adf_hash1(uint keyLo, uint keyHi, uint seed, uint r) {
    return adf_mix((keyLo * 0x9E3779B1u) ^ adf_mix(keyHi + seed)) % r;
}

/// The perfect hash (Lefebvre & Hoppe 2006, in one dimension): h(k) = (h0(k) + offsets[h1(k)]) mod m.
/// @p offset is offsets[adf_hash1(...)], which is < m.
ADF_FN uint adf_slot(uint h0, uint offset, uint m) { return (h0 + offset) % m; }

ADF_FN uint adf_cellLevel(uint flags) {
    return (flags >> ADF_CELL_LEVEL_SHIFT) & ADF_CELL_LEVEL_MASK;
}

/// Texel origin of voxel block @p block along one axis: blocks are tiled x fastest over a grid of
/// blockDimX * blockDimY * blockDimZ blocks.
ADF_FN uint adf_blockX(uint block, uint blockDimX) { return (block % blockDimX) * ADF_BLOCK_SIDE; }
ADF_FN uint adf_blockY(uint block, uint blockDimX, uint blockDimY) {
    return ((block / blockDimX) % blockDimY) * ADF_BLOCK_SIDE;
}
ADF_FN uint adf_blockZ(uint block, uint blockDimX, uint blockDimY) {
    return (block / (blockDimX * blockDimY)) * ADF_BLOCK_SIDE;
}

/// Decode one RGB10_A2 normal component (0-1023) to [-1, 1].
ADF_FN float adf_unpackNormal10(uint bits) { return float(bits & 1023u) * (2.0f / 1023.0f) - 1.0f; }

#ifdef __cplusplus
} // namespace adf::gpu
static_assert(sizeof(adf::gpu::AdfCell) == 16, "AdfCell must match its std430 stride");
static_assert(sizeof(adf::gpu::uint) == 4, "uint must be 32 bits");
#endif

#endif // ADF_GPU_LAYOUT_H
// clang-format on
