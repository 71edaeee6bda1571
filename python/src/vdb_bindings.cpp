// The OpenVDB part of the _adf extension: .vdb level sets and meshes in (band extension, then the
// top-down build of Bastos & Celes 2008, sections 2-3), ADFs out as narrow-band level sets (.vdb,
// or NanoVDB .nvdb).
//
// It uses only the plugin's OpenVDB-free API (adf/openvdb/level_set.h), so no OpenVDB header is
// compiled here. pyopenvdb grids reach it as files: the Python layer writes them with
// pyopenvdb.write and reads exports back with pyopenvdb.read (PLATFORM.md: the robust route; the
// Boost.Python object is never touched from C++).

#include "bindings.h"

#include <adf/core/error.h>
#include <adf/core/threads.h>
#include <adf/openvdb/check.h>
#include <adf/openvdb/level_set.h>
#include <adf/pack/adf_info.h>
#include <adf/query/continuity.h>

#include <pybind11/stl.h>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace adf::python {

namespace {

py::dict meshReport(const vdb::MeshReport& r) {
    py::dict d;
    d["is_mesh"] = r.isMesh;
    d["vertices"] = r.vertices;
    d["triangles"] = r.triangles;
    d["boundary_edges"] = r.boundaryEdges;
    d["non_manifold_edges"] = r.nonManifoldEdges;
    d["voxel_size"] = r.voxelSize;
    d["closed"] = r.isClosed();
    d["sign"] = vdb::meshSignName(r.sign);
    return d;
}

vdb::MeshSign parseSign(const std::string& sign, const char* where) {
    try {
        return vdb::parseMeshSign(sign);
    } catch (const InputError& e) {
        throw InputError(std::string(where) + ": sign: " + e.what());
    }
}

py::tuple convertFilePy(const std::string& path, const std::string& mode, double maxError,
                        double relative, int maxDepth, double isovalue, const std::string& grid,
                        int resolution, double voxelSize, const std::string& extend, int farSpacing,
                        const std::string& sign, bool crackFree, int voxelBits,
                        const std::string& normals, int threads, const py::object& progress) {
    vdb::ConvertOptions options;
    options.build.mode = parseMode(mode, "adf.convert");
    options.build.maxError = maxError;
    options.build.relative = relative;
    options.build.maxDepth = maxDepth;
    options.build.isovalue = isovalue;
    options.build.crackFree = crackFree;
    options.build.voxelBits = voxelBits;
    options.pack.normals = parseNormalSource(normals, "adf.convert: normals");
    options.gridName = grid;
    if (resolution > 0) options.mesh.resolution = resolution; // 0: MeshOptions' default
    options.mesh.voxelSize = voxelSize;
    try {
        options.extend.method = vdb::parseExtendMethod(extend);
    } catch (const InputError& e) {
        throw InputError(std::string("adf.convert: extend: ") + e.what());
    }
    options.extend.farSpacing = farSpacing;
    options.mesh.sign = parseSign(sign, "adf.convert");
    auto adf = std::make_shared<Adf>();
    vdb::ConvertResult result = withProgress(progress, [&](const ProgressFn& fn) {
        return withThreadLimit(threads, [&] { return vdb::convertFile(path, options, fn); });
    });
    *adf = std::move(result.adf);
    py::list warnings;
    for (const auto& w : result.warnings) warnings.append(w);
    return py::make_tuple(adf, warnings, meshReport(result.mesh),
                          vdb::extendMethodName(result.method));
}

py::dict exportVdbPy(const Adf& adf, const std::string& path, double halfWidth, double voxelSize,
                     const std::string& gridName) {
    vdb::ExportOptions options;
    options.halfWidthVoxels = halfWidth;
    options.voxelSize = voxelSize;
    options.gridName = gridName;
    vdb::ExportReport report;
    {
        py::gil_scoped_release release;
        report = vdb::exportLevelSet(adf, path, options);
    }
    py::dict d;
    d["grid_name"] = report.gridName;
    d["voxel_size"] = report.voxelSize;
    d["active_voxels"] = report.activeVoxels;
    d["queries"] = report.queries;
    d["seconds"] = report.seconds;
    return d;
}

py::dict exportNanoVdbPy(const Adf& adf, const std::string& path, const std::string& codec,
                         double tolerance, double halfWidth, double voxelSize,
                         const std::string& gridName) {
    vdb::ExportOptions options;
    options.halfWidthVoxels = halfWidth;
    options.voxelSize = voxelSize;
    options.gridName = gridName;
    vdb::NanoOptions nano;
    try {
        nano.codec = vdb::parseNanoCodec(codec);
    } catch (const InputError& e) {
        throw InputError(std::string("Field.to_nanovdb: codec: ") + e.what());
    }
    nano.tolerance = tolerance;
    vdb::NanoReport report;
    {
        py::gil_scoped_release release;
        report = vdb::exportNanoVdb(adf, path, options, nano);
    }
    py::dict d;
    d["grid_name"] = report.grid.gridName;
    d["voxel_size"] = report.grid.voxelSize;
    d["active_voxels"] = report.grid.activeVoxels;
    d["queries"] = report.grid.queries;
    d["seconds"] = report.grid.seconds;
    d["codec"] = vdb::nanoCodecName(report.codec);
    d["tolerance"] = report.tolerance;
    d["quantisation"] = report.quantisationWorld;
    d["grid_bytes"] = report.gridBytes;
    d["file_bytes"] = report.fileBytes;
    return d;
}

py::dict meshToVdbPy(const std::string& meshPath, const std::string& vdbPath, int resolution,
                     double voxelSize, double halfWidth, const std::string& sign) {
    vdb::MeshOptions options;
    options.sign = parseSign(sign, "mesh_to_vdb");
    options.resolution = resolution;
    options.voxelSize = voxelSize;
    options.halfWidthVoxels = halfWidth;
    vdb::MeshReport report;
    {
        py::gil_scoped_release release;
        report = vdb::meshToLevelSet(meshPath, vdbPath, options);
    }
    return meshReport(report);
}

// What `adf check` does (src/apps/adf/cmd_check.cpp): re-import the recorded source (or
// @p against), re-measure at random points and, for a crack-free ADF, the jumps across faces.
// Unset options keep CheckOptions' defaults, so they are stated once, in C++.
py::dict checkPy(const Adf& adf, const std::string& against, std::optional<std::int64_t> points,
                 std::optional<std::uint64_t> seed) {
    vdb::CheckOptions options;
    if (points) {
        // A negative count cannot reach CheckOptions' unsigned field; checkAdf rejects 0.
        if (*points < 0)
            throw InputError("Field.check: points must be > 0, got " + std::to_string(*points));
        options.points = std::uint64_t(*points);
    }
    if (seed) options.seed = *seed;
    vdb::CheckReport r;
    std::string source;
    std::optional<Continuity> continuity;
    {
        py::gil_scoped_release release;
        const vdb::ImportedField imported = vdb::reimportSource(adf, against);
        r = vdb::checkAdf(adf, *imported.field, options);
        source = imported.source.description;
        if (adf.options.crackFree) continuity = measureContinuity(adf);
    }
    py::dict d;
    d["source"] = source;
    d["seed"] = options.seed;
    d["points"] = r.points;
    d["near_points"] = r.nearPoints;
    d["near_band"] = r.nearBandWorld;
    d["max_error"] = r.maxError;
    d["max_error_near"] = r.maxErrorNear;
    d["bound"] = adf.bound.absolute;
    d["relative_bound"] = adf.bound.relative;
    d["bound_statement"] = boundStatement(adf);
    d["worst_ratio"] = r.worstRatio;
    d["worst_point"] = py::make_tuple(r.worstPoint.x, r.worstPoint.y, r.worstPoint.z);
    d["worst_adf"] = r.worstAdf;
    d["worst_source"] = r.worstSource;
    d["violations"] = r.violations;
    d["seconds"] = r.seconds;
    bool passed = r.passed();
    if (continuity) {
        const double tolerance = crackTolerance(adf);
        const bool continuous = continuity->largestExcess <= 0.0;
        py::dict c;
        c["largest_jump"] = continuity->largestJump;
        c["largest_excess"] = continuity->largestExcess;
        c["junctions"] = continuity->junctions;
        c["tolerance"] = tolerance;
        c["passed"] = continuous;
        d["continuity"] = c;
        passed = passed && continuous;
    }
    d["passed"] = passed;
    return d;
}

} // namespace

void bindVdb(py::module_& m) {
    m.def("convert_file", &convertFilePy, py::arg("path"), py::arg("mode"), py::arg("max_error"),
          py::arg("relative"), py::arg("max_depth"), py::arg("isovalue"), py::arg("grid"),
          py::arg("resolution"), py::arg("voxel_size"), py::arg("extend"), py::arg("far_spacing"),
          py::arg("sign"), py::arg("crack_free"), py::arg("voxel_bits"), py::arg("normals"),
          py::arg("threads"), py::arg("progress"));
    m.def("export_vdb", &exportVdbPy, py::arg("adf"), py::arg("path"), py::arg("half_width"),
          py::arg("voxel_size"), py::arg("grid_name"));
    m.def("export_nanovdb", &exportNanoVdbPy, py::arg("adf"), py::arg("path"), py::arg("codec"),
          py::arg("tolerance"), py::arg("half_width"), py::arg("voxel_size"), py::arg("grid_name"));
    m.def("mesh_to_vdb", &meshToVdbPy, py::arg("mesh_path"), py::arg("vdb_path"),
          py::arg("resolution"), py::arg("voxel_size"), py::arg("half_width"), py::arg("sign"));
    m.def("check_adf", &checkPy, py::arg("adf"), py::arg("against"), py::arg("points"),
          py::arg("seed"));
}

} // namespace adf::python
