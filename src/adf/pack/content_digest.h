#pragma once

#include <adf/pack/packed_adf.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace adf {

/// FNV-1a 64 offset basis: the hash of no bytes.
constexpr std::uint64_t kFnv1a64Basis = 0xCBF29CE484222325ull;

/// @brief FNV-1a 64 (Fowler, Noll, Vo) of @p size bytes, continuing from @p hash, so a digest can
/// be fed piece by piece: fnv1a64(b, nb, fnv1a64(a, na)) is the hash of a followed by b.
[[nodiscard]] std::uint64_t fnv1a64(const void* data, std::size_t size,
                                    std::uint64_t hash = kFnv1a64Basis);

/// @brief A digest of what an ADF *is*: equal for ADFs built from the same input with the same
/// options, whatever the thread count, the run, or where the files were.
///
/// FNV-1a 64 over, in this order and in fixed-width little-endian form: the META fields of the
/// .adf file but the timings, the source path (SourceInfo::file) and the source description, which
/// is free text that names the path (the frame, the build options, the error bound with its
/// statement, the source's voxel size and provenance record, depth, cell count, distinct voxels);
/// then the hash seeds, the root's flags, the cell and offset tables, the block grid and block
/// count, and the voxel and normal textures (arrays and strings preceded by their lengths; a
/// distance-only ADF's normal texture is empty, so its digest differs from the one with normals).
/// @note Stable for a given format version (ADF_FORMAT_VERSION). The META fields are listed once,
/// for the writer and this digest (src/adf/detail/meta_fields.h); a new field of the other
/// sections must be added here too (tests/core/test_io.cpp checks every field counts).
[[nodiscard]] std::uint64_t contentDigest(const Adf& adf);

/// @brief @p digest as 16 lower-case hex digits, the form `adf info` and Python show.
[[nodiscard]] std::string digestHex(std::uint64_t digest);

} // namespace adf
