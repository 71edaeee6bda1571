#pragma once

#include <adf/build/octree.h>
#include <adf/core/progress.h>
#include <adf/field/distance_field.h>
#include <adf/pack/packed_adf.h>

namespace adf {

/// @brief Pack a built octree for the GPU (paper section 3): voxel texture of 3x3x3 sibling
/// blocks, perfect-hash cell table, and the smooth normal texture of paper section 4.3
/// (normals by central differences of @p field at every voxel, then re-estimated top-down on the
/// faces and edges of leaves so that neighbours of different sizes agree).
/// @throw InputError if the texture would exceed ADF_MAX_TEXTURE_SIDE texels a side
[[nodiscard]] Adf packOctree(const Octree& tree, const DistanceField& field,
                             const ProgressFn& progress = {});

/// @brief buildOctree followed by packOctree.
[[nodiscard]] Adf buildAdf(const DistanceField& field, const BuildOptions& options,
                           const ProgressFn& progress = {});

} // namespace adf
