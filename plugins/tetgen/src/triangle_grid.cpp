// Triangle-triangle crossing by segment-triangle tests, and the uniform grid of faces.
//
// Two triangles that are not coplanar and share no corner cross iff an edge of one passes through
// the other: their intersection is a segment whose ends lie on edges of one or the other. If they
// share one corner v, their planes meet in a line through v and the intersection is a segment from
// v, whose other end lies on the edge of one triangle opposite v; so only the two opposite edges
// need testing. A segment pq passes through triangle abc iff p and q lie on opposite sides of its
// plane (or one on it) and the point where it meets the plane lies inside the triangle. Deciding
// by the signs of the tetrahedra (p, q, edge) instead refused operations on fandisk's flat faces
// that this test accepts (crack-free at 192 voxels its tets then went down to 0.7 degrees).

#include "triangle_grid.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace adf::tet {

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

} // namespace

Box PlacedTriangle::box() const {
    return {glm::min(p[0], glm::min(p[1], p[2])), glm::max(p[0], glm::max(p[1], p[2]))};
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

template <class F> void TriangleGrid::forEachCell(const Box& box, F&& f) {
    const auto cell = [&](double x) { return std::int64_t(std::floor(x / mCell)); };
    const std::int64_t x0 = cell(box.min.x), x1 = cell(box.max.x), y0 = cell(box.min.y),
                       y1 = cell(box.max.y), z0 = cell(box.min.z), z1 = cell(box.max.z);
    for (std::int64_t k = z0; k <= z1; ++k)
        for (std::int64_t j = y0; j <= y1; ++j)
            for (std::int64_t i = x0; i <= x1; ++i) // 21 bits per axis: cells up to 2^20 apart
                f((std::uint64_t(i & 0x1fffff) << 42) | (std::uint64_t(j & 0x1fffff) << 21) |
                  std::uint64_t(k & 0x1fffff));
}

void TriangleGrid::insert(std::uint32_t face, const Box& box) {
    forEachCell(box, [&](std::uint64_t key) {
        std::vector<std::uint32_t>& c = mCells[key];
        if (std::find(c.begin(), c.end(), face) == c.end()) c.push_back(face);
    });
}

void TriangleGrid::near(const Box& box, std::vector<std::uint32_t>& faces) {
    faces.clear();
    if (++mQuery == 0) { // wrapped: forget every earlier query
        std::fill(mSeen.begin(), mSeen.end(), 0);
        mQuery = 1;
    }
    forEachCell(box, [&](std::uint64_t key) {
        const auto it = mCells.find(key);
        if (it == mCells.end()) return;
        for (std::uint32_t f : it->second) {
            if (f >= mSeen.size()) mSeen.resize(std::size_t(f) + 1 + f / 2, 0);
            if (mSeen[f] == mQuery) continue;
            mSeen[f] = mQuery;
            faces.push_back(f);
        }
    });
}

} // namespace adf::tet
