// adf render: ray-cast an ADF (paper section 4) to a PNG or an EXR with its AOVs, on the GPU
// through an EGL offscreen context or on the CPU with the reference tracer.

#include "cli.h"

#include <adf/adf.h>
#include <render/camera.h>
#include <render/cpu_tracer.h>
#include <render/image.h>
#include <render/render_settings.h>
#include <render/scene.h>
#ifdef ADF_HAVE_GL
#include <render/gl_context.h>
#include <render/gl_renderer.h>
#endif
#ifdef ADF_HAVE_OPENEXR
#include <adf/openexr/exr_image.h>
#endif

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

namespace adf::cli {

namespace {

/// Is @p pattern a printf pattern with exactly one integer conversion (%d, %03d) and no other?
bool isFramePattern(const std::string& pattern) {
    int conversions = 0;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            ++i;
            continue;
        }
        std::size_t j = i + 1;
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j]))) ++j;
        if (j >= pattern.size() || pattern[j] != 'd' || j - i > 4) return false;
        ++conversions;
        i = j;
    }
    return conversions == 1;
}

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

} // namespace

int runRender(const std::vector<std::string>& args) {
    CLI::App app{"Ray-cast an ADF by sphere tracing (Bastos & Celes 2008, section 4) into a PNG, "
                 "or an EXR with colour, depth (Z), normal (N.X N.Y N.Z), cell level and "
                 "iteration channels. A camera inside the solid sees it at depth 0; an isovalue "
                 "outside the distances the ADF holds is an error.",
                 "adf render"};
    std::string file, output, cameraText, view = "iso", normals = "smooth", color = "shade";
    std::string backend = "gl";
    int width = 512, height = 512;
    render::RenderSettings settings;
    double isovalue = 0.0, fov = 40.0;
    std::string sceneFile;
    app.add_option("file", file, ".adf file (or give --scene)");
    app.add_option("-o,--output", output, "output image: .png or .exr")->required();
    app.add_option("--scene", sceneFile,
                   "scene JSON naming the volumes, camera, image and effects (see "
                   "examples/scenes); only -o and --backend may be given with it");
    app.add_option("--width", width, "image width in pixels")->capture_default_str();
    app.add_option("--height", height, "image height in pixels")->capture_default_str();
    auto* camOpt = app.add_option("--camera", cameraText,
                                  "eye x,y,z, target x,y,z, up x,y,z, fov degrees (world units)");
    app.add_option("--view", view, "preset fitted to the surface: front, back, side, top, iso")
        ->capture_default_str()
        ->excludes(camOpt);
    app.add_option("--fov", fov, "vertical field of view of --view, degrees")
        ->capture_default_str();
    auto* isoOpt = app.add_option("--isovalue", isovalue,
                                  "iso-surface to draw (world units; offset surfaces)");
    app.add_option("--lod", settings.maxLevel, "LOD cap: deepest octree level used (-1 = none)")
        ->capture_default_str();
    app.add_option("--normals", normals, "smooth (normal texture) or cell (cell gradients)")
        ->capture_default_str()
        ->check(CLI::IsMember({"smooth", "cell"}));
    app.add_option("--color", color, "shade, level (colour by cell level) or iterations")
        ->capture_default_str()
        ->check(CLI::IsMember({"shade", "level", "iterations"}));
    app.add_option("--max-iterations", settings.maxIterations,
                   "cells a ray may visit (morphs: sphere-tracing steps)")
        ->capture_default_str();
    app.add_option("--tolerance", settings.toleranceWorld,
                   "hit tolerance of morphs and shadow rays, world units, > the error bound (0 "
                   "= automatic)")
        ->capture_default_str();
    std::string morphFile;
    double morphT = 0.5;
    int frames = 0;
    bool fitMorph = false;
    app.add_option(
        "--morph", morphFile,
        "second .adf: draw (1 - t) dA + t dB (paper section 5; complete ADFs are exact)");
    app.add_option("--t", morphT, "morph weight of the second ADF, in [0, 1]")
        ->capture_default_str();
    app.add_option("--frames", frames,
                   "render a morph sequence of N frames, t = 0..1; -o then holds a printf "
                   "pattern such as morph_%03d.png");
    app.add_flag(
        "--fit-morph", fitMorph,
        "move and scale the second ADF's surface box onto the first's (unrelated sources)");
    app.add_flag("--bounds-check", settings.boundsCheck,
                 "range-check every GPU buffer read; bad reads draw magenta (debugging)");
    bool compute = false;
    app.add_flag("--compute", compute,
                 "gl: ray-cast with the compute shader instead of the fragment shader (colour "
                 "only, PNG; for measuring one against the other)");
    app.add_option("--backend", backend, "gl (OpenGL, headless through EGL) or cpu")
        ->capture_default_str()
        ->check(CLI::IsMember({"gl", "cpu"}));
    if (const int code = parse(app, args); code >= 0) return code;
    std::optional<render::Scene> scene;
    if (!sceneFile.empty()) {
        for (const char* opt : {"file", "--width", "--height", "--camera", "--view", "--fov",
                                "--isovalue", "--lod", "--normals", "--color", "--max-iterations",
                                "--tolerance", "--morph", "--t", "--frames", "--fit-morph"})
            if (app.count(opt))
                throw UsageError(std::string(opt) + " cannot be given with --scene");
        scene = render::loadScene(sceneFile);
        file = scene->volumeA;
        if (scene->volumeB) morphFile = *scene->volumeB;
        width = scene->width;
        height = scene->height;
        const bool boundsCheck = settings.boundsCheck;
        settings = scene->settings;
        settings.boundsCheck = boundsCheck;
        if (settings.morphT) morphT = *settings.morphT;
        fitMorph = scene->fitMorph;
        frames = scene->morphFrames;
    } else if (file.empty()) {
        throw UsageError("give an .adf file or --scene");
    }

    const bool exr = endsWith(output, ".exr");
    if (compute && (exr || backend != "gl"))
        throw UsageError("--compute renders colour only, with --backend gl, into a PNG");
    if (!exr && !endsWith(output, ".png"))
        throw UsageError("output '" + output + "' must end in .png or .exr");
#ifndef ADF_HAVE_OPENEXR
    if (exr) throw UsageError("this build has no EXR support (ADF_PLUGIN_OPENEXR=OFF)");
#endif
    if (sameFile(file, output)) throw InputError("output " + output + " is the input file");
    if (isoOpt->count()) settings.isovalue = isovalue;
    settings.normals = normals == "cell" ? render::NormalMode::Cell : render::NormalMode::Smooth;
    settings.color = color == "level"        ? render::ColorMode::Level
                     : color == "iterations" ? render::ColorMode::Iterations
                                             : render::ColorMode::Shade;
    if (width <= 0 || height <= 0) throw InputError("image size must be positive");

    const Adf adf = loadAdf(file);
    std::optional<Adf> adfB;
    if (!morphFile.empty()) {
        if (sameFile(morphFile, output)) throw InputError("output " + output + " is an input file");
        adfB = loadAdf(morphFile);
        if (adfB->options.mode == Mode::Superficial || adf.options.mode == Mode::Superficial)
            std::fprintf(stderr,
                         "adf render: note: a superficial input bounds its error only relative to "
                         "its distance; the morph steps by (1 - relative) x distance and may be "
                         "less exact where the two fields disagree in sign\n");
    }
    if (frames < 0 || (frames > 0 && !adfB)) throw UsageError("--frames needs --morph and N >= 1");
    if (frames > 0 && !isFramePattern(output))
        throw UsageError("with --frames, -o must be a printf pattern such as morph_%03d.png");
    if (adfB) settings.morphT = morphT;
    const render::Camera camera =
        scene             ? render::sceneCamera(*scene, render::surfaceBox(adf))
        : camOpt->count() ? render::parseCamera(cameraText)
                          : render::cameraFor(render::surfaceBox(adf), render::parseView(view),
                                              double(width) / double(height), fov);
    const int count = frames > 0 ? frames : 1;
    std::vector<std::string> outputs;
    for (int f = 0; f < count; ++f) {
        if (frames > 0) {
            char name[4096];
            std::snprintf(name, sizeof name, output.c_str(), f);
            outputs.emplace_back(name);
        } else {
            outputs.push_back(output);
        }
    }
    const ProgressFn progress = terminalProgress("render");
    std::string device = "cpu";
    const auto start = std::chrono::steady_clock::now();
    double gpuMs = 0.0, frameMs = 0.0;
    std::size_t hits = 0, pixels = 0;
    const auto renderAll = [&](auto&& renderOne) {
        for (int f = 0; f < count; ++f) {
            if (frames > 1) settings.morphT = double(f) / double(frames - 1);
            const render::Image image = renderOne();
#ifdef ADF_HAVE_OPENEXR
            if (exr) openexr::writeExr(image, outputs[std::size_t(f)]);
#endif
            if (!exr) render::writePng(image, outputs[std::size_t(f)]);
            for (std::size_t i = 0; i < image.pixelCount(); ++i) hits += image.isHit(i) ? 1 : 0;
            pixels += image.pixelCount();
            if (progress && frames > 0) progress("frames", double(f + 1) / double(count));
        }
    };
    if (backend == "gl") {
#ifdef ADF_HAVE_GL
        try {
            render::OffscreenContext context;
            device = render::describeCurrentContext();
            render::GlRenderer renderer(adf);
            if (adfB) renderer.setMorph(*adfB, fitMorph);
            renderAll([&] {
                render::Image image = compute
                                          ? renderer.renderCompute(camera, settings, width, height)
                                          : renderer.render(camera, settings, width, height);
                gpuMs = renderer.lastGpuMilliseconds();
                frameMs = renderer.lastWallMilliseconds();
                return image;
            });
        } catch (const GpuError& e) {
            endProgress();
            std::cerr << "adf render: error: " << e.what()
                      << "\n(use --backend cpu to render without OpenGL)\n";
            return kInternal;
        }
#else
        throw UsageError("this build has no OpenGL renderer; use --backend cpu");
#endif
    } else {
        render::CpuTracer tracer(adf);
        if (adfB) tracer.setMorph(*adfB, fitMorph);
        renderAll([&] { return tracer.render(camera, settings, width, height); });
    }
    endProgress();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::string timing;
    if (backend == "gl") {
        char text[96];
        std::snprintf(text, sizeof text, ", last frame %.1f ms (GL timer query %.2f ms)", frameMs,
                      gpuMs);
        timing = text;
    }
    const std::string what =
        frames > 0 ? std::to_string(frames) + " frames " + output : outputs.front();
    std::printf("adf render: wrote %s (%dx%d, %s, %.1f ms in all%s, %.1f%% of pixels hit)\n",
                what.c_str(), width, height, device.c_str(), ms, timing.c_str(),
                100.0 * double(hits) / double(std::max<std::size_t>(pixels, 1)));
    return kOk;
}

} // namespace adf::cli
