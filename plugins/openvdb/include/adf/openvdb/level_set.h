#pragma once

/// @file level_set.h
/// @brief VDB level sets and meshes as the core's DistanceField, and ADFs back to VDB: the
/// OpenVDB-free face of the plugin, used by the `adf` program and by Python.
///
/// A narrow-band level set holds true distances only within its band (usually 3 voxels); beyond it
/// the values are clamped to the background. The builder samples the whole domain cube, so the
/// importers extend the field over that cube first (see ExtendMethod and README.md), sparsely: a
/// near grid around the surface and a coarse far lattice (source_field.h says what the field is,
/// piecewise). That field is the one the ADF is built from, and the one its bound is proven
/// against.

#include <adf/build/octree.h>
#include <adf/core/progress.h>
#include <adf/field/distance_field.h>
#include <adf/pack/pack.h>
#include <adf/pack/packed_adf.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace adf::vdb {

/// @brief How the distance field is extended beyond the narrow band.
enum class ExtendMethod : std::uint8_t {
    /// OpenVDB's sparse fast sweeping (tools::maskSdf) from the band's values: an eikonal
    /// solution, first-order accurate; the band's own values are kept.
    FastSweeping = 0,
    /// Exact distances to the zero iso-surface: for meshes, OpenVDB's meshToVolume with a band
    /// wide enough to cover the domain; for VDB files, the same applied to the band's zero
    /// iso-surface (tools::volumeToMesh), with the band's own values kept.
    Exact = 1,
    /// No extension: only allowed when the whole domain lies inside the band (it never does for a
    /// real level set); otherwise importLevelSet throws instead of building from clamped values.
    None = 2
};

/// @brief Name used on the command line and in SourceInfo ("fast-sweeping", "exact", "none").
[[nodiscard]] const char* extendMethodName(ExtendMethod method);
/// @brief Inverse of extendMethodName. @throw InputError on an unknown name
[[nodiscard]] ExtendMethod parseExtendMethod(const std::string& name);

struct ExtendOptions;
/// @brief What SourceInfo::extension records of an extension, so that a check rebuilds the same
/// field: the method's name, and for fast sweeping ":s", the far-field spacing used
/// ("fast-sweeping:4").
[[nodiscard]] std::string extensionRecord(ExtendMethod method, int farSpacing);
/// @brief Set @p options' method and far-field spacing from an extensionRecord. A bare
/// "fast-sweeping" (files written before the two-level extension) means every voxel swept.
/// @throw InputError on anything else
void parseExtensionRecord(const std::string& record, ExtendOptions& options);

/// @brief Options of the band extension.
struct ExtendOptions {
    ExtendMethod method = ExtendMethod::FastSweeping;
    int sweeps = 1; ///< FastSweeping: iterations (each is 8 directional sweeps)
    /// FastSweeping: voxels between the nodes of the far field (a power of two). 1 sweeps every
    /// voxel of the domain cube with the eikonal solver. s > 1 sweeps only the band widened by s
    /// voxels that way; beyond it, distances to surface points carried over a lattice s voxels
    /// apart (a vector distance transform), read with trilinear interpolation. That is both faster
    /// ((n/s)^3 nodes for a cube of n^3 voxels) and, away from the surface, more accurate than the
    /// eikonal solution. 0 picks the smallest s >= 2 that leaves at most 128 far-field nodes along
    /// the cube's edge. Neither level is dense over the cube (source_field.h); s = 1 is, and is
    /// refused when it does not fit in memory.
    int farSpacing = 0;
    double marginVoxels = 2.0; ///< empty room added around the band's bounding box, in voxels
    double isovalue = 0.0;     ///< the iso-surface the ADF is for: a positive one beyond the band
                               ///< widens the bounds so the offset surface fits in the domain
};

/// @brief How a mesh conversion tells inside from outside.
enum class MeshSign : std::uint8_t {
    /// Winding when the mesh is not closed (it has boundary or non-manifold edges), Flood when it
    /// is. Self-intersections are not looked for: name Winding for a closed mesh that overlaps
    /// itself.
    Auto = 0,
    /// OpenVDB's meshToVolume: a flood fill from outside the narrow band. Right for closed meshes
    /// of either orientation; for an open mesh the fill leaks through every hole and the field may
    /// come out positive everywhere.
    Flood = 1,
    /// Generalised winding numbers (WindingNumbers, winding_number.h): inside where |w| >= 1/2,
    /// for open meshes, meshes with holes, overlapping ones and triangle soups; the magnitudes are
    /// OpenVDB's unsigned distances to the triangles. A hole is closed where w crosses 1/2, so the
    /// field jumps there from -d to +d (d > 0, the distance to the hole's rim); the zero
    /// iso-surface of the ADF caps the hole. Triangles must face one way (either way); a flipped
    /// triangle in a consistently facing mesh is a small hole.
    Winding = 2,
    /// No sign: OpenVDB's unsigned distance to the triangles, for surfaces with no inside (sheets,
    /// scans of one side). Its zero iso-surface is the mesh itself, where the distance has a kink;
    /// draw and mesh it at a positive isovalue (a shell of that thickness around the mesh).
    Unsigned = 3
};

/// @brief Name used on the command line, in Python and in the provenance ("auto", "flood",
/// "winding", "unsigned").
[[nodiscard]] const char* meshSignName(MeshSign sign);
/// @brief Inverse of meshSignName. @throw InputError on an unknown name
[[nodiscard]] MeshSign parseMeshSign(const std::string& name);

/// @brief What a mesh import found (zero-initialised for VDB files).
struct MeshReport {
    bool isMesh = false;
    std::uint64_t vertices = 0;
    std::uint64_t triangles = 0;
    std::uint64_t boundaryEdges = 0;    ///< > 0: the mesh is open
    std::uint64_t nonManifoldEdges = 0; ///< > 0: the mesh is not a 2-manifold
    double voxelSize = 0.0;             ///< world units
    MeshSign sign = MeshSign::Flood;    ///< the sign used (never Auto)
    [[nodiscard]] bool isClosed() const { return boundaryEdges == 0 && nonManifoldEdges == 0; }
};

/// @brief An imported source: the extended field, what to record about it, and what it cost.
struct ImportedField {
    /// The sparse source field (vdb::SourceField, source_field.h): the band's near grid and the
    /// far lattice, piecewise trilinear on the source voxels; its domain() is the ADF's cube.
    std::unique_ptr<DistanceField> field;
    SourceInfo source; ///< file, voxel size, provenance (VdbProvenance)
    ExtendMethod method = ExtendMethod::FastSweeping;
    double extendSeconds = 0.0;   ///< wall-clock time of the band extension
    double loadSeconds = 0.0;     ///< reading (and meshing) before the extension
    std::uint64_t bandVoxels = 0; ///< active voxels of the source band
    std::uint64_t nearVoxels = 0; ///< active voxels of the near grid (the band; the whole cube
                                  ///< for the extensions that compute every voxel)
    std::uint64_t midNodes = 0;   ///< nodes of the mid lattices (0: none)
    std::uint64_t farNodes = 0;   ///< nodes of the far lattice (0: the near grid covers the cube)
    std::uint64_t fieldBytes = 0; ///< memory the field holds (near grid, far lattice, masks)
    double bandHalfWidth = 0.0;   ///< background of the source, world units
    double isovalue = 0.0;        ///< the isovalue the domain was chosen for: ExtendOptions's,
                                  ///< or one voxel for a mesh's unsigned distance given none
    int farSpacing = 1;           ///< fast sweeping: voxels between far-field nodes
    MeshReport mesh;
    /// The ADF's domain cube, decided once by the import (the field's domain()).
    [[nodiscard]] Frame frame() const { return *field->domain(); }
};

/// @brief Read a level set from a .vdb file (or, for a path ending in .nvdb, a NanoVDB file: a
/// float, double, Fp4, Fp8, Fp16 or FpN level set whose checksum, as stored, and structure are
/// verified, then converted with nanovdb::nanoToOpenVDB) and extend it over the ADF's domain cube.
/// Both kinds of file then pass the same validation.
/// @param gridName  grid to read; empty = the only level set in the file
/// @throw IoError if the file cannot be opened; FormatError if it is not a VDB file or is
///        truncated; InputError (naming the grid and file) if the grid is missing (the message
///        lists the level sets present), if the file holds several level sets and none was named,
///        if the grid is a fog volume or of another class, holds vectors or integers, has a
///        non-uniform, rotated or non-linear transform, is empty, holds NaN or infinite values, or
///        has a voxel size outside [1e-5, 1e5]. Double grids are accepted (converted to float).
[[nodiscard]] ImportedField importLevelSet(const std::string& path,
                                           const std::string& gridName = {},
                                           const ExtendOptions& extend = {});

/// @brief Voxel size of a mesh conversion.
struct MeshOptions {
    int resolution = 244;         ///< voxels along the longest side of the mesh's bounding box;
                                  ///< 244 keeps the domain cube (band + margin) at 256^3
    double voxelSize = 0.0;       ///< world units; > 0 overrides resolution
    double halfWidthVoxels = 3.0; ///< narrow band of the intermediate level set
    MeshSign sign = MeshSign::Auto;
};

/// @brief Read a mesh (see readMesh), make a level set of it with OpenVDB's meshToVolume, signed
/// as MeshOptions::sign says, and extend it like importLevelSet. The sign used is recorded in
/// the provenance (VdbProvenance::sign) and the description. For MeshSign::Unsigned without an
/// isovalue (ExtendOptions::isovalue 0), the isovalue is one voxel (ImportedField::isovalue).
/// @throw as readMesh; InputError if the resolution or voxel size is out of range
[[nodiscard]] ImportedField importMesh(const std::string& path, const MeshOptions& mesh = {},
                                       const ExtendOptions& extend = {});

/// @brief Mesh to narrow-band level set written as a .vdb file (grid named after the file stem),
/// atomically. Returns what the mesh import found.
/// @throw as importMesh; IoError if the output cannot be written
MeshReport meshToLevelSet(const std::string& meshPath, const std::string& vdbPath,
                          const MeshOptions& mesh = {});

/// @brief Options of exportLevelSet / toLevelSet.
struct ExportOptions {
    double halfWidthVoxels = 3.0; ///< narrow band half width, in voxels (>= 1)
    double voxelSize = 0.0;       ///< world units; 0 = the source's transform (or, without one, the
                                  ///< finest cell of the ADF)
    std::string gridName;         ///< empty = the source's grid name (or "adf")
};

/// @brief What an export wrote.
struct ExportReport {
    std::string gridName;
    double voxelSize = 0.0;
    std::uint64_t activeVoxels = 0;
    std::uint64_t queries = 0; ///< ADF queries made
    double seconds = 0.0;
};

/// @brief Sample @p adf into a narrow-band level set (GRID_LEVEL_SET, background halfWidth *
/// voxelSize, signed flood fill, metadata adf_mode, adf_max_error, adf_error_bound, adf_relative,
/// adf_max_depth, adf_isovalue) and write it to @p outPath atomically: the file appears complete
/// or not at all.
/// @throw InputError on bad options; IoError if the file cannot be written
ExportReport exportLevelSet(const Adf& adf, const std::string& outPath,
                            const ExportOptions& options = {});

/// @brief How a NanoVDB grid stores its values (nanovdb::GridType). The Fp codecs quantise each
/// 8^3 leaf between its own minimum and maximum, rounding to the nearest code (no dithering).
enum class NanoCodec : std::uint8_t {
    Float = 0, ///< 32-bit floats: the values exactly
    Fp16 = 1,  ///< 16 bits a value: error <= range / (2 (2^16 - 1)) of each leaf
    Fp8 = 2,   ///< 8 bits a value: error <= range / (2 (2^8 - 1)) of each leaf
    Fp4 = 3,   ///< 4 bits a value: error <= range / (2 (2^4 - 1)) of each leaf
    /// 1 to 16 bits per leaf, the fewest that keep every value of the leaf within
    /// NanoOptions::tolerance (nanovdb::AbsDiff); a leaf that 16 bits cannot keep within it stays
    /// at 16 bits, so the bound is max(tolerance, the Fp16 bound)
    FpN = 4
};

/// @brief Name used on the command line and in Python ("float", "fp16", "fp8", "fp4", "fpn").
[[nodiscard]] const char* nanoCodecName(NanoCodec codec);
/// @brief Inverse of nanoCodecName (case-insensitive). @throw InputError on an unknown name
[[nodiscard]] NanoCodec parseNanoCodec(const std::string& name);

/// @brief Options of a NanoVDB output.
struct NanoOptions {
    NanoCodec codec = NanoCodec::Float;
    /// FpN: the largest |stored - written| allowed for any value, world units. 0 = half the ADF's
    /// absolute error bound (exportNanoVdb; a quarter voxel if the ADF states none), so the stored
    /// values are within 1.5 times that bound of the ADF's source; a quarter voxel for a level set
    /// (levelSetToNanoVdb), half of the bound `adf convert` gives its ADFs by default.
    double tolerance = 0.0;
};

/// @brief What a NanoVDB output wrote, besides ExportReport's fields.
struct NanoReport {
    ExportReport grid; ///< name, voxel size, active voxels; queries and time of the sampling
    NanoCodec codec = NanoCodec::Float;
    double tolerance = 0.0; ///< FpN: the tolerance used, world units (0 for other codecs)
    /// The largest |stored - written| of any value, world units, from the grid written: half the
    /// largest quantum of its leaves (0 for float; float rounding of the decode comes on top)
    double quantisationWorld = 0.0;
    std::uint64_t gridBytes = 0; ///< bytes of the NanoVDB grid buffer (what a reader holds)
    std::uint64_t fileBytes = 0; ///< bytes of the file
};

/// @brief True if @p path ends in .vdb / .nvdb (case-insensitive).
[[nodiscard]] bool isVdbPath(const std::string& path);
[[nodiscard]] bool isNanoVdbPath(const std::string& path);

/// @brief Sample @p adf into the narrow-band level set of exportLevelSet and write it as a
/// NanoVDB file (nanovdb::openToNanoVDB with @p nano's codec, full checksum, grid name, level set
/// class and transform of the OpenVDB export) to @p outPath atomically. The values written are
/// within NanoReport::quantisationWorld of the ADF's distances at the voxel centres (the bound of
/// @p nano's codec, see NanoCodec); with respect to the ADF's source, within the ADF's own bound
/// plus that.
/// @throw InputError on bad options; IoError if the file cannot be written
NanoReport exportNanoVdb(const Adf& adf, const std::string& outPath,
                         const ExportOptions& options = {}, const NanoOptions& nano = {});

/// @brief Read a level set as importLevelSet reads it (validated the same way) and write it as a
/// NanoVDB file with @p nano's codec, atomically (the source's values, quantised by the codec).
/// @param gridName  grid to read; empty = the only level set in the file
/// @throw as importLevelSet; IoError if the output cannot be written
NanoReport levelSetToNanoVdb(const std::string& inPath, const std::string& outPath,
                             const std::string& gridName = {}, const NanoOptions& nano = {});

/// @brief Everything `adf convert` (and Python's convert) needs.
struct ConvertOptions {
    BuildOptions build;   ///< maxError 0 = half a source voxel; maxDepth <= 0 = so the finest
                          ///< cell is one source voxel (chooseFrame derives it)
    std::string gridName; ///< .vdb inputs: grid to read (empty = the only level set)
    MeshOptions mesh;     ///< mesh inputs
    ExtendOptions extend; ///< its isovalue is taken from build.isovalue
    PackOptions pack;     ///< what is stored beside the voxels (the normal texture or none)
};

/// @brief The ADF and what the import found (the CLI turns an open mesh into a warning).
struct ConvertResult {
    Adf adf;
    MeshReport mesh;
    ExtendMethod method = ExtendMethod::FastSweeping;
    double loadSeconds = 0.0;
    std::vector<std::string> warnings; ///< one line each, for the caller to print (an open
                                       ///< mesh signed by flood fill)
};

/// @brief Import @p path (.vdb level set, or a mesh by extension), extend it, build and pack the
/// ADF, and fill its SourceInfo and timings.extend. Used by `adf convert` and Python.
/// @throw as importLevelSet / importMesh / buildAdf
[[nodiscard]] ConvertResult convertFile(const std::string& path, const ConvertOptions& options = {},
                                        const ProgressFn& progress = {});

/// @brief The warning for an open mesh (@p mesh, read from @p path) signed by flood fill.
[[nodiscard]] std::string openMeshFloodWarning(const std::string& path, const MeshReport& mesh);

/// @brief Re-import the source an ADF was built from, the way it was built (same grid, same mesh
/// voxel size and extension method, read from @p adf.source), or @p againstPath instead if given.
/// @throw as importLevelSet / importMesh
[[nodiscard]] ImportedField reimportSource(const Adf& adf, const std::string& againstPath = {});

} // namespace adf::vdb
