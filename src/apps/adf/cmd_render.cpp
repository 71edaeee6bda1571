// adf render: ray-cast an ADF (paper section 4) to a PNG or an EXR with its AOVs, on the GPU
// through an EGL offscreen context or on the CPU with the reference tracer.

#include "cli.h"
#include "frames.h"

#include <adf/adf.h>
#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/image.h>
#include <adf/trace/render_settings.h>
#include <adf/trace/scene.h>
#ifdef ADF_HAVE_GL
#include <adf/gl/gl_context.h>
#include <adf/gl/gl_renderer.h>
#endif
#ifdef ADF_HAVE_OPENEXR
#include <adf/openexr/exr_image.h>
#endif

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>

namespace adf::cli {

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void writeImage(const render::Image& image, const std::string& path, bool exr) {
#ifdef ADF_HAVE_OPENEXR
    if (exr) return openexr::writeExr(image, path);
#endif
    if (!exr) render::writePng(image, path);
}

/// What renders one image of an ADF: the backend, camera, settings and size chosen once.
struct ImageJob {
    std::string backend;
    bool compute = false, exr = false;
    render::RenderSettings settings;
    int width = 0, height = 0;
};

/// `adf render fluid.####.adf -o fluid.####.png`: every frame with one camera, @p camera if given,
/// else @p fitCamera of the first frame that loads (so the view does not jump between frames).
/// OpenGL renders one frame at a time on this thread (its context is current here only).
int renderSequence(const std::string& pattern, const std::string& output, const FrameFlags& flags,
                   const ImageJob& job, std::optional<render::Camera> camera,
                   const std::function<render::Camera(const Adf&)>& fitCamera) {
    std::optional<std::vector<std::int64_t>> range;
    if (!flags.frames.empty()) range = parseFrameRange(flags.frames);
    if (!camera)
        for (const PlannedFrame& p : planFrames(pattern, output, range)) {
            try {
                camera = fitCamera(loadAdf(p.input));
                break;
            } catch (const std::exception&) { // that frame fails on its own line below
            }
        }
    if (!camera) throw InputError("no frame of '" + pattern + "' loads, so none can be rendered");
#ifdef ADF_HAVE_GL
    std::optional<render::OffscreenContext> context;
    if (job.backend == "gl") context.emplace();
#else
    if (job.backend == "gl")
        throw UsageError("this build has no OpenGL renderer; use --backend cpu");
#endif
    const auto renderFrame = [&](const std::string& in, const std::string& out) {
        const Adf adf = loadAdf(in);
        render::Image image;
#ifdef ADF_HAVE_GL
        if (job.backend == "gl") {
            render::GlRenderer renderer(adf);
            image = job.compute
                        ? renderer.renderCompute(*camera, job.settings, job.width, job.height)
                        : renderer.render(*camera, job.settings, job.width, job.height);
        }
#endif
        if (job.backend == "cpu")
            image = render::CpuTracer(adf).render(*camera, job.settings, job.width, job.height);
        writeImage(image, out, job.exr);
        std::size_t hits = 0;
        for (std::size_t i = 0; i < image.pixelCount(); ++i) hits += image.isHit(i) ? 1 : 0;
        char line[64];
        std::snprintf(line, sizeof line, " (%.1f%% of pixels hit)",
                      100.0 * double(hits) / double(std::max<std::size_t>(image.pixelCount(), 1)));
        return FrameOutcome{"wrote " + out + line, {}};
    };
    // A frame holds its ADF (about its file's size) and the image: 4 bytes per input byte is a
    // rough allowance, not a measurement.
    return runFrameSequence({"render", 4.0, job.backend == "gl" ? 1 : 0}, pattern, output, flags,
                            renderFrame);
}

} // namespace

int runRender(const std::vector<std::string>& args) {
    CLI::App app{"Ray-cast an ADF (Bastos & Celes 2008, section 4; a certified walk cell by cell "
                 "with exact hits, empty space skipped) into a PNG, "
                 "or an EXR with colour, depth (Z), normal (N.X N.Y N.Z), cell level and "
                 "iteration channels. A camera inside the solid sees it at depth 0; an isovalue "
                 "outside the distances the ADF holds is an error.",
                 "adf render"};
    std::string file, output, backend = "gl", sceneFile;
    render::SceneFlags flags;
    double isovalue = 0.0;
    app.add_option("file", file, ".adf file (or give --scene)");
    app.add_option("-o,--output", output, "output image: .png or .exr")->required();
    app.add_option("--scene", sceneFile,
                   "scene JSON naming the volumes, camera, image and effects (see "
                   "examples/scenes); only -o and --backend may be given with it");
    app.add_option("--width", flags.width, "image width in pixels")->capture_default_str();
    app.add_option("--height", flags.height, "image height in pixels")->capture_default_str();
    auto* camOpt = app.add_option("--camera", flags.camera,
                                  "eye x,y,z, target x,y,z, up x,y,z, fov degrees (world units)");
    app.add_option("--view", flags.view,
                   "preset fitted to the surface: front, back, side, top, iso")
        ->capture_default_str()
        ->excludes(camOpt);
    app.add_option("--fov", flags.fovYDegrees, "vertical field of view of --view, degrees")
        ->capture_default_str();
    auto* isoOpt = app.add_option("--isovalue", isovalue,
                                  "iso-surface to draw (world units; offset surfaces)");
    app.add_option("--lod", flags.lod, "LOD cap: deepest octree level used (-1 = none)")
        ->capture_default_str();
    app.add_option("--normals", flags.normals, "smooth (normal texture) or cell (cell gradients)")
        ->capture_default_str()
        ->check(CLI::IsMember(render::normalModeNames()));
    app.add_option("--color", flags.color, "shade, level (colour by cell level) or iterations")
        ->capture_default_str()
        ->check(CLI::IsMember(render::colorModeNames()));
    app.add_option("--max-iterations", flags.maxIterations,
                   "cells a ray may visit (morphs: sphere-tracing steps)")
        ->capture_default_str();
    app.add_option("--tolerance", flags.toleranceWorld,
                   "hit tolerance of morphs and shadow rays, world units, > the error bound (0 "
                   "= automatic)")
        ->capture_default_str();
    std::string morphFile;
    std::string framesText;
    FrameFlags frameFlags;
    app.add_option(
        "--morph", morphFile,
        "second .adf: draw (1 - t) dA + t dB (paper section 5; complete ADFs are exact)");
    app.add_option("--t", flags.t, "morph weight of the second ADF, in [0, 1]")
        ->capture_default_str();
    app.add_option("--frames", framesText,
                   "a morph: render N frames, t = 0..1, into -o morph_###.png (a frame pattern); "
                   "a sequence of ADFs (file a frame pattern such as fluid.####.adf): the frames "
                   "to render, 1-240, 1-240x2 or 1,5,10-20 (default: every file found)");
    addFrameFlags(app, frameFlags, /*withFrames=*/false);
    app.add_flag(
        "--fit-morph", flags.fitMorph,
        "move and scale the second ADF's surface box onto the first's (unrelated sources)");
    app.add_flag("--bounds-check", flags.boundsCheck,
                 "range-check every GPU buffer read; bad reads draw magenta (debugging)");
    bool compute = false;
    app.add_flag("--compute", compute,
                 "gl: ray-cast with the compute shader instead of the fragment shader (colour "
                 "only, PNG; for measuring one against the other)");
    app.add_option("--backend", backend, "gl (OpenGL, headless through EGL) or cpu")
        ->capture_default_str()
        ->check(CLI::IsMember({"gl", "cpu"}));
    if (const int code = parse(app, args); code >= 0) return code;
    if (!sceneFile.empty()) {
        for (const char* opt : {"file", "--width", "--height", "--camera", "--view", "--fov",
                                "--isovalue", "--lod", "--normals", "--color", "--max-iterations",
                                "--tolerance", "--morph", "--t", "--frames", "--fit-morph"})
            if (app.count(opt))
                throw UsageError(std::string(opt) + " cannot be given with --scene");
    } else if (file.empty()) {
        throw UsageError("give an .adf file or --scene");
    }
    if (isFramePattern(file)) {
        frameFlags.frames = framesText;
    } else if (!framesText.empty()) {
        try {
            std::size_t used = 0;
            flags.morphFrames = std::stoi(framesText, &used);
            if (used != framesText.size()) throw std::invalid_argument(framesText);
        } catch (const std::exception&) {
            throw UsageError("--frames of a morph is a frame count, not '" + framesText +
                             "' (a range needs a frame pattern as the input file)");
        }
    }
    flags.volumes = {file};
    if (!morphFile.empty()) flags.volumes.push_back(morphFile);
    if (isoOpt->count()) flags.isovalue = isovalue;
    const render::Scene scene =
        sceneFile.empty() ? render::sceneFromFlags(flags) : render::loadScene(sceneFile);
    file = scene.volumeA;
    morphFile = scene.volumeB.value_or("");
    const bool sequence = isFramePattern(file);
    const int width = scene.width, height = scene.height, frames = scene.morphFrames;
    render::RenderSettings settings = scene.settings;
    settings.boundsCheck = flags.boundsCheck;

    const bool exr = endsWith(output, ".exr");
    if (compute && (exr || backend != "gl"))
        throw UsageError("--compute renders colour only, with --backend gl, into a PNG");
    if (!exr && !endsWith(output, ".png"))
        throw UsageError("output '" + output + "' must end in .png or .exr");
#ifndef ADF_HAVE_OPENEXR
    if (exr) throw UsageError("this build has no EXR support (ADF_PLUGIN_OPENEXR=OFF)");
#endif
    if (!sequence && sameFile(file, output))
        throw InputError("output " + output + " is the input file");
    if (sequence) {
        if (!morphFile.empty()) throw UsageError("a sequence of ADFs cannot be morphed");
        if (!sceneFile.empty()) throw UsageError("a scene's volume cannot be a frame pattern");
        const auto fit = [&](const Adf& first) {
            return render::sceneCamera(scene, render::surfaceBox(first));
        };
        return renderSequence(file, output, frameFlags,
                              {backend, compute, exr, settings, width, height}, scene.camera, fit);
    }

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
    const std::optional<FramePattern> outputs = FramePattern::parse(output);
    if (frames > 0 && !outputs)
        throw UsageError("with --frames, -o must be a frame pattern such as morph_###.png");
    if (frames == 0 && outputs)
        throw UsageError("-o '" + output + "' is a frame pattern, but there is one image to write");
    const render::Camera camera = render::sceneCamera(scene, render::surfaceBox(adf));
    const int count = frames > 0 ? frames : 1;
    const auto outputOf = [&](int f) { return outputs ? outputs->path(f) : output; };
    const ProgressFn progress = terminalProgress("render");
    std::string device = "cpu";
    const auto start = std::chrono::steady_clock::now();
    std::size_t hits = 0, pixels = 0;
    std::string timing; // GL: the last frame's wall and GPU times
    // One image for every frame: renderOne rewrites it (no allocation after the first frame).
    render::Image image;
    const auto renderAll = [&](auto&& renderOne) {
        for (int f = 0; f < count; ++f) {
            if (frames > 1) settings.morphT = double(f) / double(frames - 1);
            renderOne();
            writeImage(image, outputOf(f), exr);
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
            if (adfB) renderer.setMorph(*adfB, scene.fitMorph);
            renderAll([&] {
                if (compute)
                    image = renderer.renderCompute(camera, settings, width, height);
                else
                    renderer.render(camera, settings, width, height, image);
            });
            const double frameMs = renderer.lastWallMilliseconds();
            char text[64];
            std::snprintf(text, sizeof text, ", last frame %.1f ms", frameMs);
            timing = std::string(text) + " (" +
                     render::gpuTimeText(renderer.lastGpuMilliseconds(), frameMs,
                                         renderer.softwareRasterizer()) +
                     ")";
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
        if (adfB) tracer.setMorph(*adfB, scene.fitMorph);
        renderAll([&] { tracer.render(camera, settings, width, height, image); });
    }
    endProgress();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const std::string what = frames > 0 ? std::to_string(frames) + " frames " + output : output;
    std::printf("adf render: wrote %s (%dx%d, %s, %.1f ms in all%s, %.1f%% of pixels hit)\n",
                what.c_str(), width, height, device.c_str(), ms, timing.c_str(),
                100.0 * double(hits) / double(std::max<std::size_t>(pixels, 1)));
    return kOk;
}

} // namespace adf::cli
