// What a simulation code checks of a tet mesh (volumes, dihedral angles, radius-edge ratios) and
// of a surface (closed, 2-manifold, consistently oriented), and the boundary of a tet mesh.

#include "dihedral.h"

#include <adf/tetgen/tetmesh.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace adf::tet {

std::string SurfaceTopology::problem() const {
    const auto say = [](std::uint64_t n, const char* what) {
        return std::to_string(n) + " " + what;
    };
    if (boundaryEdges) return say(boundaryEdges, "boundary edges (not closed)");
    if (nonManifoldEdges) return say(nonManifoldEdges, "edges of three triangles or more");
    if (misorientedEdges)
        return say(misorientedEdges, "edges whose triangles disagree on orientation");
    if (nonManifoldVertices) return say(nonManifoldVertices, "vertices where several fans meet");
    if (degenerateTriangles) return say(degenerateTriangles, "triangles with a repeated vertex");
    return "";
}

SurfaceTopology surfaceTopology(const SurfaceMesh& mesh) {
    SurfaceTopology topo;
    struct Half {
        std::uint32_t lo, hi;
        bool forward;
    };
    std::vector<Half> halves;
    halves.reserve(3 * mesh.triangles.size());
    std::vector<std::uint32_t> degree(mesh.points.size(), 0);
    for (const auto& t : mesh.triangles) {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
            ++topo.degenerateTriangles;
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t u = t[k], w = t[(k + 1) % 3];
            halves.push_back({std::min(u, w), std::max(u, w), u < w});
            ++degree[u];
        }
    }
    std::sort(halves.begin(), halves.end(), [](const Half& x, const Half& y) {
        return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
    });
    for (std::size_t i = 0; i < halves.size();) {
        std::size_t j = i;
        while (j < halves.size() && halves[j].lo == halves[i].lo && halves[j].hi == halves[i].hi)
            ++j;
        const std::size_t n = j - i;
        if (n == 1) ++topo.boundaryEdges;
        if (n > 2) ++topo.nonManifoldEdges;
        if (n == 2 && halves[i].forward == halves[i + 1].forward) ++topo.misorientedEdges;
        i = j;
    }
    for (std::uint32_t d : degree)
        if (d == 0) ++topo.unusedPoints;
    if (!topo.isClosedManifold()) return topo; // the fan test below assumes manifold edges

    // One fan per vertex: walk the triangles around v through their edges v-w; a closed
    // manifold vertex reaches all of its triangles in one walk.
    std::vector<std::uint32_t> start(mesh.points.size() + 1, 0);
    for (const auto& t : mesh.triangles)
        for (std::uint32_t v : t) ++start[v + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<std::uint32_t> faces(start.back());
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
        for (std::uint32_t v : mesh.triangles[f]) faces[fill[v]++] = f;
    for (std::uint32_t v = 0; v < mesh.points.size(); ++v) {
        const std::uint32_t n = start[v + 1] - start[v];
        if (n == 0) continue;
        // next vertex after v in face f, and the one before it
        const auto after = [&](std::uint32_t f) {
            const auto& t = mesh.triangles[f];
            for (int k = 0; k < 3; ++k)
                if (t[k] == v) return t[(k + 1) % 3];
            return v;
        };
        const auto before = [&](std::uint32_t f) {
            const auto& t = mesh.triangles[f];
            for (int k = 0; k < 3; ++k)
                if (t[k] == v) return t[(k + 2) % 3];
            return v;
        };
        std::uint32_t f = faces[start[v]], steps = 0;
        do {
            const std::uint32_t w = after(f); // the next face around v runs w -> v... before = w
            std::uint32_t next = f;
            for (std::uint32_t i = start[v]; i < start[v + 1]; ++i)
                if (before(faces[i]) == w) next = faces[i];
            f = next;
            ++steps;
        } while (f != faces[start[v]] && steps <= n);
        if (steps != n) ++topo.nonManifoldVertices;
    }
    return topo;
}

TetQuality measureQuality(const TetMesh& mesh) {
    TetQuality q;
    q.tets = mesh.tets.size();
    q.points = mesh.points.size();
    q.minVolume = std::numeric_limits<double>::infinity();
    q.minDihedral = 180.0;
    q.maxDihedral = 0.0;
    for (const auto& t : mesh.tets) {
        const std::array<Vec3, 4> p = {mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]],
                                       mesh.points[t[3]]};
        const Vec3 b = p[1] - p[0], c = p[2] - p[0], d = p[3] - p[0];
        const double det = glm::dot(b, glm::cross(c, d));
        const double volume = det / 6.0;
        q.volume += volume;
        q.minVolume = std::min(q.minVolume, volume);
        for (const double angle : dihedralAngles(p)) {
            q.minDihedral = std::min(q.minDihedral, angle);
            q.maxDihedral = std::max(q.maxDihedral, angle);
            ++q.dihedralHistogram[std::min<std::size_t>(17,
                                                        std::size_t(std::max(0.0, angle) / 10))];
        }
        double shortest = std::numeric_limits<double>::infinity();
        for (const auto& e : kTetEdges)
            shortest = std::min(shortest, glm::length(p[e[0]] - p[e[1]]));
        // Circumcentre relative to p0: (|b|^2 c x d + |c|^2 d x b + |d|^2 b x c) / (2 det).
        const Vec3 centre = (glm::dot(b, b) * glm::cross(c, d) + glm::dot(c, c) * glm::cross(d, b) +
                             glm::dot(d, d) * glm::cross(b, c)) /
                            (2.0 * det);
        const double ratio = det != 0.0 && shortest > 0.0 ? glm::length(centre) / shortest
                                                          : std::numeric_limits<double>::infinity();
        q.maxRadiusEdge = std::max(q.maxRadiusEdge, ratio);
    }
    if (mesh.tets.empty()) q.minVolume = 0.0, q.minDihedral = 0.0;
    q.boundaryTriangles = boundarySurface(mesh).triangles.size();
    return q;
}

SurfaceMesh boundarySurface(const TetMesh& mesh) {
    // The outward faces of a positively oriented tet (a, b, c, d).
    static const int kFaces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    struct Face {
        std::array<std::uint32_t, 3> key; ///< sorted corners
        std::array<std::uint32_t, 3> face;
    };
    std::vector<Face> all;
    all.reserve(4 * mesh.tets.size());
    for (const auto& t : mesh.tets)
        for (const auto& f : kFaces) {
            Face x{{t[f[0]], t[f[1]], t[f[2]]}, {t[f[0]], t[f[1]], t[f[2]]}};
            std::sort(x.key.begin(), x.key.end());
            all.push_back(x);
        }
    std::sort(all.begin(), all.end(), [](const Face& x, const Face& y) { return x.key < y.key; });
    SurfaceMesh s;
    s.points = mesh.points;
    for (std::size_t i = 0; i < all.size();) {
        std::size_t j = i + 1;
        while (j < all.size() && all[j].key == all[i].key) ++j;
        if (j - i == 1) s.triangles.push_back(all[i].face);
        i = j;
    }
    return s;
}

double enclosedVolume(const SurfaceMesh& mesh) {
    if (mesh.points.empty()) return 0.0;
    const Vec3 o = mesh.points[0]; // any origin; a near one keeps the products small
    double v = 0.0;
    for (const auto& t : mesh.triangles)
        v += glm::dot(mesh.points[t[0]] - o,
                      glm::cross(mesh.points[t[1]] - o, mesh.points[t[2]] - o));
    return v / 6.0;
}

} // namespace adf::tet
