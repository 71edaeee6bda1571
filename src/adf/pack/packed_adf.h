#pragma once

#include <adf/build/octree.h>
#include <adf/core/types.h>

#include <adf/gpu/layout.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace adf {

/// @brief Where the ADF came from, kept so an export can reproduce the source's frame.
struct SourceInfo {
    std::string description; ///< what the field said of itself
    std::string file;        ///< source path, if any
    std::string gridName;    ///< VDB grid name, if any
    double voxelSize = 0.0;  ///< source voxel size in world units (0 = none)
    std::string extension;   ///< how the source was extended beyond its band ("fast-sweeping:2",
                             ///< "exact"; empty = not extended), so a check rebuilds the same field
    /// Source index-to-world transform, row-major 4x4 (OpenVDB convention: world = [i j k 1] * M);
    /// all zero when the source had none.
    std::array<double, 16> indexToWorld{};
    [[nodiscard]] bool hasTransform() const { return indexToWorld[15] != 0.0; }
};

/// @brief A packed ADF (paper section 3): the arrays the ray caster uploads, the hash that finds
/// cells in them, and what was promised when it was built. See shaders/include/adf/gpu/layout.h
/// for the layout of every array down to the bit.
struct Adf {
    // What it is.
    Frame frame;          ///< world cube of the root cell
    BuildOptions options; ///< how it was built
    ErrorBound bound;     ///< what the builder guarantees
    BuildTimings timings; ///< how long each stage took
    SourceInfo source;    ///< where it came from
    int depth = 0;        ///< deepest level present
    std::uint64_t cellCount = 0;
    std::uint64_t uniqueVoxels = 0; ///< distinct corner positions among all stored voxels

    // Perfect spatial hash.
    std::uint32_t seed0 = 0, seed1 = 0; ///< seeds of adf_hash0 / adf_hash1
    std::vector<gpu::AdfCell> cells;    ///< cell table, m slots
    std::vector<std::uint32_t> offsets; ///< offset table, r entries, each < m

    // Voxel and normal textures.
    std::array<std::uint32_t, 3> blockDim{0, 0, 0}; ///< blocks along x, y, z
    std::uint32_t blockCount = 0;                   ///< blocks in use (the rest are padding)
    std::vector<float> voxels;                      ///< texDim() texels, x fastest
    std::vector<std::uint32_t> normals;             ///< same texels, RGB10_A2

    [[nodiscard]] std::array<std::uint32_t, 3> texDim() const {
        return {blockDim[0] * ADF_BLOCK_SIDE, blockDim[1] * ADF_BLOCK_SIDE,
                blockDim[2] * ADF_BLOCK_SIDE};
    }
    [[nodiscard]] std::uint64_t voxelBytes() const { return voxels.size() * sizeof(float); }
    [[nodiscard]] std::uint64_t normalBytes() const { return normals.size() * 4; }
    [[nodiscard]] std::uint64_t cellBytes() const { return cells.size() * sizeof(gpu::AdfCell); }
    [[nodiscard]] std::uint64_t hashBytes() const { return offsets.size() * 4; }
    [[nodiscard]] std::uint64_t totalBytes() const {
        return voxelBytes() + normalBytes() + cellBytes() + hashBytes();
    }
    /// Stored voxels (27 per block in use) over distinct corner positions; 1 = no replication.
    [[nodiscard]] double replicationRatio() const {
        return uniqueVoxels ? double(blockCount) * 27.0 / double(uniqueVoxels) : 0.0;
    }
    /// Cells and leaves per level, counted from the cell table.
    [[nodiscard]] std::vector<std::uint64_t> cellsPerLevel() const;
    [[nodiscard]] std::vector<std::uint64_t> leavesPerLevel() const;
};

} // namespace adf
