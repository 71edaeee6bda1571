#pragma once

// What every contourAdf() mesh must be, checked the same way for analytic and real shapes: a
// closed, oriented 2-manifold without degenerate triangles whose every vertex lies on the ADF's
// iso-surface (by the ADF's own queries), and the count of its sharp edges; for simplified meshes,
// the distance at the certified sample points and densely between them, and self-intersections.

#include <adf/adf.h>
#include <adf/mesh/contour.h>
#include <adf/mesh/triangle_grid.h>

#include <gtest/gtest.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <utility>
#include <vector>

namespace adf::test {

/// True if the reconstruction takes values on both sides of @p iso within @p radius of @p p
/// (along the 26 lattice directions): a point where it jumps across the isovalue.
inline bool bracketsIsovalue(Query& q, const Vec3& p, double iso, double radius) {
    bool below = q.distance(p) < iso, above = !below;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const double f = q.distance(p + radius * Vec3(dx, dy, dz));
                below |= f < iso;
                above |= f >= iso;
            }
    return below && above;
}

/// Asserts what contourAdf() promises of @p mesh, extracted from @p adf with @p report.
inline void expectContourHolds(const Adf& adf, const TriangleMesh& mesh,
                               const ContourReport& report) {
    const MeshTopology topo = meshTopology(mesh);
    EXPECT_TRUE(topo.isClosedManifold()) << topo.problem();
    EXPECT_EQ(topo.unusedPoints, 0u);
    EXPECT_EQ(report.vertices, mesh.points.size());
    EXPECT_EQ(report.triangles, mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
        const double area = glm::length(glm::cross(mesh.points[t[1]] - mesh.points[t[0]],
                                                   mesh.points[t[2]] - mesh.points[t[0]]));
        ASSERT_GT(area, 0.0) << "a degenerate triangle";
    }
    // Every vertex on the iso-surface within the stated tolerance, or on a jump of it.
    Query q(adf);
    std::uint64_t jumps = 0;
    for (const Vec3& v : mesh.points) {
        const double residual = std::abs(q.distance(v) - report.isovalue);
        if (residual <= report.tolerance) continue;
        ++jumps;
        ASSERT_TRUE(bracketsIsovalue(q, v, report.isovalue, 1e-3 * report.spacing))
            << "vertex (" << v.x << ", " << v.y << ", " << v.z << ") is " << residual
            << " off the iso-surface, above the tolerance " << report.tolerance;
    }
    EXPECT_EQ(jumps, report.jumpVertices);
    if (adf.options.crackFree) {
        EXPECT_EQ(jumps, 0u) << "a crack-free ADF has no jumps";
    }
    EXPECT_LE(report.maxResidual, report.tolerance);
    EXPECT_GT(enclosedVolume(mesh), 0.0) << "the mesh faces inward";
}

/// Each edge of two triangles with the angle between their normals, degrees.
inline std::vector<std::pair<std::array<Vec3, 2>, double>> bentEdges(const TriangleMesh& mesh) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<Vec3>> normals;
    for (const auto& t : mesh.triangles) {
        const Vec3 n = glm::normalize(glm::cross(mesh.points[t[1]] - mesh.points[t[0]],
                                                 mesh.points[t[2]] - mesh.points[t[0]]));
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
            normals[{std::min(a, b), std::max(a, b)}].push_back(n);
        }
    }
    std::vector<std::pair<std::array<Vec3, 2>, double>> out;
    for (const auto& [e, n] : normals)
        if (n.size() == 2)
            out.push_back({{mesh.points[e.first], mesh.points[e.second]},
                           std::acos(std::clamp(glm::dot(n[0], n[1]), -1.0, 1.0)) * 180.0 / M_PI});
    return out;
}

/// Edges whose two triangles' normals differ by more than some angle: how many, how long.
struct SharpEdges {
    std::size_t count = 0;
    double length = 0.0;
};
inline SharpEdges sharpEdges(const TriangleMesh& mesh, double degrees) {
    SharpEdges sharp;
    for (const auto& [e, angle] : bentEdges(mesh))
        if (angle > degrees) {
            ++sharp.count;
            sharp.length += glm::length(e[1] - e[0]);
        }
    return sharp;
}

/// The fraction of the length of @p source's creases (edges bent by more than @p degrees) that
/// @p mesh keeps: points along them, @p step apart, within @p radius of an edge of @p mesh bent
/// by at least @p kept times the crease's angle there.
inline double creaseKept(const TriangleMesh& source, const TriangleMesh& mesh, double degrees,
                         double kept, double radius, double step) {
    const auto meshEdges = bentEdges(mesh);
    double total = 0, found = 0;
    for (const auto& [e, angle] : bentEdges(source)) {
        if (angle <= degrees) continue;
        const double length = glm::length(e[1] - e[0]);
        const int n = std::max(1, int(std::ceil(length / step)));
        for (int i = 0; i < n; ++i) {
            const Vec3 p = e[0] + ((i + 0.5) / n) * (e[1] - e[0]);
            bool near = false;
            for (const auto& [m, bend] : meshEdges) {
                if (bend < kept * angle) continue;
                const Vec3 d = m[1] - m[0];
                const double t = std::clamp(glm::dot(p - m[0], d) / glm::dot(d, d), 0.0, 1.0);
                if (glm::length(m[0] + t * d - p) <= radius) {
                    near = true;
                    break;
                }
            }
            total += length / n;
            found += near ? length / n : 0.0;
        }
    }
    return total > 0 ? found / total : 0.0;
}

/// Largest |distance(p)| at the points simplifyOnAdf certifies on each triangle (its vertices,
/// its centroid and the barycentric lattice of ceil(longest side / spacing) divisions), and at
/// @p dense random points per triangle (seeded by @p seed) between them.
struct SurfaceDeviation {
    double atSamples = 0.0, dense = 0.0;
};
inline SurfaceDeviation surfaceDeviation(const TriangleMesh& mesh, double spacing,
                                         const std::function<double(const Vec3&)>& distance,
                                         unsigned seed, int dense = 64) {
    SurfaceDeviation d;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (const auto& t : mesh.triangles) {
        const Vec3 a = mesh.points[t[0]], b = mesh.points[t[1]], c = mesh.points[t[2]];
        const auto at = [&](double& worst, const Vec3& p) {
            worst = std::max(worst, std::abs(distance(p)));
        };
        at(d.atSamples, (a + b + c) / 3.0);
        const double longest =
            std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
        const int n = std::max(1, int(std::ceil(longest / spacing)));
        for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j)
                at(d.atSamples, a + (double(i) / n) * (b - a) + (double(j) / n) * (c - a));
        for (int k = 0; k < dense; ++k) {
            double u = unit(rng), v = unit(rng);
            if (u + v > 1) u = 1 - u, v = 1 - v;
            at(d.dense, a + u * (b - a) + v * (c - a));
        }
    }
    return d;
}

/// Pairs of triangles of @p mesh that cross each other away from the vertices they share (an edge
/// of one, not through a shared vertex, crossing the other), by brute force over bounding boxes
/// (the segment test is the simplifier's own; the search for pairs is independent of its grid).
inline std::uint64_t selfIntersections(const TriangleMesh& mesh) {
    const std::size_t n = mesh.triangles.size();
    std::vector<std::array<Vec3, 2>> box(n);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) {
        Vec3 lo(HUGE_VAL), hi(-HUGE_VAL);
        for (const std::uint32_t v : mesh.triangles[i])
            lo = glm::min(lo, mesh.points[v]), hi = glm::max(hi, mesh.points[v]);
        box[i] = {lo, hi};
        order[i] = i;
    }
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return box[a][0].x < box[b][0].x; });
    // Edges of triangle x that do not run through a vertex of y, tested against y.
    const auto crosses = [&](std::size_t x, std::size_t y) {
        const auto& tx = mesh.triangles[x];
        const auto& ty = mesh.triangles[y];
        const auto shared = [&](std::uint32_t v) { return v == ty[0] || v == ty[1] || v == ty[2]; };
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t p = tx[std::size_t(k)], q = tx[std::size_t((k + 1) % 3)];
            if (shared(p) || shared(q)) continue;
            if (segmentCrossesTriangle(mesh.points[p], mesh.points[q], mesh.points[ty[0]],
                                       mesh.points[ty[1]], mesh.points[ty[2]]))
                return true;
        }
        return false;
    };
    std::uint64_t count = 0;
    for (std::size_t oi = 0; oi < n; ++oi) {
        const std::size_t i = order[oi];
        for (std::size_t oj = oi + 1; oj < n && box[order[oj]][0].x <= box[i][1].x; ++oj) {
            const std::size_t j = order[oj];
            bool overlap = true;
            for (int a = 1; a < 3; ++a)
                overlap &= box[j][0][a] <= box[i][1][a] && box[i][0][a] <= box[j][1][a];
            if (overlap && (crosses(i, j) || crosses(j, i))) ++count;
        }
    }
    return count;
}

} // namespace adf::test
