// The sign of a mesh's unsigned narrow band from generalised winding numbers (Jacobson et al.
// 2013; fast by Barill et al. 2018, src/adf/mesh/winding_number.h), for meshes that a flood fill
// cannot sign: open ones, ones with holes, soups.
//
// Where w is evaluated. A flood fill of regions of constant sign (the band split by the surface)
// would need one w per region, but the regions of an open mesh leak through its holes and one
// region can hold both signs, so no such shortcut is correct there. Instead:
//  - every active voxel of the band within one voxel of the mesh gets the sign of its own w (the
//    voxels on either side of the mesh, where the sign flips), and the others the sign of a face
//    neighbour already signed, which cannot lie across the mesh (signBand); where w crosses 1/2 (a
//    hole's cap) the crossing lands within the band's voxels;
//  - the inactive voxels of the band's leaves take the sign of their leaf's active voxels
//    (OpenVDB's leaf-local scanline fill);
//  - everything beyond the leaves (the tiles, which the far field's signs are read from) is signed
//    per cube, top-down from 128^3: a cube without band leaves takes the sign of w at its centre
//    when |w| stays on one side of 1/2 over the whole cube, which the gradient bound of w over the
//    cube proves (|grad w| <= area / (2 pi d^3) cluster by cluster); otherwise it is split, down
//    to 8^3 blocks, which take their centre's sign. A cube far from the surface is settled at
//    once, so the cost follows the surface's area, not the domain's volume. Beyond the band's
//    bounding box every point lies outside the mesh's convex hull, where |w| < 1/2 for a surface
//    that does not wind around itself: outside.

#include "detail.h"

#include <adf/mesh/winding_number.h>

#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <array>
#include <cmath>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace adf::vdb::detail {

namespace {

using openvdb::Coord;
using openvdb::Index;

constexpr int kLeafDim = 8;   // voxels along a leaf (and a level-1 tile)
constexpr int kNodeDim = 128; // voxels along a level-1 internal node (and a level-2 tile)

/// Inside by the winding number: |w| >= 1/2, so that a mesh facing inwards throughout is read
/// the same as one facing outwards.
bool isInside(double w) {
    return std::abs(w) >= 0.5;
}

/// Which aligned cubes of 8, 16, ..., 128 voxels hold a leaf of the band.
class LeafPyramid {
public:
    explicit LeafPyramid(const openvdb::FloatTree& tree) {
        for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf)
            for (int k = 0; k < kLevels; ++k)
                mCubes[std::size_t(k)].insert(key(leaf->origin(), kLeafDim << k));
    }
    /// Does the cube of @p n voxels (8..128, a power of two) at aligned origin @p o hold a leaf?
    [[nodiscard]] bool holdsLeaf(const Coord& o, int n) const {
        int k = 0;
        while ((kLeafDim << k) < n) ++k;
        return mCubes[std::size_t(k)].count(key(o, n)) > 0;
    }

private:
    static constexpr int kLevels = 5; // 8 .. 128
    static std::uint64_t key(const Coord& c, int n) {
        const auto part = [n](int v) {
            return std::uint64_t(std::int64_t(floorDiv(v, n)) + (1 << 20)) & 0x1FFFFFu;
        };
        return part(c.x()) | (part(c.y()) << 21) | (part(c.z()) << 42);
    }
    std::array<std::unordered_set<std::uint64_t>, kLevels> mCubes;
};

struct Cube {
    Coord origin;
    int size = 0; ///< voxels
};

/// The cubes inside the mesh, settled top-down from @p cube (see the file's comment).
class CubeSigner {
public:
    CubeSigner(const WindingNumbers& w, const LeafPyramid& leaves,
               const openvdb::math::Transform& xform)
        : mW(w), mLeaves(leaves), mXform(xform), mVoxel(xform.voxelSize()[0]) {}

    void sign(const Cube& cube, std::vector<Cube>& inside) const {
        if (mLeaves.holdsLeaf(cube.origin, cube.size)) {
            if (cube.size == kLeafDim) return; // a band leaf: signed voxel by voxel
            split(cube, inside);
            return;
        }
        const double half = 0.5 * double(cube.size);
        const openvdb::Vec3d centreIndex = cube.origin.asVec3d() + openvdb::Vec3d(half - 0.5);
        const openvdb::Vec3d c = mXform.indexToWorld(centreIndex);
        const double w = mW.at(Vec3(c[0], c[1], c[2]));
        if (cube.size == kLeafDim) {
            if (isInside(w)) inside.push_back(cube);
            return;
        }
        // The cube's voxel centres lie within half its diagonal of its centre; w is known to
        // within the hierarchy's tolerance.
        const double margin = std::abs(std::abs(w) - 0.5) - WindingNumbers::kDefaultTolerance;
        const double reach = std::sqrt(3.0) * (half - 0.5) * mVoxel;
        if (margin > 0.0) {
            const openvdb::Vec3d lo = mXform.indexToWorld(cube.origin.asVec3d());
            const openvdb::Vec3d hi =
                mXform.indexToWorld(cube.origin.asVec3d() + openvdb::Vec3d(cube.size - 1));
            const Box box{Vec3(lo[0], lo[1], lo[2]), Vec3(hi[0], hi[1], hi[2])};
            const double grad = mW.gradientBound(box, margin / reach);
            if (grad * reach < margin) {
                if (isInside(w)) inside.push_back(cube);
                return;
            }
        }
        split(cube, inside);
    }

private:
    void split(const Cube& cube, std::vector<Cube>& inside) const {
        const int h = cube.size / 2;
        for (int i = 0; i < 8; ++i)
            sign({cube.origin.offsetBy((i & 1) * h, ((i >> 1) & 1) * h, ((i >> 2) & 1) * h), h},
                 inside);
    }

    const WindingNumbers& mW;
    const LeafPyramid& mLeaves;
    const openvdb::math::Transform& mXform;
    double mVoxel;
};

/// The band's active voxels: w at those within one voxel of the mesh, and the others from a
/// face neighbour already signed, outwards, pass by pass (any left over by w).
void signBand(openvdb::FloatGrid& band, const WindingNumbers& w) {
    using Leaf = openvdb::FloatTree::LeafNodeType;
    using Mask = openvdb::util::NodeMask<3>;
    const openvdb::math::Transform& xform = band.transform();
    const float vs = float(xform.voxelSize()[0]);
    openvdb::tree::LeafManager<openvdb::FloatTree> leaves(band.tree());
    std::unordered_map<const Leaf*, std::size_t> indexOf;
    for (std::size_t i = 0; i < leaves.leafCount(); ++i) indexOf[&leaves.leaf(i)] = i;
    std::vector<Mask> done(leaves.leafCount());
    const auto byW = [&](const Leaf::ValueOnIter& it) {
        const openvdb::Vec3d p = xform.indexToWorld(it.getCoord());
        const float d = std::abs(*it);
        it.setValue(isInside(w.at(Vec3(p[0], p[1], p[2]))) ? -d : d);
    };
    leaves.foreach ([&](Leaf& leaf, std::size_t i) {
        for (auto it = leaf.beginValueOn(); it; ++it)
            if (std::abs(*it) <= vs) byW(it), done[i].setOn(it.pos());
    });
    // A voxel more than one voxel from the mesh and a face neighbour lie on the same side of it:
    // the segment between them (one voxel long) would otherwise meet the mesh at a point x, and
    // their distances would add up to at most |u - x| + |x - v| = 1. (A hole's cap is no part of
    // the mesh: where w crosses 1/2 beyond one voxel, the sign follows the neighbours.)
    constexpr int kPasses = 4; // the band is 3 voxels wide
    for (int pass = 0; pass <= kPasses; ++pass) {
        const std::vector<Mask> before = done;
        leaves.foreach ([&](Leaf& leaf, std::size_t i) {
            auto acc = band.getConstAccessor();
            for (auto it = leaf.beginValueOn(); it; ++it) {
                if (before[i].isOn(it.pos())) continue;
                if (pass == kPasses) { // left over: unreachable through signed neighbours
                    byW(it);
                    continue;
                }
                const Coord ijk = it.getCoord();
                for (int n = 0; n < 6; ++n) {
                    Coord q = ijk;
                    q[n / 2] += n % 2 ? 1 : -1;
                    const Leaf* other = acc.probeConstLeaf(q);
                    if (!other) continue;
                    const auto at = indexOf.find(other);
                    const Index pos = Leaf::coordToOffset(q);
                    if (at == indexOf.end() || !before[at->second].isOn(pos)) continue;
                    const float d = std::abs(*it);
                    it.setValue(other->getValue(pos) < 0.f ? -d : d);
                    done[i].setOn(it.pos());
                    break;
                }
            }
        });
    }
}

} // namespace

void signByWindingNumbers(openvdb::FloatGrid& band, const TriangleMesh& mesh) {
    const WindingNumbers w(mesh);
    const openvdb::math::Transform& xform = band.transform();
    openvdb::FloatTree& tree = band.tree();
    const float bg = band.background();

    signBand(band, w);
    // The leaves' inactive voxels from their own active ones (the fill's leaf pass is local to
    // each leaf); its tiles are replaced below.
    openvdb::tools::signedFloodFill(tree);
    auto tile = tree.beginValueOff();
    tile.setMaxDepth(tile.getLeafDepth() - 1);
    for (; tile; ++tile) tile.setValue(bg);

    // Tiles: the cubes of 128 voxels around the band's leaves, top-down.
    const LeafPyramid pyramid(tree);
    const openvdb::CoordBBox active = band.evalActiveVoxelBoundingBox();
    if (active.empty()) return;
    const auto cubeOf = [](int v) { return int(floorDiv(v, kNodeDim)) * kNodeDim; };
    const Coord lo(cubeOf(active.min().x() - kLeafDim), cubeOf(active.min().y() - kLeafDim),
                   cubeOf(active.min().z() - kLeafDim));
    const Coord hi(cubeOf(active.max().x() + kLeafDim), cubeOf(active.max().y() + kLeafDim),
                   cubeOf(active.max().z() + kLeafDim));
    std::vector<Cube> roots;
    for (int z = lo.z(); z <= hi.z(); z += kNodeDim)
        for (int y = lo.y(); y <= hi.y(); y += kNodeDim)
            for (int x = lo.x(); x <= hi.x(); x += kNodeDim)
                roots.push_back({Coord(x, y, z), kNodeDim});
    const CubeSigner signer(w, pyramid, xform);
    tbb::enumerable_thread_specific<std::vector<Cube>> found;
    tbb::parallel_for(
        std::size_t(0), roots.size(), [&](std::size_t i) { signer.sign(roots[i], found.local()); },
        tbb::simple_partitioner());
    for (const std::vector<Cube>& cubes : found)
        for (const Cube& c : cubes) {
            if (c.size == kNodeDim) {
                tree.addTile(2, c.origin, -bg, false);
                continue;
            }
            for (int z = 0; z < c.size; z += kLeafDim)
                for (int y = 0; y < c.size; y += kLeafDim)
                    for (int x = 0; x < c.size; x += kLeafDim)
                        tree.addTile(1, c.origin.offsetBy(x, y, z), -bg, false);
        }
}

} // namespace adf::vdb::detail
