// The sparse source field (source_field.h): a near grid, mid lattices and a far lattice read as one
// piecewise trilinear field on the voxel lattice, and the walk over the nodes that define it in a
// cube, which keeps the builder's check exact at a cost that follows the surface, not the cube.

#include "detail.h"

#include <adf/openvdb/source_field.h>

#include <openvdb/tools/Morphology.h>
#include <openvdb/tree/LeafManager.h>

#include <glm/common.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace adf::vdb {

namespace {

using detail::floorDiv;
using openvdb::Coord;

/// Trilinear interpolation of c[dx | dy << 1 | dz << 2] at fraction (fx, fy, fz).
double lerp3(const double c[8], double fx, double fy, double fz) {
    const double x00 = c[0] + (c[1] - c[0]) * fx, x10 = c[2] + (c[3] - c[2]) * fx;
    const double x01 = c[4] + (c[5] - c[4]) * fx, x11 = c[6] + (c[7] - c[6]) * fx;
    const double y0 = x00 + (x10 - x00) * fy, y1 = x01 + (x11 - x01) * fy;
    return y0 + (y1 - y0) * fz;
}

/// The corners of a cell that a trilinear interpolation at fraction (fx, fy, fz) gives weight:
/// corner n (dx | dy << 1 | dz << 2) has weight if n & reach == n.
int reachOf(double fx, double fy, double fz) {
    return int(fx != 0.0) | int(fy != 0.0) << 1 | int(fz != 0.0) << 2;
}

/// c[n] = read(n) for the corners with weight (reachOf), c[n & reach] for the others: lerp3 then
/// adds (c[hi] - c[lo]) * 0 to a finite c[lo], which gives c[lo] whatever c[hi] is (but for the
/// sign of a zero: -0 + -0 against -0 + +0), so the corners without weight are not read.
/// @return false as soon as read(n, c[n]) does
template <typename Read> bool readCorners(int reach, double c[8], Read&& read) {
    for (int n = 0; n < 8; ++n) {
        if ((n & reach) != n)
            c[n] = c[n & reach];
        else if (!read(n, c[n]))
            return false;
    }
    return true;
}

/// Reads one mid lattice through an accessor and keeps the corners of the last cell it read:
/// the voxel centres of one cell (64 in a cell of the finest lattice) all ask for the same
/// nodes, which are looked up once. The lattice must not change while a reader is in use.
class MidReader {
public:
    explicit MidReader(const MidLattice& mid) : mMid(&mid), mAcc(mid.grid->getConstAccessor()) {}

    /// M at voxel centre (i, j, k), if every node of it that interpolates the centre is present
    /// (rule 2).
    bool value(std::int64_t i, std::int64_t j, std::int64_t k, double& out) {
        const std::int64_t ms = mMid->spacing;
        const std::int64_t r[3] = {i - mMid->origin.x(), j - mMid->origin.y(),
                                   k - mMid->origin.z()};
        Coord a;
        double f[3];
        for (int d = 0; d < 3; ++d) {
            const std::int64_t q = floorDiv(r[d], ms);
            a[d] = int(q);
            f[d] = double(r[d] - q * ms) / double(ms);
        }
        // Only the nodes that interpolate v are read, and must be present (a node of zero weight
        // is the same node as its lower neighbour's on a mid lattice plane, as at a mid node).
        double c[8];
        if (!readCorners(reachOf(f[0], f[1], f[2]), c, [&](int n, double& value) {
                float v = 0.f;
                if (!corner(a, n, v)) return false;
                value = double(v);
                return true;
            }))
            return false;
        out = lerp3(c, f[0], f[1], f[2]);
        return true;
    }

    /// The values at the 8 corners of cell @p cell, if all are present.
    bool corners(const Coord& cell, double c[8]) {
        for (int n = 0; n < 8; ++n) {
            float v = 0.f;
            if (!corner(cell, n, v)) return false;
            c[n] = double(v);
        }
        return true;
    }

private:
    /// Corner @p n (dx | dy << 1 | dz << 2) of cell @p cell, if present.
    bool corner(const Coord& cell, int n, float& v) {
        if (cell != mCell) mCell = cell, mKnown = 0;
        const auto bit = std::uint8_t(1u << n);
        if (!(mKnown & bit)) {
            mKnown |= bit;
            if (mAcc.probeValue(cell.offsetBy(n & 1, (n >> 1) & 1, n >> 2), mValue[n]))
                mPresent |= bit;
            else
                mPresent &= std::uint8_t(~bit);
        }
        v = mValue[n];
        return (mPresent & bit) != 0;
    }

    const MidLattice* mMid;
    openvdb::FloatGrid::ConstAccessor mAcc;
    Coord mCell{std::numeric_limits<int>::max()};
    std::uint8_t mKnown = 0, mPresent = 0; ///< corners of mCell looked up; found present
    float mValue[8]{};
};

/// F at fine index position (x, y, z): trilinear in the far lattice @p far, in double.
double farValue(const FarLattice& far, double x, double y, double z) {
    const double s = double(far.spacing);
    const double u[3] = {(x - far.origin.x()) / s, (y - far.origin.y()) / s,
                         (z - far.origin.z()) / s};
    int c[3];
    double w[3];
    for (int a = 0; a < 3; ++a) {
        const int last = std::max(0, far.dim[a] - 2);
        c[a] = std::clamp(int(std::floor(u[a])), 0, last);
        w[a] = std::clamp(u[a] - c[a], 0.0, 1.0);
    }
    // A far node itself (most of what a complete ADF's cells away from the surface read) is one
    // look-up.
    double v[8];
    readCorners(reachOf(w[0], w[1], w[2]), v, [&](int n, double& value) {
        value = double(far.at(std::min(c[0] + (n & 1), far.dim.x() - 1),
                              std::min(c[1] + ((n >> 1) & 1), far.dim.y() - 1),
                              std::min(c[2] + (n >> 2), far.dim.z() - 1)));
        return true;
    });
    return lerp3(v, w[0], w[1], w[2]);
}

/// Whether node (@p x, @p y, @p z) of a cube of @p m^3 cells is a corner of a cell (cx, cy, cz)
/// of the cube for which @p pick(cx, cy, cz) holds.
template <class Pick> bool isCornerOf(int x, int y, int z, int m, const Pick& pick) {
    for (int c = 0; c < 8; ++c) {
        const int cx = x - (c & 1), cy = y - ((c >> 1) & 1), cz = z - (c >> 2);
        if (cx >= 0 && cy >= 0 && cz >= 0 && cx < m && cy < m && cz < m && pick(cx, cy, cz))
            return true;
    }
    return false;
}

/// Reads a SourceField; one per thread (it holds OpenVDB accessors).
class SourceSampler final : public FieldSampler {
public:
    explicit SourceSampler(const SourceField& field)
        : mField(field), mMids(field.mids()), mFar(field.far()),
          mNear(field.nearGrid().getConstAccessor()), mLattice(*field.lattice()) {
        mMidReaders.reserve(mMids.size());
        mMidNearAcc.reserve(mMids.size());
        for (std::size_t l = 0; l < mMids.size(); ++l) {
            mMidReaders.emplace_back(mMids[l]);
            mMidNearAcc.push_back(field.midNearMask(l).getConstAccessor());
        }
    }

    double node(std::int64_t i, std::int64_t j, std::int64_t k) override {
        // The builder reads many nodes more than once (a cell's early-rejection samples again
        // among its defining nodes, the faces its siblings share): a node's value is a function
        // of the node alone, so the last one read at each slot of a small table is kept.
        const auto h = std::uint64_t(i) * 0x9E3779B97F4A7C15ull ^
                       std::uint64_t(j) * 0xC2B2AE3D27D4EB4Full ^
                       std::uint64_t(k) * 0x165667B19E3779F9ull;
        NodeMemo& memo = mMemo[(h >> 40) & (kMemoSlots - 1)];
        if (memo.i == i && memo.j == j && memo.k == k) return memo.value;
        const double value = lookUpNode(i, j, k);
        memo = NodeMemo{i, j, k, value};
        return value;
    }

private:
    /// The value at node (i, j, k), read through the cascade (source_field.h).
    double lookUpNode(std::int64_t i, std::int64_t j, std::int64_t k) {
        // In a far cell with no near voxel and no mid node in its closed box (the one floorDiv
        // names holds the node, and every mid node that could interpolate it), the cascade below
        // would find no near voxel and no complete mid cell: the value is F, read at once.
        if (!mFar.empty()) {
            const std::int64_t s = mFar.spacing;
            if (!mField.isNearCell(int(floorDiv(i - mFar.origin.x(), s)),
                                   int(floorDiv(j - mFar.origin.y(), s)),
                                   int(floorDiv(k - mFar.origin.z(), s))))
                return farAt(double(i), double(j), double(k));
        }
        float v = 0.f;
        if (mNear.probeValue(Coord(int(i), int(j), int(k)), v) || mFar.empty()) return double(v);
        double m = 0.0;
        for (std::size_t l = 0; l < mMids.size(); ++l)
            if (midAt(l, i, j, k, m)) return m;
        return farAt(double(i), double(j), double(k));
    }

public:
    double distance(const Vec3& p) override {
        const Vec3 u = (p - mLattice.origin) / mLattice.spacing;
        const Vec3 base = glm::floor(u);
        const auto i = std::int64_t(base.x), j = std::int64_t(base.y), k = std::int64_t(base.z);
        if (!mFar.empty()) {
            // Shortcuts where the field is F or M itself (source_field.h); same values as below.
            const std::int64_t s = mFar.spacing;
            if (!mField.isNearCell(int(floorDiv(i - mFar.origin.x(), s)),
                                   int(floorDiv(j - mFar.origin.y(), s)),
                                   int(floorDiv(k - mFar.origin.z(), s))))
                return farAt(u.x, u.y, u.z);
        }
        double c[8];
        // In a cell of a mid lattice whose 8 corners are present and that holds no near voxel and
        // no finer mid node, the field is that lattice's M itself: 8 mid nodes instead of 8 voxel
        // centres, each a cascade of look-ups. Coarsest first: away from the surface it answers
        // at once; near it, a coarse cell is ruled out by one mask look-up.
        for (std::size_t l = mMids.size(); l-- > 0;) {
            const MidLattice& mid = mMids[l];
            const double ms = double(mid.spacing);
            const Vec3 w((u.x - mid.origin.x()) / ms, (u.y - mid.origin.y()) / ms,
                         (u.z - mid.origin.z()) / ms);
            const Vec3 cell = glm::floor(w);
            const Coord a(int(cell.x), int(cell.y), int(cell.z));
            if (!mMidNearAcc[l].isValueOn(a) && midCorners(l, a, c)) {
                const Vec3 f = w - cell;
                return lerp3(c, f.x, f.y, f.z);
            }
        }
        // Points on lattice planes (the normals' samples at lattice vertices) read fewer nodes.
        const Vec3 f = u - base;
        readCorners(reachOf(f.x, f.y, f.z), c, [&](int n, double& value) {
            value = node(i + (n & 1), j + ((n >> 1) & 1), k + (n >> 2));
            return true;
        });
        return lerp3(c, f.x, f.y, f.z);
    }

    bool forEachDefiningNode(std::int64_t i0, std::int64_t j0, std::int64_t k0, std::int64_t n,
                             NodeVisitor visit) override {
        if (mFar.empty()) return FieldSampler::forEachDefiningNode(i0, j0, k0, n, visit);
        const std::int64_t s = mFar.spacing;
        const std::int64_t ri = i0 - mFar.origin.x(), rj = j0 - mFar.origin.y(),
                           rk = k0 - mFar.origin.z();
        if (n < s) {
            // The cube lies in one far cell (both are aligned powers of two from the domain's
            // corner). Without near voxels or mid nodes the field is F, trilinear on the whole far
            // cell, so on the cube too: its 8 corners define it.
            if (!mField.isNearCell(int(floorDiv(ri, s)), int(floorDiv(rj, s)),
                                   int(floorDiv(rk, s)))) {
                for (int c = 0; c < 8; ++c) {
                    const std::int64_t i = i0 + (c & 1 ? n : 0), j = j0 + (c & 2 ? n : 0),
                                       k = k0 + (c & 4 ? n : 0);
                    if (!visit(NodeValue{i, j, k, farAt(double(i), double(j), double(k))}))
                        return false;
                }
                return true;
            }
            return visitMidCells(mMids.size(), i0, j0, k0, n, visit);
        }
        // The cube is m^3 far cells. First the far nodes that are corners of a cell where the
        // field is F (such a node lies in that cell's closed box, so it is neither a near voxel
        // nor interpolated by a mid node: its value is the stored far value); they are few and
        // cheap, and a cell that fails usually fails here.
        const int m = int(n / s);
        const int c0x = int(ri / s), c0y = int(rj / s), c0z = int(rk / s);
        for (int z = 0; z <= m; ++z)
            for (int y = 0; y <= m; ++y)
                for (int x = 0; x <= m; ++x) {
                    if (!isCornerOf(x, y, z, m, [&](int cx, int cy, int cz) {
                            return !mField.isNearCell(c0x + cx, c0y + cy, c0z + cz);
                        }))
                        continue;
                    const std::int64_t i = i0 + std::int64_t(x) * s, j = j0 + std::int64_t(y) * s,
                                       k = k0 + std::int64_t(z) * s;
                    if (!visit(NodeValue{i, j, k, double(mFar.at(c0x + x, c0y + y, c0z + z))}))
                        return false;
                }
        // Then the far cells that hold near voxels or mid nodes, a mid cell at a time.
        for (int z = 0; z < m; ++z)
            for (int y = 0; y < m; ++y)
                for (int x = 0; x < m; ++x)
                    if (mField.isNearCell(c0x + x, c0y + y, c0z + z) &&
                        !visitMidCells(mMids.size(), i0 + std::int64_t(x) * s,
                                       j0 + std::int64_t(y) * s, k0 + std::int64_t(z) * s, s,
                                       visit))
                        return false;
        return true;
    }

private:
    /// The defining nodes of a cube of side @p n inside one far cell that holds near voxels or
    /// mid nodes, through the mid lattices below @p levels: per cell of lattice levels - 1, its 8
    /// corners where the field is trilinear on it (no near voxel and no finer mid node in its
    /// closed box, source_field.h), else the same on the next finer lattice; below the finest,
    /// every voxel centre.
    bool visitMidCells(std::size_t levels, std::int64_t i0, std::int64_t j0, std::int64_t k0,
                       std::int64_t n, NodeVisitor visit) {
        if (levels == 0) return FieldSampler::forEachDefiningNode(i0, j0, k0, n, visit);
        const std::size_t l = levels - 1;
        const MidLattice& mid = mMids[l];
        const std::int64_t ms = mid.spacing;
        const Coord c0(int(floorDiv(i0 - mid.origin.x(), ms)),
                       int(floorDiv(j0 - mid.origin.y(), ms)),
                       int(floorDiv(k0 - mid.origin.z(), ms)));
        if (n < ms) // inside one cell of this lattice
            return isMidCellClean(l, c0) ? visitCorners(i0, j0, k0, n, visit)
                                         : visitMidCells(l, i0, j0, k0, n, visit);
        // m^3 cells of this lattice (m: the ratio of two lattices' spacings, 2 or 4): first the
        // corners of the clean ones, each node once though up to 8 cells share it (a node's value
        // does not depend on the cell it is read for, and the builder's verdict depends neither
        // on the order of the nodes nor on their repetition), then the other cells, finer.
        const int m = int(n / ms);
        std::array<std::uint8_t, 64> few{};
        std::vector<std::uint8_t> many(m > 4 ? std::size_t(m) * m * m : 0);
        std::uint8_t* clean = m > 4 ? many.data() : few.data();
        auto at = [m](int x, int y, int z) { return std::size_t(x + m * (y + m * z)); };
        bool any = false;
        for (int z = 0; z < m; ++z)
            for (int y = 0; y < m; ++y)
                for (int x = 0; x < m; ++x)
                    any |= (clean[at(x, y, z)] = isMidCellClean(l, c0.offsetBy(x, y, z))) != 0;
        if (any)
            for (int z = 0; z <= m; ++z)
                for (int y = 0; y <= m; ++y)
                    for (int x = 0; x <= m; ++x) {
                        if (!isCornerOf(x, y, z, m, [&](int cx, int cy, int cz) {
                                return clean[at(cx, cy, cz)] != 0;
                            }))
                            continue;
                        const std::int64_t i = i0 + x * ms, j = j0 + y * ms, k = k0 + z * ms;
                        if (!visit(NodeValue{i, j, k, node(i, j, k)})) return false;
                    }
        for (int z = 0; z < m; ++z)
            for (int y = 0; y < m; ++y)
                for (int x = 0; x < m; ++x)
                    if (!clean[at(x, y, z)] &&
                        !visitMidCells(l, i0 + x * ms, j0 + y * ms, k0 + z * ms, ms, visit))
                        return false;
        return true;
    }

    /// The 8 corners of a cube on which the field is trilinear, values through node().
    bool visitCorners(std::int64_t i0, std::int64_t j0, std::int64_t k0, std::int64_t n,
                      NodeVisitor visit) {
        for (int c = 0; c < 8; ++c) {
            const std::int64_t i = i0 + (c & 1 ? n : 0), j = j0 + (c & 2 ? n : 0),
                               k = k0 + (c & 4 ? n : 0);
            if (!visit(NodeValue{i, j, k, node(i, j, k)})) return false;
        }
        return true;
    }

    /// A cell of mid lattice @p l whose closed box holds no near voxel and no node of a finer mid
    /// lattice: the field is trilinear on it, whichever of its corners are present (the lattices
    /// are complete, source_field.h).
    bool isMidCellClean(std::size_t l, const Coord& cell) {
        return !mMidNearAcc[l].isValueOn(cell);
    }

    /// The values at the 8 corners of cell @p cell of mid lattice @p l, if all are present.
    bool midCorners(std::size_t l, const Coord& cell, double c[8]) {
        return mMidReaders[l].corners(cell, c);
    }

    bool midAt(std::size_t l, std::int64_t i, std::int64_t j, std::int64_t k, double& out) {
        return mMidReaders[l].value(i, j, k, out);
    }
    double farAt(double x, double y, double z) const { return farValue(mFar, x, y, z); }

    /// One slot of the table of nodes read (node()); i = INT64_MIN: empty.
    struct NodeMemo {
        std::int64_t i = std::numeric_limits<std::int64_t>::min(), j = 0, k = 0;
        double value = 0.0;
    };
    static constexpr std::size_t kMemoSlots = 4096;
    std::vector<NodeMemo> mMemo = std::vector<NodeMemo>(kMemoSlots);

    const SourceField& mField;
    const std::vector<MidLattice>& mMids;
    const FarLattice& mFar;
    openvdb::FloatGrid::ConstAccessor mNear;
    std::vector<MidReader> mMidReaders;                        ///< one per mid lattice
    std::vector<openvdb::MaskGrid::ConstAccessor> mMidNearAcc; ///< one per mid lattice
    Lattice mLattice;
};

/// Cells of a lattice with @p spacing from @p origin whose closed box meets index box @p b (a
/// voxel on a node belongs to the closed boxes of the cells on both sides).
openvdb::CoordBBox cellsMeeting(const openvdb::CoordBBox& b, const Coord& origin,
                                std::int64_t spacing) {
    Coord lo, hi;
    for (int a = 0; a < 3; ++a) {
        lo[a] = int(floorDiv(b.min()[a] - origin[a] - 1, spacing));
        hi[a] = int(floorDiv(b.max()[a] - origin[a], spacing));
    }
    return {lo, hi};
}

/// Calls @p f with the active bounding box of every leaf and the box of every active tile.
template <typename TreeT, typename F> void forEachActiveBox(const TreeT& tree, F&& f) {
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
        openvdb::CoordBBox b;
        leaf->evalActiveBoundingBox(b, /*visitVoxels=*/true);
        if (!b.empty()) f(b);
    }
    auto tiles = tree.cbeginValueOn();
    tiles.setMaxDepth(TreeT::ValueOnCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles) {
        openvdb::CoordBBox b;
        tiles.getBoundingBox(b);
        f(b);
    }
}

} // namespace

SourceField::SourceField(openvdb::FloatGrid::ConstPtr nearGrid, std::vector<MidLattice> mids,
                         FarLattice far, const Frame& domain, const Box& bounds, const Box& valid,
                         std::string description)
    : mNear(std::move(nearGrid)), mMids(std::move(mids)), mFar(std::move(far)), mDomain(domain),
      mBounds(bounds), mValid(valid), mDescription(std::move(description)) {
    const openvdb::Vec3d o = mNear->transform().indexToWorld(openvdb::Vec3d(0.0));
    mLattice = Lattice{Vec3(o[0], o[1], o[2]), mNear->voxelSize()[0]};
    if (mFar.empty()) return;
    // Mark the far cells whose closed box meets a near voxel or a mid node, from each leaf's
    // active bounding box and each active tile's box (conservative: only ever too many cells
    // are marked, which costs time, never exactness).
    const int nx = std::max(0, mFar.dim.x() - 1), ny = std::max(0, mFar.dim.y() - 1),
              nz = std::max(0, mFar.dim.z() - 1);
    mNearCells.assign(std::size_t(nx) * std::size_t(ny) * std::size_t(nz), 0);
    auto markFar = [&](const openvdb::CoordBBox& fine) {
        const openvdb::CoordBBox c = cellsMeeting(fine, mFar.origin, mFar.spacing);
        for (int z = std::max(0, c.min().z()); z <= std::min(nz - 1, c.max().z()); ++z)
            for (int y = std::max(0, c.min().y()); y <= std::min(ny - 1, c.max().y()); ++y)
                for (int x = std::max(0, c.min().x()); x <= std::min(nx - 1, c.max().x()); ++x)
                    mNearCells[(std::size_t(z) * std::size_t(ny) + std::size_t(y)) *
                                   std::size_t(nx) +
                               std::size_t(x)] = 1;
    };
    completeMidLattices();
    // Mark, on every mid lattice, the cells whose closed box meets a near voxel or a node of a
    // finer mid lattice.
    std::vector<openvdb::MaskGrid::Accessor> midAcc;
    for (std::size_t l = 0; l < mMids.size(); ++l) {
        mMidNear.push_back(openvdb::MaskGrid::create());
        midAcc.push_back(mMidNear.back()->getAccessor());
    }
    auto markMid = [&](std::size_t from, const openvdb::CoordBBox& fine) {
        for (std::size_t l = from; l < mMids.size(); ++l) {
            const openvdb::CoordBBox c = cellsMeeting(fine, mMids[l].origin, mMids[l].spacing);
            for (auto ijk = c.begin(); ijk; ++ijk) midAcc[l].setValueOn(*ijk);
        }
    };
    forEachActiveBox(mNear->tree(), [&](const openvdb::CoordBBox& b) {
        markFar(b);
        markMid(0, b);
    });
    for (std::size_t l = 0; l < mMids.size(); ++l)
        forEachActiveBox(mMids[l].grid->tree(), [&](const openvdb::CoordBBox& b) {
            const MidLattice& mid = mMids[l];
            const std::int64_t ms = mid.spacing;
            const openvdb::CoordBBox fine(Coord(int(mid.origin.x() + b.min().x() * ms),
                                                int(mid.origin.y() + b.min().y() * ms),
                                                int(mid.origin.z() + b.min().z() * ms)),
                                          Coord(int(mid.origin.x() + b.max().x() * ms),
                                                int(mid.origin.y() + b.max().y() * ms),
                                                int(mid.origin.z() + b.max().z() * ms)));
            markFar(fine);
            markMid(l + 1, fine);
        });
}

void SourceField::completeMidLattices() {
    // Coarsest first: a lattice's new nodes read only the coarser ones, already complete.
    for (std::size_t l = mMids.size(); l-- > 0;) {
        openvdb::FloatTree& tree = mMids[l].grid->tree();
        const openvdb::MaskTree before(tree, false, openvdb::TopologyCopy());
        openvdb::tools::dilateActiveValues(tree, 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                           openvdb::tools::IGNORE_TILES);
        openvdb::tree::LeafManager<openvdb::FloatTree> leaves(tree);
        tbb::parallel_for(leaves.leafRange(), [&](const auto& range) {
            openvdb::tree::ValueAccessor<const openvdb::MaskTree> old(before);
            std::vector<MidReader> coarser;
            for (std::size_t c = l + 1; c < mMids.size(); ++c) coarser.emplace_back(mMids[c]);
            const MidLattice& mid = mMids[l];
            for (auto leaf = range.begin(); leaf; ++leaf)
                for (auto it = leaf->beginValueOn(); it; ++it) {
                    if (old.isValueOn(it.getCoord())) continue;
                    const Coord a = it.getCoord();
                    const std::int64_t i = mid.origin.x() + std::int64_t(a.x()) * mid.spacing,
                                       j = mid.origin.y() + std::int64_t(a.y()) * mid.spacing,
                                       k = mid.origin.z() + std::int64_t(a.z()) * mid.spacing;
                    double v = 0.0;
                    bool found = false;
                    for (std::size_t c = 0; c < coarser.size() && !found; ++c)
                        found = coarser[c].value(i, j, k, v);
                    if (!found) v = farValue(mFar, double(i), double(j), double(k));
                    it.setValue(float(v));
                }
        });
    }
}

bool SourceField::isNearCell(int x, int y, int z) const {
    const int nx = mFar.dim.x() - 1, ny = mFar.dim.y() - 1, nz = mFar.dim.z() - 1;
    if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) return true; // no far cell
    return mNearCells[(std::size_t(z) * std::size_t(ny) + std::size_t(y)) * std::size_t(nx) +
                      std::size_t(x)] != 0;
}

std::unique_ptr<FieldSampler> SourceField::sampler() const {
    return std::make_unique<SourceSampler>(*this);
}

std::uint64_t SourceField::memUsage() const {
    std::uint64_t bytes =
        std::uint64_t(mNear->memUsage()) + mFar.values.size() * sizeof(float) + mNearCells.size();
    for (const MidLattice& mid : mMids) bytes += mid.grid->memUsage();
    for (const auto& mask : mMidNear) bytes += mask->memUsage();
    return bytes;
}

const SourceField* sourceField(const DistanceField& field) {
    return dynamic_cast<const SourceField*>(&field);
}

} // namespace adf::vdb
