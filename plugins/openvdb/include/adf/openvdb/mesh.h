#pragma once

/// @file mesh.h
/// @brief Small readers of triangle meshes (OFF, OBJ, STL ascii and binary, PLY ascii and binary
/// little-endian) and the closedness test that decides whether inside/outside signs can be trusted.
/// Free of OpenVDB types.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace adf::vdb {

/// @brief An indexed triangle mesh; polygons are split into triangle fans on reading.
struct TriangleMesh {
    std::vector<std::array<float, 3>> points;            ///< world units
    std::vector<std::array<std::uint32_t, 3>> triangles; ///< indices into points
};

/// @brief Edge statistics of a mesh: a closed 2-manifold has every edge shared by two triangles.
struct MeshTopology {
    std::uint64_t boundaryEdges = 0;       ///< edges used by one triangle only
    std::uint64_t nonManifoldEdges = 0;    ///< edges used by three triangles or more
    std::uint64_t degenerateTriangles = 0; ///< triangles with a repeated vertex
    [[nodiscard]] bool isClosed() const { return boundaryEdges == 0 && nonManifoldEdges == 0; }
};

/// @brief Read a mesh; the format comes from the extension (.off, .obj, .stl, .ply, any case).
/// STL vertices are welded (bit-identical positions merged) so that edges can be counted.
/// @throw IoError if the file cannot be read; FormatError naming the file, line or byte offset if
///        its contents are malformed (bad header, index out of range, non-finite coordinate,
///        truncated binary data, big-endian PLY); InputError if the extension is unknown or the
///        mesh has no triangles
[[nodiscard]] TriangleMesh readMesh(const std::string& path);

/// @brief Decode the bytes of a mesh file held in memory, as readMesh() does a file.
/// @param name  a file name: its extension picks the format; it names the mesh in messages
/// @throw FormatError and InputError as readMesh()
[[nodiscard]] TriangleMesh decodeMesh(const std::vector<char>& bytes, const std::string& name);

/// @brief True if @p path has a mesh extension that readMesh() knows.
[[nodiscard]] bool isMeshPath(const std::string& path);

/// @brief Longest side of @p mesh's bounding box, world units (0 for a mesh without points).
[[nodiscard]] double longestSide(const TriangleMesh& mesh);

/// @brief Count boundary, non-manifold edges and degenerate triangles of @p mesh.
[[nodiscard]] MeshTopology meshTopology(const TriangleMesh& mesh);

/// @brief Write @p mesh as a binary little-endian PLY, or as ASCII OFF/OBJ/STL/PLY by the
/// extension of @p path (for tests and conversions); written atomically.
/// @param binary  for .ply and .stl: binary (true) or ASCII (false)
/// @throw IoError if the file cannot be written; InputError on an unknown extension
void writeMesh(const TriangleMesh& mesh, const std::string& path, bool binary = false);

} // namespace adf::vdb
