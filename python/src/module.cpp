// The _adf extension module: pybind11 bindings of the adf core, an implementation of Bastos &
// Celes 2008, "GPU-Accelerated Adaptively Sampled Distance Fields" (after Frisken et al. 2000).
//
// The public Python API is the pure-Python package around it (python/adf): it checks arguments,
// converts arrays and documents everything, so this layer stays thin. What lives here:
// - error translation: InputError -> ValueError, FormatError -> adf.FormatError (a ValueError),
//   IoError -> OSError, GpuError -> adf.GpuError (a RuntimeError);
// - the packed ADF as an opaque class (_adf.Adf) with batched queries that release the GIL while
//   TBB spreads the points over threads, and single-point queries through adf::Query (the C++
//   reference the batched path is tested against bit for bit);
// - load / save / encode / decode of .adf files, and analytic shapes built by buildAdf.

#include "bindings.h"

#include <adf/adf.h>

#include <adf/gpu/layout.h>
#include <adf/mesh/contour.h>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace adf::python {

ProgressBridge::ProgressBridge(py::object callback) : mCallback(std::move(callback)) {}

ProgressBridge::~ProgressBridge() = default;

ProgressFn ProgressBridge::function() {
    return [this](const char* stage, double fraction) {
        py::gil_scoped_acquire gil;
        if (mError) throw Abort{};
        // Ctrl-C during a long build: Python's handler only runs when we ask.
        if (PyErr_CheckSignals() != 0) {
            mError.emplace();
            throw Abort{};
        }
        if (mCallback.is_none()) return;
        try {
            mCallback(stage, fraction);
        } catch (py::error_already_set& e) {
            mError.emplace(std::move(e));
            throw Abort{};
        }
    };
}

void ProgressBridge::rethrow() {
    if (mError) throw *mError;
}

Mode parseMode(const std::string& name, const char* where) {
    if (name == "complete") return Mode::Complete;
    if (name == "superficial") return Mode::Superficial;
    throw InputError(std::string(where) + ": mode must be 'complete' or 'superficial', got '" +
                     name + "'");
}

namespace {

/// The three batched query kinds by their Python names.
QueryKind parseKind(const std::string& kind) {
    if (kind == "distance") return QueryKind::Distance;
    if (kind == "gradient") return QueryKind::Gradient;
    if (kind == "normal") return QueryKind::Normal;
    throw InputError("Adf.query_batch: kind must be 'distance', 'gradient' or 'normal', got '" +
                     kind + "'");
}

std::string shapeText(const py::array& a) {
    std::ostringstream s;
    s << '(';
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
    s << (a.ndim() == 1 ? ",)" : ")");
    return s.str();
}

/// Batched query of C-contiguous (N, 3) float64 points; (N,) or (N, 3) float64 results.
py::array queryBatchPy(const Adf& adf, const std::string& kindName,
                       const py::array_t<double, py::array::c_style>& points, int maxLevel) {
    const QueryKind kind = parseKind(kindName);
    if (points.ndim() != 2 || points.shape(1) != 3)
        throw InputError("Adf.query_batch: expected an (N, 3) array of points, got shape " +
                         shapeText(points));
    const auto n = static_cast<std::size_t>(points.shape(0));
    py::array_t<double> out =
        kind == QueryKind::Distance
            ? py::array_t<double>(std::vector<py::ssize_t>{py::ssize_t(n)})
            : py::array_t<double>(std::vector<py::ssize_t>{py::ssize_t(n), 3});
    const double* in = points.data();
    double* result = out.mutable_data();
    if (n > 0) {
        py::gil_scoped_release release;
        queryBatch(adf, kind, in, n, result, maxLevel);
    }
    return std::move(out);
}

/// One point through a fresh adf::Query: the non-batched reference path.
py::object queryOne(const Adf& adf, const std::string& kindName, double x, double y, double z,
                    int maxLevel) {
    const QueryKind kind = parseKind(kindName);
    const Vec3 p(x, y, z);
    if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) { // as queryBatch does
        const double nan = std::numeric_limits<double>::quiet_NaN();
        if (kind == QueryKind::Distance) return py::float_(nan);
        return py::make_tuple(nan, nan, nan);
    }
    Query q(adf, maxLevel);
    if (kind == QueryKind::Distance) return py::float_(q.distance(p));
    const Vec3 v = kind == QueryKind::Gradient ? q.gradient(p) : q.normal(p);
    return py::make_tuple(v.x, v.y, v.z);
}

using ShapeSizes = std::map<std::string, std::vector<double>>;

/// The shapes makeShape knows: {name: {parameter: default numbers}} (adf.shape's defaults).
py::dict shapesPy() {
    py::dict out;
    for (const auto& [name, params] : shapeCatalogue()) {
        py::dict p;
        for (const ShapeParameter& q : params) p[q.name.c_str()] = q.defaults;
        out[name.c_str()] = p;
    }
    return out;
}

AdfPtr buildShape(const std::string& name, const std::array<double, 3>& center,
                  const ShapeSizes& sizes, double margin, const std::string& mode, double maxError,
                  double relative, int maxDepth, double isovalue, int samplesPerAxis,
                  bool crackFree, int voxelBits, const std::string& normals,
                  const py::object& progress) {
    const auto field = makeShape(name, Vec3(center[0], center[1], center[2]), sizes, margin);
    PackOptions pack;
    pack.normals = parseNormalSource(normals, "adf.shape: normals");
    BuildOptions options;
    options.mode = parseMode(mode, "adf.shape");
    options.maxError = maxError;
    options.relative = relative;
    options.maxDepth = maxDepth;
    options.isovalue = isovalue;
    options.samplesPerAxis = samplesPerAxis;
    options.crackFree = crackFree;
    options.voxelBits = voxelBits;
    auto adf = std::make_shared<Adf>();
    withProgress(progress,
                 [&](const ProgressFn& fn) { *adf = buildAdf(*field, options, fn, pack); });
    adf->source.description = field->describe();
    return adf;
}

/// The analytic field's exact distance at @p points (for tests and examples).
/// The iso-surface as (points (N, 3) float64, triangles (M, 3) int64, report dict).
py::tuple contourPy(const Adf& adf, double isovalue, std::optional<double> adaptivity,
                    double tolerance) {
    ContourOptions options;
    options.isovalue = isovalue;
    options.adaptivity = adaptivity;
    options.tolerance = tolerance;
    ContourReport r;
    TriangleMesh mesh;
    {
        py::gil_scoped_release release;
        mesh = contourAdf(adf, options, &r);
    }
    py::array_t<double> points(std::vector<py::ssize_t>{py::ssize_t(mesh.points.size()), 3});
    py::array_t<std::int64_t> triangles(
        std::vector<py::ssize_t>{py::ssize_t(mesh.triangles.size()), 3});
    auto p = points.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < p.shape(0); ++i)
        for (py::ssize_t a = 0; a < 3; ++a) p(i, a) = mesh.points[std::size_t(i)][int(a)];
    auto t = triangles.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < t.shape(0); ++i)
        for (py::ssize_t k = 0; k < 3; ++k)
            t(i, k) = mesh.triangles[std::size_t(i)][std::size_t(k)];
    py::dict report;
    report["isovalue"] = r.isovalue;
    report["lattice_level"] = r.latticeLevel;
    report["spacing"] = r.spacing;
    report["tolerance"] = r.tolerance;
    report["max_residual"] = r.maxResidual;
    report["jump_vertices"] = r.jumpVertices;
    report["split_vertices"] = r.splitClusters;
    report["simplified"] = r.simplified;
    report["contoured_triangles"] = r.contouredTriangles;
    report["collapses"] = r.collapses;
    report["max_sample_residual"] = r.maxSampleResidual;
    report["seconds"] = r.seconds;
    return py::make_tuple(points, triangles, report);
}

py::array shapeDistance(const std::string& name, const std::array<double, 3>& center,
                        const ShapeSizes& sizes, double margin,
                        const py::array_t<double, py::array::c_style>& points) {
    const auto field = makeShape(name, Vec3(center[0], center[1], center[2]), sizes, margin);
    if (points.ndim() != 2 || points.shape(1) != 3)
        throw InputError("shape_distance: expected an (N, 3) array of points, got shape " +
                         shapeText(points));
    const auto n = py::ssize_t(points.shape(0));
    py::array_t<double> out(std::vector<py::ssize_t>{n});
    const double* in = points.data();
    double* result = out.mutable_data();
    {
        py::gil_scoped_release release;
        auto sampler = field->sampler();
        for (py::ssize_t i = 0; i < n; ++i)
            result[i] = sampler->distance(Vec3(in[3 * i], in[3 * i + 1], in[3 * i + 2]));
    }
    return std::move(out);
}

AdfPtr loadPy(const std::string& path) {
    auto adf = std::make_shared<Adf>();
    py::gil_scoped_release release;
    *adf = loadAdf(path);
    return adf;
}

AdfPtr decodePy(const py::bytes& data, const std::string& name) {
    const std::string bytes = data; // copy out while the GIL is held
    auto adf = std::make_shared<Adf>();
    py::gil_scoped_release release;
    *adf = decodeAdf(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), name);
    return adf;
}

py::dict features() {
    py::dict d;
#ifdef ADF_PY_HAVE_OPENVDB
    d["openvdb"] = true;
#else
    d["openvdb"] = false;
#endif
#ifdef ADF_PY_HAVE_TRACE
    d["render_cpu"] = true;
#else
    d["render_cpu"] = false;
#endif
#ifdef ADF_PY_HAVE_GL
    d["render_gl"] = true;
#else
    d["render_gl"] = false;
#endif
#ifdef ADF_PY_HAVE_TETGEN
    d["tetgen"] = true;
#else
    d["tetgen"] = false;
#endif
    d["max_level"] = int(ADF_MAX_LEVEL);
    d["format_version"] = int(ADF_FORMAT_VERSION);
    return d;
}

} // namespace

} // namespace adf::python

PYBIND11_MODULE(_adf, m) {
    namespace py = pybind11;
    using namespace adf;
    using namespace adf::python;

    m.doc() = "Compiled core of the adf package (use `import adf`, not this module).";
    m.attr("__version__") = ADF_PY_VERSION;

    // Exceptions. FormatError derives from ValueError: a corrupt file is bad data handed to us,
    // as json.JSONDecodeError is. GpuError derives from RuntimeError.
    // The two types are kept for the life of the process (never released: a static py::object
    // would be released after the interpreter is finalised).
    static const auto* formatError =
        new py::exception<FormatError>(m, "FormatError", PyExc_ValueError);
    static const auto* gpuError = new py::exception<GpuError>(m, "GpuError", PyExc_RuntimeError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const FormatError& e) {
            PyErr_SetString(formatError->ptr(), e.what());
        } catch (const GpuError& e) {
            PyErr_SetString(gpuError->ptr(), e.what());
        } catch (const IoError& e) {
            PyErr_SetString(PyExc_OSError, e.what());
        } catch (const InputError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        }
    });

    py::class_<Adf, AdfPtr>(m, "Adf", "A packed ADF (opaque; wrapped by adf.Field).")
        .def("info_json", [](const Adf& a) { return infoJson(a); })
        .def("info_text", [](const Adf& a) { return infoText(a); })
        .def("bound_statement", [](const Adf& a) { return boundStatement(a); })
        .def_property_readonly("mode", [](const Adf& a) { return modeName(a.options.mode); })
        .def_property_readonly("error_bound", [](const Adf& a) { return a.bound.absolute; })
        .def_property_readonly("relative_bound", [](const Adf& a) { return a.bound.relative; })
        .def_property_readonly("bound_exact", [](const Adf& a) { return a.bound.exact; })
        .def_property_readonly("crack_free", [](const Adf& a) { return a.options.crackFree; })
        .def_property_readonly("voxel_bits", [](const Adf& a) { return a.voxelBits; })
        .def_property_readonly("normals",
                               [](const Adf& a) {
                                   return normalSourceName(a.hasNormalTexture()
                                                               ? NormalSource::Stored
                                                               : NormalSource::Field);
                               })
        .def_property_readonly("isovalue", [](const Adf& a) { return a.options.isovalue; })
        .def_property_readonly(
            "origin",
            [](const Adf& a) {
                return std::array<double, 3>{a.frame.origin.x, a.frame.origin.y, a.frame.origin.z};
            })
        .def_property_readonly("size", [](const Adf& a) { return a.frame.size; })
        .def_property_readonly("depth", [](const Adf& a) { return a.depth; })
        .def_property_readonly("cell_count", [](const Adf& a) { return a.cellCount; })
        .def_property_readonly("total_bytes", [](const Adf& a) { return a.totalBytes(); })
        .def_property_readonly(
            "content_digest",
            py::cpp_function([](const Adf& a) { return digestHex(contentDigest(a)); },
                             py::call_guard<py::gil_scoped_release>()))
        .def_property_readonly("source_file", [](const Adf& a) { return a.source.file; })
        .def("set_source_file", [](Adf& a, const std::string& file) { a.source.file = file; })
        .def("query_batch", &queryBatchPy, py::arg("kind"), py::arg("points").noconvert(),
             py::arg("max_level"))
        .def("contour", &contourPy, py::arg("isovalue"), py::arg("adaptivity"),
             py::arg("tolerance"))
        .def("query_one", &queryOne, py::arg("kind"), py::arg("x"), py::arg("y"), py::arg("z"),
             py::arg("max_level"))
        .def(
            "save",
            [](const Adf& a, const std::string& path) {
                py::gil_scoped_release release;
                saveAdf(a, path);
            },
            py::arg("path"))
        .def("encode", [](const Adf& a) {
            std::vector<std::uint8_t> bytes;
            {
                py::gil_scoped_release release;
                bytes = encodeAdf(a);
            }
            return py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
        });

    m.def("load", &loadPy, py::arg("path"));
    m.def("decode", &decodePy, py::arg("data"), py::arg("name"));
    m.def("shapes", &shapesPy);
    m.def("build_shape", &buildShape, py::arg("name"), py::arg("center"), py::arg("sizes"),
          py::arg("margin"), py::arg("mode"), py::arg("max_error"), py::arg("relative"),
          py::arg("max_depth"), py::arg("isovalue"), py::arg("samples_per_axis"),
          py::arg("crack_free"), py::arg("voxel_bits"), py::arg("normals"), py::arg("progress"));
    m.def("shape_distance", &shapeDistance, py::arg("name"), py::arg("center"), py::arg("sizes"),
          py::arg("margin"), py::arg("points").noconvert());
    m.def("features", &features);
    bindFrames(m);

#ifdef ADF_PY_HAVE_OPENVDB
    bindVdb(m);
#endif
#ifdef ADF_PY_HAVE_TRACE
    bindRender(m);
#endif
#ifdef ADF_PY_HAVE_TETGEN
    bindTetgen(m);
#endif
}
