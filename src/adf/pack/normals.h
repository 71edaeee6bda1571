#pragma once

#include <adf/build/octree.h>
#include <adf/core/progress.h>
#include <adf/field/distance_field.h>
#include <adf/gpu/normals.h>

#include <glm/vec3.hpp>

#include <cmath>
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
/// @brief Decode a 16-bit octahedral normal to a unit vector in the float arithmetic of the
/// shaders (normals.h's adf_octNormal, normalised as common_query.glsl's adf_cornerNormal). Inline:
/// a smooth normal decodes 8 of them (Query::normal, at every hit of the CPU tracer).
[[nodiscard]] inline glm::vec3 decodeNormal(std::uint16_t bits) {
    glm::vec3 n;
    gpu::adf_octNormal(gpu::adf_snorm8(bits), gpu::adf_snorm8(std::uint32_t(bits) >> 8), n.x, n.y,
                       n.z);
    return n / std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z); // the length is >= 1/sqrt(3)
}
/// @brief decodeNormal in double, of unit length to double precision.
[[nodiscard]] inline Vec3 unpackNormal(std::uint16_t bits) {
    const Vec3 n(decodeNormal(bits));
    return n / std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
}

} // namespace adf
