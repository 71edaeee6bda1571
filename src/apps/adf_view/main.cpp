// adf-view: the interactive viewer of the OpenGL ray caster (Bastos & Celes 2008, section 4).
// A GLFW window with Dear ImGui controls: orbit (left drag), pan (right or middle drag), zoom
// (wheel), sliders for isovalue and LOD level, normal and colour modes, GPU frame time from GL
// timer queries where the driver's are times (trustedGpuMilliseconds), a screenshot key (S, without
// the controls). Non-interactive modes for tests and benchmarks: --screenshot out.png --frames N,
// and --bench N.

#include "orbit_camera.h"

#include <adf/adf.h>
#include <adf/gl/gl_context.h>
#include <adf/gl/gl_renderer.h>
#include <adf/trace/camera.h>
#include <adf/trace/image.h>
#include <adf/trace/scene.h>

#include <CLI/CLI.hpp>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

using namespace adf;

namespace {

struct Options {
    render::SceneFlags flags; ///< the initial scene, unless --scene names one
    std::string scene;
    std::string screenshot;
    int frames = 3;
    int bench = 0;
    bool noUi = false;
    bool compute = false; ///< --bench: time the compute variant instead of the fragment program
};

struct State {
    view::OrbitCamera* orbit = nullptr;
    double lastX = 0.0, lastY = 0.0;
    bool dragging = false;
    int button = -1;
    int height = 1;
    bool screenshotRequested = false;
    bool resetRequested = false;
};

void onScroll(GLFWwindow* window, double, double dy) {
    auto* s = static_cast<State*>(glfwGetWindowUserPointer(window));
    if (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse) return;
    s->orbit->zoom(dy);
}

void onKey(GLFWwindow* window, int key, int, int action, int) {
    auto* s = static_cast<State*>(glfwGetWindowUserPointer(window));
    if (action != GLFW_PRESS) return;
    if (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureKeyboard) return;
    if (key == GLFW_KEY_S) s->screenshotRequested = true;
    if (key == GLFW_KEY_R) s->resetRequested = true;
    if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(window, GLFW_TRUE);
}

void handleMouse(GLFWwindow* window, State& s) {
    double x = 0.0, y = 0.0;
    glfwGetCursorPos(window, &x, &y);
    const bool ui = ImGui::GetIO().WantCaptureMouse;
    int pressed = -1;
    for (int b : {GLFW_MOUSE_BUTTON_LEFT, GLFW_MOUSE_BUTTON_RIGHT, GLFW_MOUSE_BUTTON_MIDDLE})
        if (glfwGetMouseButton(window, b) == GLFW_PRESS) pressed = b;
    if (pressed >= 0 && !s.dragging && !ui) {
        s.dragging = true;
        s.button = pressed;
    } else if (pressed < 0) {
        s.dragging = false;
    }
    if (s.dragging) {
        const double dx = x - s.lastX, dy = y - s.lastY;
        if (dx != 0.0 || dy != 0.0) {
            if (s.button == GLFW_MOUSE_BUTTON_LEFT)
                s.orbit->orbit(dx, dy);
            else
                s.orbit->pan(dx, dy, s.height);
        }
    }
    s.lastX = x;
    s.lastY = y;
}

/// Read the colour of the back buffer (before the controls are drawn) as RGBA, row 0 at the top.
std::vector<std::uint8_t> readBackBuffer(int w, int h) {
    std::vector<std::uint8_t> raw(std::size_t(w) * std::size_t(h) * 4), out(raw.size());
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, raw.data());
    const std::size_t row = std::size_t(w) * 4;
    for (int y = 0; y < h; ++y)
        std::memcpy(out.data() + std::size_t(h - 1 - y) * row, raw.data() + std::size_t(y) * row,
                    row);
    return out;
}

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5))];
}

/// Start GLFW and open a window of the scene's size with a current OpenGL 4.5 core context,
/// titled after the volumes; @p vsync ties the frame rate to the display.
/// @throw GpuError when there is no display or no such context
GLFWwindow* openWindow(const render::Scene& scene, bool vsync) {
    glfwSetErrorCallback([](int code, const char* text) {
        std::fprintf(stderr, "adf-view: GLFW error %d: %s\n", code, text);
    });
    if (!glfwInit())
        throw GpuError("cannot start GLFW: no display (set DISPLAY, or run under "
                       "xvfb-run -a -s '-screen 0 1280x800x24'; 'adf render' needs none)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
    const std::string title =
        "adf-view - " + scene.volumeA + (scene.volumeB ? " -> " + *scene.volumeB : std::string());
    GLFWwindow* window =
        glfwCreateWindow(scene.width, scene.height, title.c_str(), nullptr, nullptr);
    if (!window) {
        glfwTerminate();
        throw GpuError("cannot open an OpenGL 4.5 core window");
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(vsync ? 1 : 0);
    return window;
}

/// What the controls set, starting from the scene's settings.
struct Controls {
    float iso = 0.f;
    int lod = -1;
    int normalMode = 0; ///< the radio buttons' values are the enums'
    int colorMode = 0;
    float morphT = 0.5f;
    bool playing = false;

    Controls(const render::RenderSettings& settings, const Adf& adf)
        : iso(float(settings.isovalue.value_or(adf.options.isovalue))), lod(settings.maxLevel),
          normalMode(int(settings.normals)), colorMode(int(settings.color)),
          morphT(float(settings.morphT.value_or(0.5))) {}

    /// Ping-pong the morph's t through [0, 1], 4 s each way, while playing.
    void advance(double seconds) {
        if (!playing) return;
        static float direction = 1.f;
        morphT += direction * float(seconds) * 0.25f;
        if (morphT >= 1.f || morphT <= 0.f) direction = -direction;
        morphT = std::clamp(morphT, 0.f, 1.f);
    }

    /// Copy the controls into @p settings (the morph's t only if there is a morph).
    void apply(render::RenderSettings& settings, bool morph) const {
        if (morph) settings.morphT = double(morphT);
        settings.isovalue = double(iso);
        settings.maxLevel = lod;
        settings.normals = render::NormalMode(normalMode);
        settings.color = render::ColorMode(colorMode);
    }
};

/// One radio button per name, on one line, each followed by @p suffix; @p value is the index of
/// the chosen name (the enum's value).
void radioButtons(const std::vector<std::string>& names, int& value, const std::string& suffix) {
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) ImGui::SameLine();
        ImGui::RadioButton((names[i] + suffix).c_str(), &value, int(i));
    }
}

/// GPU (timer query) and wall-clock milliseconds of every frame drawn.
struct FrameTimes {
    std::vector<double> gpu, wall;
};

/// The controls' window: the ADF, the last frame's time, the sliders and buttons, the effects
/// compiled and the last error.
void drawControlsWindow(const render::Scene& scene, const Adf& adf, bool morph,
                        const render::GlRenderer& renderer, const FrameTimes& times, int fbw,
                        int fbh, Controls& c, render::RenderSettings& settings, State& state,
                        const std::string& error) {
    const render::ValueRange range = renderer.range();
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
    ImGui::Begin("adf");
    ImGui::Text("%s: %d levels, %llu cells", scene.volumeA.c_str(), adf.depth,
                static_cast<unsigned long long>(adf.cellCount));
    const double wallMs = times.wall.empty() ? 0.0 : times.wall.back();
    ImGui::Text("frame %.1f ms, %s, %dx%d", wallMs,
                render::gpuTimeText(times.gpu.empty() ? 0.0 : times.gpu.back(), wallMs,
                                    renderer.softwareRasterizer())
                    .c_str(),
                fbw, fbh);
    ImGui::SliderFloat("isovalue", &c.iso, float(range.min) * 0.999f, float(range.max) * 0.999f,
                       "%.4f");
    ImGui::SliderInt("LOD level", &c.lod, -1, adf.depth);
    radioButtons(render::normalModeNames(), c.normalMode, " normals");
    radioButtons(render::colorModeNames(), c.colorMode, "");
    ImGui::SliderInt("max iterations", &settings.maxIterations, 8, 512);
    if (morph) {
        ImGui::SliderFloat("morph t", &c.morphT, 0.f, 1.f, "%.3f");
        ImGui::SameLine();
        if (ImGui::Button(c.playing ? "pause" : "play")) c.playing = !c.playing;
    }
    if (ImGui::Button("screenshot (S)")) state.screenshotRequested = true;
    ImGui::SameLine();
    if (ImGui::Button("reset view (R)")) state.resetRequested = true;
    ImGui::Text("effects: %s", render::effectList(renderer.lastEffects()).c_str());
    if (!error.empty()) ImGui::TextWrapped("%s", error.c_str());
    ImGui::End();
}

/// `--bench`: print the frames' GPU times (wall times where the driver's timer queries are no
/// times), the effects and the context.
void printBenchFigures(const FrameTimes& t, int fbw, int fbh, const render::GlRenderer& renderer) {
    const bool software = renderer.softwareRasterizer(); // no GPU to time
    // The first frames pay for the shader JIT; report them apart.
    const auto skip = std::min<std::ptrdiff_t>(2, std::ptrdiff_t(t.gpu.size()));
    const std::vector<double> steady(t.gpu.begin() + skip, t.gpu.end());
    const std::vector<double> steadyWall(t.wall.begin() + skip, t.wall.end());
    // One frame whose timer query is no time makes the driver's others suspect too.
    bool trusted = !t.gpu.empty();
    for (std::size_t i = 0; i < t.gpu.size(); ++i)
        trusted =
            trusted && render::trustedGpuMilliseconds(t.gpu[i], t.wall[i], software).has_value();
    char figures[160];
    if (trusted)
        std::snprintf(figures, sizeof figures,
                      "GPU ms (GL timer queries) median %.3f min %.3f p90 %.3f, first "
                      "frame %.3f; wall ms median %.3f",
                      percentile(steady, 0.5), percentile(steady, 0.0), percentile(steady, 0.9),
                      t.gpu.front(), percentile(steadyWall, 0.5));
    else
        std::snprintf(
            figures, sizeof figures, "%s; wall ms median %.3f min %.3f p90 %.3f, first frame %.3f",
            render::kGpuTimeUnavailable, percentile(steadyWall, 0.5), percentile(steadyWall, 0.0),
            percentile(steadyWall, 0.9), t.wall.empty() ? 0.0 : t.wall.front());
    std::printf("adf-view --bench: %zu frames %dx%d, %s; effects %s; %s\n", steady.size(), fbw, fbh,
                figures, render::effectList(renderer.lastEffects()).c_str(),
                render::describeCurrentContext().c_str());
}

/// Draw frames until the window closes (or, for --screenshot and --bench, their last frame).
void runFrames(const Options& o, GLFWwindow* window, const render::Scene& scene, const Adf& adf,
               const std::optional<Adf>& adfB, render::GlRenderer& renderer) {
    int fbw = 0, fbh = 0;
    glfwGetFramebufferSize(window, &fbw, &fbh);
    const render::Camera start = render::sceneCamera(scene, render::surfaceBox(adf));
    if (std::getenv("ADF_VIEW_DEBUG"))
        std::fprintf(stderr, "adf-view: framebuffer %dx%d, eye %g %g %g\n", fbw, fbh, start.eye.x,
                     start.eye.y, start.eye.z);
    view::OrbitCamera orbit(start);
    State state;
    state.orbit = &orbit;
    glfwSetWindowUserPointer(window, &state);
    glfwSetScrollCallback(window, onScroll);
    glfwSetKeyCallback(window, onKey);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 450");

    render::RenderSettings settings = scene.settings;
    Controls controls(settings, adf);
    double lastTime = glfwGetTime();
    FrameTimes times;
    std::string error;
    int frame = 0, shots = 0;
    const int lastFrame = o.bench > 0 ? o.bench : (!o.screenshot.empty() ? o.frames : -1);
    while (!glfwWindowShouldClose(window)) {
        glfwPollEvents();
        glfwGetFramebufferSize(window, &fbw, &fbh);
        state.height = fbh;
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        if (lastFrame < 0) handleMouse(window, state);
        if (state.resetRequested) {
            orbit = view::OrbitCamera(start);
            state.resetRequested = false;
        }
        const double now = glfwGetTime();
        controls.advance(now - lastTime);
        lastTime = now;
        controls.apply(settings, adfB.has_value());
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glViewport(0, 0, fbw, fbh);
        const bool plain = !o.screenshot.empty() || o.bench > 0;
        if (plain)
            glClearColor(0.f, 0.f, 0.f, 0.f);
        else
            glClearColor(0.13f, 0.14f, 0.16f, 1.f);
        glClearDepth(1.0);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        if (fbw > 0 && fbh > 0) {
            try {
                if (o.compute && o.bench > 0)
                    (void)renderer.renderCompute(orbit.camera(), settings, fbw, fbh);
                else
                    renderer.draw(orbit.camera(), settings, fbw, fbh);
                times.wall.push_back(renderer.lastWallMilliseconds());
                times.gpu.push_back(renderer.lastGpuMilliseconds());
                error.clear();
            } catch (const InputError& e) {
                error = e.what();
            }
        }
        ++frame;
        const bool finalShot = !o.screenshot.empty() && frame == lastFrame;
        if (state.screenshotRequested || finalShot) {
            const std::string path =
                finalShot ? o.screenshot : "adf-view-" + std::to_string(++shots) + ".png";
            render::writePng(readBackBuffer(fbw, fbh), fbw, fbh, path);
            if (!finalShot) std::printf("adf-view: wrote %s\n", path.c_str());
            state.screenshotRequested = false;
        }
        if (!o.noUi)
            drawControlsWindow(scene, adf, adfB.has_value(), renderer, times, fbw, fbh, controls,
                               settings, state, error);
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        glfwSwapBuffers(window);
        if (lastFrame > 0 && frame >= lastFrame) break;
    }
    if (o.bench > 0) printBenchFigures(times, fbw, fbh, renderer);
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
}

int run(const Options& o) {
    const render::Scene scene =
        o.scene.empty() ? render::sceneFromFlags(o.flags) : render::loadScene(o.scene);
    const Adf adf = loadAdf(scene.volumeA);
    std::optional<Adf> adfB;
    if (scene.volumeB) adfB = loadAdf(*scene.volumeB);
    GLFWwindow* window = openWindow(scene, /*vsync=*/o.bench <= 0 && o.screenshot.empty());
    {
        render::GlRenderer renderer(adf);
        if (adfB) renderer.setMorph(*adfB, scene.fitMorph);
        runFrames(o, window, scene, adf, adfB, renderer);
    }
    glfwDestroyWindow(window);
    glfwTerminate();
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"adf-view: interactive viewer of an ADF, ray-cast on the GPU. Left drag orbits, "
                 "right or middle drag pans, the wheel zooms, S saves a screenshot, R resets the "
                 "view.",
                 "adf-view"};
    Options o;
    render::SceneFlags& f = o.flags;
    f.width = 1024;
    f.height = 768;
    double isovalue = 0.0;
    app.add_option("files", f.volumes, "an .adf file, or two to morph (paper section 5)")
        ->expected(1, 2);
    app.add_option("--scene", o.scene, "scene JSON (volumes, camera, image, effects)");
    app.add_option("--t", f.t, "initial morph t, in [0, 1]")->capture_default_str();
    app.add_flag("--fit-morph", f.fitMorph, "fit the second ADF's surface box onto the first's");
    app.add_option("--width", f.width, "window width")->capture_default_str();
    app.add_option("--height", f.height, "window height")->capture_default_str();
    app.add_option("--view", f.view, "initial view: front, back, side, top, iso")
        ->capture_default_str();
    auto* iso = app.add_option("--isovalue", isovalue, "initial isovalue (world units)");
    app.add_option("--lod", f.lod, "initial LOD cap (-1 = none)")->capture_default_str();
    app.add_option("--normals", f.normals, "smooth or cell")
        ->check(CLI::IsMember(render::normalModeNames()));
    app.add_option("--color", f.color, "shade, level or iterations")
        ->check(CLI::IsMember(render::colorModeNames()));
    app.add_option("--screenshot", o.screenshot,
                   "draw --frames frames, save the last one (without the controls) and exit");
    app.add_option("--frames", o.frames, "frames drawn before --screenshot")->capture_default_str();
    app.add_option("--bench", o.bench,
                   "draw N frames, print their GL timer-query times (wall times where the "
                   "driver's timer queries exceed them), exit");
    app.add_flag("--no-ui", o.noUi, "draw no controls");
    app.add_flag("--compute", o.compute,
                 "with --bench: time the compute-shader ray caster instead of the fragment one");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    if (iso->count()) f.isovalue = isovalue;
    if (o.scene.empty() && f.volumes.empty()) {
        std::cerr << "adf-view: error: give one or two .adf files, or --scene\n";
        return 1;
    }
    if (!o.scene.empty() && !f.volumes.empty()) {
        std::cerr << "adf-view: error: give .adf files or --scene, not both\n";
        return 1;
    }
    if (o.frames <= 0 || o.bench < 0) {
        std::cerr << "adf-view: error: --frames and --bench must be positive\n";
        return 1;
    }
    try {
        return run(o);
    } catch (const std::invalid_argument& e) {
        std::cerr << "adf-view: error: " << e.what() << '\n';
        return 2;
    } catch (const FormatError& e) {
        std::cerr << "adf-view: error: " << e.what() << '\n';
        return 2;
    } catch (const IoError& e) {
        std::cerr << "adf-view: error: " << e.what() << '\n';
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "adf-view: error: " << e.what() << '\n';
        return 3;
    }
}
