#pragma once

#include <adf/core/types.h>

#include <adf/gpu/layout.h>

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace adf {

/// The 27 samples of one voxel block, x fastest: sample (i, j, k), each in {0, 1, 2}, sits at
/// fraction (i, j, k) / 2 of the cell that owns the block. They are the corners of that cell's 8
/// children. The root's block holds the root's own trilinear interpolation at the midpoints.
using Block = std::array<float, 27>;

/// Index of sample (i, j, k) in a Block.
[[nodiscard]] constexpr int blockIndex(int i, int j, int k) {
    return i + 3 * (j + 3 * k);
}

/// @brief One cell of a built (unpacked) octree.
struct OctreeCell {
    CellCoord coord;
    std::int32_t firstChild = -1; ///< index of the first of 8 children (octant order), -1 = leaf
    std::int32_t block = 0;       ///< block holding this cell's 8 corners (the parent's; root: 0)
    std::uint8_t flags = 0;       ///< ADF_CELL_* bits (leaf, surface, capped)
    float error = 0.f;            ///< largest error the builder measured in the cell (leaves)
    /// Smallest |d - iso| the builder measured at the cell's check points (leaves), rounded down.
    float nearest = std::numeric_limits<float>::infinity();

    [[nodiscard]] bool isLeaf() const { return firstChild < 0; }
};

/// @brief What the builder promises, and where (see buildOctree).
struct ErrorBound {
    double absolute = 0.0; ///< world units; holds in complete ADFs everywhere, in superficial
                           ///< ones in cells that meet the iso-surface
    double relative = 0.0; ///< superficial only: elsewhere |error(p)| <= relative * |d(p) - iso|
    bool exact = false;    ///< true: proven at every point (piecewise-trilinear source checked at
                           ///< every lattice node); false: checked at sample points only
    std::uint64_t cappedLeaves = 0; ///< leaves at max depth that missed the policy (their error
                                    ///< is folded into `absolute`)
    std::string how;                ///< one sentence saying how the bound was established
};

/// @brief Wall-clock seconds of each build stage.
struct BuildTimings {
    double extend = 0.0;    ///< distance-field extension (set by importers)
    double subdivide = 0.0; ///< top-down subdivision (and the crack-free rounds)
    double normals = 0.0;   ///< smooth normal estimation
    double pack = 0.0;      ///< voxel texture
    double hash = 0.0;      ///< perfect spatial hash
    [[nodiscard]] double total() const { return extend + subdivide + normals + pack + hash; }
};

/// @brief The build parameters, stored with the ADF.
struct BuildOptions {
    Mode mode = Mode::Superficial;
    double maxError = 0.0;     ///< world units; 0 = 1/1000 of the domain's side
    double relative = 0.1;     ///< superficial: relative discard rule (paper section 4.2)
    int maxDepth = 8;          ///< levels below the root (root = 0), 1..ADF_MAX_LEVEL
    double isovalue = 0.0;     ///< superficial: the iso-surface that is refined
    int samplesPerAxis = 9;    ///< fields without a lattice: check points per cell side (odd, >= 3)
    double sampleSafety = 0.9; ///< fields without a lattice: accept a cell when the sampled
                               ///< error is below sampleSafety * bound (margin between samples)
    bool crackFree = true;     ///< constrain T-junctions so the reconstruction is continuous across
                               ///< every face (buildOctree); false: the paper's reconstruction,
    ///< which jumps by up to the bound where leaves of different sizes meet
    /// texels of the voxel texture (ADF_VOXEL_BITS_*): 16 (the default) = the fewest bits of 16
    /// and 32 (float) with which every leaf still meets the policy; 8 or 0 = the fewest of 8, 16
    /// and 32 (smaller: the leaves 8-bit codes break are split, so more cells and a longer
    /// build); 32 = floats
    int voxelBits = ADF_VOXEL_BITS_16;
};

/// The values at the 8 corners of @p cell (index dx | dy << 1 | dz << 2) in its block of
/// @p blocks (an octree's own or another set of the same layout).
void cellCorners(const std::vector<Block>& blocks, const OctreeCell& cell, double c[8]);

/// @brief A full octree (every cell has 0 or 8 children) and its voxel blocks.
struct Octree {
    Frame frame;
    BuildOptions options;
    std::vector<OctreeCell> cells; ///< cells[0] is the root; children follow parents level by level
    std::vector<Block> blocks;     ///< blocks[0] is the root's; then one per internal cell
    ErrorBound bound;
    BuildTimings timings;
    int depth = 0; ///< deepest level present
    /// Bits of a texel once packed (ADF_VOXEL_BITS_*); below 32, every value in `blocks` is
    /// exactly what its code decodes to (quantize.h).
    int voxelBits = ADF_VOXEL_BITS_FLOAT;
    std::vector<gpu::AdfBlockDecode> decode; ///< one per block; empty for floats

    /// Index of the leaf containing unit-cube point @p u (clamped into the cube), stopping at
    /// @p maxLevel if given (>= 0).
    [[nodiscard]] std::int32_t locate(const Vec3& u, int maxLevel = -1) const;
    /// Trilinear reconstruction at world point @p p from the pointer tree: the reference the
    /// packed query is tested against.
    [[nodiscard]] double sample(const Vec3& p, int maxLevel = -1) const;
    /// Number of cells at each level.
    [[nodiscard]] std::vector<std::uint64_t> cellsPerLevel() const;
};

} // namespace adf
