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

/// The normals of the faces of the tet with corners @p p, each opposite its corner and pointing
/// away from it (not normalised).
inline std::array<Vec3, 4> faceNormals(const std::array<Vec3, 4>& p) {
    std::array<Vec3, 4> n;
    for (int v = 0; v < 4; ++v) {
        const Vec3& x = p[(v + 1) % 4];
        const Vec3& y = p[(v + 2) % 4];
        const Vec3& z = p[(v + 3) % 4];
        n[v] = glm::cross(y - x, z - x);
        if (glm::dot(n[v], p[v] - x) > 0) n[v] = -n[v];
    }
    return n;
}

/// The cosine between the normals of the faces that meet at edge @p e of kTetEdges: the dihedral
/// angle there is 180 degrees less its arc cosine (1 where a face is degenerate).
inline double normalCosine(const std::array<Vec3, 4>& n, int e) {
    const Vec3& a = n[kTetEdges[e][2]];
    const Vec3& b = n[kTetEdges[e][3]];
    const double ln = glm::length(a) * glm::length(b);
    return ln > 0 ? std::clamp(glm::dot(a, b) / ln, -1.0, 1.0) : 1.0;
}

/// The dihedral angle at each edge of kTetEdges of the tet with corners @p p, degrees (180 at an
/// edge with a degenerate face).
inline std::array<double, 6> dihedralAngles(const std::array<Vec3, 4>& p) {
    const std::array<Vec3, 4> n = faceNormals(p);
    std::array<double, 6> angle{};
    for (int e = 0; e < 6; ++e)
        angle[e] = 180.0 - std::acos(normalCosine(n, e)) * (180.0 / 3.14159265358979323846);
    return angle;
}

/// True if a dihedral angle of the tet with corners @p p is below @p degrees, without arc
/// cosines: 180 - acos(c) < degrees where c < cos(180 - degrees) = -cos(degrees).
inline bool hasDihedralBelow(const std::array<Vec3, 4>& p, double degrees) {
    const std::array<Vec3, 4> n = faceNormals(p);
    const double limit = -std::cos(degrees * (3.14159265358979323846 / 180.0));
    for (int e = 0; e < 6; ++e)
        if (normalCosine(n, e) < limit) return true;
    return false;
}

} // namespace adf::tet
