#pragma once

#include <adf/build/octree.h>
#include <adf/core/types.h>

#include <adf/gpu/hash.h>
#include <adf/gpu/layout.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace adf {

/// @brief What one kind of source knows of itself that the core does not: a record named by the
/// plugin that wrote it (e.g. "openvdb": the grid name, OpenVDB's transform, the extension), kept,
/// digested and printed by the core, read only by that plugin.
struct Provenance {
    std::string kind;                                        ///< who wrote the record; empty = none
    std::vector<std::pair<std::string, std::string>> fields; ///< key, value; in the order set

    /// The value of @p key, or nullptr.
    [[nodiscard]] const std::string* find(const std::string& key) const;
    /// Sets @p key (replacing its value if present). @throw std::invalid_argument for an empty key
    /// or one SourceInfo uses itself (isReservedKey).
    void set(const std::string& key, std::string value);
    /// Sets @p key to @p n numbers, written so that they read back exactly.
    void setNumbers(const std::string& key, const double* values, std::size_t n);
    /// Reads @p n numbers of @p key into @p out; false if absent or not exactly @p n numbers.
    [[nodiscard]] bool numbers(const std::string& key, double* out, std::size_t n) const;
    /// Keys the record may not use: `adf info --json` lists the fields beside SourceInfo's own.
    [[nodiscard]] static bool isReservedKey(const std::string& key);
    bool operator==(const Provenance& o) const { return kind == o.kind && fields == o.fields; }
};

/// @brief Where the ADF came from.
struct SourceInfo {
    std::string description; ///< what the field said of itself
    std::string file;        ///< source path, if any
    double voxelSize = 0.0;  ///< the source lattice's spacing in world units (0 = none)
    Provenance provenance;   ///< what only the source's plugin reads
};

/// @brief One cell of a packed ADF's cell table, decoded.
struct PackedCell {
    int level = 0;
    std::uint32_t coord[3] = {0, 0, 0}; ///< the cell's coordinates at its level, each < 2^level
    std::uint32_t block = 0;            ///< voxel block holding its 8 corners
    std::uint32_t flags = 0;            ///< ADF_CELL_LEAF, ADF_CELL_SURFACE, ADF_CELL_CAPPED
    std::uint32_t slot = 0; ///< the slot of its parent (ADF_ROOT_SLOT for the root), as Query finds
    [[nodiscard]] bool isLeaf() const { return (flags & ADF_CELL_LEAF) != 0; }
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
    std::vector<gpu::AdfCell> cells;    ///< cell table, m slots: one per cell that has children
    std::uint32_t rootFlags = 0;        ///< ADF_CELL_* flags of the root, which has no slot
    std::vector<std::uint32_t> offsets; ///< offset table, r entries, each < m

    // Voxel and normal textures.
    std::array<std::uint32_t, 3> blockDim{0, 0, 0}; ///< blocks along x, y, z
    std::uint32_t blockCount = 0;                   ///< blocks in use (the rest are padding)
    std::vector<float> voxels;                      ///< texDim() texels, x fastest, decoded
    /// The same texels, octahedral (layout.h); empty in a distance-only ADF (packed with
    /// NormalSource::Field), whose smooth normals come from its voxels (hasNormalTexture).
    std::vector<std::uint16_t> normals;
    /// How the voxel texture is stored (ADF_VOXEL_BITS_*): below 32 bits every voxel is exactly
    /// adf_decodeVoxel of its block's decode and an integer code (voxelCodes), and the CPU keeps
    /// the decoded values.
    int voxelBits = ADF_VOXEL_BITS_FLOAT;
    std::vector<gpu::AdfBlockDecode> decode; ///< one per block of blockDim; empty for floats

    [[nodiscard]] std::array<std::uint32_t, 3> texDim() const {
        return {blockDim[0] * ADF_BLOCK_SIDE, blockDim[1] * ADF_BLOCK_SIDE,
                blockDim[2] * ADF_BLOCK_SIDE};
    }
    /// Bytes of the voxel texture as stored (in the file and on the GPU) and of its decode table.
    [[nodiscard]] std::uint64_t voxelBytes() const {
        return voxels.size() * std::uint64_t(voxelBits / 8) +
               decode.size() * sizeof(gpu::AdfBlockDecode);
    }
    [[nodiscard]] std::uint64_t normalBytes() const { return normals.size() * 2; }
    /// Does it store smooth normals? Without them (a distance-only ADF) Query::normal and the ray
    /// casters take the normal from the voxels of the hit cell's block (normals.h's
    /// adf_blockNormal).
    [[nodiscard]] bool hasNormalTexture() const { return !normals.empty(); }
    [[nodiscard]] std::uint64_t cellBytes() const { return cells.size() * sizeof(gpu::AdfCell); }
    [[nodiscard]] std::uint64_t hashBytes() const { return offsets.size() * 4; }
    [[nodiscard]] std::uint64_t totalBytes() const {
        return voxelBytes() + normalBytes() + cellBytes() + hashBytes();
    }
    /// Stored voxels (27 per block in use) over distinct corner positions; 1 = no replication.
    [[nodiscard]] double replicationRatio() const {
        return uniqueVoxels ? double(blockCount) * 27.0 / double(uniqueVoxels) : 0.0;
    }
    /// Index into voxels / normals of corner @p corner (dx | dy << 1 | dz << 2) of @p cell.
    [[nodiscard]] std::size_t cornerTexel(const PackedCell& cell, int corner) const {
        return gpu::adf_cornerTexel(cell.block, std::uint32_t(cell.level), cell.coord,
                                    std::uint32_t(corner), blockDim.data());
    }
    /// Index into voxels / normals of texel (i, j, k) of block @p block, each in [0, 3).
    [[nodiscard]] std::size_t blockTexel(std::uint32_t block, int i, int j, int k) const {
        return gpu::adf_blockTexel(block, std::uint32_t(i), std::uint32_t(j), std::uint32_t(k),
                                   blockDim.data());
    }
    /// The voxel block of the cell Query::locate or adf_search found in @p slot.
    [[nodiscard]] std::uint32_t locatedBlock(std::uint32_t slot) const {
        return slot == ADF_ROOT_SLOT ? 0u : cells[slot].block;
    }
    /// The hash arrays as the shared search (cell_search.h, adf_search) reads them.
    [[nodiscard]] gpu::AdfHashView hashView() const {
        const auto m = std::uint32_t(cells.size()), r = std::uint32_t(offsets.size());
        return {cells.data(),
                offsets.data(),
                m,
                r,
                seed0,
                seed1,
                gpu::adf_divisor(m ? m : 1),
                gpu::adf_divisor(r ? r : 1),
                (rootFlags & ADF_CELL_LEAF) != 0};
    }
    /// The decode of every block, floats' included (offset 0, step 1): what the GPU reads.
    [[nodiscard]] std::vector<gpu::AdfBlockDecode> blockDecodes() const;
    /// The code of every voxel (texDim() texels, x fastest): (voxel - offset) / step of its
    /// block, exact. @throw FormatError if a voxel is not a code of its block (a damaged ADF)
    [[nodiscard]] std::vector<std::uint16_t> voxelCodes() const;
    /// Every cell, decoded: the root, then the 8 children of each slot of the cell table, in slot
    /// then octant order.
    [[nodiscard]] std::vector<PackedCell> decodeCells() const;
    /// Cells and leaves per level, counted from the cell table.
    [[nodiscard]] std::vector<std::uint64_t> cellsPerLevel() const;
    [[nodiscard]] std::vector<std::uint64_t> leavesPerLevel() const;
};

/// @brief The voxels that @p codes (texDim() texels, x fastest) decode to with the block tiling
/// and decode table of @p shape (blockDim, decode; one decode per block of the tiling).
[[nodiscard]] std::vector<float> decodeVoxels(const Adf& shape,
                                              const std::vector<std::uint16_t>& codes);

} // namespace adf
