#pragma once

#include <adf/build/octree.h>
#include <adf/core/progress.h>
#include <adf/field/distance_field.h>
#include <adf/pack/packed_adf.h>

#include <string>

namespace adf {

/// @brief Where the shading normals of a packed ADF come from.
enum class NormalSource {
    Stored, ///< a normal texture (layout.h's `normals`): the source's smooth normals at every
            ///< voxel (paper section 4.3), 2 bytes a texel
    Field,  ///< none stored (a distance-only ADF): shading takes the normal from the voxels of
            ///< the hit cell's block (normals.h's adf_blockNormal)
};

/// @brief What packOctree stores beside the voxels and the cell table.
struct PackOptions {
    NormalSource normals = NormalSource::Stored;
};

/// @brief "stored" or "field".
[[nodiscard]] const char* normalSourceName(NormalSource source);
/// @brief The NormalSource named @p name ("stored" or "field").
/// @throw InputError naming @p what, the name and the choices if it is neither
[[nodiscard]] NormalSource parseNormalSource(const std::string& name, const std::string& what);

/// @brief Pack a built octree for the GPU (paper section 3): voxel texture of 3x3x3 sibling
/// blocks, perfect-hash cell table, and the smooth normal texture of paper section 4.3
/// (normals by central differences of @p field at every voxel, then re-estimated top-down on the
/// faces and edges of leaves so that neighbours of different sizes agree), unless @p pack says
/// to store none (NormalSource::Field).
/// @throw InputError if the texture would exceed ADF_MAX_TEXTURE_SIDE texels a side
[[nodiscard]] Adf packOctree(const Octree& tree, const DistanceField& field,
                             const ProgressFn& progress = {}, const PackOptions& pack = {});

/// @brief buildOctree followed by packOctree.
[[nodiscard]] Adf buildAdf(const DistanceField& field, const BuildOptions& options,
                           const ProgressFn& progress = {}, const PackOptions& pack = {});

} // namespace adf
