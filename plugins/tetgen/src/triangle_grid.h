#pragma once

/// @file triangle_grid.h
/// @brief Internal to adf::tetgen: which triangles of a surface lie near a box (a uniform grid of
/// cubic cells hashed by their integer coordinates), and whether two triangles cross. The
/// remesher keeps its surface free of self-intersections with these: every operation's new
/// triangles are tested against the triangles near them before the operation is made.

#include <adf/core/types.h>

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace adf::tet {

/// @brief A triangle as vertex ids (to tell shared corners) and positions.
struct PlacedTriangle {
    std::array<std::uint32_t, 3> id;
    std::array<Vec3, 3> p;
    [[nodiscard]] Box box() const;
};

[[nodiscard]] inline bool boxesOverlap(const Box& a, const Box& b) {
    return a.min.x <= b.max.x && b.min.x <= a.max.x && a.min.y <= b.max.y && b.min.y <= a.max.y &&
           a.min.z <= b.max.z && b.min.z <= a.max.z;
}

/// @brief True if the triangles meet anywhere but at the corners they share (by id). Two
/// triangles sharing an edge are never reported: they can meet beyond it only by lying in one
/// plane, folded onto each other, which the remesher's outward test excludes. Coplanar
/// triangles without a shared edge are not reported either.
[[nodiscard]] bool trianglesCross(const PlacedTriangle& a, const PlacedTriangle& b);

/// @brief Face ids in cubic cells of one size, each face in every cell its box overlaps. Entries
/// are not removed when a face changes (insert it again as it is now): a query returns a
/// superset of the faces near the box, each once, and the caller tests them as they are.
class TriangleGrid {
public:
    explicit TriangleGrid(double cellSize) { reset(cellSize); }

    /// Empties the grid and sets its cell size (0: none yet).
    void reset(double cellSize) {
        mCells.clear();
        mCell = cellSize;
    }
    [[nodiscard]] double cellSize() const { return mCell; }
    void insert(std::uint32_t face, const Box& box);
    /// Replaces @p faces by the faces in the cells that @p box overlaps, each once.
    void near(const Box& box, std::vector<std::uint32_t>& faces);

private:
    template <class F> void forEachCell(const Box& box, F&& f);

    double mCell = 0.0;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> mCells;
    std::vector<std::uint32_t> mSeen; ///< per face: the query that last returned it
    std::uint32_t mQuery = 0;
};

} // namespace adf::tet
