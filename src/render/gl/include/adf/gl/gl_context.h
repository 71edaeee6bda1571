#pragma once

#include <string>

namespace adf::render {

/// @brief A headless OpenGL 4.5 core context through EGL, made current on construction: the first
/// hardware EGL device (the NVIDIA driver on a GPU machine), else Mesa's surfaceless platform
/// (llvmpipe needs no display), else any EGL device, else the default display. The environment
/// variable ADF_EGL_DEVICE overrides that: "surfaceless" (Mesa, llvmpipe) or an EGL device index.
/// It has no window surface: the renderer draws into its own framebuffer object.
/// @note One context per thread; it stays current on the creating thread until destroyed.
class OffscreenContext {
public:
    /// @throw GpuError with what failed (no EGL display, no OpenGL 4.5 core context, ...)
    OffscreenContext();
    ~OffscreenContext();
    OffscreenContext(const OffscreenContext&) = delete;
    OffscreenContext& operator=(const OffscreenContext&) = delete;

    /// Make the context current on the calling thread. @throw GpuError on failure
    void makeCurrent();
    /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile)".
    [[nodiscard]] std::string describe() const;

private:
    void* mDisplay = nullptr;
    void* mContext = nullptr;
    void* mSurface = nullptr;
};

/// @brief GL_RENDERER and GL_VERSION of the current context.
[[nodiscard]] std::string describeCurrentContext();

/// @brief Throw GpuError naming @p where if glGetError reports an error.
void checkGl(const char* where);

} // namespace adf::render
