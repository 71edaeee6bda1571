#include <adf/pack/packed_adf.h>

namespace adf {

std::vector<PackedCell> Adf::decodeCells() const {
    std::vector<PackedCell> out;
    out.reserve(std::size_t(cellCount));
    for (std::uint32_t s = 0; s < cells.size(); ++s) {
        const gpu::AdfCell& c = cells[s];
        if ((c.keyLo | c.keyHi) == 0u) continue;
        PackedCell p;
        p.level = int(gpu::adf_cellLevel(c.flags));
        const std::uint32_t base = 1u << p.level;
        p.coord[0] = gpu::adf_keyX(c.keyLo) - base;
        p.coord[1] = gpu::adf_keyY(c.keyLo, c.keyHi) - base;
        p.coord[2] = gpu::adf_keyZ(c.keyHi) - base;
        p.block = c.block;
        p.flags = c.flags & (ADF_CELL_LEAF | ADF_CELL_SURFACE | ADF_CELL_CAPPED);
        p.slot = s;
        out.push_back(p);
    }
    return out;
}

std::vector<std::uint64_t> Adf::cellsPerLevel() const {
    std::vector<std::uint64_t> counts(std::size_t(depth + 1), 0);
    for (const PackedCell& c : decodeCells())
        if (std::size_t(c.level) < counts.size()) ++counts[std::size_t(c.level)];
    return counts;
}

std::vector<std::uint64_t> Adf::leavesPerLevel() const {
    std::vector<std::uint64_t> counts(std::size_t(depth + 1), 0);
    for (const PackedCell& c : decodeCells())
        if (c.isLeaf() && std::size_t(c.level) < counts.size()) ++counts[std::size_t(c.level)];
    return counts;
}

} // namespace adf
