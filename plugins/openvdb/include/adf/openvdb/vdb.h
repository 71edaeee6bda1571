#pragma once

/// @file vdb.h
/// @brief The plugin's API in OpenVDB types, for C++ users who already hold grids. Including it
/// pulls in openvdb/openvdb.h; the CLI and Python use level_set.h instead.

#include <adf/mesh/mesh_io.h>
#include <adf/openvdb/level_set.h>
#include <adf/openvdb/provenance.h>
#include <adf/openvdb/source_field.h>

#include <openvdb/openvdb.h>

#include <memory>
#include <string>

namespace adf::vdb {

/// @brief openvdb::initialize(), once per process (thread-safe).
void initializeOpenVdb();

/// @brief Validate @p grid as a level set (see importLevelSet for the checks) and extend it over
/// the ADF domain cube; the result is a SourceField (source_field.h), piecewise trilinear on the
/// voxel lattice, so the builder's bound is exact with respect to it.
/// @param where  how messages name the grid's origin, e.g. "bunny.vdb" (empty = "memory")
/// @throw InputError naming the grid and the problem
[[nodiscard]] ImportedField levelSetField(openvdb::FloatGrid::ConstPtr grid,
                                          const ExtendOptions& extend = {},
                                          const std::string& where = {});

/// @brief The same for a grid of any type (as read from a file): double level sets are converted
/// to float, anything else is rejected with a message naming the grid's type or class.
[[nodiscard]] ImportedField anyGridField(openvdb::GridBase::ConstPtr grid,
                                         const ExtendOptions& extend = {},
                                         const std::string& where = {});

/// @brief Narrow-band level set of a triangle mesh (openvdb::tools::meshToVolume), signed as
/// @p sign says (MeshSign; Auto is decided by meshTopology). Winding and Unsigned bands hold the
/// sign of every value, tiles included: a signed flood fill would undo it.
/// @throw InputError if @p voxelSize is not in [1e-5, 1e5] or the mesh has no triangles
[[nodiscard]] openvdb::FloatGrid::Ptr meshToLevelSet(const TriangleMesh& mesh, double voxelSize,
                                                     double halfWidthVoxels = 3.0,
                                                     MeshSign sign = MeshSign::Flood);

/// @brief Sample @p adf into a narrow-band level set (see exportLevelSet).
[[nodiscard]] openvdb::FloatGrid::Ptr toLevelSet(const Adf& adf, const ExportOptions& options = {},
                                                 ExportReport* report = nullptr);

} // namespace adf::vdb
