#pragma once

#include <adf/pack/packed_adf.h>

#include <cstdint>
#include <string>
#include <vector>

namespace adf {

/// @brief Encode @p adf as the bytes of a .adf file.
///
/// Layout (little-endian): 8-byte magic "ADFFIELD", u32 format version (ADF_FORMAT_VERSION;
/// decodeAdf reads every version from 1 on, see the history in adf_file.cpp),
/// u32 endianness tag 0x01020304, u32 section count, u32 CRC-32 of the section table, then the
/// section table (per section: 4-byte tag, u32 CRC-32 of the payload, u64 offset, u64 size) and
/// the payloads. Sections: META (frame, build options, bound, timings, source), HASH (seeds, cell
/// table, offset table), TEXR (block dims, voxels, normals).
[[nodiscard]] std::vector<std::uint8_t> encodeAdf(const Adf& adf);

/// @brief Decode and fully validate .adf bytes; @p name is used in error messages.
/// @throw FormatError naming what is wrong (truncated, bad magic, a version this build does not
///        read, checksum, inconsistent section)
[[nodiscard]] Adf decodeAdf(const std::vector<std::uint8_t>& bytes, const std::string& name);

/// @brief Write @p adf to @p path atomically (temporary file in the same folder, then rename).
/// @throw IoError if the file cannot be written
void saveAdf(const Adf& adf, const std::string& path);

/// @brief Read and validate a .adf file.
/// @throw IoError if it cannot be read; FormatError if its bytes are wrong
[[nodiscard]] Adf loadAdf(const std::string& path);

/// @brief Write @p bytes to @p path atomically: a temporary file beside it, then rename. Shared by
/// every writer of the project (ADF, VDB, images), so none leaves a partial file.
void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes);

/// @brief CRC-32 (IEEE 802.3, the polynomial of zlib) of @p size bytes.
[[nodiscard]] std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

} // namespace adf
