// The voxel positions of an octree and its T-junctions (see junctions.h), shared by the smooth
// normals (paper section 4.3) and the crack-free reconstruction (builder.cpp).

#include <adf/build/junctions.h>

#include <adf/pack/perfect_hash.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_sort.h>

#include <algorithm>

namespace adf {

namespace {

constexpr int kBits = detail::kFixedBits;

} // namespace

std::uint32_t Junctions::vertexAt(std::uint64_t key) const {
    return std::uint32_t(std::lower_bound(vertices.begin(), vertices.end(), key) -
                         vertices.begin());
}

Vec3 Junctions::unit(std::uint32_t v) const {
    const double s = 1.0 / double(1u << kBits);
    const auto k = cellKeyComponents(vertices[v]);
    return Vec3(double(k[0]), double(k[1]), double(k[2])) * s;
}

void Junctions::leafCorners(const Octree& tree, const Hanging& h, std::uint32_t corners[8],
                            Vec3& fraction) const {
    const OctreeCell& leaf = tree.cells[std::size_t(h.leaf)];
    const CellCoord& c = leaf.coord;
    // The leaf's corners are texels of its block (the root's: the block's own corners), so their
    // vertices are known without searching for their positions.
    const int o = c.level == 0 ? 0 : c.octant();
    const int scale = c.level == 0 ? 2 : 1;
    for (int k = 0; k < 8; ++k)
        corners[k] = texelVertex[std::size_t(leaf.block) * 27 +
                                 std::size_t(blockIndex((o & 1) + scale * (k & 1),
                                                        ((o >> 1) & 1) + scale * ((k >> 1) & 1),
                                                        ((o >> 2) & 1) + scale * ((k >> 2) & 1)))];
    // The vertex lies in the leaf: each component minus the leaf's corner is >= 0.
    const std::uint32_t size = 1u << (kBits - c.level);
    const auto key = cellKeyComponents(vertices[h.vertex]);
    fraction = Vec3(double(key[0] - c.x * size) / size, double(key[1] - c.y * size) / size,
                    double(key[2] - c.z * size) / size);
}

Junctions findJunctions(const Octree& tree) {
    const std::size_t blockCount = tree.blocks.size();
    // Which cell owns each block (block 0: the root's own corners).
    std::vector<std::int32_t> owner(blockCount, -1);
    for (std::size_t i = 0; i < tree.cells.size(); ++i)
        if (!tree.cells[i].isLeaf())
            owner[std::size_t(tree.cells[tree.cells[i].firstChild].block)] = std::int32_t(i);

    // Fixed-point position of every texel, paired with the texel, sorted by position: the
    // distinct positions are the vertices, and each run of equal ones names its texels.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> texelPos(blockCount * 27);
    tbb::parallel_for(std::size_t(0), blockCount, [&](std::size_t b) {
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j)
                for (int i = 0; i < 3; ++i) {
                    std::uint32_t x, y, z;
                    if (b == 0) {
                        const std::uint32_t half = 1u << (kBits - 1);
                        x = std::uint32_t(i) * half, y = std::uint32_t(j) * half,
                        z = std::uint32_t(k) * half;
                    } else {
                        const CellCoord& c = tree.cells[std::size_t(owner[b])].coord;
                        const int shift = kBits - c.level - 1;
                        x = (2 * c.x + std::uint32_t(i)) << shift;
                        y = (2 * c.y + std::uint32_t(j)) << shift;
                        z = (2 * c.z + std::uint32_t(k)) << shift;
                    }
                    const std::size_t t = b * 27 + std::size_t(blockIndex(i, j, k));
                    texelPos[t] = {cellKey(x, y, z), std::uint32_t(t)};
                }
    });
    tbb::parallel_sort(texelPos.begin(), texelPos.end());
    Junctions out;
    out.texelVertex.resize(texelPos.size());
    for (std::size_t n = 0; n < texelPos.size(); ++n) {
        if (n == 0 || texelPos[n].first != texelPos[n - 1].first)
            out.vertices.push_back(texelPos[n].first);
        out.texelVertex[texelPos[n].second] = std::uint32_t(out.vertices.size() - 1);
    }

    // The coarsest leaf around each vertex: the leaves holding the 8 points a quarter of the
    // finest fixed-point step away along the diagonals.
    out.byLevel.resize(std::size_t(tree.depth + 1));
    tbb::enumerable_thread_specific<std::vector<std::vector<Junctions::Hanging>>> local(
        [&] { return std::vector<std::vector<Junctions::Hanging>>(std::size_t(tree.depth + 1)); });
    const double eps = 0.25 / double(1u << kBits);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, out.vertices.size(), 256), [&](const auto& r) {
            auto& mine = local.local();
            for (std::size_t v = r.begin(); v != r.end(); ++v) {
                const Vec3 u = out.unit(std::uint32_t(v));
                std::int32_t best = -1;
                for (int o = 0; o < 8; ++o) {
                    const Vec3 q =
                        u + Vec3(o & 1 ? eps : -eps, o & 2 ? eps : -eps, o & 4 ? eps : -eps);
                    if (q.x < 0 || q.y < 0 || q.z < 0 || q.x >= 1 || q.y >= 1 || q.z >= 1) continue;
                    const std::int32_t leaf = tree.locate(q);
                    if (best < 0 || tree.cells[std::size_t(leaf)].coord.level <
                                        tree.cells[std::size_t(best)].coord.level)
                        best = leaf;
                }
                if (best < 0) continue;
                const CellCoord& c = tree.cells[std::size_t(best)].coord;
                const std::uint64_t size = std::uint64_t(1) << (kBits - c.level);
                const auto key = cellKeyComponents(out.vertices[v]);
                const bool corner = key[0] % size == 0 && key[1] % size == 0 && key[2] % size == 0;
                if (!corner) mine[std::size_t(c.level)].push_back({std::uint32_t(v), best});
            }
        });
    for (auto& m : local)
        for (std::size_t l = 0; l < m.size(); ++l)
            out.byLevel[l].insert(out.byLevel[l].end(), m[l].begin(), m[l].end());
    return out;
}

} // namespace adf
