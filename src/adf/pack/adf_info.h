#pragma once

#include <adf/pack/packed_adf.h>

#include <string>

namespace adf {

/// @brief Everything `adf info` shows, as one JSON object (keys: error_bound, relative, exact,
/// bound_holds, mode, max_depth, depth, cells, leaves, bytes, bytes_per_part, voxel_bits,
/// normals ("stored" or "field"), cells_per_level,
/// leaves_per_level, texture_dims, block_dims, blocks, replication_ratio, unique_voxels,
/// hash {table_size, offsets, load}, domain {origin, size}, build {max_error, relative, isovalue,
/// samples_per_axis}, timings {...}, source {...}, content_digest (16 hex digits, see
/// contentDigest)). Python's Field.info parses the same text.
[[nodiscard]] std::string infoJson(const Adf& adf);

/// @brief The same facts for people: a few aligned lines and a per-level table.
[[nodiscard]] std::string infoText(const Adf& adf);

/// @brief One sentence saying where the bound holds, e.g. "|error| <= 0.002 everywhere in the
/// domain (exact: checked at every source voxel)".
[[nodiscard]] std::string boundStatement(const Adf& adf);

} // namespace adf
