#pragma once

/// @file triangle_grid.h
/// @brief Which triangles of a changing surface lie near a box (a uniform grid of cubic cells
/// hashed by their integer coordinates), and two tests of whether two triangles cross, which
/// differ in what counts at the corners they share. The simplifier (simplify.cpp) and the tet
/// mesher's remesher keep their surfaces free of self-intersections with them: an operation's new
/// triangles are tested against the triangles near them before it is made.

#include <adf/core/types.h>

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace adf {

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

/// @brief Whether segment [p, q] passes through the inside of triangle (a, b, c) (Moller &
/// Trumbore 1997), strictly: parameters within 1e-9 of the segment's ends or the triangle's
/// edges, and a segment in the triangle's plane, do not count.
[[nodiscard]] bool segmentCrossesTriangle(const Vec3& p, const Vec3& q, const Vec3& a,
                                          const Vec3& b, const Vec3& c);

/// @brief True if an edge of one triangle that ends at no corner of the other (by id) crosses the
/// other (segmentCrossesTriangle): an edge from a shared corner is never tested, so two triangles
/// that share an edge are never reported, nor coplanar overlaps. The simplifier's test.
[[nodiscard]] bool freeEdgeCrosses(const PlacedTriangle& a, const PlacedTriangle& b);

/// @brief True if the triangles meet anywhere but at the corners they share (by id), closed:
/// touching at an edge or a corner counts. Two triangles sharing an edge are never reported: they
/// can meet beyond it only by lying in one plane, folded onto each other, which the remesher's
/// outward test excludes. Coplanar triangles without a shared edge are not reported either. The
/// tet mesher's test.
[[nodiscard]] bool trianglesCross(const PlacedTriangle& a, const PlacedTriangle& b);

/// @brief Face ids in cubic cells of one size, each face in every cell its box overlaps. A face
/// that changed is inserted again as it is now, and one that is gone removed; near() returns each
/// face whose current box overlaps a box once, and drops the entries of the cells it reads that
/// no longer apply (a face gone, or moved off the cell), so cells stay as full as the surface is.
class TriangleGrid {
public:
    explicit TriangleGrid(double cellSize) { reset(cellSize); }

    /// Empties the grid and sets its cell size (0: none yet; insert nothing before one is set).
    void reset(double cellSize);
    [[nodiscard]] double cellSize() const { return mCell; }
    /// Puts @p face into the cells @p box overlaps, as its current box.
    void insert(std::uint32_t face, const Box& box);
    /// Forgets @p face.
    void remove(std::uint32_t face);
    /// Replaces @p faces by the faces whose current box overlaps @p box, each once.
    void near(const Box& box, std::vector<std::uint32_t>& faces);

private:
    struct Range {
        std::int64_t lo[3], hi[3];
    };
    [[nodiscard]] Range cells(const Box& box) const;

    double mCell = 0.0;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> mCells;
    std::vector<Box> mBox;            ///< per face: its box when last inserted
    std::vector<Range> mRange;        ///< per face: the cells of that box
    std::vector<std::uint8_t> mLive;  ///< per face: inserted and not removed since
    std::vector<std::uint32_t> mSeen; ///< per face: the query that last returned it
    std::uint32_t mQuery = 0;
};

} // namespace adf
