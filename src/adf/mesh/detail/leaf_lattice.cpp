// The reconstruction at lattice nodes, leaf by leaf.
//
// Query::distance(p) takes the fixed point of p's unit position, finds the leaf whose cell holds
// it, and interpolates that leaf's 8 corners at cellFraction of the unit position. Here every leaf
// near a block takes the nodes of the block whose fixed point its cell holds, and interpolates them
// the same way: the same arithmetic on the same numbers, so the same values. A node lattice i
// lies at unit position i / n up to rounding, whose fixed point is that of the cell boundary or
// one below it; so the nodes of a leaf lie in its closed node range, and a node on a leaf's
// lower face may belong to the leaf below (which is why the neighbouring blocks' leaves are
// candidates too). A node no candidate takes is queried (none is expected).
//
// Skipped leaves. The trilinear interpolant is a convex combination of the corners, and each of
// its seven lerps in double rounds by at most a few units in the last place of the largest corner
// magnitude M, so every value v lies in [min - 1e-12 M, max + 1e-12 M]. Rounding to float is
// monotone, so if float(min - 1e-12 M) >= iso, every float(v) is >= iso too (outside), and if
// float(max + 1e-12 M) < iso, every float(v) < iso (inside): such a leaf gives its nodes' sides
// without interpolating.

#include "leaf_lattice.h"

#include "leaf_query.h"

#include <adf/detail/trilinear.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace adf::detail {

namespace {

/// The closed node range [a, e] of a level-@p level cell of coordinate @p c on a lattice of
/// 2^@p latticeLevel cubes a side.
void leafNodes(int level, std::uint32_t c, int latticeLevel, std::uint32_t& a, std::uint32_t& e) {
    if (level <= latticeLevel) {
        a = c << (latticeLevel - level);
        e = (c + 1) << (latticeLevel - level);
    } else {
        const int s = level - latticeLevel;
        a = c >> s;
        e = (c + 1 + (std::uint32_t(1) << s) - 1) >> s;
    }
}

int log2(std::uint32_t count) {
    int l = 0;
    while ((std::uint32_t(1) << l) < count) ++l;
    return l;
}

} // namespace

LeafLattice::LeafLattice(const Adf& adf, const IsoGrid& grid, std::uint32_t blockCount)
    : mAdf(adf), mGrid(grid), mCount(blockCount), mBlockLevel(log2(blockCount)) {
    const std::size_t blocks = std::size_t(mCount) * mCount * mCount;
    mCover.assign(blocks, kNone);
    mStart.assign(blocks + 1, 0);
    std::vector<std::uint32_t> blockOf; // per leaf: its block if inside one, else kNone
    for (const PackedCell& c : adf.decodeCells()) {
        if (!c.isLeaf()) continue;
        Leaf leaf;
        leaf.level = c.level;
        for (int a = 0; a < 3; ++a) {
            leaf.coord[a] = c.coord[a];
            leafNodes(c.level, c.coord[a], grid.level, leaf.nodes[a][0], leaf.nodes[a][1]);
        }
        for (int k = 0; k < 8; ++k) leaf.corner[k] = adf.voxels[adf.cornerTexel(c, k)];
        const auto id = std::uint32_t(mLeaves.size());
        mLeaves.push_back(leaf);
        if (c.level <= mBlockLevel) { // it holds 2^(bl - level) blocks a side
            const int s = mBlockLevel - c.level;
            std::uint32_t lo[3], hi[3];
            for (int a = 0; a < 3; ++a) lo[a] = c.coord[a] << s, hi[a] = (c.coord[a] + 1) << s;
            for (std::uint32_t z = lo[2]; z < hi[2]; ++z)
                for (std::uint32_t y = lo[1]; y < hi[1]; ++y)
                    for (std::uint32_t x = lo[0]; x < hi[0]; ++x)
                        mCover[(std::size_t(z) * mCount + y) * mCount + x] = id;
            blockOf.push_back(kNone);
        } else {
            const int s = c.level - mBlockLevel;
            const std::uint32_t b =
                ((c.coord[2] >> s) * mCount + (c.coord[1] >> s)) * mCount + (c.coord[0] >> s);
            blockOf.push_back(b);
            ++mStart[b + 1];
        }
    }
    for (std::size_t b = 0; b < blocks; ++b) mStart[b + 1] += mStart[b];
    mInside.resize(mStart[blocks]);
    std::vector<std::uint32_t> fill(mStart.begin(), mStart.end() - 1);
    for (std::uint32_t id = 0; id < blockOf.size(); ++id)
        if (blockOf[id] != kNone) mInside[fill[blockOf[id]]++] = id;
}

void LeafLattice::candidates(const std::uint32_t block[3], const std::uint32_t lo[3],
                             const std::uint32_t hi[3], std::vector<std::uint32_t>& out) const {
    out.clear();
    const auto meets = [&](std::uint32_t id) {
        const Leaf& leaf = mLeaves[id];
        for (int a = 0; a < 3; ++a)
            if (leaf.nodes[a][0] > hi[a] || leaf.nodes[a][1] < lo[a]) return false;
        return true;
    };
    std::size_t covers = 0; // a leaf holding several blocks comes once for each: they lead
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const std::int64_t x = std::int64_t(block[0]) + dx, y = std::int64_t(block[1]) + dy,
                                   z = std::int64_t(block[2]) + dz;
                if (x < 0 || y < 0 || z < 0 || x >= mCount || y >= mCount || z >= mCount) continue;
                const std::size_t b =
                    (std::size_t(z) * mCount + std::size_t(y)) * mCount + std::size_t(x);
                if (mCover[b] != kNone) {
                    if (meets(mCover[b]))
                        out.insert(out.begin() + std::ptrdiff_t(covers++), mCover[b]);
                    continue;
                }
                for (std::uint32_t i = mStart[b]; i < mStart[b + 1]; ++i)
                    if (meets(mInside[i])) out.push_back(mInside[i]);
            }
    std::sort(out.begin(), out.begin() + std::ptrdiff_t(covers));
    out.erase(std::unique(out.begin(), out.begin() + std::ptrdiff_t(covers)),
              out.begin() + std::ptrdiff_t(covers));
}

void LeafLattice::sample(const std::uint32_t block[3], const std::uint32_t lo[3],
                         const std::uint32_t hi[3], std::vector<float>& out) const {
    const std::uint32_t size[3] = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
    // Each axis's unit positions and fixed points, as Query::distance makes them of
    // IsoGrid::nodePosition (the components are computed apart).
    std::vector<double> unit[3];
    std::vector<std::uint32_t> fixed[3];
    for (int a = 0; a < 3; ++a) {
        unit[a].resize(size[a]);
        fixed[a].resize(size[a]);
        for (std::uint32_t i = 0; i < size[a]; ++i) {
            std::uint32_t node[3] = {lo[0], lo[1], lo[2]};
            node[a] += i;
            const Vec3 u = mGrid.frame.toUnit(mGrid.nodePosition(node[0], node[1], node[2]));
            unit[a][i] = u[a];
            fixed[a][i] = toFixed(u[a]);
        }
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    out.assign(std::size_t(size[0]) * size[1] * size[2], nan);
    std::vector<std::uint32_t> leaves;
    candidates(block, lo, hi, leaves);
    const double iso = mGrid.isovalue;
    for (const std::uint32_t id : leaves) {
        const Leaf& leaf = mLeaves[id];
        std::uint32_t from[3], to[3]; // node range, block-local, inclusive
        bool empty = false;
        for (int a = 0; a < 3; ++a) {
            const std::uint32_t f = std::max(leaf.nodes[a][0], lo[a]),
                                t = std::min(leaf.nodes[a][1], hi[a]);
            empty |= f > t;
            from[a] = f - lo[a], to[a] = t - lo[a];
        }
        if (empty) continue;
        double c[8], least = HUGE_VAL, most = -HUGE_VAL, scale = std::abs(iso);
        for (int k = 0; k < 8; ++k) {
            c[k] = double(leaf.corner[k]);
            least = std::min(least, c[k]), most = std::max(most, c[k]);
            scale = std::max(scale, std::abs(c[k]));
        }
        const float side = double(float(least - 1e-12 * scale)) >= iso ? inf
                           : double(float(most + 1e-12 * scale)) < iso ? -inf
                                                                       : 0.f;
        const int shift = kFixedBits - leaf.level;
        for (std::uint32_t k = from[2]; k <= to[2]; ++k) {
            if ((fixed[2][k] >> shift) != leaf.coord[2]) continue;
            for (std::uint32_t j = from[1]; j <= to[1]; ++j) {
                if ((fixed[1][j] >> shift) != leaf.coord[1]) continue;
                for (std::uint32_t i = from[0]; i <= to[0]; ++i) {
                    if ((fixed[0][i] >> shift) != leaf.coord[0]) continue;
                    float& v = out[(std::size_t(k) * size[1] + j) * size[0] + i];
                    if (side != 0.f) {
                        v = side;
                        continue;
                    }
                    const Vec3 f(cellFraction(unit[0][i], leaf.level, leaf.coord[0]),
                                 cellFraction(unit[1][j], leaf.level, leaf.coord[1]),
                                 cellFraction(unit[2][k], leaf.level, leaf.coord[2]));
                    v = float(trilinear(c, f));
                }
            }
        }
    }
    // A node no candidate took (not expected): queried.
    std::optional<LeafQuery> query;
    for (std::uint32_t k = 0; k < size[2]; ++k)
        for (std::uint32_t j = 0; j < size[1]; ++j)
            for (std::uint32_t i = 0; i < size[0]; ++i) {
                float& v = out[(std::size_t(k) * size[1] + j) * size[0] + i];
                if (!std::isnan(v)) continue;
                if (!query) query.emplace(mAdf);
                v = float(query->distance(mGrid.nodePosition(lo[0] + i, lo[1] + j, lo[2] + k)));
            }
}

} // namespace adf::detail
