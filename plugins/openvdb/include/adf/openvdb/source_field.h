#pragma once

/// @file source_field.h
/// @brief The field an ADF is built from and checked against when its source is a VDB level set:
/// a sparse near grid and a coarse far lattice, read through one view. Includes OpenVDB.
///
/// The field, piecewise. Let v be a voxel centre (a node of the source's voxel lattice) and
/// E(v) its value; the first rule that applies gives it:
///   1. E(v) = near(v) where v is an active voxel (or lies in an active tile) of the near grid:
///      the source's narrow band itself, its values kept bit for bit;
///   2. E(v) = M(v) where every node of the mid lattice that interpolates v is present: M is the
///      trilinear interpolation of a sparse lattice m voxels apart (m = 4) holding distances to
///      the band's surface points (band_extension.cpp) within about s voxels of the surface, its
///      sign the band's;
///   3. E(v) = F(v) elsewhere: F is the trilinear interpolation of the far lattice, signed
///      distances to the band's surface points at nodes s voxels apart (s = 8 for a 1024^3 cube),
///      dense over the cube but at most 129^3 nodes.
/// The lattices are aligned on the corner of the ADF's domain cube. Between voxel centres the
/// field is the trilinear interpolation of the 8 surrounding E(v) (OpenVDB's BoxSampler).
///
/// Where a far cell's closed box holds no near voxel and no mid node, E is F at every voxel
/// centre in it, and the trilinear interpolation of samples of a trilinear function is that
/// function: the field is F itself there, trilinear on the whole far cell. Likewise on a mid cell
/// whose 8 corners are present and whose closed box holds no near voxel, the field is M. That is
/// what lets the builder check such cells at their 8 corners instead of their voxels and keep its
/// bound exact (FieldSampler::forEachDefiningNode).
///
/// Nothing here is dense over the domain cube: memory is the near grid and the mid lattice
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

/// @brief The mid lattice: exact distances at fine voxel index origin + spacing * (a, b, c), for
/// the active voxels of @p grid (index (a, b, c)); empty when the far lattice is fine enough.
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
    SourceField(openvdb::FloatGrid::ConstPtr nearGrid, MidLattice mid, FarLattice far,
                const Frame& domain, const Box& bounds, const Box& valid, std::string description);

    [[nodiscard]] Box bounds() const override { return mBounds; }
    [[nodiscard]] std::unique_ptr<FieldSampler> sampler() const override;
    [[nodiscard]] std::optional<Lattice> lattice() const override { return mLattice; }
    [[nodiscard]] std::optional<Frame> domain() const override { return mDomain; }
    [[nodiscard]] Box validBox() const override { return mValid; }
    [[nodiscard]] std::string describe() const override { return mDescription; }

    [[nodiscard]] const openvdb::FloatGrid& nearGrid() const { return *mNear; }
    [[nodiscard]] const MidLattice& mid() const { return mMid; }
    [[nodiscard]] const FarLattice& far() const { return mFar; }
    /// True when far cell (x, y, z) (nodes (x..x+1, y..y+1, z..z+1)) may hold a near voxel or a mid
    /// node in its closed box, so the field is not simply F there. Conservative: set for every
    /// cell that a near leaf's or a mid leaf's active bounding box touches.
    [[nodiscard]] bool isNearCell(int x, int y, int z) const;
    /// Mid cells (index (a, b, c)) that may hold a near voxel in their closed box: active in this
    /// mask (conservative, from the near leaves' active bounding boxes). Null without a mid
    /// lattice.
    [[nodiscard]] const openvdb::MaskGrid* midNearMask() const { return mMidNear.get(); }
    /// Bytes held: the near grid's and the mid lattice's memUsage(), the far lattice, the masks.
    [[nodiscard]] std::uint64_t memUsage() const;

private:
    openvdb::FloatGrid::ConstPtr mNear;
    MidLattice mMid;
    FarLattice mFar;
    std::vector<std::uint8_t> mNearCells; ///< far cells, (dim - 1) per axis, x fastest
    openvdb::MaskGrid::Ptr mMidNear;      ///< mid cells (index (a, b, c)) touching near voxels
    Frame mDomain;
    Box mBounds, mValid;
    Lattice mLattice;
    std::string mDescription;
};

/// @brief The SourceField behind a field returned by levelSetField / importLevelSet / importMesh
/// (nullptr for any other field).
[[nodiscard]] const SourceField* sourceField(const DistanceField& field);

} // namespace adf::vdb
