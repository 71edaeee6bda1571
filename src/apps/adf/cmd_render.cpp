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

/// Pixels of @p image whose ray hit the surface.
std::size_t hitCount(const render::Image& image) {
    std::size_t hits = 0;
    for (std::size_t i = 0; i < image.pixelCount(); ++i) hits += image.isHit(i) ? 1 : 0;
    return hits;
}

/// "12.3% of pixels hit" for @p hits of @p pixels.
std::string hitText(std::size_t hits, std::size_t pixels) {
    char line[64];
    std::snprintf(line, sizeof line, "%.1f%% of pixels hit",
                  100.0 * double(hits) / double(std::max<std::size_t>(pixels, 1)));
    return line;
}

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
        return FrameOutcome{
            "wrote " + out + " (" + hitText(hitCount(image), image.pixelCount()) + ")", {}};
    };
    // A frame holds its ADF (about its file's size) and the image: 4 bytes per input byte is a
    // rough allowance, not a measurement.
    return runFrameSequence({"render", 4.0, job.backend == "gl" ? 1 : 0}, pattern, output, flags,
                            renderFrame);
}

/// The command line of `adf render`, as parsed.
struct RenderArgs {
    std::string file, output, backend = "gl", sceneFile, morphFile, framesText;
    render::SceneFlags flags;
    double isovalue = 0.0;
    bool compute = false;
    FrameFlags frameFlags;
};

/// Declare the options of `adf render` on @p app, each bound to its field of @p a.
void addRenderOptions(CLI::App& app, RenderArgs& a) {
    render::SceneFlags& flags = a.flags;
    app.add_option("file", a.file, ".adf file (or give --scene)");
    app.add_option("-o,--output", a.output, "output image: .png or .exr")->required();
    app.add_option("--scene", a.sceneFile,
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
    app.add_option("--isovalue", a.isovalue, "iso-surface to draw (world units; offset surfaces)");
    app.add_option("--lod", flags.lod, "LOD cap: deepest octree level used (-1 = none)")
        ->capture_default_str();
    app.add_option("--normals", flags.normals,
                   "smooth (the normal texture, or a distance-only ADF's voxels) or cell (cell "
                   "gradients)")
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
    app.add_option(
        "--morph", a.morphFile,
        "second .adf: draw (1 - t) dA + t dB (paper section 5; complete ADFs are exact)");
    app.add_option("--t", flags.t, "morph weight of the second ADF, in [0, 1]")
        ->capture_default_str();
    app.add_option("--frames", a.framesText,
                   "a morph: render N frames, t = 0..1, into -o morph_###.png (a frame pattern); "
                   "a sequence of ADFs (file a frame pattern such as fluid.####.adf): the frames "
                   "to render, 1-240, 1-240x2 or 1,5,10-20 (default: every file found)");
    addFrameFlags(app, a.frameFlags, /*withFrames=*/false);
    app.add_flag(
        "--fit-morph", flags.fitMorph,
        "move and scale the second ADF's surface box onto the first's (unrelated sources)");
    app.add_flag("--bounds-check", flags.boundsCheck,
                 "range-check every GPU buffer read; bad reads draw magenta (debugging)");
    app.add_flag("--compute", a.compute,
                 "gl: ray-cast with the compute shader instead of the fragment shader (colour "
                 "only, PNG; for measuring one against the other)");
    app.add_option("--backend", a.backend, "gl (OpenGL, headless through EGL) or cpu")
        ->capture_default_str()
        ->check(CLI::IsMember(render::backendNames()));
}

/// The scene that the parsed @p app asks for: the --scene file, or one made of the flags. Reads
/// --frames as a morph's frame count, or as the range of a sequence of ADFs (into a.frameFlags).
/// @throw UsageError on a flag given with --scene, no input, or a morph's --frames not a count
render::Scene sceneOfArgs(const CLI::App& app, RenderArgs& a) {
    if (!a.sceneFile.empty()) {
        for (const char* opt : {"file", "--width", "--height", "--camera", "--view", "--fov",
                                "--isovalue", "--lod", "--normals", "--color", "--max-iterations",
                                "--tolerance", "--morph", "--t", "--frames", "--fit-morph"})
            if (app.count(opt))
                throw UsageError(std::string(opt) + " cannot be given with --scene");
    } else if (a.file.empty()) {
        throw UsageError("give an .adf file or --scene");
    }
    if (isFramePattern(a.file)) {
        a.frameFlags.frames = a.framesText;
    } else if (!a.framesText.empty()) {
        try {
            std::size_t used = 0;
            a.flags.morphFrames = std::stoi(a.framesText, &used);
            if (used != a.framesText.size()) throw std::invalid_argument(a.framesText);
        } catch (const std::exception&) {
            throw UsageError("--frames of a morph is a frame count, not '" + a.framesText +
                             "' (a range needs a frame pattern as the input file)");
        }
    }
    a.flags.volumes = {a.file};
    if (!a.morphFile.empty()) a.flags.volumes.push_back(a.morphFile);
    if (app.count("--isovalue")) a.flags.isovalue = a.isovalue;
    return a.sceneFile.empty() ? render::sceneFromFlags(a.flags) : render::loadScene(a.sceneFile);
}

/// Refuse what cannot be written: @return true for an EXR output, false for a PNG.
/// @throw UsageError on another extension, --compute with an EXR or the CPU, an EXR without
///        OpenEXR; InputError if the output is the input @p file
bool checkOutput(const RenderArgs& a, const std::string& file, bool sequence) {
    const bool exr = endsWith(a.output, ".exr");
    if (a.compute && (exr || a.backend != "gl"))
        throw UsageError("--compute renders colour only, with --backend gl, into a PNG");
    if (!exr && !endsWith(a.output, ".png"))
        throw UsageError("output '" + a.output + "' must end in .png or .exr");
#ifndef ADF_HAVE_OPENEXR
    if (exr) throw UsageError("this build has no EXR support (ADF_PLUGIN_OPENEXR=OFF)");
#endif
    if (!sequence && sameFile(file, a.output))
        throw InputError("output " + a.output + " is the input file");
    return exr;
}

/// The second ADF of a morph, loaded from @p morphFile, with a note when either is superficial.
/// @throw InputError if it is the @p output file
Adf loadMorphTarget(const std::string& morphFile, const std::string& output, const Adf& adf) {
    if (sameFile(morphFile, output)) throw InputError("output " + output + " is an input file");
    Adf adfB = loadAdf(morphFile);
    if (adfB.options.mode == Mode::Superficial || adf.options.mode == Mode::Superficial)
        std::fprintf(stderr,
                     "adf render: note: a superficial input bounds its error only relative to "
                     "its distance; the morph steps by (1 - relative) x distance and may be "
                     "less exact where the two fields disagree in sign\n");
    return adfB;
}

/// Writes one image, or each of a morph's frames at t = 0..1, and counts the pixels that hit.
class FrameWriter {
public:
    /// @p frames 0: one image into @p output; else that many, into the frame pattern @p output.
    /// @throw UsageError if @p output is a frame pattern exactly when @p frames is 0
    FrameWriter(ImageJob& job, int frames, std::string output)
        : mJob(job), mFrames(frames), mOutput(std::move(output)),
          mOutputs(FramePattern::parse(mOutput)), mProgress(terminalProgress("render")) {
        if (frames > 0 && !mOutputs)
            throw UsageError("with --frames, -o must be a frame pattern such as morph_###.png");
        if (frames == 0 && mOutputs)
            throw UsageError("-o '" + mOutput +
                             "' is a frame pattern, but there is one image to write");
    }

    /// Render every frame with @p renderOne, which fills image() from job().settings, and write it.
    template <class RenderOne> void writeAll(RenderOne&& renderOne) {
        const int count = mFrames > 0 ? mFrames : 1;
        for (int f = 0; f < count; ++f) {
            if (mFrames > 1) mJob.settings.morphT = double(f) / double(mFrames - 1);
            renderOne();
            writeImage(mImage, mOutputs ? mOutputs->path(f) : mOutput, mJob.exr);
            mHits += hitCount(mImage);
            mPixels += mImage.pixelCount();
            if (mProgress && mFrames > 0) mProgress("frames", double(f + 1) / double(count));
        }
    }

    const ImageJob& job() const { return mJob; }
    /// One image for every frame: renderOne rewrites it (no allocation after the first frame).
    render::Image& image() { return mImage; }
    std::string hitSummary() const { return hitText(mHits, mPixels); }

private:
    ImageJob& mJob;
    int mFrames;
    std::string mOutput;
    std::optional<FramePattern> mOutputs;
    ProgressFn mProgress;
    render::Image mImage;
    std::size_t mHits = 0, mPixels = 0;
};

/// The ADFs and camera of one image or of a morph's frames.
struct ImageScene {
    const Adf& adf;
    const std::optional<Adf>& adfB; ///< a morph's second ADF
    bool fitMorph = false;
    render::Camera camera;
};

/// Where the frames were rendered and how long the last took (GL: wall and GPU times).
struct RenderReport {
    std::string device = "cpu";
    std::string timing;
};

#ifdef ADF_HAVE_GL
/// Render and write every frame with OpenGL through an offscreen context.
/// @throw GpuError when OpenGL fails
RenderReport renderOnGl(const ImageScene& s, FrameWriter& writer) {
    render::OffscreenContext context;
    RenderReport report{render::describeCurrentContext(), {}};
    render::GlRenderer renderer(s.adf);
    if (s.adfB) renderer.setMorph(*s.adfB, s.fitMorph);
    const ImageJob& job = writer.job();
    writer.writeAll([&] {
        if (job.compute)
            writer.image() = renderer.renderCompute(s.camera, job.settings, job.width, job.height);
        else
            renderer.render(s.camera, job.settings, job.width, job.height, writer.image());
    });
    const double frameMs = renderer.lastWallMilliseconds();
    char text[64];
    std::snprintf(text, sizeof text, ", last frame %.1f ms", frameMs);
    report.timing = std::string(text) + " (" +
                    render::gpuTimeText(renderer.lastGpuMilliseconds(), frameMs,
                                        renderer.softwareRasterizer()) +
                    ")";
    return report;
}
#endif

/// Render and write every frame with the CPU tracer.
RenderReport renderOnCpu(const ImageScene& s, FrameWriter& writer) {
    render::CpuTracer tracer(s.adf);
    if (s.adfB) tracer.setMorph(*s.adfB, s.fitMorph);
    const ImageJob& job = writer.job();
    writer.writeAll(
        [&] { tracer.render(s.camera, job.settings, job.width, job.height, writer.image()); });
    return {};
}

} // namespace

int runRender(const std::vector<std::string>& args) {
    CLI::App app{"Ray-cast an ADF (Bastos & Celes 2008, section 4; a certified walk cell by cell "
                 "with exact hits, empty space skipped) into a PNG, "
                 "or an EXR with colour, depth (Z), normal (N.X N.Y N.Z), cell level and "
                 "iteration channels. A camera inside the solid sees it at depth 0; an isovalue "
                 "outside the distances the ADF holds is an error.",
                 "adf render"};
    RenderArgs a;
    addRenderOptions(app, a);
    if (const int code = parse(app, args); code >= 0) return code;
    const render::Scene scene = sceneOfArgs(app, a);
    const std::string& file = scene.volumeA;
    const std::string morphFile = scene.volumeB.value_or("");
    const bool sequence = isFramePattern(file);
    ImageJob job{a.backend,      a.compute,   checkOutput(a, file, sequence),
                 scene.settings, scene.width, scene.height};
    job.settings.boundsCheck = a.flags.boundsCheck;
    if (sequence) {
        if (!morphFile.empty()) throw UsageError("a sequence of ADFs cannot be morphed");
        if (!a.sceneFile.empty()) throw UsageError("a scene's volume cannot be a frame pattern");
        const auto fit = [&](const Adf& first) {
            return render::sceneCamera(scene, render::surfaceBox(first));
        };
        return renderSequence(file, a.output, a.frameFlags, job, scene.camera, fit);
    }

    const Adf adf = loadAdf(file);
    std::optional<Adf> adfB;
    if (!morphFile.empty()) adfB = loadMorphTarget(morphFile, a.output, adf);
    const int frames = scene.morphFrames;
    FrameWriter writer(job, frames, a.output);
    const ImageScene images{adf, adfB, scene.fitMorph,
                            render::sceneCamera(scene, render::surfaceBox(adf))};
    const auto start = std::chrono::steady_clock::now();
    RenderReport report;
    if (a.backend == "gl") {
#ifdef ADF_HAVE_GL
        try {
            report = renderOnGl(images, writer);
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
        report = renderOnCpu(images, writer);
    }
    endProgress();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const std::string what = frames > 0 ? std::to_string(frames) + " frames " + a.output : a.output;
    std::printf("adf render: wrote %s (%dx%d, %s, %.1f ms in all%s, %s)\n", what.c_str(), job.width,
                job.height, report.device.c_str(), ms, report.timing.c_str(),
                writer.hitSummary().c_str());
    return kOk;
}

} // namespace adf::cli
