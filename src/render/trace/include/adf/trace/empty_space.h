#pragma once

#include <adf/gpu/ray_cell.h>
#include <adf/pack/packed_adf.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace adf::render {

// Empty-space skipping for the cell walk (shaders/include/adf/gpu/ray_cell.h), with proofs that
// use only the reconstruction, so that what is skipped is certified empty as each cell the walk
// leaves by its Lipschitz bound is: a leaf's trilinear function is a convex combination of its 8
// corners, so it exceeds v wherever its smallest corner does, and a region every one of whose
// cells has all its corners above the isovalue holds no point of the zero set.

/// @brief For any v, a box (unit-cube coordinates) outside which the reconstruction exceeds v
/// everywhere: the box of every leaf whose smallest corner is <= v. The ray casters clip their
/// rays to the box of the isovalue: a ray that misses it costs nothing (most of a frame's rays
/// miss the surface, and the root cube is wider than it).
struct SublevelBoxes {
    std::vector<double> value; ///< ascending: the smallest corners at which the box grows
    std::vector<Box> box;      ///< box[i]: the box of every leaf whose smallest corner <= value[i]

    /// The box for @p v (empty, min > max, when no leaf reaches it).
    [[nodiscard]] Box at(double v) const;
};

/// @brief The smallest voxel below each slot of the cell table: over the blocks of the slot and
/// of every slot under it, which hold the corners of every cell inside the slot's cell (at any
/// LOD cap too: a cell's corners are in its parent's block). Independent of the isovalue.
struct SubtreeMinima {
    std::vector<float> min;            ///< per slot (empty slots: +infinity)
    std::vector<float> childMin;       ///< per slot, 8: each child's smallest corner (8 s + octant)
    std::vector<std::uint32_t> parent; ///< per slot: its parent's slot (ADF_ROOT_SLOT: none)
    std::vector<std::uint8_t> level;   ///< per slot: its cell's level
    std::vector<std::uint32_t> byLevel; ///< the slots in use, coarsest level first
};

/// @brief Both, from one pass over the cells.
[[nodiscard]] SublevelBoxes sublevelBoxes(const Adf& adf);
[[nodiscard]] SubtreeMinima subtreeMinima(const Adf& adf);

/// @brief What the walk skips for isovalue @p iso, 16 bits a slot:
/// - bits 0-7, the empty level: the coarsest level l at which the ancestor of the slot's cell (the
///   slot's cell included) has its smallest voxel below it above @p iso, so that the walk at any
///   cell whose parent is the slot leaves that whole level-l cube in one step; ADF_NO_SKIP (255)
///   where none has;
/// - bit 8 + o: child o's 8 corners (in the slot's block, at any LOD cap) all exceed @p iso, so
///   that the walk leaves that cell in one step without reading them (its trilinear function is a
///   convex combination of them).
/// One pass over the slots, coarsest first. The shader reads the same table, two slots to a 32-bit
/// word (slot s in bits 16 (s mod 2) up).
using EmptyTable = std::vector<std::uint16_t>;
[[nodiscard]] EmptyTable emptyLevels(const SubtreeMinima& subtrees, double iso);
/// (An entry is read by gpu::adf_emptyLevel, adf_emptyChild and adf_skipLevel of ray_cell.h, for
/// the CPU walk and the shader alike.)

/// @brief emptyLevels for the last isovalue asked of one ADF, made once and shared (thread-safe):
/// the ray casters ask it every frame.
class EmptyLevelsCache {
public:
    [[nodiscard]] std::shared_ptr<const EmptyTable> get(const SubtreeMinima& subtrees,
                                                        double iso) const;

private:
    mutable std::mutex mMutex;
    mutable double mIso = 0.0;
    mutable std::shared_ptr<const EmptyTable> mLevels;
};

} // namespace adf::render
