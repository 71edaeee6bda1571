#pragma once

#include <adf/pack/packed_adf.h>

#include <array>
#include <optional>
#include <string>

namespace adf::vdb {

/// @brief What the OpenVDB plugin records of a source in SourceInfo::provenance (kind
/// "openvdb"; the core keeps it without reading it): the grid's name, OpenVDB's index-to-world
/// matrix, how the band was extended and how a mesh was signed, so that `adf export` reproduces the
/// grid's frame and name and `adf check` rebuilds the same field.
struct VdbProvenance {
    static constexpr const char* kKind = "openvdb";

    std::string gridName; ///< empty = none
    /// Row-major 4x4, OpenVDB's convention: world = [i j k 1] * M.
    std::optional<std::array<double, 16>> indexToWorld;
    std::string extension; ///< extensionRecord() ("fast-sweeping:8", "exact"); empty = none
    /// Meshes: meshSignName() of the sign used ("flood", "winding", "unsigned"); empty = none
    /// (level sets, and meshes converted before the sign was recorded, which were flood filled).
    std::string sign;

    /// Replaces @p source's provenance with this record.
    void writeTo(SourceInfo& source) const;
    /// The record in @p source; empty when it holds another kind's or none. @throw InputError
    /// when an "openvdb" record's transform is not 16 finite numbers.
    [[nodiscard]] static VdbProvenance readFrom(const SourceInfo& source);
};

} // namespace adf::vdb
