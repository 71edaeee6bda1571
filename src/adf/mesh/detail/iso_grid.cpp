// The lattice under an ADF's iso-surface, and the lattice edges the iso-surface crosses.
//
// The lattice has the finest cells' spacing, so every lattice cube lies inside one leaf and every
// lattice edge on one leaf's closure. Each cube is cut into Kuhn's six tetrahedra around its main
// diagonal (corner 0 to corner 7); all the diagonals then run from a node's lowest to its highest
// corner, the same diagonal for the two cubes that share a face, and the tetrahedra triangulate
// the lattice (Freudenthal's triangulation). Its edges from a node run in the seven directions
// {0,1}^3 \ 0; the edge from node a in direction d belongs to the cube whose corner 0 is a.
//
// Only blocks of 8^3 cubes near the iso-surface are sampled: one query at a block's centre c
// decides the whole block if |f(c) - iso| > 1.5 (r + sqrt(3) h), r the block's half diagonal, h
// the spacing (a distance field changes by at most |p - c| from c to p; 1.5 leaves room for a
// reconstruction's gradient above 1). Such a block's nodes all take the sign of f(c); where a
// sampled neighbour disagrees on a shared node, the block is sampled too, so that every node has
// one sign and the crossed cubes found are exactly the cubes with corners of both signs.

#include <adf/mesh/detail/iso_grid.h>

#include "leaf_lattice.h"
#include "leaf_query.h"

#include <adf/core/error.h>
#include <adf/query/query.h>

#include <glm/geometric.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace adf::detail {

namespace {

constexpr std::uint32_t kBlock = 8; ///< cubes per block side

/// Kuhn's tetrahedra of the unit cube as corner indices (bit 0 = +x, 1 = +y, 2 = +z): the
/// monotone paths 0 -> e_a -> e_a + e_b -> 7 over the six axis orders.
struct KuhnTets {
    int corner[kTetsPerCube][4];
    KuhnTets() {
        const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
        for (int t = 0; t < kTetsPerCube; ++t) {
            const int a = 1 << orders[t][0], b = a | (1 << orders[t][1]);
            corner[t][0] = 0, corner[t][1] = a, corner[t][2] = b, corner[t][3] = 7;
        }
    }
};
const KuhnTets kKuhn;

Vec3 cornerOffset(int corner) {
    return Vec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
}

/// The tets around the edge from the origin to corner d (1..7), as (cube offset, tet) in
/// counter-clockwise order about +d; found once by brute force over the 8 cubes at the origin.
struct RingTable {
    struct Entry {
        int offset[3];
        int tet;
    };
    std::vector<Entry> ring[8];
    RingTable() {
        for (int d = 1; d < 8; ++d) {
            const Vec3 end = cornerOffset(d), axis = glm::normalize(end);
            // u, w: a right-handed basis of the plane normal to the edge (u x w = axis).
            const Vec3 seed = std::abs(axis.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
            const Vec3 u = glm::normalize(glm::cross(seed, axis)), w = glm::cross(axis, u);
            std::vector<std::pair<double, Entry>> found;
            for (int o = 0; o < 8; ++o) {
                const Vec3 off = -cornerOffset(o);
                for (int t = 0; t < kTetsPerCube; ++t) {
                    bool hasStart = false, hasEnd = false;
                    Vec3 centroid(0.0);
                    for (int v = 0; v < 4; ++v) {
                        const Vec3 p = off + cornerOffset(kKuhn.corner[t][v]);
                        hasStart |= p == Vec3(0.0);
                        hasEnd |= p == end;
                        centroid += 0.25 * p;
                    }
                    if (!hasStart || !hasEnd) continue;
                    const Vec3 r = centroid - 0.5 * end;
                    found.push_back({std::atan2(glm::dot(r, w), glm::dot(r, u)),
                                     {{int(off.x), int(off.y), int(off.z)}, t}});
                }
            }
            std::sort(found.begin(), found.end(),
                      [](const auto& a, const auto& b) { return a.first < b.first; });
            for (const auto& f : found) ring[d].push_back(f.second);
        }
    }
};
const RingTable kRings;

/// The node range [lo, hi] (inclusive) of block @p b along one axis of @p n cubes.
void blockNodes(std::uint32_t b, std::uint32_t n, std::uint32_t& lo, std::uint32_t& hi) {
    lo = b * kBlock;
    hi = std::min(n, lo + kBlock);
}

std::string point(const Vec3& p) {
    return "(" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) +
           ")";
}

[[noreturn]] void throwOpen(double iso, const Vec3& p) {
    throw InputError("the iso-surface " + std::to_string(iso) +
                     " is not closed inside the domain: the inside reaches its boundary at " +
                     point(p));
}

/// The lattice's blocks of kBlock^3 cubes: the value at each one's centre, and the nodes of those
/// sampled.
struct Blocks {
    std::uint32_t count = 0; ///< per axis
    std::uint32_t n = 0;     ///< the lattice's cubes per axis
    std::vector<double> centre;
    std::vector<std::uint8_t> sampled;      ///< 0 not, 1 sampled, 2 queued
    std::vector<std::vector<float>> values; ///< a sampled block's nodes, x fastest

    explicit Blocks(std::uint32_t cubes)
        : count((cubes + kBlock - 1) / kBlock), n(cubes), centre(total()), sampled(total(), 0),
          values(total()) {}
    [[nodiscard]] std::uint32_t total() const { return count * count * count; }
    [[nodiscard]] std::uint32_t index(std::uint32_t bx, std::uint32_t by, std::uint32_t bz) const {
        return (bz * count + by) * count + bx;
    }
    /// Block @p b's node range [lo, hi] (inclusive) along each axis.
    void nodeRange(std::uint32_t b, std::uint32_t lo[3], std::uint32_t hi[3]) const {
        blockNodes(b % count, n, lo[0], hi[0]);
        blockNodes((b / count) % count, n, lo[1], hi[1]);
        blockNodes(b / (count * count), n, lo[2], hi[2]);
    }
    [[nodiscard]] bool touchesBoundary(std::uint32_t b) const {
        std::uint32_t lo[3], hi[3];
        nodeRange(b, lo, hi);
        return lo[0] == 0 || lo[1] == 0 || lo[2] == 0 || hi[0] == n || hi[1] == n || hi[2] == n;
    }
};

/// The value at every block's centre.
void queryCentres(const Adf& adf, const IsoGrid& g, Blocks& blocks) {
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, blocks.total(), 64), [&](const auto& r) {
        Query q(adf);
        for (std::uint32_t b = r.begin(); b != r.end(); ++b) {
            std::uint32_t lo[3], hi[3];
            blocks.nodeRange(b, lo, hi);
            const Vec3 centre =
                0.5 * (g.nodePosition(lo[0], lo[1], lo[2]) + g.nodePosition(hi[0], hi[1], hi[2]));
            blocks.centre[b] = q.distance(centre);
        }
    });
}

/// Whether block @p b's centre value decides all its nodes' signs (see the top of the file).
bool isFar(const IsoGrid& g, const Blocks& blocks, std::uint32_t b) {
    std::uint32_t lo[3], hi[3];
    blocks.nodeRange(b, lo, hi);
    const double r = 0.5 * g.spacing *
                     std::sqrt(double(hi[0] - lo[0]) * (hi[0] - lo[0]) +
                               double(hi[1] - lo[1]) * (hi[1] - lo[1]) +
                               double(hi[2] - lo[2]) * (hi[2] - lo[2]));
    return std::abs(blocks.centre[b] - g.isovalue) > 1.5 * (r + std::sqrt(3.0) * g.spacing);
}

/// The nodes of the blocks @p which, leaf by leaf (leaf_lattice.h).
void sampleBlocks(const LeafLattice& leaves, Blocks& blocks,
                  const std::vector<std::uint32_t>& which) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, which.size(), 4), [&](const auto& r) {
        for (std::size_t w = r.begin(); w != r.end(); ++w) {
            const std::uint32_t b = which[w];
            std::uint32_t lo[3], hi[3];
            blocks.nodeRange(b, lo, hi);
            const std::uint32_t c = blocks.count;
            const std::uint32_t bc[3] = {b % c, (b / c) % c, b / (c * c)};
            leaves.sample(bc, lo, hi, blocks.values[b]);
        }
    });
}

/// Queue in @p next every unsampled block that shares a node with sampled block @p b and whose
/// centre's sign disagrees with that node's.
void queueDisagreeingNeighbours(const IsoGrid& g, Blocks& blocks, std::uint32_t b,
                                std::vector<std::uint32_t>& next) {
    std::uint32_t lo[3], hi[3];
    blocks.nodeRange(b, lo, hi);
    const std::uint32_t c = blocks.count;
    const std::uint32_t bc[3] = {b % c, (b / c) % c, b / (c * c)};
    std::size_t id = 0;
    for (std::uint32_t k = lo[2]; k <= hi[2]; ++k)
        for (std::uint32_t j = lo[1]; j <= hi[1]; ++j)
            for (std::uint32_t i = lo[0]; i <= hi[0]; ++i, ++id) {
                const std::uint32_t node[3] = {i, j, k};
                // The other blocks holding this node: one lower along an axis where it is the
                // block's first node, one higher where it is the last.
                int range[3][2];
                bool shared = false;
                for (int a = 0; a < 3; ++a) {
                    range[a][0] = node[a] == lo[a] && bc[a] > 0 ? -1 : 0;
                    range[a][1] = node[a] == hi[a] && bc[a] + 1 < c ? 1 : 0;
                    shared |= range[a][0] != 0 || range[a][1] != 0;
                }
                if (!shared) continue; // only this block, sampled, holds it
                const bool inside = double(blocks.values[b][id]) < g.isovalue;
                for (int dz = range[2][0]; dz <= range[2][1]; ++dz)
                    for (int dy = range[1][0]; dy <= range[1][1]; ++dy)
                        for (int dx = range[0][0]; dx <= range[0][1]; ++dx) {
                            const std::uint32_t nb =
                                blocks.index(bc[0] + dx, bc[1] + dy, bc[2] + dz);
                            if (blocks.sampled[nb] || (blocks.centre[nb] < g.isovalue) == inside)
                                continue;
                            blocks.sampled[nb] = 2;
                            next.push_back(nb);
                        }
            }
}

/// Sample the blocks near the iso-surface, then any far block a sampled node disagrees with,
/// until none does.
void sampleNearBlocks(const Adf& adf, const IsoGrid& g, Blocks& blocks) {
    const LeafLattice leaves(adf, g, blocks.count);
    std::vector<std::uint32_t> todo;
    for (std::uint32_t b = 0; b < blocks.total(); ++b)
        if (!isFar(g, blocks, b)) todo.push_back(b);
    while (!todo.empty()) {
        sampleBlocks(leaves, blocks, todo);
        for (const std::uint32_t b : todo) blocks.sampled[b] = 1;
        std::vector<std::uint32_t> next;
        for (const std::uint32_t b : todo) queueDisagreeingNeighbours(g, blocks, b, next);
        todo.swap(next);
    }
}

/// @throw InputError if a node on the domain's boundary is inside.
void checkInsideStaysInDomain(const IsoGrid& g, const Blocks& blocks) {
    for (std::uint32_t b = 0; b < blocks.total(); ++b) {
        if (!blocks.touchesBoundary(b)) continue;
        std::uint32_t lo[3], hi[3];
        blocks.nodeRange(b, lo, hi);
        if (!blocks.sampled[b]) {
            if (blocks.centre[b] < g.isovalue)
                throwOpen(g.isovalue, g.nodePosition(lo[0], lo[1], lo[2]));
            continue;
        }
        std::size_t id = 0;
        for (std::uint32_t k = lo[2]; k <= hi[2]; ++k)
            for (std::uint32_t j = lo[1]; j <= hi[1]; ++j)
                for (std::uint32_t i = lo[0]; i <= hi[0]; ++i, ++id)
                    if ((i == 0 || j == 0 || k == 0 || i == g.n || j == g.n || k == g.n) &&
                        double(blocks.values[b][id]) < g.isovalue)
                        throwOpen(g.isovalue, g.nodePosition(i, j, k));
    }
}

/// The crossed cubes of the sampled blocks, by key, with their corners' values (those of a skipped
/// leaf's nodes, infinite in the block, queried).
std::vector<std::pair<std::uint64_t, std::array<float, 8>>>
crossedCubes(const Adf& adf, const IsoGrid& g, const Blocks& blocks) {
    std::vector<std::uint32_t> sampled;
    for (std::uint32_t b = 0; b < blocks.total(); ++b)
        if (blocks.sampled[b]) sampled.push_back(b);
    std::vector<std::vector<std::pair<std::uint64_t, std::array<float, 8>>>> found(sampled.size());
    tbb::enumerable_thread_specific<LeafQuery> queries([&adf] { return LeafQuery(adf); });
    tbb::parallel_for(std::size_t(0), sampled.size(), [&](std::size_t s) {
        const std::uint32_t b = sampled[s];
        std::uint32_t lo[3], hi[3];
        blocks.nodeRange(b, lo, hi);
        const std::uint32_t sx = hi[0] - lo[0] + 1, sy = hi[1] - lo[1] + 1;
        const std::vector<float>& v = blocks.values[b];
        for (std::uint32_t k = lo[2]; k < hi[2]; ++k)
            for (std::uint32_t j = lo[1]; j < hi[1]; ++j)
                for (std::uint32_t i = lo[0]; i < hi[0]; ++i) {
                    std::array<float, 8> corner;
                    int inside = 0;
                    for (int cc = 0; cc < 8; ++cc) {
                        const std::uint32_t li = i - lo[0] + (cc & 1),
                                            lj = j - lo[1] + ((cc >> 1) & 1),
                                            lk = k - lo[2] + ((cc >> 2) & 1);
                        corner[std::size_t(cc)] = v[(lk * sy + lj) * sx + li];
                        inside += double(corner[std::size_t(cc)]) < g.isovalue;
                    }
                    if (inside == 0 || inside == 8) continue;
                    for (int cc = 0; cc < 8; ++cc)
                        if (std::isinf(corner[std::size_t(cc)]))
                            corner[std::size_t(cc)] = float(queries.local().distance(g.nodePosition(
                                i + std::uint32_t(cc & 1), j + std::uint32_t((cc >> 1) & 1),
                                k + std::uint32_t((cc >> 2) & 1))));
                    found[s].push_back({g.cubeKey(i, j, k), corner});
                }
    });
    std::vector<std::pair<std::uint64_t, std::array<float, 8>>> all;
    for (auto& f : found) all.insert(all.end(), f.begin(), f.end());
    std::sort(all.begin(), all.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    return all;
}

} // namespace

bool tetIsCrossed(int tet, unsigned insideMask) {
    int inside = 0;
    for (int v = 0; v < 4; ++v) inside += (insideMask >> kKuhn.corner[tet][v]) & 1u;
    return inside > 0 && inside < 4;
}

namespace {

std::size_t tableSlot(std::uint64_t key, std::size_t mask) {
    return std::size_t((key * 0x9E3779B97F4A7C15ull) >> 32) & mask;
}

} // namespace

void IsoGrid::indexCubes() {
    std::size_t slots = 16;
    while (slots < 2 * cubeKeys.size()) slots *= 2;
    cubeTable.assign(slots, kNone);
    for (std::uint32_t c = 0; c < cubeKeys.size(); ++c) {
        std::size_t s = tableSlot(cubeKeys[c], slots - 1);
        while (cubeTable[s] != kNone) s = (s + 1) & (slots - 1);
        cubeTable[s] = c;
    }
}

std::uint32_t IsoGrid::findCube(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
    const std::uint64_t key = cubeKey(i, j, k);
    const std::size_t mask = cubeTable.size() - 1;
    for (std::size_t s = tableSlot(key, mask);; s = (s + 1) & mask) {
        const std::uint32_t c = cubeTable[s];
        if (c == kNone || cubeKeys[c] == key) return c;
    }
}

IsoGrid sampleIsoGrid(const Adf& adf, double isovalue, int level) {
    IsoGrid g;
    g.frame = adf.frame;
    g.level = level;
    g.n = std::uint32_t(1) << level;
    g.spacing = adf.frame.size / double(g.n);
    g.isovalue = isovalue;
    Blocks blocks(g.n);
    queryCentres(adf, g, blocks);
    sampleNearBlocks(adf, g, blocks);
    checkInsideStaysInDomain(g, blocks);
    const auto all = crossedCubes(adf, g, blocks);
    if (all.empty())
        throw InputError("there is no iso-surface " + std::to_string(isovalue) +
                         " in the domain (no lattice node is inside)");
    g.cubeKeys.reserve(all.size());
    g.cubeValues.reserve(all.size());
    g.cubes.reserve(all.size());
    for (const auto& [key, values] : all) {
        g.cubeKeys.push_back(key);
        g.cubeValues.push_back(values);
        g.cubes.push_back({std::uint32_t(key % g.n), std::uint32_t((key / g.n) % g.n),
                           std::uint32_t(key / (std::uint64_t(g.n) * g.n))});
    }
    g.indexCubes();
    return g;
}

std::vector<Crossing> findCrossings(const Adf& adf, const IsoGrid& g) {
    const double iso = g.isovalue;
    // Regula falsi stops this close to the isovalue (a thousandth of the contour tolerance).
    const double close = 1e-5 * g.spacing;
    const std::size_t chunk = 1024, chunks = (g.cubes.size() + chunk - 1) / chunk;
    std::vector<std::vector<Crossing>> found(chunks);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t ch) {
        LeafQuery q(adf);
        const std::size_t end = std::min(g.cubes.size(), (ch + 1) * chunk);
        found[ch].reserve(3 * (end - ch * chunk)); // about 3 crossed edges a cube
        for (std::size_t ci = ch * chunk; ci < end; ++ci) {
            const auto& cube = g.cubes[ci];
            const auto& value = g.cubeValues[ci];
            const Vec3 start = g.nodePosition(cube[0], cube[1], cube[2]);
            for (int d = 1; d < 8; ++d) {
                const double fa = double(value[0]) - iso, fb = double(value[std::size_t(d)]) - iso;
                if ((fa < 0) == (fb < 0)) continue;
                Crossing x;
                x.cube = std::uint32_t(ci);
                x.direction = std::uint8_t(d);
                x.startInside = fa < 0;
                for (const RingTable::Entry& e : kRings.ring[d]) {
                    const std::uint32_t nc = g.findCube(cube[0] + std::uint32_t(e.offset[0]),
                                                        cube[1] + std::uint32_t(e.offset[1]),
                                                        cube[2] + std::uint32_t(e.offset[2]));
                    if (nc == kNone) // a cube around a crossed edge is crossed
                        throw std::logic_error("findCrossings: a cube around a crossed edge is "
                                               "missing from the lattice");
                    x.ring[x.ringSize++] = nc * kTetsPerCube + std::uint32_t(e.tet);
                }
                // Regula falsi (Illinois) on [0, 1] along the edge, keeping the bracket.
                const Vec3 edge = g.spacing * cornerOffset(d);
                double lo = 0, hi = 1, flo = fa, fhi = fb, bestT = 0, bestF = HUGE_VAL;
                int side = 0;
                for (int it = 0; it < 24 && hi - lo > 1e-12; ++it) {
                    double t = flo != fhi ? lo + (hi - lo) * flo / (flo - fhi) : 0.5 * (lo + hi);
                    t = std::clamp(t, lo, hi);
                    const double f = q.distance(start + t * edge) - iso;
                    if (std::abs(f) < bestF) bestF = std::abs(f), bestT = t;
                    if (std::abs(f) <= close) break;
                    if ((f < 0) == (flo < 0)) {
                        lo = t, flo = f;
                        if (side == -1) fhi *= 0.5;
                        side = -1;
                    } else {
                        hi = t, fhi = f;
                        if (side == 1) flo *= 0.5;
                        side = 1;
                    }
                }
                x.point = start + bestT * edge;
                x.residual = float(bestF);
                Vec3 grad = q.gradient(x.point);
                if (const double l0 = glm::length(grad); l0 > 0 && std::isfinite(l0)) {
                    for (const double way : {-1.0, 1.0}) {
                        const Vec3 other = q.gradient(x.point + way * g.spacing * grad / l0);
                        if (std::abs(glm::length(other) - 1.0) < std::abs(glm::length(grad) - 1.0))
                            grad = other;
                    }
                }
                const double len = glm::length(grad);
                const Vec3 outward = (x.startInside ? 1.0 : -1.0) * glm::normalize(edge);
                x.normal = len > 0 && std::isfinite(len) ? grad / len : outward;
                x.weight = len > 0 && std::isfinite(len)
                               ? float(std::clamp(1.0 - 10.0 * std::abs(len - 1.0), 0.02, 1.0))
                               : 0.02f;
                found[ch].push_back(x);
            }
        }
    });
    std::vector<Crossing> all;
    for (auto& f : found) all.insert(all.end(), f.begin(), f.end());
    return all;
}

} // namespace adf::detail
