#pragma once

#include <adf/build/octree.h>
#include <adf/core/progress.h>
#include <adf/field/distance_field.h>

#include <cstdint>
#include <vector>

namespace adf {

/// @brief Smooth normals for every voxel of every block (paper section 4.3).
struct BlockNormals {
    std::vector<Vec3> texels;         ///< 27 per block, in block order then Block index order
    std::uint64_t uniqueVertices = 0; ///< distinct voxel positions over all blocks
};

/// @brief Estimate a unit normal at every distinct voxel position by central differences of
/// @p field, then re-estimate the normals of vertices that lie on a face or edge of a larger leaf
/// (a T-junction) by trilinear interpolation of that leaf's corner normals, coarsest leaves
/// first, so that a surface crossing cells of different sizes is shaded without seams.
[[nodiscard]] BlockNormals computeNormals(const Octree& tree, const DistanceField& field,
                                          const ProgressFn& progress = {});

/// @brief Encode a normal in 16-bit octahedral coordinates (layout.h): of the 4 codes around the
/// exact coordinates, the one whose direction is nearest @p n (Cigolle et al. 2014, "precise").
/// A zero or non-finite @p n encodes +z.
[[nodiscard]] std::uint16_t packNormal(const Vec3& n);
/// @brief Decode a 16-bit octahedral normal to a unit vector, in the float arithmetic of the
/// shaders (layout.h, adf_octNormal), normalised in double.
[[nodiscard]] Vec3 unpackNormal(std::uint16_t bits);

} // namespace adf
