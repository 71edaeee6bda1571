// Headless OpenGL through EGL (PLATFORM.md): a hardware EGL device (a GPU) where there is one,
// else the surfaceless Mesa platform (llvmpipe), with a context made without a config
// (EGL_KHR_no_config_context) and current with no surface; on drivers without those, a 1x1
// pbuffer. ADF_EGL_DEVICE overrides the choice (openDisplay). libepoxy loads every entry point; the
// EXT form of eglGetPlatformDisplay is used because epoxy aborts on the EGL 1.5 one before a
// display exists.

#include <adf/gl/gl_context.h>

#include <adf/core/error.h>

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdlib>
#include <cstring>
#include <sstream>
#include <vector>

namespace adf::render {

namespace {

bool hasExtension(const char* list, const char* name) {
    if (!list) return false;
    const std::size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

std::string eglErrorText(const char* what) {
    std::ostringstream os;
    os << "OpenGL offscreen context: " << what << " (EGL error 0x" << std::hex << eglGetError()
       << ")";
    return os.str();
}

EGLDisplay initialized(EGLDisplay d) {
    return d != EGL_NO_DISPLAY && eglInitialize(d, nullptr, nullptr) ? d : EGL_NO_DISPLAY;
}

EGLDisplay surfacelessDisplay(const char* client) {
    if (!hasExtension(client, "EGL_MESA_platform_surfaceless") ||
        !hasExtension(client, "EGL_EXT_platform_base"))
        return EGL_NO_DISPLAY;
    return initialized(
        eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr));
}

std::vector<EGLDeviceEXT> eglDevices(const char* client) {
    if (!hasExtension(client, "EGL_EXT_device_enumeration") ||
        !hasExtension(client, "EGL_EXT_platform_device"))
        return {};
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (!eglQueryDevicesEXT(16, devices, &count)) return {};
    return std::vector<EGLDeviceEXT>(devices, devices + count);
}

/// Mesa's software device (llvmpipe) says so in its extensions; a GPU's device does not.
bool isSoftware(EGLDeviceEXT device) {
    return hasExtension(eglQueryDeviceStringEXT(device, EGL_EXTENSIONS),
                        "EGL_MESA_device_software");
}

EGLDisplay deviceDisplay(EGLDeviceEXT device) {
    return initialized(eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, device, nullptr));
}

/// ADF_EGL_DEVICE picks the display: "surfaceless" (Mesa's, llvmpipe) or an EGL device's index
/// (0, 1, ...). Unset or "auto": the first hardware EGL device (a GPU; with libglvnd Mesa's
/// surfaceless platform is offered beside the NVIDIA driver and would give llvmpipe), else Mesa's
/// surfaceless platform, else any EGL device, else the default display.
EGLDisplay openDisplay() {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const std::vector<EGLDeviceEXT> devices = eglDevices(client);
    const char* env = std::getenv("ADF_EGL_DEVICE");
    const std::string choice = env ? env : "auto";
    if (choice == "surfaceless") {
        if (EGLDisplay d = surfacelessDisplay(client)) return d;
        throw GpuError(eglErrorText("ADF_EGL_DEVICE=surfaceless: Mesa's surfaceless EGL "
                                    "platform could not be opened"));
    }
    if (choice != "auto") {
        char* end = nullptr;
        const long i = std::strtol(choice.c_str(), &end, 10);
        if (choice.empty() || *end != '\0' || i < 0)
            throw GpuError("OpenGL offscreen context: ADF_EGL_DEVICE='" + choice +
                           "' is not auto, surfaceless or an EGL device index");
        if (std::size_t(i) >= devices.size())
            throw GpuError("OpenGL offscreen context: ADF_EGL_DEVICE=" + choice +
                           " but EGL lists " + std::to_string(devices.size()) + " devices");
        if (EGLDisplay d = deviceDisplay(devices[std::size_t(i)])) return d;
        throw GpuError(eglErrorText(("ADF_EGL_DEVICE=" + choice +
                                     ": that EGL device's display "
                                     "could not be initialised")
                                        .c_str()));
    }
    for (EGLDeviceEXT dev : devices)
        if (!isSoftware(dev))
            if (EGLDisplay d = deviceDisplay(dev)) return d;
    if (EGLDisplay d = surfacelessDisplay(client)) return d;
    for (EGLDeviceEXT dev : devices)
        if (EGLDisplay d = deviceDisplay(dev)) return d;
    if (EGLDisplay d = initialized(eglGetDisplay(EGL_DEFAULT_DISPLAY))) return d;
    throw GpuError(eglErrorText("no EGL display could be opened (is Mesa's libEGL installed?)"));
}

} // namespace

OffscreenContext::OffscreenContext() {
    EGLDisplay display = openDisplay();
    mDisplay = display;
    if (!eglBindAPI(EGL_OPENGL_API)) {
        eglTerminate(display);
        throw GpuError(eglErrorText("EGL has no desktop OpenGL API"));
    }
    const char* ext = eglQueryString(display, EGL_EXTENSIONS);
    EGLConfig config = EGL_NO_CONFIG_KHR;
    const bool noConfig = hasExtension(ext, "EGL_KHR_no_config_context");
    const bool surfaceless = hasExtension(ext, "EGL_KHR_surfaceless_context");
    if (!noConfig || !surfaceless) {
        const EGLint attribs[] = {EGL_SURFACE_TYPE,
                                  EGL_PBUFFER_BIT,
                                  EGL_RENDERABLE_TYPE,
                                  EGL_OPENGL_BIT,
                                  EGL_RED_SIZE,
                                  8,
                                  EGL_GREEN_SIZE,
                                  8,
                                  EGL_BLUE_SIZE,
                                  8,
                                  EGL_NONE};
        EGLint n = 0;
        if (!eglChooseConfig(display, attribs, &config, 1, &n) || n < 1) {
            eglTerminate(display);
            throw GpuError(eglErrorText("no EGL config supports OpenGL pbuffers"));
        }
    }
    const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                     4,
                                     EGL_CONTEXT_MINOR_VERSION,
                                     5,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                     EGL_NONE};
    EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttribs);
    if (context == EGL_NO_CONTEXT) {
        eglTerminate(display);
        throw GpuError(eglErrorText("the driver gives no OpenGL 4.5 core context"));
    }
    mContext = context;
    if (!surfaceless) {
        const EGLint pb[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
        mSurface = eglCreatePbufferSurface(display, config, pb);
    }
    makeCurrent();
}

OffscreenContext::~OffscreenContext() {
    auto display = static_cast<EGLDisplay>(mDisplay);
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (mSurface) eglDestroySurface(display, static_cast<EGLSurface>(mSurface));
    eglDestroyContext(display, static_cast<EGLContext>(mContext));
    eglTerminate(display);
}

void OffscreenContext::makeCurrent() {
    auto surface = mSurface ? static_cast<EGLSurface>(mSurface) : EGL_NO_SURFACE;
    if (!eglMakeCurrent(static_cast<EGLDisplay>(mDisplay), surface, surface,
                        static_cast<EGLContext>(mContext)))
        throw GpuError(eglErrorText("eglMakeCurrent failed"));
}

std::string OffscreenContext::describe() const {
    return describeCurrentContext();
}

std::string describeCurrentContext() {
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return std::string(renderer ? renderer : "?") + ", " + (version ? version : "?");
}

void checkGl(const char* where) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) return;
    std::ostringstream os;
    os << where << ": OpenGL error 0x" << std::hex << e;
    if (e == GL_OUT_OF_MEMORY) os << " (out of GPU memory)";
    throw GpuError(os.str());
}

} // namespace adf::render
