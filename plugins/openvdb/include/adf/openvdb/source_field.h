#pragma once

/// @file source_field.h
/// @brief The field an ADF is built from and checked against when its source is a VDB level set:
/// a sparse near grid, sparse mid lattices and a coarse far lattice, read through one view.
/// Includes OpenVDB.
///
/// The field, piecewise. Let v be a voxel centre (a node of the source's voxel lattice) and
/// E(v) its value; the first rule that applies gives it:
///   1. E(v) = near(v) where v is an active voxel (or lies in an active tile) of the near grid:
///      the source's narrow band itself, its values kept bit for bit;
///   2. E(v) = M_k(v) for the finest mid lattice k whose nodes that interpolate v are all present:
///      M_k is the trilinear interpolation of a sparse lattice m_k voxels apart (m_k = 4, 16,
///      64, ... below s) holding distances to the band's surface points within about
///      sqrt(3) m_(k+1) voxels of the surface (m_(k+1) the next coarser spacing, or s), so that
///      every cell of the next lattice that the surface crosses is covered; its sign the band's;
///   3. E(v) = F(v) elsewhere: F is the trilinear interpolation of the far lattice, signed
///      distances to the band's surface points at nodes s voxels apart (s = 8 for a 1024^3 cube),
///      dense over the cube but at most 129^3 nodes.
/// The lattices are aligned on the corner of the ADF's domain cube. Between voxel centres the
/// field is the trilinear interpolation of the 8 surrounding E(v) (OpenVDB's BoxSampler).
///
/// The mid lattices are complete: every cell of lattice k that has one of the nodes computed for
/// it gets its missing corners, valued by the coarser lattices (E without lattice k and finer:
/// M_(k+1) where its nodes are present, and so on, else F). Then, by induction from the far
/// lattice down, the field of lattice k and the coarser ones is trilinear on every cell of
/// lattice k: on a cell with all 8 corners it is M_k; on any other it is the coarser field G,
/// trilinear there, because M_k on the cell's faces and edges interpolates corners valued by G
/// (stored as floats: there the field is trilinear up to their rounding, 2^-24 of |G|, far below
/// the allowance for float rounding that every check of the bound makes; such cells lie beyond
/// the lattice's reach, at least 14 voxels (8 sqrt(3)) from the surface for the finest).
///
/// Where a far cell's closed box holds no near voxel and no mid node, E is F at every voxel
/// centre in it, and the trilinear interpolation of samples of a trilinear function is that
/// function: the field is F itself there, trilinear on the whole far cell. Likewise on a cell of
/// mid lattice k whose closed box holds no near voxel and no node of a finer mid lattice, the
/// field is trilinear (a finer lattice's cell holding a voxel centre of it would have its corners
/// in that box). That is what lets the builder check such cells at their 8 corners instead of
/// their voxels and keep its bound exact (FieldSampler::forEachDefiningNode); without the
/// completion, a shell of cells at the edge of each lattice would mix M_k on their faces with G
/// inside, and need every voxel (m_k^3 of them a cell, 262144 at m_k = 64).
///
/// Nothing here is dense over the domain cube: memory is the near grid and the mid lattices
/// (proportional to the surface) plus the far lattice (bounded whatever the resolution). The
/// extensions that compute every voxel (`--far-spacing 1`, `--extend exact`) give a near grid
/// covering the whole cube and no mid or far lattice; they are refused when that will not fit.

#include <adf/field/distance_field.h>

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>
#include <vector>

namespace adf::vdb {

/// @brief The far lattice of the two-level extension: signed distances at fine voxel index
/// origin + spacing * (x, y, z), x fastest.
struct FarLattice {
    openvdb::Coord origin{0};  ///< voxel index of node (0, 0, 0)
    int spacing = 0;           ///< voxels between nodes (a power of two); 0 = no far lattice
    openvdb::Coord dim{0};     ///< nodes along x, y, z
    std::vector<float> values; ///< signed distances, world units

    [[nodiscard]] bool empty() const { return spacing == 0; }
    [[nodiscard]] float at(int x, int y, int z) const {
        return values[(std::size_t(z) * std::size_t(dim.y()) + std::size_t(y)) *
                          std::size_t(dim.x()) +
                      std::size_t(x)];
    }
};

/// @brief A mid lattice: distances at fine voxel index origin + spacing * (a, b, c), for the
/// active voxels of @p grid (index (a, b, c)).
struct MidLattice {
    openvdb::FloatGrid::Ptr grid; ///< active values only; null = no mid lattice
    openvdb::Coord origin{0};     ///< voxel index of mid node (0, 0, 0)
    int spacing = 0;              ///< voxels between nodes; 0 = none

    [[nodiscard]] bool empty() const { return spacing == 0; }
};

/// @brief The sparse source field (see the file comment): a DistanceField on the source's voxel
/// lattice whose domain() is the cube the band was extended over.
class SourceField final : public DistanceField {
public:
    /// @param nearGrid  sparse grid whose active values are the near field
    /// @param far       far lattice (empty when the near grid covers the domain)
    /// @param valid     world box where the field is defined (the domain plus a voxel all round)
    /// @param mids      mid lattices, finest first (none when the far lattice is fine enough)
    SourceField(openvdb::FloatGrid::ConstPtr nearGrid, std::vector<MidLattice> mids, FarLattice far,
                const Frame& domain, const Box& bounds, const Box& valid, std::string description);

    [[nodiscard]] Box bounds() const override { return mBounds; }
    [[nodiscard]] std::unique_ptr<FieldSampler> sampler() const override;
    [[nodiscard]] std::optional<Lattice> lattice() const override { return mLattice; }
    [[nodiscard]] std::optional<Frame> domain() const override { return mDomain; }
    [[nodiscard]] Box validBox() const override { return mValid; }
    [[nodiscard]] std::string describe() const override { return mDescription; }

    [[nodiscard]] const openvdb::FloatGrid& nearGrid() const { return *mNear; }
    /// The mid lattices, finest first.
    [[nodiscard]] const std::vector<MidLattice>& mids() const { return mMids; }
    [[nodiscard]] const FarLattice& far() const { return mFar; }
    /// True when far cell (x, y, z) (nodes (x..x+1, y..y+1, z..z+1)) may hold a near voxel or a mid
    /// node in its closed box, so the field is not simply F there. Conservative: set for every
    /// cell that a near leaf's or a mid leaf's active bounding box touches.
    [[nodiscard]] bool isNearCell(int x, int y, int z) const;
    /// Cells of mid lattice @p k (index (a, b, c)) that may hold a near voxel or a node of a finer
    /// mid lattice in their closed box: active in this mask (conservative, from the leaves' active
    /// bounding boxes).
    [[nodiscard]] const openvdb::MaskGrid& midNearMask(std::size_t k) const { return *mMidNear[k]; }
    /// Bytes held: the near grid's and the mid lattices' memUsage(), the far lattice, the masks.
    [[nodiscard]] std::uint64_t memUsage() const;

private:
    openvdb::FloatGrid::ConstPtr mNear;
    /// Gives every cell of each mid lattice that has a node all 8 corners (see the file comment).
    void completeMidLattices();

    std::vector<MidLattice> mMids;
    FarLattice mFar;
    std::vector<std::uint8_t> mNearCells;         ///< far cells, (dim - 1) per axis, x fastest
    std::vector<openvdb::MaskGrid::Ptr> mMidNear; ///< per mid lattice: cells touching finer data
    Frame mDomain;
    Box mBounds, mValid;
    Lattice mLattice;
    std::string mDescription;
};

/// @brief The SourceField behind a field returned by levelSetField / importLevelSet / importMesh
/// (nullptr for any other field).
[[nodiscard]] const SourceField* sourceField(const DistanceField& field);

} // namespace adf::vdb
