#pragma once

/// @file leaf_lattice.h
/// @brief An ADF's leaves by the lattice block they lie in, to evaluate the reconstruction at a
/// block's lattice nodes leaf by leaf instead of with a search per node (iso_grid.cpp).

#include "iso_grid.h"

#include <adf/pack/packed_adf.h>

#include <cstdint>
#include <vector>

namespace adf::detail {

/// @brief The leaves of an ADF indexed by the blocks of kBlock^3 cubes of an IsoGrid's lattice:
/// for a block inside one leaf that leaf, else the leaves inside the block.
class LeafLattice {
public:
    /// @param blockCount  the lattice's blocks per axis (a power of two)
    LeafLattice(const Adf& adf, const IsoGrid& grid, std::uint32_t blockCount);

    /// The values at lattice nodes [lo, hi] (inclusive per axis, x fastest) of block @p block
    /// (index per axis), each the one Query::distance returns at IsoGrid::nodePosition, rounded
    /// to float: the leaf whose cell holds the node's fixed-point position interpolates its
    /// corners there. A leaf whose corners all lie on one side of the isovalue (so its values
    /// do too, see leaf_lattice.cpp) gives its nodes -inf (inside) or +inf (outside) instead,
    /// which only a node of a crossed cube needs the value of.
    void sample(const std::uint32_t block[3], const std::uint32_t lo[3], const std::uint32_t hi[3],
                std::vector<float>& out) const;

private:
    struct Leaf {
        std::uint32_t coord[3];
        int level;
        std::uint32_t nodes[3][2]; ///< its closed node range per axis
        float corner[8];
    };
    /// The leaves of block @p block and its neighbours whose closed node range meets the nodes
    /// [lo, hi], each once.
    void candidates(const std::uint32_t block[3], const std::uint32_t lo[3],
                    const std::uint32_t hi[3], std::vector<std::uint32_t>& out) const;

    const Adf& mAdf;
    const IsoGrid& mGrid;
    std::uint32_t mCount;
    int mBlockLevel;
    std::vector<Leaf> mLeaves;
    std::vector<std::uint32_t> mCover;  ///< per block: the leaf that holds it, or kNone
    std::vector<std::uint32_t> mStart;  ///< per block + 1: where its leaves start in mInside
    std::vector<std::uint32_t> mInside; ///< the leaves inside each block, block by block
};

} // namespace adf::detail
