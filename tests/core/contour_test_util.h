#pragma once

// What every contourAdf() mesh must be, checked the same way for analytic and real shapes: a
// closed, oriented 2-manifold without degenerate triangles whose every vertex lies on the ADF's
// iso-surface (by the ADF's own queries), and the count of its sharp edges.

#include <adf/adf.h>
#include <adf/mesh/contour.h>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <map>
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

/// Edges whose two triangles' normals differ by more than some angle: how many, how long.
struct SharpEdges {
    std::size_t count = 0;
    double length = 0.0;
};
inline SharpEdges sharpEdges(const TriangleMesh& mesh, double degrees) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<Vec3>> normals;
    for (const auto& t : mesh.triangles) {
        const Vec3 n = glm::normalize(glm::cross(mesh.points[t[1]] - mesh.points[t[0]],
                                                 mesh.points[t[2]] - mesh.points[t[0]]));
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
            normals[{std::min(a, b), std::max(a, b)}].push_back(n);
        }
    }
    const double limit = std::cos(degrees * M_PI / 180.0);
    SharpEdges sharp;
    for (const auto& [e, n] : normals)
        if (n.size() == 2 && glm::dot(n[0], n[1]) < limit) {
            ++sharp.count;
            sharp.length += glm::length(mesh.points[e.first] - mesh.points[e.second]);
        }
    return sharp;
}

} // namespace adf::test
