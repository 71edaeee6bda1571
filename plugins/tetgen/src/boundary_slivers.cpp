// Boundary sliver peeling. TetGen keeps the surface (-Y): it cannot split a tet whose four
// corners all lie on it, so where two adjacent surface triangles are nearly coplanar, or fold
// into a knife edge, the one tet over both can stay flat (armadillo's ears, thinner than a voxel:
// 0.02 degrees) whatever -q asks. Such a tet, below the asked angle and with two or three faces on
// the boundary, is removed and the boundary runs across it instead:
//   - two faces abc, abd (sharing the surface edge ab) become acd, bcd: an edge flip on the same
//     vertices, made only where cd is not a boundary edge already (the boundary stays a closed
//     2-manifold; ab is then in no tet),
//   - three faces around a corner v (then v has three boundary neighbours and this tet is its
//     only one) become the fourth face, and v goes.
// Every boundary vertex is still one of the surface's, on the iso-surface; the volume drops by
// the tet's own. A tet exposed by a removal is peeled in turn if it qualifies. Serial, in the
// order of (angle, index): the result does not depend on the number of threads.

#include "dihedral.h"

#include <adf/tetgen/tetmesh.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

namespace adf::tet {

namespace {

std::array<Vec3, 4> corners(const TetMesh& mesh, std::uint32_t t) {
    const auto& v = mesh.tets[t];
    return {mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]};
}

bool hasCorner(const std::array<std::uint32_t, 4>& t, std::uint32_t v) {
    return t[0] == v || t[1] == v || t[2] == v || t[3] == v;
}

/// The live tets around the corners of the candidate tets (each list in index order).
class Around {
public:
    Around(const TetMesh& mesh, const std::vector<std::uint32_t>& candidates)
        : mMesh(mesh), mSlot(mesh.points.size(), ~0u), mDead(mesh.tets.size(), 0) {
        for (std::uint32_t t : candidates)
            for (std::uint32_t v : mesh.tets[t])
                if (mSlot[v] == ~0u) mSlot[v] = std::uint32_t(mLists.size()), mLists.emplace_back();
        for (std::uint32_t t = 0; t < mesh.tets.size(); ++t)
            for (std::uint32_t v : mesh.tets[t])
                if (mSlot[v] != ~0u) mLists[mSlot[v]].push_back(t);
    }
    [[nodiscard]] bool dead(std::uint32_t t) const { return mDead[t] != 0; }
    void kill(std::uint32_t t) { mDead[t] = 1; }
    /// True if face (a, b, c) of live tet @p t is in no other live tet (@p a: a candidate's
    /// corner).
    [[nodiscard]] bool onBoundary(std::uint32_t t, std::uint32_t a, std::uint32_t b,
                                  std::uint32_t c) const {
        for (std::uint32_t u : mLists[mSlot[a]])
            if (u != t && !mDead[u] && hasCorner(mMesh.tets[u], b) && hasCorner(mMesh.tets[u], c))
                return false;
        return true;
    }
    /// True if the edge (c, d) lies on the boundary (@p c: a candidate's corner).
    [[nodiscard]] bool edgeOnBoundary(std::uint32_t c, std::uint32_t d) const {
        for (std::uint32_t u : mLists[mSlot[c]]) {
            if (mDead[u] || !hasCorner(mMesh.tets[u], d)) continue;
            for (std::uint32_t x : mMesh.tets[u])
                if (x != c && x != d && onBoundary(u, c, d, x)) return true;
        }
        return false;
    }
    /// How many live tets have corner @p v (a candidate's corner).
    [[nodiscard]] std::size_t liveTets(std::uint32_t v) const {
        const auto& l = mLists[mSlot[v]];
        return std::size_t(
            std::count_if(l.begin(), l.end(), [&](std::uint32_t u) { return !mDead[u]; }));
    }

private:
    const TetMesh& mMesh;
    std::vector<std::uint32_t> mSlot; ///< per point: its list, or ~0u
    std::vector<std::vector<std::uint32_t>> mLists;
    std::vector<char> mDead;
};

/// Removes the dead tets and the points left in none, keeping the order of the rest.
void compact(TetMesh& mesh, const Around& around) {
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<std::uint32_t> remap(mesh.points.size(), ~0u);
    for (std::uint32_t t = 0; t < mesh.tets.size(); ++t)
        if (!around.dead(t)) {
            tets.push_back(mesh.tets[t]);
            for (std::uint32_t v : mesh.tets[t]) remap[v] = 0;
        }
    std::vector<Vec3> points;
    for (std::size_t v = 0; v < mesh.points.size(); ++v)
        if (remap[v] == 0)
            remap[v] = std::uint32_t(points.size()), points.push_back(mesh.points[v]);
    for (auto& t : tets)
        for (std::uint32_t& v : t) v = remap[v];
    mesh.points = std::move(points);
    mesh.tets = std::move(tets);
}

} // namespace

PeeledSlivers peelBoundarySlivers(TetMesh& mesh, double minDihedral) {
    std::vector<char> below(mesh.tets.size());
    tbb::parallel_for(std::size_t(0), mesh.tets.size(), [&](std::size_t t) {
        below[t] = hasDihedralBelow(corners(mesh, std::uint32_t(t)), minDihedral);
    });
    std::vector<std::uint32_t> slivers;
    std::vector<double> worst;
    for (std::uint32_t t = 0; t < mesh.tets.size(); ++t)
        if (below[t]) {
            const auto angles = dihedralAngles(corners(mesh, t));
            slivers.push_back(t);
            worst.push_back(*std::min_element(angles.begin(), angles.end()));
        }
    PeeledSlivers peeled;
    if (slivers.empty()) return peeled;
    std::vector<std::size_t> order(slivers.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
        return worst[x] != worst[y] ? worst[x] < worst[y] : x < y;
    });
    for (std::size_t& i : order) i = slivers[i];
    slivers.assign(order.begin(), order.end());
    Around around(mesh, slivers);
    for (bool changed = true; changed;) {
        changed = false;
        for (std::uint32_t s : slivers) {
            if (around.dead(s)) continue;
            const auto& t = mesh.tets[s];
            int boundary[4], n = 0; // corners whose opposite face is on the boundary
            for (int k = 0; k < 4; ++k)
                if (around.onBoundary(s, t[(k + 1) % 4], t[(k + 2) % 4], t[(k + 3) % 4]))
                    boundary[n++] = k;
            if (n == 2) {
                // The faces opposite c and d share the edge ab; acd and bcd take their place.
                if (around.edgeOnBoundary(t[boundary[0]], t[boundary[1]])) continue;
            } else if (n == 3) {
                // The three faces meet at the corner whose opposite face is inside.
                const int v = 6 - boundary[0] - boundary[1] - boundary[2];
                if (around.liveTets(t[v]) != 1) continue;
                ++peeled.points;
            } else {
                continue;
            }
            const auto p = corners(mesh, s);
            peeled.volume += glm::dot(p[1] - p[0], glm::cross(p[2] - p[0], p[3] - p[0])) / 6.0;
            ++peeled.tets;
            around.kill(s);
            changed = true;
        }
    }
    if (peeled.tets > 0) compact(mesh, around);
    return peeled;
}

} // namespace adf::tet
