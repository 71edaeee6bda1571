#pragma once

/// @file leaf_query.h
/// @brief Query::distance and Query::gradient, bit for bit, for points that come in runs inside
/// one leaf (a lattice cube's crossings, a triangle's samples, a vertex's Newton steps): the leaf
/// of the last point is held with its 8 corner values, and a point whose fixed-point position lies
/// in it is evaluated from them without a search.

#include <adf/detail/trilinear.h>
#include <adf/pack/packed_adf.h>
#include <adf/query/query.h>

#include <cstdint>

namespace adf::detail {

/// @brief The reconstruction of one leaf at a time. The same arithmetic as Query::distance (the
/// fixed point of the unit position decides the leaf, cellFraction the position in it, trilinear
/// the value), so every value is the one Query returns. Not thread-safe: one per thread.
class LeafQuery {
public:
    explicit LeafQuery(const Adf& adf) : mAdf(&adf), mQuery(adf) {}

    /// Holds @p leaf, a leaf of Adf::decodeCells(), without a search.
    void hold(const PackedCell& leaf) {
        float c[8];
        for (int k = 0; k < 8; ++k) c[k] = mAdf->voxels[mAdf->cornerTexel(leaf, k)];
        set(leaf.level, leaf.coord, c);
    }
    /// Whether the held leaf contains fixed point @p f (detail::toFixed of a unit position).
    [[nodiscard]] bool holds(const std::uint32_t f[3]) const {
        return mLevel >= 0 && (f[0] >> mShift) == mCoord[0] && (f[1] >> mShift) == mCoord[1] &&
               (f[2] >> mShift) == mCoord[2];
    }
    /// Query::distance(@p p).
    [[nodiscard]] double distance(const Vec3& p) {
        const Vec3 u = mAdf->frame.toUnit(p);
        locate(u);
        return trilinear(mCorner, fraction(u));
    }
    /// Query::gradient(@p p).
    [[nodiscard]] Vec3 gradient(const Vec3& p) {
        const Vec3 u = mAdf->frame.toUnit(p);
        locate(u);
        return trilinearGradient(mCorner, fraction(u)) / mAdf->frame.cellSize(mLevel);
    }
    /// The held leaf's value at unit position @p u, which it must contain (holds()).
    [[nodiscard]] double valueInHeld(const Vec3& u) const {
        return trilinear(mCorner, fraction(u));
    }
    /// The held leaf's corner values, world units (index dx | dy << 1 | dz << 2).
    [[nodiscard]] const double* corners() const { return mCorner; }

private:
    void set(int level, const std::uint32_t coord[3], const float c[8]) {
        mLevel = level;
        mShift = kFixedBits - level;
        for (int a = 0; a < 3; ++a) mCoord[a] = coord[a];
        for (int k = 0; k < 8; ++k) mCorner[k] = double(c[k]);
    }
    void locate(const Vec3& u) {
        const std::uint32_t f[3] = {toFixed(u.x), toFixed(u.y), toFixed(u.z)};
        if (holds(f)) return;
        const Query::Cell cell = mQuery.find(f);
        float c[8];
        mQuery.corners(cell, c);
        set(cell.level, cell.coord, c);
    }
    [[nodiscard]] Vec3 fraction(const Vec3& u) const {
        return Vec3(cellFraction(u.x, mLevel, mCoord[0]), cellFraction(u.y, mLevel, mCoord[1]),
                    cellFraction(u.z, mLevel, mCoord[2]));
    }

    const Adf* mAdf;
    Query mQuery;
    int mLevel = -1; ///< -1: none held
    int mShift = 0;  ///< kFixedBits - mLevel
    std::uint32_t mCoord[3] = {0, 0, 0};
    double mCorner[8] = {};
};

} // namespace adf::detail
