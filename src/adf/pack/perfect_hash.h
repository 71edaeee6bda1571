#pragma once

#include <adf/core/types.h>

#include <array>
#include <cstdint>
#include <vector>

namespace adf {

/// @brief A 63-bit cell identifier, as in layout.h: x | y << 21 | z << 42.
[[nodiscard]] std::uint64_t cellKey(std::uint32_t x, std::uint32_t y, std::uint32_t z);
/// @brief The components x, y, z of an identifier made by cellKey.
[[nodiscard]] std::array<std::uint32_t, 3> cellKeyComponents(std::uint64_t key);
/// @brief The identifier of a cell: cellKey of S(l, p) = 2^l + its coordinates (paper section 3.2),
/// unique over all levels.
[[nodiscard]] inline std::uint64_t cellKey(const CellCoord& c) {
    const std::uint32_t base = 1u << c.level;
    return cellKey(base + c.x, base + c.y, base + c.z);
}

/// @brief A perfect spatial hash over a static set of keys (Lefebvre & Hoppe 2006, one dimension):
/// slot(k) = (h0(k) + offsets[h1(k)]) mod m, collision-free by construction.
struct PerfectHash {
    std::uint32_t seed0 = 0, seed1 = 0;
    std::uint32_t tableSize = 0;        ///< m, the cell-table size (>= key count)
    std::vector<std::uint32_t> offsets; ///< r entries, each < m
    std::vector<std::uint32_t> slots;   ///< slot of each input key, in input order

    /// The slot of @p key as the readers find it (hash.h, adf_hashSlot); makes the tables'
    /// divisors each call.
    [[nodiscard]] std::uint32_t slot(std::uint64_t key) const;
};

/// @brief Build a perfect hash for @p keys (distinct, nonzero). The cell table gets about 3% more
/// slots than keys and the offset table about half as many entries; buckets are placed largest
/// first, each at the first offset where all its keys land on free slots. On the rare failure the
/// offset table grows and new seeds are drawn.
/// @throw InputError if @p keys has duplicates or zeros
[[nodiscard]] PerfectHash buildPerfectHash(const std::vector<std::uint64_t>& keys);

} // namespace adf
