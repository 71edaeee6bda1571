#pragma once

// Internals of the OpenVDB plugin shared by its .cpp files (OpenVDB types; not installed).

#include <adf/openvdb/level_set.h>
#include <adf/openvdb/mesh.h>

#include <openvdb/openvdb.h>

#include <string>

namespace adf::vdb::detail {

/// "name.vdb" for messages: the file name without its folders.
[[nodiscard]] std::string baseName(const std::string& path);

/// Exact extension (see ExtendMethod::Exact): signed distances to @p mesh (or, if null, to the
/// zero iso-surface of @p band) over index box @p box; the band's own values are kept when
/// @p keepBand.
[[nodiscard]] openvdb::FloatGrid::Ptr extendExact(const openvdb::FloatGrid& band,
                                                  const TriangleMesh* mesh,
                                                  const openvdb::CoordBBox& box);

/// Build the ImportedField of a validated float level set; @p mesh (may be null) is the mesh it
/// was made from, used by the exact extension.
[[nodiscard]] ImportedField makeField(openvdb::FloatGrid::Ptr band, const ExtendOptions& extend,
                                      const std::string& where, const TriangleMesh* mesh);

} // namespace adf::vdb::detail
