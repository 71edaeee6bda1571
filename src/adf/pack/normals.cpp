// Smooth normal texture (Bastos & Celes 2008, section 4.3).
//
// Step 1: a normal at every distinct voxel position, by central differences of the source field
// (one lattice spacing for lattice fields, half the finest cell otherwise).
// Step 2: a vertex that lies on a face or an edge of a larger leaf without being one of its
// corners (a T-junction) takes the trilinear interpolation of that leaf's corner normals. Doing
// the coarsest leaves first makes the result consistent: the corners of a leaf are either final
// or lie on an even coarser leaf, which was handled before. After this, the normals on both
// sides of a face between leaves of different size interpolate the same values, so shading has
// no C1 seams there.

#include <adf/pack/normals.h>
#include <adf/pack/perfect_hash.h>

#include <adf/detail/trilinear.h>

#include <adf/gpu/layout.h>

#include <glm/geometric.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

namespace adf {

namespace {

constexpr int kBits = detail::kFixedBits; // vertex positions on the 2^-20 grid of the unit cube

Vec3 safeNormalize(const Vec3& g) {
    const double len = glm::length(g);
    return len > 1e-300 && std::isfinite(len) ? g / len : Vec3(0, 0, 1);
}

} // namespace

Vec3 unpackNormal(std::uint16_t bits) {
    float x = 0.f, y = 0.f, z = 0.f;
    gpu::adf_octNormal(gpu::adf_snorm8(bits), gpu::adf_snorm8(std::uint32_t(bits) >> 8), x, y, z);
    return glm::normalize(Vec3(x, y, z));
}

std::uint16_t packNormal(const Vec3& n) {
    const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
    if (!(l1 > 0.0) || !std::isfinite(l1)) return packNormal(Vec3(0, 0, 1));
    // Octahedral coordinates: project onto |x| + |y| + |z| = 1, fold the lower half outwards.
    double u = n.x / l1, v = n.y / l1;
    if (n.z < 0.0) {
        const double fu = (1.0 - std::abs(v)) * (u >= 0.0 ? 1.0 : -1.0);
        const double fv = (1.0 - std::abs(u)) * (v >= 0.0 ? 1.0 : -1.0);
        u = fu, v = fv;
    }
    const Vec3 want = glm::normalize(n);
    std::uint16_t best = 0;
    double bestDot = -2.0;
    for (int du = 0; du < 2; ++du)
        for (int dv = 0; dv < 2; ++dv) {
            const auto code = [](double c, int up) {
                const double q = std::clamp(c, -1.0, 1.0) * 127.0;
                return std::uint32_t(std::int32_t(up ? std::ceil(q) : std::floor(q)) & 255);
            };
            const auto bits = std::uint16_t(code(u, du) | (code(v, dv) << 8));
            const double d = glm::dot(unpackNormal(bits), want);
            if (d > bestDot) bestDot = d, best = bits;
        }
    return best;
}

BlockNormals computeNormals(const Octree& tree, const DistanceField& field,
                            const ProgressFn& progress) {
    const std::size_t blockCount = tree.blocks.size();
    // Which cell owns each block (block 0: the root's own corners).
    std::vector<std::int32_t> owner(blockCount, -1);
    for (std::size_t i = 0; i < tree.cells.size(); ++i)
        if (!tree.cells[i].isLeaf())
            owner[std::size_t(tree.cells[tree.cells[i].firstChild].block)] = std::int32_t(i);

    // Fixed-point position of every texel.
    std::vector<std::uint64_t> texelPos(blockCount * 27);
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
                    texelPos[b * 27 + std::size_t(blockIndex(i, j, k))] = cellKey(x, y, z);
                }
    });
    std::vector<std::uint64_t> vertices(texelPos);
    tbb::parallel_sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    auto vertexId = [&](std::uint64_t key) {
        return std::size_t(std::lower_bound(vertices.begin(), vertices.end(), key) -
                           vertices.begin());
    };
    auto unitOf = [](std::uint64_t key) {
        const double s = 1.0 / double(1u << kBits);
        const auto k = cellKeyComponents(key);
        return Vec3(double(k[0]), double(k[1]), double(k[2])) * s;
    };
    if (progress) progress("normals", 0.2);

    // Step 1: central differences.
    const auto lattice = field.lattice();
    const double delta = lattice ? lattice->spacing : 0.5 * tree.frame.cellSize(tree.depth);
    std::vector<Vec3> normal(vertices.size());
    tbb::enumerable_thread_specific<std::unique_ptr<FieldSampler>> samplers(
        [&field] { return field.sampler(); });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vertices.size(), 256), [&](const auto& r) {
        auto& s = *samplers.local();
        for (std::size_t v = r.begin(); v != r.end(); ++v) {
            const Vec3 p = tree.frame.toWorld(unitOf(vertices[v]));
            Vec3 g;
            for (int a = 0; a < 3; ++a) {
                Vec3 d(0.0);
                d[a] = delta;
                g[a] = s.distance(p + d) - s.distance(p - d);
            }
            normal[v] = safeNormalize(g);
        }
    });
    if (progress) progress("normals", 0.6);

    // Step 2: T-junction vertices, grouped by the level of the coarsest leaf they lie on.
    struct Hanging {
        std::uint32_t vertex;
        std::int32_t leaf;
    };
    std::vector<std::vector<Hanging>> byLevel(std::size_t(tree.depth + 1));
    {
        tbb::enumerable_thread_specific<std::vector<std::vector<Hanging>>> local(
            [&] { return std::vector<std::vector<Hanging>>(std::size_t(tree.depth + 1)); });
        const double eps = 0.25 / double(1u << kBits);
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, vertices.size(), 256), [&](const auto& r) {
                auto& mine = local.local();
                for (std::size_t v = r.begin(); v != r.end(); ++v) {
                    const Vec3 u = unitOf(vertices[v]);
                    std::int32_t best = -1;
                    for (int o = 0; o < 8; ++o) {
                        const Vec3 q =
                            u + Vec3(o & 1 ? eps : -eps, o & 2 ? eps : -eps, o & 4 ? eps : -eps);
                        if (q.x < 0 || q.y < 0 || q.z < 0 || q.x >= 1 || q.y >= 1 || q.z >= 1)
                            continue;
                        const std::int32_t leaf = tree.locate(q);
                        if (best < 0 || tree.cells[std::size_t(leaf)].coord.level <
                                            tree.cells[std::size_t(best)].coord.level)
                            best = leaf;
                    }
                    if (best < 0) continue;
                    const CellCoord& c = tree.cells[std::size_t(best)].coord;
                    const std::uint64_t size = std::uint64_t(1) << (kBits - c.level);
                    const auto key = cellKeyComponents(vertices[v]);
                    const bool corner =
                        key[0] % size == 0 && key[1] % size == 0 && key[2] % size == 0;
                    if (!corner) mine[std::size_t(c.level)].push_back({std::uint32_t(v), best});
                }
            });
        for (auto& m : local)
            for (std::size_t l = 0; l < m.size(); ++l)
                byLevel[l].insert(byLevel[l].end(), m[l].begin(), m[l].end());
    }
    for (auto& group : byLevel) {
        tbb::parallel_for(std::size_t(0), group.size(), [&](std::size_t n) {
            const CellCoord& c = tree.cells[std::size_t(group[n].leaf)].coord;
            const std::uint32_t size = 1u << (kBits - c.level);
            Vec3 corners[8];
            for (int k = 0; k < 8; ++k)
                corners[k] = normal[vertexId(cellKey((c.x + std::uint32_t(k & 1)) * size,
                                                     (c.y + std::uint32_t((k >> 1) & 1)) * size,
                                                     (c.z + std::uint32_t((k >> 2) & 1)) * size))];
            const auto key = cellKeyComponents(vertices[group[n].vertex]);
            // The vertex lies in the leaf: each component minus the leaf's corner is >= 0.
            const Vec3 f(double(key[0] - c.x * size) / size, double(key[1] - c.y * size) / size,
                         double(key[2] - c.z * size) / size);
            Vec3 n3(0.0);
            for (int a = 0; a < 3; ++a) {
                double cs[8];
                for (int k = 0; k < 8; ++k) cs[k] = corners[k][a];
                n3[a] = detail::trilinear(cs, f);
            }
            normal[group[n].vertex] = safeNormalize(n3);
        });
    }
    if (progress) progress("normals", 1.0);

    BlockNormals out;
    out.uniqueVertices = vertices.size();
    out.texels.resize(texelPos.size());
    tbb::parallel_for(std::size_t(0), texelPos.size(),
                      [&](std::size_t t) { out.texels[t] = normal[vertexId(texelPos[t])]; });
    return out;
}

} // namespace adf
