// Dual contouring of an ADF's iso-surface (Ju, Losasso, Schaefer & Warren 2002, "Dual Contouring
// of Hermite Data"), adaptive and 2-manifold by construction.
//
// Why it is closed and 2-manifold. The lattice under the ADF (iso_grid.h) is triangulated into
// Kuhn's tetrahedra. In a tetrahedron with corners on both sides the piecewise-linear iso-surface
// is one disk (a triangle or a quad): any subset of a tetrahedron's corners is connected. Take one
// vertex per such tetrahedron and, for every crossed lattice edge, the polygon of the tetrahedra
// around it in order. Each crossed tetrahedron face holds one segment of the surface, which joins
// the two tetrahedra sharing the face and the two crossed edges of the face, so every polygon edge
// belongs to exactly two polygons, running it opposite ways when each polygon is ordered by the
// right hand about its edge's inside-to-outside direction; a vertex's polygons follow its disk's
// boundary, one fan. That dual of marching tetrahedra is a closed 2-manifold; a fan of a polygon
// adds diagonals between tetrahedra around one edge, and no two such tetrahedra share any other
// crossed edge, so the triangulated mesh is one too.
//
// Why it is small. The vertices of tetrahedra joined inside a lattice cube are merged into one
// (a cube's vertex, as in Ju et al.), and, with adaptivity > 0, the vertices of the 8 children of
// an octree cell into the cell's (Ju et al.'s octree simplification, bottom-up) while every
// crossing point of the merged cell lies within adaptivity x the ADF's bound of the plane through
// it normal to its gradient (its quadric error, the QEF, measured as a maximum) and the vertex
// stays in its cell. A merged vertex is placed where the QEF of its crossings (points and
// gradients) is least (truncated pseudo-inverse about their mean, so sharp edges and corners are
// kept where the gradients disagree). It stays there if the ADF's value is within the ADF's bound
// of the isovalue (the reconstruction rounds a crease within its finest cell, where the true
// corner is as likely the surface as the rounded one; projecting smooth vertices too made the
// meshes farther from the source, not nearer), and is otherwise moved onto the reconstruction's
// iso-surface by Newton steps.
// Gradients at crossings are least trustworthy in cells a crease passes through, where the
// trilinear reconstruction blends the two faces (and its gradient's length leaves 1): the QEF
// weighs each crossing by how close that length is to 1, and takes the gradient one spacing inside
// or outside the surface where that is closer to 1.
//
// Merging may join pieces that must stay apart (two surface sheets that meet one cell, a tunnel).
// The mesh is checked: an edge not of exactly two opposite triangles, a vertex whose triangles are
// not one fan, or a polygon that visits a vertex twice marks its vertices, which are split back
// into their children (a cube's into its tetrahedra), and the check is repeated. The fully split
// mesh is the dual of marching tetrahedra above, so this ends in a 2-manifold.

#include <adf/mesh/contour.h>

#include "detail/iso_grid.h"
#include "detail/leaf_query.h"
#include "detail/option_checks.h"

#include <adf/core/error.h>
#include <adf/mesh/simplify.h>

#include <glm/geometric.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace adf {

namespace {

using detail::Crossing;
using detail::IsoGrid;
using detail::kNone;
using detail::kTetsPerCube;
using detail::LeafQuery;

/// Deepest lattice: 1024^3 cubes (its crossed cubes, not its nodes, are held).
constexpr int kMaxLatticeLevel = 10;
/// Newton steps take a vertex this many lattice spacings close to the iso-surface (|f - iso|).
constexpr double kToleranceSpacings = 1e-2;
/// QEF eigenvalues below this fraction of the largest are dropped (Ju et al.'s truncation).
constexpr double kQefTruncation = 0.05;

struct UnionFind {
    std::vector<std::uint32_t> parent;
    explicit UnionFind(std::size_t n) : parent(n) {
        std::iota(parent.begin(), parent.end(), std::uint32_t(0));
    }
    std::uint32_t find(std::uint32_t a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    }
    void unite(std::uint32_t a, std::uint32_t b) {
        a = find(a), b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
};

/// A mesh vertex: the merged surface pieces of a cell (a tetrahedron, a lattice cube, or an
/// octree cell of 2^level cubes a side).
struct Cluster {
    int level = 0;                       ///< -1 tetrahedron, 0 cube, s > 0: 2^s cubes a side
    std::uint32_t cell[3] = {0, 0, 0};   ///< the cell's coordinates at its level (tet: its cube's)
    std::vector<std::uint32_t> tets;     ///< cube index * kTetsPerCube + tet
    std::vector<std::uint32_t> edges;    ///< the crossings it holds, sorted
    std::vector<std::uint32_t> children; ///< the clusters it was merged from (level > 0)
    Vec3 vertex{0.0};
    bool onJump = false;
    double residual = 0.0; ///< |f(vertex) - iso|
};

/// Minimiser of sum_i (n_i . (x - p_i))^2 near the mean of the p_i, by a truncated
/// pseudo-inverse (Jacobi eigen-decomposition of the symmetric 3x3 normal matrix).
Vec3 solveQef(const std::vector<Crossing>& xs, const std::vector<std::uint32_t>& edges) {
    Vec3 mass(0.0);
    double total = 0;
    for (const std::uint32_t e : edges)
        mass += double(xs[e].weight) * xs[e].point, total += xs[e].weight;
    mass /= total;
    double a[3][3] = {}, b[3] = {};
    for (const std::uint32_t e : edges) {
        const Vec3& n = xs[e].normal;
        const double w = xs[e].weight, d = glm::dot(n, xs[e].point - mass);
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) a[r][c] += w * n[r] * n[c];
            b[r] += w * n[r] * d;
        }
    }
    double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int sweep = 0; sweep < 12; ++sweep) {
        double off = std::abs(a[0][1]) + std::abs(a[0][2]) + std::abs(a[1][2]);
        if (off < 1e-14) break;
        for (int p = 0; p < 2; ++p)
            for (int q = p + 1; q < 3; ++q) {
                if (std::abs(a[p][q]) < 1e-18) continue;
                const double theta = 0.5 * (a[q][q] - a[p][p]) / a[p][q];
                const double t =
                    (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
                const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < 3; ++k) { // columns p, q of a
                    const double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; ++k) { // rows p, q
                    const double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; ++k) {
                    const double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
    }
    const double top = std::max({a[0][0], a[1][1], a[2][2]});
    Vec3 x(0.0);
    for (int k = 0; k < 3; ++k) {
        if (!(a[k][k] > kQefTruncation * top)) continue;
        double proj = 0;
        for (int r = 0; r < 3; ++r) proj += v[r][k] * b[r];
        for (int r = 0; r < 3; ++r) x[r] += v[r][k] * proj / a[k][k];
    }
    return mass + x;
}

/// Largest distance from @p v to the tangent planes of @p edges' crossings.
double planeResidual(const std::vector<Crossing>& xs, const std::vector<std::uint32_t>& edges,
                     const Vec3& v) {
    double worst = 0;
    for (const std::uint32_t e : edges)
        worst = std::max(worst, std::abs(glm::dot(xs[e].normal, v - xs[e].point)));
    return worst;
}

class Contourer {
public:
    Contourer(const Adf& adf, const IsoGrid& grid, std::vector<Crossing> crossings,
              double mergeTolerance)
        : mGrid(grid), mXs(std::move(crossings)), mBound(adf.bound.absolute),
          mNewtonTolerance(kToleranceSpacings * grid.spacing), mMergeTolerance(mergeTolerance),
          mCurrent(grid.cubes.size() * kTetsPerCube, kNone),
          mQueries([&adf] { return LeafQuery(adf); }) {}

    TriangleMesh run(ContourReport& report) {
        makeCubeClusters();
        if (mMergeTolerance > 0)
            for (int s = 1; s <= mGrid.level; ++s)
                if (!mergeLevel(s)) break;
        std::vector<std::array<std::uint32_t, 3>> triangles;
        for (int pass = 0;; ++pass) {
            std::vector<std::uint8_t> bad(mClusters.size(), 0);
            triangles = polygons(bad);
            markNonManifold(triangles, bad);
            if (std::find(bad.begin(), bad.end(), 1) == bad.end()) break;
            if (pass == 64 || !split(bad, triangles)) {
                if (mFullySplit)
                    throw std::logic_error("contourAdf: the fully split dual mesh is not a "
                                           "2-manifold");
                splitAll();
            }
        }
        return output(triangles, report);
    }

private:
    [[nodiscard]] std::uint32_t cubeOf(std::uint32_t tet) const { return tet / kTetsPerCube; }
    [[nodiscard]] unsigned insideMask(std::uint32_t cube) const {
        unsigned m = 0;
        for (int c = 0; c < 8; ++c)
            if (double(mGrid.cubeValues[cube][std::size_t(c)]) < mGrid.isovalue) m |= 1u << c;
        return m;
    }
    /// The box of a cluster's cell, world units.
    [[nodiscard]] Box cellBox(const Cluster& c) const {
        const int s = std::max(c.level, 0);
        const double side = mGrid.spacing * double(std::uint64_t(1) << s);
        const Vec3 lo = mGrid.frame.origin + side * Vec3(c.cell[0], c.cell[1], c.cell[2]);
        return {lo, lo + Vec3(side)};
    }

    /// Place @p c's vertex: the QEF's minimiser in the cell (else the crossings' mean), moved
    /// onto the iso-surface. False if it does not get within the tolerance of it; then, if
    /// @p mustPlace, the crossing nearest the isovalue is taken.
    bool place(Cluster& c, bool mustPlace) {
        LeafQuery& q = mQueries.local();
        const Box box = cellBox(c);
        const double slack = 1e-9 * mGrid.spacing;
        const auto inBox = [&](const Vec3& p) {
            for (int a = 0; a < 3; ++a)
                if (p[a] < box.min[a] - slack || p[a] > box.max[a] + slack) return false;
            return true;
        };
        Vec3 v = solveQef(mXs, c.edges);
        if (!inBox(v) || !std::isfinite(v.x + v.y + v.z)) {
            v = Vec3(0.0);
            for (const std::uint32_t e : c.edges) v += mXs[e].point;
            v /= double(c.edges.size());
        }
        // The QEF's point stays where the ADF cannot tell it from the iso-surface (within its
        // bound: the reconstruction rounds a crease within a cell, and differs from its source
        // by up to the bound anyway); farther off, Newton steps take it onto the
        // reconstruction's iso-surface.
        double f = q.distance(v) - mGrid.isovalue;
        if (std::abs(f) > mBound)
            for (int it = 0; it < 8 && std::abs(f) > mNewtonTolerance; ++it) {
                const Vec3 g = q.gradient(v);
                const double g2 = glm::dot(g, g);
                if (!(g2 > 0)) break;
                const Vec3 next = v - f * g / g2;
                if (!inBox(next)) break;
                v = next;
                f = q.distance(v) - mGrid.isovalue;
            }
        if (std::abs(f) <= mBound + mNewtonTolerance) {
            c.vertex = v, c.residual = std::abs(f), c.onJump = false;
            return true;
        }
        if (!mustPlace) return false;
        std::uint32_t best = c.edges.front();
        for (const std::uint32_t e : c.edges)
            if (mXs[e].residual < mXs[best].residual) best = e;
        c.vertex = mXs[best].point;
        c.residual = double(mXs[best].residual);
        c.onJump = c.residual > mBound + mNewtonTolerance;
        return true;
    }

    void placeAll(std::size_t from) {
        tbb::parallel_for(from, mClusters.size(),
                          [&](std::size_t i) { place(mClusters[i], true); });
    }

    /// Gives the clusters created from @p from on the crossings of their tets.
    void collectEdges(std::size_t from) {
        for (std::uint32_t e = 0; e < mXs.size(); ++e) {
            const Crossing& x = mXs[e];
            std::uint32_t seen[detail::kMaxRing];
            int n = 0;
            for (int r = 0; r < x.ringSize; ++r) {
                const std::uint32_t c = mCurrent[x.ring[r]];
                if (c < from || std::find(seen, seen + n, c) != seen + n) continue;
                seen[n++] = c;
                mClusters[c].edges.push_back(e);
            }
        }
    }

    /// One cluster per piece of surface in each crossed cube (its crossed tets joined through
    /// the faces they share inside the cube, which are the faces around the crossed edges).
    void makeCubeClusters() {
        mClusters.reserve(2 * mGrid.cubes.size()); // the cubes' and the merged ones
        UnionFind uf(mCurrent.size());
        for (const Crossing& x : mXs)
            for (int r = 0; r < x.ringSize; ++r) {
                const std::uint32_t a = x.ring[r], b = x.ring[(r + 1) % x.ringSize];
                if (cubeOf(a) == cubeOf(b)) uf.unite(a, b);
            }
        std::vector<std::uint32_t> ofRoot(mCurrent.size(), kNone);
        for (std::uint32_t cube = 0; cube < mGrid.cubes.size(); ++cube) {
            const unsigned mask = insideMask(cube);
            for (int t = 0; t < kTetsPerCube; ++t) {
                if (!detail::tetIsCrossed(t, mask)) continue;
                const std::uint32_t tet = cube * kTetsPerCube + std::uint32_t(t);
                std::uint32_t& c = ofRoot[uf.find(tet)];
                if (c == kNone) {
                    c = std::uint32_t(mClusters.size());
                    Cluster cl;
                    cl.level = 0;
                    for (int a = 0; a < 3; ++a) cl.cell[a] = mGrid.cubes[cube][std::size_t(a)];
                    mClusters.push_back(std::move(cl));
                }
                mClusters[c].tets.push_back(tet);
                mCurrent[tet] = c;
            }
        }
        collectEdges(0);
        placeAll(0);
    }

    /// Merge the clusters of each octree cell of level @p s (2^s cubes a side) whose children
    /// all merged, if every piece passes; false if no cell merged.
    bool mergeLevel(int s) {
        // The clusters now in use, each at the cell of level s that holds it.
        std::vector<std::uint32_t> top;
        {
            std::vector<std::uint8_t> used(mClusters.size(), 0);
            for (const std::uint32_t c : mCurrent)
                if (c != kNone && !used[c]) used[c] = 1, top.push_back(c);
        }
        const auto key = [&](std::uint32_t c) {
            const Cluster& cl = mClusters[c];
            const int shift = s - std::max(cl.level, 0);
            const std::uint64_t n = mGrid.n;
            return ((std::uint64_t(cl.cell[2] >> shift) * n + (cl.cell[1] >> shift)) * n) +
                   (cl.cell[0] >> shift);
        };
        {
            std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(top.size());
            for (std::size_t i = 0; i < top.size(); ++i) keyed[i] = {key(top[i]), top[i]};
            std::sort(keyed.begin(), keyed.end());
            for (std::size_t i = 0; i < top.size(); ++i) top[i] = keyed[i].second;
        }
        // Groups of the same cell; eligible if all its clusters are of level s - 1.
        std::vector<std::uint8_t> candidate(mClusters.size(), 0);
        std::vector<std::pair<std::size_t, std::size_t>> groups;
        for (std::size_t i = 0; i < top.size();) {
            std::size_t j = i;
            bool eligible = true;
            const std::uint64_t cell = key(top[i]);
            while (j < top.size() && key(top[j]) == cell) {
                eligible &= mClusters[top[j]].level == s - 1;
                ++j;
            }
            if (eligible) {
                groups.push_back({i, j});
                for (std::size_t k = i; k < j; ++k) candidate[top[k]] = 1;
            }
            i = j;
        }
        if (groups.empty()) return false;
        UnionFind uf(mClusters.size());
        for (const Crossing& x : mXs)
            for (int r = 0; r < x.ringSize; ++r) {
                const std::uint32_t a = mCurrent[x.ring[r]],
                                    b = mCurrent[x.ring[(r + 1) % x.ringSize]];
                if (a != b && candidate[a] && candidate[b] && key(a) == key(b)) uf.unite(a, b);
            }
        // Each group's pieces, tried in parallel; a group merges only if all of them pass.
        std::vector<std::vector<Cluster>> merged(groups.size());
        std::vector<std::uint8_t> accepted(groups.size(), 0);
        tbb::parallel_for(std::size_t(0), groups.size(), [&](std::size_t gi) {
            const auto [i, j] = groups[gi];
            std::vector<std::pair<std::uint32_t, std::uint32_t>> byRoot; // root, cluster
            for (std::size_t k = i; k < j; ++k) byRoot.push_back({uf.find(top[k]), top[k]});
            std::sort(byRoot.begin(), byRoot.end());
            std::vector<Cluster>& out = merged[gi];
            for (std::size_t k = 0; k < byRoot.size();) {
                std::size_t l = k;
                Cluster m;
                m.level = s;
                const Cluster& first = mClusters[byRoot[k].second];
                for (int a = 0; a < 3; ++a) m.cell[a] = first.cell[a] >> 1;
                while (l < byRoot.size() && byRoot[l].first == byRoot[k].first) {
                    const Cluster& child = mClusters[byRoot[l].second];
                    m.children.push_back(byRoot[l].second);
                    m.tets.insert(m.tets.end(), child.tets.begin(), child.tets.end());
                    m.edges.insert(m.edges.end(), child.edges.begin(), child.edges.end());
                    ++l;
                }
                std::sort(m.edges.begin(), m.edges.end());
                m.edges.erase(std::unique(m.edges.begin(), m.edges.end()), m.edges.end());
                if (!place(m, false) || planeResidual(mXs, m.edges, m.vertex) > mMergeTolerance)
                    return;
                out.push_back(std::move(m));
                k = l;
            }
            accepted[gi] = 1;
        });
        bool any = false;
        for (std::size_t gi = 0; gi < groups.size(); ++gi) {
            if (!accepted[gi]) continue;
            for (Cluster& m : merged[gi]) {
                const auto id = std::uint32_t(mClusters.size());
                for (const std::uint32_t t : m.tets) mCurrent[t] = id;
                mClusters.push_back(std::move(m));
                any = true;
            }
        }
        return any;
    }

    /// The mesh's triangles (cluster ids): each crossing's ring of clusters, consecutive repeats
    /// dropped, oriented outward and cut into triangles. A ring that visits a cluster twice marks
    /// its clusters in @p bad.
    std::vector<std::array<std::uint32_t, 3>> polygons(std::vector<std::uint8_t>& bad) const {
        std::vector<std::array<std::uint32_t, 3>> tris;
        tris.reserve(mXs.size() * 2);
        for (const Crossing& x : mXs) {
            std::uint32_t ring[detail::kMaxRing];
            int n = 0;
            for (int r = 0; r < x.ringSize; ++r) {
                const std::uint32_t c = mCurrent[x.ring[r]];
                if (n == 0 || ring[n - 1] != c) ring[n++] = c;
            }
            while (n > 1 && ring[n - 1] == ring[0]) --n;
            if (n < 3) continue;
            bool repeated = false;
            for (int a = 0; a < n; ++a)
                for (int b = a + 1; b < n; ++b) repeated |= ring[a] == ring[b];
            if (repeated) {
                for (int a = 0; a < n; ++a) bad[ring[a]] = 1;
                continue;
            }
            if (!x.startInside) std::reverse(ring, ring + n);
            if (n == 4) { // the diagonal whose two triangles bend least
                const auto normal = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
                    const Vec3 m = glm::cross(mClusters[b].vertex - mClusters[a].vertex,
                                              mClusters[c].vertex - mClusters[a].vertex);
                    const double l = glm::length(m);
                    return l > 0 ? m / l : m;
                };
                const double d02 =
                    glm::dot(normal(ring[0], ring[1], ring[2]), normal(ring[0], ring[2], ring[3]));
                const double d13 =
                    glm::dot(normal(ring[0], ring[1], ring[3]), normal(ring[1], ring[2], ring[3]));
                if (d13 > d02) {
                    tris.push_back({ring[0], ring[1], ring[3]});
                    tris.push_back({ring[1], ring[2], ring[3]});
                    continue;
                }
            }
            for (int k = 1; k + 1 < n; ++k) tris.push_back({ring[0], ring[k], ring[k + 1]});
        }
        return tris;
    }

    /// Marks in @p bad the ends of every edge not of exactly two triangles running it opposite
    /// ways, and every vertex whose triangles do not form one fan.
    static void markNonManifold(const std::vector<std::array<std::uint32_t, 3>>& tris,
                                std::vector<std::uint8_t>& bad) {
        std::vector<std::uint64_t> halfEdges; // min << 33 | max << 1 | (forward)
        halfEdges.reserve(tris.size() * 3);
        for (const auto& t : tris)
            for (int k = 0; k < 3; ++k) {
                const std::uint64_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
                halfEdges.push_back((std::min(a, b) << 33) | (std::max(a, b) << 1) | (a < b));
            }
        std::sort(halfEdges.begin(), halfEdges.end());
        for (std::size_t i = 0; i < halfEdges.size();) {
            std::size_t j = i;
            while (j < halfEdges.size() && (halfEdges[j] >> 1) == (halfEdges[i] >> 1)) ++j;
            if (j - i != 2 || (halfEdges[i] & 1) == (halfEdges[i + 1] & 1)) {
                bad[halfEdges[i] >> 33] = 1;
                bad[(halfEdges[i] >> 1) & 0xffffffffu] = 1;
            }
            i = j;
        }
        // Each vertex's link: the opposite edges (next -> previous) must form one cycle.
        std::vector<std::array<std::uint32_t, 3>> corners; // vertex, next, previous
        corners.reserve(tris.size() * 3);
        for (const auto& t : tris)
            for (int k = 0; k < 3; ++k)
                corners.push_back(
                    {t[std::size_t(k)], t[std::size_t((k + 1) % 3)], t[std::size_t((k + 2) % 3)]});
        std::sort(corners.begin(), corners.end());
        for (std::size_t i = 0; i < corners.size();) {
            std::size_t j = i;
            while (j < corners.size() && corners[j][0] == corners[i][0]) ++j;
            if (!bad[corners[i][0]]) {
                std::size_t visited = 1;
                std::uint32_t at = corners[i][2];
                while (at != corners[i][1] && visited <= j - i) {
                    std::size_t k = i;
                    while (k < j && corners[k][1] != at) ++k;
                    if (k == j) break;
                    at = corners[k][2];
                    ++visited;
                }
                if (at != corners[i][1] || visited != j - i) bad[corners[i][0]] = 1;
            }
            i = j;
        }
    }

    /// Split the marked clusters into their children (a cube's into its tets); clusters of
    /// tets cannot split, so their neighbours in @p tris are split instead. False if nothing
    /// could be split.
    bool split(std::vector<std::uint8_t>& bad,
               const std::vector<std::array<std::uint32_t, 3>>& tris) {
        const auto splittable = [&](std::uint32_t c) { return bad[c] && mClusters[c].level >= 0; };
        bool any = false;
        for (std::uint32_t c = 0; c < bad.size() && !any; ++c) any = splittable(c);
        if (!any) { // only tets are marked: take the clusters that share a triangle with them
            std::vector<std::uint8_t> near(bad.size(), 0);
            for (const auto& t : tris)
                if (bad[t[0]] || bad[t[1]] || bad[t[2]])
                    for (const std::uint32_t v : t) near[v] = 1;
            bad.swap(near);
            for (std::uint32_t c = 0; c < bad.size() && !any; ++c) any = splittable(c);
            if (!any) return false;
        }
        const std::size_t from = mClusters.size();
        for (std::uint32_t c = 0; c < bad.size(); ++c) {
            if (!splittable(c)) continue;
            ++mSplit;
            if (mClusters[c].level > 0) {
                for (const std::uint32_t child : mClusters[c].children)
                    for (const std::uint32_t t : mClusters[child].tets) mCurrent[t] = child;
                continue;
            }
            const std::vector<std::uint32_t> tets = mClusters[c].tets;
            for (const std::uint32_t t : tets) makeTetCluster(t);
        }
        collectEdges(from);
        placeAll(from);
        return true;
    }

    /// Tet @p t its own cluster (its edges and vertex are left to collectEdges and placeAll).
    void makeTetCluster(std::uint32_t t) {
        Cluster tc;
        tc.level = -1;
        for (int a = 0; a < 3; ++a) tc.cell[a] = mGrid.cubes[cubeOf(t)][std::size_t(a)];
        tc.tets.push_back(t);
        mCurrent[t] = std::uint32_t(mClusters.size());
        mClusters.push_back(std::move(tc));
    }

    /// Every crossed tet its own vertex: the proven 2-manifold.
    void splitAll() {
        const std::size_t from = mClusters.size();
        for (std::uint32_t t = 0; t < mCurrent.size(); ++t)
            if (mCurrent[t] != kNone) makeTetCluster(t);
        collectEdges(from);
        placeAll(from);
        mFullySplit = true;
    }

    TriangleMesh output(const std::vector<std::array<std::uint32_t, 3>>& tris,
                        ContourReport& report) const {
        TriangleMesh mesh;
        std::vector<std::uint32_t> index(mClusters.size(), kNone);
        mesh.triangles.reserve(tris.size());
        for (const auto& t : tris) {
            std::array<std::uint32_t, 3> out;
            for (int k = 0; k < 3; ++k) {
                std::uint32_t& i = index[t[std::size_t(k)]];
                if (i == kNone) {
                    i = std::uint32_t(mesh.points.size());
                    const Cluster& c = mClusters[t[std::size_t(k)]];
                    mesh.points.push_back(c.vertex);
                    if (c.onJump)
                        ++report.jumpVertices;
                    else
                        report.maxResidual = std::max(report.maxResidual, c.residual);
                }
                out[std::size_t(k)] = i;
            }
            mesh.triangles.push_back(out);
        }
        report.splitClusters = mSplit;
        return mesh;
    }

    const IsoGrid& mGrid;
    const std::vector<Crossing> mXs;
    const double mBound, mNewtonTolerance, mMergeTolerance;
    std::vector<Cluster> mClusters;
    std::vector<std::uint32_t> mCurrent; ///< each tet's cluster (kNone: not crossed)
    tbb::enumerable_thread_specific<LeafQuery> mQueries;
    std::uint64_t mSplit = 0;
    bool mFullySplit = false;
};

} // namespace

TriangleMesh contourAdf(const Adf& adf, const ContourOptions& options, ContourReport* report) {
    const auto start = std::chrono::steady_clock::now();
    const bool simplify = !std::isnan(options.tolerance);
    const double adaptivity = options.adaptivity.value_or(simplify ? 1.0 : 0.0);
    if (!(adaptivity >= 0.0 && adaptivity <= 1.0))
        throw InputError("contourAdf: the adaptivity must be in [0, 1], got " +
                         detail::numberText(adaptivity));
    const double iso = std::isnan(options.isovalue) ? adf.options.isovalue : options.isovalue;
    if (!std::isfinite(iso)) throw InputError("contourAdf: the isovalue must be finite");
    if (simplify) detail::checkTolerance(adf, options.tolerance, "contourAdf");
    ContourReport r;
    r.isovalue = iso;
    r.latticeLevel = std::clamp(adf.depth, 2, kMaxLatticeLevel);
    const IsoGrid grid = detail::sampleIsoGrid(adf, iso, r.latticeLevel);
    r.spacing = grid.spacing;
    r.tolerance = adf.bound.absolute + kToleranceSpacings * grid.spacing;
    r.crossedCubes = grid.cubes.size();
    std::vector<Crossing> crossings = detail::findCrossings(adf, grid);
    r.crossedEdges = crossings.size();
    Contourer contourer(adf, grid, std::move(crossings), adaptivity * adf.bound.absolute);
    TriangleMesh mesh = contourer.run(r);
    r.contouredTriangles = mesh.triangles.size();
    if (simplify) {
        SimplifyOptions so;
        so.isovalue = iso;
        so.tolerance = options.tolerance;
        so.sampleSpacing = grid.spacing;
        SimplifyReport sr;
        mesh = simplifyOnAdf(mesh, adf, so, &sr);
        r.simplified = true;
        r.collapses = sr.collapses;
        r.maxSampleResidual = sr.maxSampleResidual;
        // Moved vertices are within tolerance - bound of the isovalue, not within the bound.
        r.tolerance = std::max(r.tolerance, options.tolerance - adf.bound.absolute);
        r.maxResidual = 0;
        LeafQuery q(adf);
        std::uint64_t jumps = 0;
        for (const Vec3& v : mesh.points) {
            const double residual = std::abs(q.distance(v) - iso);
            if (residual > r.tolerance)
                ++jumps;
            else
                r.maxResidual = std::max(r.maxResidual, residual);
        }
        r.jumpVertices = jumps;
    }
    r.vertices = mesh.points.size();
    r.triangles = mesh.triangles.size();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (report) *report = r;
    return mesh;
}

} // namespace adf
