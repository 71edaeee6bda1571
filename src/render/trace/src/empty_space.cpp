// Empty-space skipping for the cell walk: the sublevel boxes of the reconstruction and the
// smallest voxel below each slot of the cell table (see empty_space.h for why both are exact).

#include <adf/trace/empty_space.h>

#include <adf/gpu/cell_search.h>
#include <adf/gpu/ray_cell.h>

#include <glm/common.hpp>

#include <algorithm>
#include <limits>

namespace adf::render {

namespace {

/// The 27 voxels of block @p block, x fastest; a block outside the texture (only a damaged ADF
/// in memory has one; the .adf reader refuses it) gives -infinity, which certifies nothing.
void blockVoxels(const Adf& adf, const gpu::BlockGrid& grid, std::uint32_t block, float out[27]) {
    const auto& dim = adf.blockDim;
    if (std::uint64_t(block) >= std::uint64_t(dim[0]) * dim[1] * dim[2]) {
        std::fill(out, out + 27, -std::numeric_limits<float>::infinity());
        return;
    }
    const std::size_t base = grid.origin(block);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i)
                out[(k * 3 + j) * 3 + i] =
                    adf.voxels[base + std::size_t(i) + std::size_t(j) * grid.row +
                               std::size_t(k) * grid.slice];
}

/// The smallest of the 8 corners of child @p o among a block's 27 voxels @p v: texels (o's bits)
/// + {0, 1}^3.
float childMin(const float v[27], std::uint32_t o) {
    float m = std::numeric_limits<float>::infinity();
    for (int corner = 0; corner < 8; ++corner) {
        const auto at = [&](int a) { return int((o >> a) & 1u) + ((corner >> a) & 1); };
        m = std::min(m, v[(at(2) * 3 + at(1)) * 3 + at(0)]);
    }
    return m;
}

} // namespace

SublevelBoxes sublevelBoxes(const Adf& adf) {
    // Every leaf as (smallest corner, parent's slot, octant): a slot's block holds the 27 corners
    // of its 8 children, child o's at texels (o's bits) + {0, 1}^3.
    struct Leaf {
        float min;
        std::uint32_t slot, octant;
    };
    std::vector<Leaf> leaves;
    const gpu::BlockGrid grid(adf.blockDim.data());
    for (std::uint32_t s = 0; s < adf.cells.size(); ++s) {
        const gpu::AdfCell& c = adf.cells[s];
        if (gpu::adf_isEmptySlot(c)) continue;
        float v[27];
        blockVoxels(adf, grid, c.block, v);
        for (std::uint32_t o = 0; o < 8; ++o)
            if (gpu::adf_childFlags(c.flags, o) & ADF_CELL_LEAF)
                leaves.push_back({childMin(v, o), s, o});
    }
    const auto boxOf = [&](const Leaf& leaf) {
        const gpu::AdfCell& c = adf.cells[leaf.slot];
        const std::uint32_t level = gpu::adf_cellLevel(c.flags), base = 1u << level;
        std::uint32_t parent[3];
        gpu::adf_keyXYZ(c.keyLo, c.keyHi, parent[0], parent[1], parent[2]);
        for (std::uint32_t& p : parent) p -= base;
        const double side = 1.0 / double(std::uint64_t(2) << level);
        Vec3 lo;
        for (int a = 0; a < 3; ++a)
            lo[a] = double((parent[a] << 1) | ((leaf.octant >> a) & 1u)) * side;
        return Box{lo, lo + Vec3(side)};
    };
    SublevelBoxes r;
    if (leaves.empty()) { // the root is the only leaf: its corners are block 0's
        float v[27];
        blockVoxels(adf, grid, 0, v);
        r.value.push_back(*std::min_element(v, v + 27));
        r.box.push_back({Vec3(0.0), Vec3(1.0)});
        return r;
    }
    // In ascending order of the smallest corner, the box of all leaves so far, kept where it grows.
    std::sort(leaves.begin(), leaves.end(),
              [](const Leaf& a, const Leaf& b) { return a.min < b.min; });
    Box box{Vec3(std::numeric_limits<double>::infinity()),
            Vec3(-std::numeric_limits<double>::infinity())};
    for (const Leaf& leaf : leaves) {
        const Box cell = boxOf(leaf);
        const Box grown{glm::min(box.min, cell.min), glm::max(box.max, cell.max)};
        if (grown.min == box.min && grown.max == box.max) continue;
        box = grown;
        if (!r.value.empty() && r.value.back() == double(leaf.min))
            r.box.back() = box;
        else
            r.value.push_back(double(leaf.min)), r.box.push_back(box);
    }
    return r;
}

Box SublevelBoxes::at(double v) const {
    const auto i = std::size_t(std::upper_bound(value.begin(), value.end(), v) - value.begin());
    if (i == 0) return {Vec3(1.0), Vec3(0.0)};
    return box[i - 1];
}

SubtreeMinima subtreeMinima(const Adf& adf) {
    const auto m = std::uint32_t(adf.cells.size());
    SubtreeMinima r;
    r.min.assign(m, std::numeric_limits<float>::infinity());
    r.childMin.assign(std::size_t(m) * 8, std::numeric_limits<float>::infinity());
    r.parent.assign(m, ADF_ROOT_SLOT);
    r.level.assign(m, 0);
    std::vector<std::vector<std::uint32_t>> levels(ADF_MAX_LEVEL + 1);
    const gpu::AdfHashView view = adf.hashView();
    const gpu::BlockGrid grid(adf.blockDim.data());
    for (std::uint32_t s = 0; s < m; ++s) {
        const gpu::AdfCell& c = adf.cells[s];
        if (gpu::adf_isEmptySlot(c)) continue;
        const std::uint32_t level = gpu::adf_cellLevel(c.flags);
        levels[level].push_back(s);
        r.level[s] = std::uint8_t(level);
        float v[27];
        blockVoxels(adf, grid, c.block, v);
        r.min[s] = *std::min_element(v, v + 27);
        for (std::uint32_t o = 0; o < 8; ++o) r.childMin[8 * std::size_t(s) + o] = childMin(v, o);
        if (level == 0) continue;
        // the parent's slot: its cell holds the point of this cell's corner 0
        const std::uint32_t base = 1u << level, shift = ADF_MAX_LEVEL - level;
        std::uint32_t k[3], parent = ADF_ROOT_SLOT;
        gpu::adf_keyXYZ(c.keyLo, c.keyHi, k[0], k[1], k[2]);
        if (gpu::adf_probe(view, level - 1, (k[0] - base) << shift, (k[1] - base) << shift,
                           (k[2] - base) << shift, false, parent))
            r.parent[s] = parent;
    }
    for (const auto& slots : levels) r.byLevel.insert(r.byLevel.end(), slots.begin(), slots.end());
    // finest first: each slot's minimum into its parent's
    for (auto it = r.byLevel.rbegin(); it != r.byLevel.rend(); ++it)
        if (r.parent[*it] != ADF_ROOT_SLOT)
            r.min[r.parent[*it]] = std::min(r.min[r.parent[*it]], r.min[*it]);
    return r;
}

EmptyTable emptyLevels(const SubtreeMinima& subtrees, double iso) {
    EmptyTable r(subtrees.min.size(), std::uint16_t(ADF_NO_SKIP));
    for (const std::uint32_t s : subtrees.byLevel) { // coarsest first: a parent before its children
        const std::uint32_t p = subtrees.parent[s];
        const std::uint32_t above = p == ADF_ROOT_SLOT ? ADF_NO_SKIP : gpu::adf_emptyLevel(r[p]);
        std::uint32_t entry = above != ADF_NO_SKIP            ? above
                              : double(subtrees.min[s]) > iso ? subtrees.level[s]
                                                              : ADF_NO_SKIP;
        for (std::uint32_t o = 0; o < 8; ++o)
            if (double(subtrees.childMin[8 * std::size_t(s) + o]) > iso) entry |= 1u << (8u + o);
        r[s] = std::uint16_t(entry);
    }
    return r;
}

std::shared_ptr<const EmptyTable> EmptyLevelsCache::get(const SubtreeMinima& subtrees,
                                                        double iso) const {
    const std::lock_guard<std::mutex> lock(mMutex);
    if (!mLevels || mIso != iso) {
        mLevels = std::make_shared<const EmptyTable>(emptyLevels(subtrees, iso));
        mIso = iso;
    }
    return mLevels;
}

} // namespace adf::render
