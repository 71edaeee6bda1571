#pragma once

// Internals of the OpenVDB plugin shared by its .cpp files (OpenVDB types; not installed).

#include <adf/core/error.h>
#include <adf/mesh/mesh_io.h>
#include <adf/openvdb/level_set.h>
#include <adf/openvdb/source_field.h>

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>
#include <vector>

namespace adf::vdb::detail {

/// "name.vdb" for messages: the file name without its folders.
[[nodiscard]] std::string baseName(const std::string& path);

/// floor(a / b) for b > 0, also for negative a.
[[nodiscard]] inline std::int64_t floorDiv(std::int64_t a, std::int64_t b) {
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

// validate.cpp: what every level set passes before it is used.

/// "'name'"
[[nodiscard]] std::string inQuotes(const std::string& s);
/// "grid 'name' in where" (or "in memory"), how messages name a grid.
[[nodiscard]] std::string gridLabel(const std::string& name, const std::string& where);
/// Voxel size of a transform that is linear, uniform, unrotated and unmirrored, with a voxel size
/// in [1e-5, 1e5]. @throw InputError naming @p label otherwise
double checkTransform(const openvdb::math::Transform& xform, const std::string& label);
/// @throw InputError naming the grid unless it is a float or double grid
void requireFloatOrDouble(const openvdb::GridBase& grid, const std::string& where);
/// A grid of any type as a validated float level set (double grids are converted).
/// @throw InputError naming the grid, its class, type, transform or the first bad value
[[nodiscard]] openvdb::FloatGrid::Ptr asFloatLevelSet(const openvdb::GridBase::ConstPtr& base,
                                                      const std::string& where);
/// The same for a grid the caller hands over (a grid just read): a float grid held by no one else
/// is validated and kept, not copied.
[[nodiscard]] openvdb::FloatGrid::Ptr asFloatLevelSet(openvdb::GridBase::Ptr&& owned,
                                                      const std::string& where);

// vdb_preflight.cpp

/// A grid of a VDB file as the preflight found it.
struct PreflightGrid {
    std::string name;       ///< as stored (OpenVDB's unique name)
    std::string type;       ///< tree type, e.g. "Tree_float_5_4_3"
    std::string instanceOf; ///< the grid whose tree this one shares, or empty
    std::uint64_t gridPos = 0, blockPos = 0, endPos = 0;
    /// Bytes OpenVDB allocates for its tree's nodes (float and double trees; 0 for others).
    std::uint64_t nodeBytes = 0;
};

/// Walks every byte of the VDB file at @p path that OpenVDB's reader trusts (header, metadata,
/// descriptors, transforms; topology and compressed buffers of float and double trees), checking
/// every size against the bytes present and what the layout implies, before OpenVDB reads it.
/// @throw FormatError naming @p where
std::vector<PreflightGrid> preflightVdb(const std::string& path, const std::string& where);

// vdb_file.cpp

/// @throw IoError "importLevelSet: cannot open '<path>': no such file" (or "not a regular file")
void requireRegularFile(const std::string& path);
/// "a, b, c", or "none" for no names.
[[nodiscard]] std::string joinNames(const std::vector<std::string>& names);
/// The error for a grid @p gridName that the file @p where does not hold, listing @p levelSets.
[[nodiscard]] InputError noSuchGrid(const std::string& where, const std::string& gridName,
                                    const std::vector<std::string>& levelSets);
/// When no grid is named: the file @p where must hold exactly one level set.
/// @param levelSets  its level sets' names, quoted; @param grids  every grid, described
/// @throw InputError "... holds no level set (grids: ...)" or "... holds N level sets (...); name
///        the one to read (--grid)"
void requireOneLevelSet(const std::string& where, const std::vector<std::string>& levelSets,
                        const std::vector<std::string>& grids);

/// The grid @p gridName (or the file's only level set when empty) of the VDB file at @p path,
/// preflighted, refused from its metadata unless it is a float or double grid, and read by
/// OpenVDB; @p where names the file in messages. Running out of memory while reading it is the
/// file's fault: an InputError naming it.
/// @throw IoError, FormatError, InputError
[[nodiscard]] openvdb::GridBase::Ptr
readGridFile(const std::string& path, const std::string& gridName, const std::string& where);

/// Write @p grid alone into the .vdb file @p path, atomically (a temporary file renamed into
/// place). @throw IoError "<who>: cannot write <path>: ..." if OpenVDB cannot write it
void writeGridFile(const openvdb::GridBase::Ptr& grid, const std::string& path,
                   const std::string& who);

// nanovdb_file.cpp

/// The level set @p gridName (or the file's only level set when empty) of the NanoVDB file at
/// @p path as an OpenVDB grid (nanovdb::nanoToOpenVDB), after checking the file's segment headers
/// against its size, the grid's nodes against its buffer, and NanoVDB's own validation (stored
/// checksum included); @p where names the file in messages. The grid must be a level set of
/// float, double, Fp4, Fp8, Fp16 or FpN values.
/// @throw IoError, FormatError (truncated, wrong magic, corrupt), InputError (no such grid, not a
///        level set, not float values, too large)
[[nodiscard]] openvdb::GridBase::Ptr
readNanoGridFile(const std::string& path, const std::string& gridName, const std::string& where);

/// The level set @p gridName of the .vdb or .nvdb file at @p path (readGridFile or
/// readNanoGridFile by its extension), validated as a float level set (asFloatLevelSet).
/// @throw as those
[[nodiscard]] openvdb::FloatGrid::Ptr
readLevelSetFile(const std::string& path, const std::string& gridName, const std::string& where);

// band_extension.cpp: the band extended over the domain cube.

/// What an extension computed: the near grid (active values = the near field), the mid lattices
/// (finest first) and the far lattice (none when the near grid covers the whole box).
struct Extension {
    openvdb::FloatGrid::Ptr nearGrid;
    std::vector<MidLattice> mids;
    FarLattice far;
};

/// Bytes the extension of @p band with @p method and far spacing @p s over index box @p box will
/// hold at its peak (estimated from the band's active voxels; the far lattice and dense methods
/// exactly).
[[nodiscard]] double extensionPeakBytes(const openvdb::FloatGrid& band, ExtendMethod method, int s,
                                        const openvdb::CoordBBox& box);

// mesh_to_volume.cpp, winding_sign.cpp: meshes to bands.

/// MeshSign::Auto decided: Winding unless @p topology is closed.
[[nodiscard]] MeshSign autoSign(const MeshTopology& topology);

/// Signs the unsigned band @p band of @p mesh by generalised winding numbers: its active voxels,
/// its leaves' inactive voxels and its tiles (winding_sign.cpp says where w is evaluated).
void signByWindingNumbers(openvdb::FloatGrid& band, const TriangleMesh& mesh);

/// Extend @p band over index box @p box whose min corner (the domain's) is voxel @p origin: with
/// fast sweeping and s > 1, the band itself as the near grid, mid lattices 4, 16, 64... voxels
/// apart below s and a far lattice s voxels apart, from @p origin (source_field.h); with s = 1 or
/// the exact method, every voxel of the box in the near grid.
/// @p mesh (may be null) is the mesh the band was made from, signed by @p sign, for the exact
/// method.
[[nodiscard]] Extension extendBand(const openvdb::FloatGrid::Ptr& band,
                                   const ExtendOptions& options, int s,
                                   const openvdb::CoordBBox& box, const openvdb::Coord& origin,
                                   const TriangleMesh* mesh, MeshSign sign);

/// Voxels of index box @p box that @p extension leaves without a finite distance (inactive, not
/// finite or still "unknown"), and the first of them in @p first. Costs the box for extensions
/// that cover every voxel, the near grid for two-level ones.
[[nodiscard]] std::uint64_t countUncovered(const Extension& extension,
                                           const openvdb::CoordBBox& box, openvdb::Coord& first);

/// ExtendOptions::farSpacing resolved for a cube @p cubeVoxels on a side.
/// @throw InputError on a bad request
[[nodiscard]] int farSpacingFor(int requested, double cubeVoxels);

/// Exact extension (see ExtendMethod::Exact): signed distances to @p mesh (or, if null, to the
/// zero iso-surface of @p band) over index box @p box; the band's own values are kept. A mesh
/// signed other than by flood fill (@p sign) gives unsigned distances that take the band's sign.
[[nodiscard]] openvdb::FloatGrid::Ptr extendExact(const openvdb::FloatGrid& band,
                                                  const TriangleMesh* mesh, MeshSign sign,
                                                  const openvdb::CoordBBox& box);

// import.cpp

/// Build the ImportedField of a validated float level set; @p mesh (may be null) is the mesh it
/// was made from, used by the exact extension, and @p sign how that mesh's band was signed: a
/// band not flood filled by OpenVDB (Winding, Unsigned) keeps every sign it holds.
[[nodiscard]] ImportedField makeField(openvdb::FloatGrid::Ptr band, const ExtendOptions& extend,
                                      const std::string& where, const TriangleMesh* mesh,
                                      MeshSign sign = MeshSign::Flood);

} // namespace adf::vdb::detail
