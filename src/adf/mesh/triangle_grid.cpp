// Triangle-triangle crossing by segment-triangle tests, and the uniform grid of faces.
//
// Two triangles that are not coplanar and share no corner cross iff an edge of one passes through
// the other: their intersection is a segment whose ends lie on edges of one or the other. If they
// share one corner v, their planes meet in a line through v and the intersection is a segment from
// v, whose other end lies on the edge of one triangle opposite v; so only the two opposite edges
// need testing (trianglesCross). A segment pq passes through triangle abc iff p and q lie on
// opposite sides of its plane (or one on it) and the point where it meets the plane lies inside
// the triangle. Deciding by the signs of the tetrahedra (p, q, edge) instead refused operations on
// fandisk's flat faces that this test accepts (crack-free at 192 voxels the tet mesher's tets then
// went down to 0.7 degrees). freeEdgeCrosses, the simplifier's, tests every edge that ends at no
// shared corner with Moller & Trumbore's strict test instead, so that a touch along a shared
// corner's fan never refuses a collapse.

#include <adf/mesh/triangle_grid.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace adf {

namespace {

double orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    return glm::dot(glm::cross(b - a, c - a), d - a);
}

bool segmentThroughTriangle(const Vec3& p, const Vec3& q, const std::array<Vec3, 3>& t) {
    const double sp = orient(t[0], t[1], t[2], p), sq = orient(t[0], t[1], t[2], q);
    if ((sp > 0.0 && sq > 0.0) || (sp < 0.0 && sq < 0.0) || sp == sq) return false;
    const Vec3 x = p + sp / (sp - sq) * (q - p); // where pq meets the plane
    const Vec3 n = glm::cross(t[1] - t[0], t[2] - t[0]);
    for (int k = 0; k < 3; ++k)
        if (glm::dot(glm::cross(t[(k + 1) % 3] - t[k], x - t[k]), n) < 0.0) return false;
    return true;
}

/// The edges of @p a that end at no corner of @p b, tested against @p b.
bool freeEdgeOfCrosses(const PlacedTriangle& a, const PlacedTriangle& b) {
    const auto inB = [&](std::uint32_t v) { return v == b.id[0] || v == b.id[1] || v == b.id[2]; };
    for (int k = 0; k < 3; ++k) {
        const int l = (k + 1) % 3;
        if (inB(a.id[k]) || inB(a.id[l])) continue;
        if (segmentCrossesTriangle(a.p[k], a.p[l], b.p[0], b.p[1], b.p[2])) return true;
    }
    return false;
}

} // namespace

Box PlacedTriangle::box() const {
    return {glm::min(p[0], glm::min(p[1], p[2])), glm::max(p[0], glm::max(p[1], p[2]))};
}

bool segmentCrossesTriangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                            const Vec3& c) {
    const Vec3 dir = q - p, e1 = b - a, e2 = c - a, h = glm::cross(dir, e2);
    const double det = glm::dot(e1, h);
    if (std::abs(det) < 1e-300) return false;
    const Vec3 s = p - a, qv = glm::cross(s, e1);
    const double u = glm::dot(s, h) / det, v = glm::dot(dir, qv) / det, t = glm::dot(e2, qv) / det;
    constexpr double eps = 1e-9;
    return u > eps && v > eps && u + v < 1 - eps && t > eps && t < 1 - eps;
}

bool freeEdgeCrosses(const PlacedTriangle& a, const PlacedTriangle& b) {
    return freeEdgeOfCrosses(a, b) || freeEdgeOfCrosses(b, a);
}

bool trianglesCross(const PlacedTriangle& a, const PlacedTriangle& b) {
    int shared = 0, ia = -1, ib = -1;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (a.id[i] == b.id[j]) ++shared, ia = i, ib = j;
    if (shared >= 2) return false;
    if (shared == 1) // the edges opposite the shared corner
        return segmentThroughTriangle(a.p[(ia + 1) % 3], a.p[(ia + 2) % 3], b.p) ||
               segmentThroughTriangle(b.p[(ib + 1) % 3], b.p[(ib + 2) % 3], a.p);
    for (int i = 0; i < 3; ++i)
        if (segmentThroughTriangle(a.p[i], a.p[(i + 1) % 3], b.p) ||
            segmentThroughTriangle(b.p[i], b.p[(i + 1) % 3], a.p))
            return true;
    return false;
}

namespace {

/// 21 bits per axis: cells up to 2^20 apart.
std::uint64_t cellKey(std::int64_t i, std::int64_t j, std::int64_t k) {
    return (std::uint64_t(i & 0x1fffff) << 42) | (std::uint64_t(j & 0x1fffff) << 21) |
           std::uint64_t(k & 0x1fffff);
}

} // namespace

void TriangleGrid::reset(double cellSize) {
    mCells.clear();
    std::fill(mLive.begin(), mLive.end(), 0);
    mCell = cellSize;
}

TriangleGrid::Range TriangleGrid::cells(const Box& box) const {
    const auto cell = [&](double x) { return std::int64_t(std::floor(x / mCell)); };
    Range r;
    for (int a = 0; a < 3; ++a) r.lo[a] = cell(box.min[a]), r.hi[a] = cell(box.max[a]);
    return r;
}

void TriangleGrid::insert(std::uint32_t face, const Box& box) {
    if (face >= mBox.size()) {
        const std::size_t n = std::size_t(face) + 1 + face / 2;
        mBox.resize(n);
        mRange.resize(n);
        mLive.resize(n, 0);
    }
    mBox[face] = box;
    mLive[face] = 1;
    const Range r = mRange[face] = cells(box);
    for (std::int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
        for (std::int64_t j = r.lo[1]; j <= r.hi[1]; ++j)
            for (std::int64_t i = r.lo[0]; i <= r.hi[0]; ++i) {
                std::vector<std::uint32_t>& c = mCells[cellKey(i, j, k)];
                if (std::find(c.begin(), c.end(), face) == c.end()) c.push_back(face);
            }
}

void TriangleGrid::remove(std::uint32_t face) {
    if (face < mLive.size()) mLive[face] = 0;
}

void TriangleGrid::near(const Box& box, std::vector<std::uint32_t>& faces) {
    faces.clear();
    if (++mQuery == 0) { // wrapped: forget every earlier query
        std::fill(mSeen.begin(), mSeen.end(), 0);
        mQuery = 1;
    }
    if (mSeen.size() < mBox.size()) mSeen.resize(mBox.size(), 0);
    const Range r = cells(box);
    for (std::int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
        for (std::int64_t j = r.lo[1]; j <= r.hi[1]; ++j)
            for (std::int64_t i = r.lo[0]; i <= r.hi[0]; ++i) {
                const auto it = mCells.find(cellKey(i, j, k));
                if (it == mCells.end()) continue;
                std::vector<std::uint32_t>& c = it->second;
                // Keep the entries of faces still here; return those near the box once.
                std::size_t kept = 0;
                for (const std::uint32_t f : c) {
                    if (!mLive[f]) continue;
                    const Range& fr = mRange[f];
                    if (i < fr.lo[0] || i > fr.hi[0] || j < fr.lo[1] || j > fr.hi[1] ||
                        k < fr.lo[2] || k > fr.hi[2])
                        continue;
                    c[kept++] = f;
                    if (mSeen[f] == mQuery || !boxesOverlap(mBox[f], box)) continue;
                    mSeen[f] = mQuery;
                    faces.push_back(f);
                }
                c.resize(kept);
            }
}

} // namespace adf
