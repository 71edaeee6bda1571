#include <adf/pack/packed_adf.h>

namespace adf {

std::vector<std::uint64_t> Adf::cellsPerLevel() const {
    std::vector<std::uint64_t> counts(std::size_t(depth + 1), 0);
    for (const auto& c : cells)
        if (c.keyLo | c.keyHi) {
            const std::uint32_t level = gpu::adf_cellLevel(c.flags);
            if (level < counts.size()) ++counts[level];
        }
    return counts;
}

std::vector<std::uint64_t> Adf::leavesPerLevel() const {
    std::vector<std::uint64_t> counts(std::size_t(depth + 1), 0);
    for (const auto& c : cells)
        if ((c.keyLo | c.keyHi) && (c.flags & ADF_CELL_LEAF)) {
            const std::uint32_t level = gpu::adf_cellLevel(c.flags);
            if (level < counts.size()) ++counts[level];
        }
    return counts;
}

} // namespace adf
