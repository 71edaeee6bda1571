#pragma once

/// @file triangle_grid.h
/// @brief A uniform grid of the triangles of a changing mesh, for finding the triangles near a
/// box, and the crossing test simplify.cpp refuses collapses by.

#include <adf/core/types.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace adf::detail {

/// @brief Whether segment [p, q] crosses triangle (a, b, c) inside both (Moller & Trumbore 1997;
/// strict: a touch at an end or along an edge does not count, nor does a coplanar overlap).
inline bool segmentCrossesTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                                   const Vec3& c) {
    const Vec3 dir = q - p, e1 = b - a, e2 = c - a, h = glm::cross(dir, e2);
    const double det = glm::dot(e1, h);
    if (std::abs(det) < 1e-300) return false;
    const Vec3 s = p - a, qv = glm::cross(s, e1);
    const double u = glm::dot(s, h) / det, v = glm::dot(dir, qv) / det, t = glm::dot(e2, qv) / det;
    constexpr double eps = 1e-9;
    return u > eps && v > eps && u + v < 1 - eps && t > eps && t < 1 - eps;
}

/// @brief Whether triangles @p x and @p y (points and vertex ids) cross away from the vertices
/// they share: an edge of one that does not end at a shared vertex crosses the other.
inline bool trianglesCross(const Vec3 (&x)[3], const std::uint32_t (&xi)[3], const Vec3 (&y)[3],
                           const std::uint32_t (&yi)[3]) {
    const auto edgesCross = [](const Vec3(&a)[3], const std::uint32_t(&ai)[3], const Vec3(&b)[3],
                               const std::uint32_t(&bi)[3]) {
        const auto inB = [&](std::uint32_t v) { return v == bi[0] || v == bi[1] || v == bi[2]; };
        for (int k = 0; k < 3; ++k) {
            const int l = (k + 1) % 3;
            if (inB(ai[k]) || inB(ai[l])) continue;
            if (segmentCrossesTriangle(a[k], a[l], b[0], b[1], b[2])) return true;
        }
        return false;
    };
    return edgesCross(x, xi, y, yi) || edgesCross(y, yi, x, xi);
}

/// @brief Triangle ids by the grid cells their bounding boxes overlap. Entries are never removed:
/// a triangle that moved is inserted again and the caller skips those that no longer apply.
class TriangleGrid {
public:
    explicit TriangleGrid(double cellSide) : mInverse(1.0 / cellSide) {}

    void insert(std::uint32_t id, const Vec3& lo, const Vec3& hi) {
        forEachCell(lo, hi, [&](std::uint64_t key) { mCells[key].push_back(id); });
    }
    /// Calls @p visit(id) for every id inserted in a cell that the box [lo, hi] overlaps (an id
    /// may come more than once).
    template <class F> void forEachNear(const Vec3& lo, const Vec3& hi, F&& visit) const {
        forEachCell(lo, hi, [&](std::uint64_t key) {
            const auto it = mCells.find(key);
            if (it != mCells.end())
                for (const std::uint32_t id : it->second) visit(id);
        });
    }

private:
    template <class F> void forEachCell(const Vec3& lo, const Vec3& hi, F&& f) const {
        std::int64_t a[3], b[3];
        for (int k = 0; k < 3; ++k) {
            a[k] = std::int64_t(std::floor(lo[k] * mInverse));
            b[k] = std::int64_t(std::floor(hi[k] * mInverse));
        }
        for (std::int64_t z = a[2]; z <= b[2]; ++z)
            for (std::int64_t y = a[1]; y <= b[1]; ++y)
                for (std::int64_t x = a[0]; x <= b[0]; ++x)
                    f((std::uint64_t(z & 0x1fffff) << 42) | (std::uint64_t(y & 0x1fffff) << 21) |
                      std::uint64_t(x & 0x1fffff));
    }

    double mInverse;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> mCells;
};

} // namespace adf::detail
