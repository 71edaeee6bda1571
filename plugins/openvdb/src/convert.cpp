// One call from a path to a packed ADF: import (VDB level set or mesh), band extension, top-down
// build and packing (Bastos & Celes 2008, sections 2-3). Free of OpenVDB types, so the CLI and the
// Python module compile fast.

#include <adf/build/builder.h>
#include <adf/core/error.h>
#include <adf/mesh/mesh_io.h>
#include <adf/openvdb/level_set.h>
#include <adf/openvdb/provenance.h>
#include <adf/pack/pack.h>

#include <adf/gpu/layout.h>

#include <filesystem>
#include <sstream>

namespace adf::vdb {

namespace {

ImportedField importAny(const std::string& path, const std::string& gridName,
                        const MeshOptions& mesh, const ExtendOptions& extend) {
    if (isMeshPath(path)) return importMesh(path, mesh, extend);
    if (!gridName.empty() || isVdbPath(path) || isNanoVdbPath(path))
        return importLevelSet(path, gridName, extend);
    // Unknown extension: try VDB, whose reader says clearly when it is not one.
    return importLevelSet(path, gridName, extend);
}

} // namespace

ConvertResult convertFile(const std::string& path, const ConvertOptions& options,
                          const ProgressFn& progress) {
    ExtendOptions extend = options.extend;
    extend.isovalue = options.build.isovalue;
    if (progress) progress("import", 0.0);
    ImportedField imported = importAny(path, options.gridName, options.mesh, extend);
    if (progress) progress("import", 1.0);

    BuildOptions build = options.build;
    build.isovalue = imported.isovalue;
    if (build.maxError <= 0.0) build.maxError = 0.5 * imported.source.voxelSize;
    // maxDepth <= 0: the builder goes down to one source voxel, in the domain the import chose.
    ConvertResult result;
    result.adf = buildAdf(*imported.field, build, progress, options.pack);
    result.adf.source = imported.source;
    result.adf.timings.extend = imported.extendSeconds;
    result.mesh = imported.mesh;
    result.method = imported.method;
    result.loadSeconds = imported.loadSeconds;
    if (imported.mesh.isMesh && !imported.mesh.isClosed() && imported.mesh.sign == MeshSign::Flood)
        result.warnings.push_back(openMeshFloodWarning(path, imported.mesh));
    return result;
}

std::string openMeshFloodWarning(const std::string& path, const MeshReport& mesh) {
    std::ostringstream s;
    s << std::filesystem::path(path).filename().string() << " is not closed (" << mesh.boundaryEdges
      << " boundary edges, " << mesh.nonManifoldEdges
      << " non-manifold edges): a flood fill's inside/outside signs may be wrong; sign it by "
         "winding numbers (sign auto or winding)";
    return s.str();
}

ImportedField reimportSource(const Adf& adf, const std::string& againstPath) {
    const SourceInfo& src = adf.source;
    const VdbProvenance provenance = VdbProvenance::readFrom(src);
    ExtendOptions extend;
    extend.isovalue = adf.options.isovalue;
    if (!provenance.extension.empty()) parseExtensionRecord(provenance.extension, extend);
    const std::string path = againstPath.empty() ? src.file : againstPath;
    if (path.empty())
        throw InputError("reimportSource: the ADF records no source file; name one (--against)");
    MeshOptions mesh;
    mesh.voxelSize = src.voxelSize; // rebuild the mesh's level set on the same lattice
    // Files from before the sign was recorded were flood filled.
    mesh.sign = provenance.sign.empty() ? MeshSign::Flood : parseMeshSign(provenance.sign);
    return importAny(path, provenance.gridName, mesh, extend);
}

} // namespace adf::vdb
