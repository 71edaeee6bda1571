#pragma once

#include <adf/build/junctions.h>
#include <adf/build/octree.h>

#include <adf/gpu/layout.h>

#include <vector>

namespace adf {

/// @brief An octree's voxel blocks as integer codes (layout.h's voxels and decode arrays).
struct QuantizedBlocks {
    int bits = ADF_VOXEL_BITS_16;            ///< ADF_VOXEL_BITS_8 or ADF_VOXEL_BITS_16
    std::vector<Block> blocks;               ///< what every texel decodes to, exactly
    std::vector<gpu::AdfBlockDecode> decode; ///< one per block
    double largestStep = 0.0; ///< world units: the coarsest step of any block of level >= 1
};

/// @brief Quantise the blocks of @p tree to codes of @p bits bits (ADF_VOXEL_BITS_8 or _16).
///
/// Every block of one level (the level of the cells whose corners it holds) gets the same step,
/// a power of two, and an offset that is a multiple of it; a leaf corner (a vertex) is rounded
/// once, to the coarsest step of the blocks that hold it as a leaf's corner, which every finer
/// power of two divides. So every block decodes a shared leaf corner to the same float, exactly:
/// a face between leaves of one level stays continuous, and so does a corner shared with a
/// coarser leaf. (Texels that are no leaf's corner are rounded to their own block's step.) In a
/// crack-free octree (BuildOptions::crackFree) each T-junction is set, coarsest leaves first, to
/// its leaf's interpolation of the leaf's decoded corners, then rounded: the reconstruction jumps
/// there by at most half the coarsest step of the leaves it is a corner of, and nowhere else. The
/// root's block holds its corners as multiples of 8 steps, so its middle texels, the root's own
/// interpolation, are codes too. The result says nothing of the error bound: the builder checks
/// every leaf with its decoded corners, and with 8 bits splits the leaves that miss it and
/// quantises again until every leaf meets it (buildOctree).
/// @throw InputError if @p bits is not 8 or 16
[[nodiscard]] QuantizedBlocks quantizeBlocks(const Octree& tree, int bits);

/// @brief quantizeBlocks with @p junctions = findJunctions(@p tree) already found, for callers
/// that try several widths on one tree.
[[nodiscard]] QuantizedBlocks quantizeBlocks(const Octree& tree, const Junctions& junctions,
                                             int bits);

} // namespace adf
