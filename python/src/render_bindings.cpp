// The render part of the _adf extension: sphere tracing of a packed ADF (Bastos & Celes 2008,
// section 4) into numpy arrays, on the CPU tracer (adf::trace) or, when the build has it, the
// OpenGL ray caster through a headless EGL context (adf::render).
//
// Each call to the GL backend makes its own offscreen context on the calling thread and releases
// it before returning: slower than a kept context, but a Python caller may come from any thread,
// and a context is current on one thread only.
//
// Morphs (paper section 5) hand the second ADF to the tracer, which interpolates the two distances
// (1 - t) dA + t dB and their normals.

#include "bindings.h"

#include <adf/core/error.h>

#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/image.h>
#include <adf/trace/render_settings.h>
#ifdef ADF_PY_HAVE_GL
#include <adf/gl/gl_context.h>
#include <adf/gl/gl_renderer.h>
#endif

#include <glm/common.hpp>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace adf::python {

namespace {

/// A numpy array that owns @p values (moved to the heap; freed with the array), no copy.
template <class T> py::array ownedArray(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
    auto* heap = new std::vector<T>(std::move(values));
    py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>(std::move(shape), heap->data(), owner);
}

py::dict renderPy(const Adf& adf, int width, int height,
                  const std::optional<std::array<double, 10>>& camera, const std::string& view,
                  double fov, const std::optional<double>& isovalue, int lod,
                  const std::string& normals, const std::string& color, int maxIterations,
                  double tolerance, const std::string& backend, const AdfPtr& morph, double morphT,
                  bool morphFit) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw InputError("adf.render: width and height must be in 1..16384, got " +
                         std::to_string(width) + " x " + std::to_string(height));
    render::RenderSettings settings;
    settings.isovalue = isovalue;
    settings.maxLevel = lod;
    settings.normals = render::parseNormalMode(normals, "adf.render: normals");
    settings.color = render::parseColorMode(color, "adf.render: color");
    settings.maxIterations = maxIterations;
    settings.toleranceWorld = tolerance;
    if (morph) {
        if (!(morphT >= 0.0 && morphT <= 1.0))
            throw InputError("adf.render: t must be in [0, 1], got " + std::to_string(morphT));
        settings.morphT = morphT;
    }
    const auto& backends = render::backendNames();
    if (std::find(backends.begin(), backends.end(), backend) == backends.end())
        throw InputError("adf.render: backend must be 'gl' or 'cpu', got '" + backend + "'");
#ifndef ADF_PY_HAVE_GL
    if (backend == "gl")
        throw InputError("adf.render: this build has no OpenGL renderer (ADF_BUILD_RENDER=OFF); "
                         "use backend='cpu'");
#endif
    render::Camera cam;
    if (camera) {
        const auto& c = *camera;
        cam.eye = Vec3(c[0], c[1], c[2]);
        cam.target = Vec3(c[3], c[4], c[5]);
        cam.up = Vec3(c[6], c[7], c[8]);
        cam.fovYDegrees = c[9];
        render::validateCamera(cam);
    } else {
        if (!(fov > 0.0 && fov < 180.0))
            throw InputError("adf.render: fov must be in (0, 180) degrees, got " +
                             std::to_string(fov));
        Box box = render::surfaceBox(adf);
        if (morph && !morphFit) { // both surfaces in view (they share A's world)
            const Box other = render::surfaceBox(*morph);
            box = {glm::min(box.min, other.min), glm::max(box.max, other.max)};
        }
        cam = render::cameraFor(box, render::parseView(view), double(width) / double(height), fov);
    }

    render::Image image;
    {
        py::gil_scoped_release release;
        if (backend == "cpu") {
            render::CpuTracer tracer(adf);
            if (morph) tracer.setMorph(*morph, morphFit);
            image = tracer.render(cam, settings, width, height);
        } else {
#ifdef ADF_PY_HAVE_GL
            render::OffscreenContext context;
            render::GlRenderer renderer(adf);
            if (morph) renderer.setMorph(*morph, morphFit);
            image = renderer.render(cam, settings, width, height);
#endif
        }
    }
    const py::ssize_t h = height, w = width;
    py::dict d;
    d["rgba"] = ownedArray(std::move(image.rgba), {h, w, 4});
    d["depth"] = ownedArray(std::move(image.depth), {h, w});
    d["normal"] = ownedArray(std::move(image.normal), {h, w, 3});
    d["level"] = ownedArray(std::move(image.level), {h, w});
    d["iterations"] = ownedArray(std::move(image.iterations), {h, w});
    return d;
}

void writePngPy(const py::array_t<std::uint8_t, py::array::c_style>& rgba,
                const std::string& path) {
    if (rgba.ndim() != 3 || rgba.shape(2) != 4)
        throw InputError("adf.write_png: expected an (H, W, 4) uint8 array");
    const auto h = int(rgba.shape(0)), w = int(rgba.shape(1));
    std::vector<std::uint8_t> bytes(rgba.data(), rgba.data() + rgba.size());
    py::gil_scoped_release release;
    render::writePng(bytes, w, h, path);
}

} // namespace

void bindRender(py::module_& m) {
    // The names render() takes, as the C++ side spells and parses them.
    m.def("render_choices", [] {
        py::dict d;
        d["views"] = render::viewNames();
        d["normals"] = render::normalModeNames();
        d["colors"] = render::colorModeNames();
        d["backends"] = render::backendNames();
        return d;
    });
    m.def("render", &renderPy, py::arg("adf"), py::arg("width"), py::arg("height"),
          py::arg("camera"), py::arg("view"), py::arg("fov"), py::arg("isovalue"), py::arg("lod"),
          py::arg("normals"), py::arg("color"), py::arg("max_iterations"), py::arg("tolerance"),
          py::arg("backend"), py::arg("morph"), py::arg("t"), py::arg("morph_fit"));
    m.def("write_png", &writePngPy, py::arg("rgba").noconvert(), py::arg("path"));
}

} // namespace adf::python
