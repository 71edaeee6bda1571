#pragma once

/// @file dihedral.h
/// @brief Internal to adf::tetgen: the six dihedral angles of a tetrahedron, shared by the
/// quality measures (quality.cpp) and the boundary sliver peeling (boundary_slivers.cpp).

#include <adf/core/types.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace adf::tet {

/// The edges of a tet as (end, end, opposite, opposite) corner indices.
inline constexpr int kTetEdges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                        {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};

/// The dihedral angle at each edge of kTetEdges of the tet with corners @p p, degrees (0 at an
/// edge whose faces are degenerate).
inline std::array<double, 6> dihedralAngles(const std::array<Vec3, 4>& p) {
    // Face normals pointing away from the opposite vertex.
    Vec3 n[4];
    for (int v = 0; v < 4; ++v) {
        const Vec3& x = p[(v + 1) % 4];
        const Vec3& y = p[(v + 2) % 4];
        const Vec3& z = p[(v + 3) % 4];
        n[v] = glm::cross(y - x, z - x);
        if (glm::dot(n[v], p[v] - x) > 0) n[v] = -n[v];
    }
    std::array<double, 6> angle{};
    for (int e = 0; e < 6; ++e) {
        // The dihedral angle at edge (e0, e1) is between the faces opposite e2 and e3.
        const Vec3& a = n[kTetEdges[e][2]];
        const Vec3& b = n[kTetEdges[e][3]];
        const double ln = glm::length(a) * glm::length(b);
        const double cosine = ln > 0 ? std::clamp(glm::dot(a, b) / ln, -1.0, 1.0) : 1.0;
        angle[e] = 180.0 - std::acos(cosine) * (180.0 / 3.14159265358979323846);
    }
    return angle;
}

} // namespace adf::tet
