#pragma once

/// @file bindings.h
/// @brief Shared pieces of the _adf extension: the progress bridge that carries Python callbacks
/// (and Ctrl-C) into long C++ work run without the GIL, and the per-part binding functions.

#include <adf/core/progress.h>
#include <adf/pack/packed_adf.h>

#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <string>

namespace adf::python {

namespace py = pybind11;

/// Shared ownership: Python objects and the renderers may hold the same packed ADF.
using AdfPtr = std::shared_ptr<Adf>;

/// @brief A ProgressFn that calls a Python callable (or nothing) with the GIL held, checks for
/// pending signals (Ctrl-C) each time, and aborts the C++ work when either raises.
///
/// Use: make one, pass function() to the C++ call inside a py::gil_scoped_release block, and call
/// rethrow() with the GIL held afterwards (also when the call threw), so the Python exception the
/// callback raised is the one the caller sees.
class ProgressBridge {
public:
    /// @param callback  None, or a callable taking (stage: str, fraction: float)
    explicit ProgressBridge(py::object callback);
    ~ProgressBridge();
    ProgressBridge(const ProgressBridge&) = delete;
    ProgressBridge& operator=(const ProgressBridge&) = delete;

    /// The ProgressFn to hand to the library; it refers to this bridge.
    [[nodiscard]] ProgressFn function();
    /// True if the callback raised or a signal arrived (the C++ call was aborted).
    [[nodiscard]] bool aborted() const { return mError.has_value(); }
    /// Re-raise the stored Python exception, if any. Call with the GIL held.
    void rethrow();

    /// Thrown through the library to unwind it when the callback raised.
    struct Abort {};

private:
    py::object mCallback;
    std::optional<py::error_already_set> mError;
};

/// @brief Run @p work (which takes a ProgressFn) without the GIL, with @p callback bridged in.
/// Python exceptions raised by the callback (or KeyboardInterrupt) propagate unchanged.
template <class Work> auto withProgress(py::object callback, Work&& work) {
    ProgressBridge bridge(std::move(callback));
    try {
        py::gil_scoped_release release;
        return work(bridge.function());
    } catch (const ProgressBridge::Abort&) {
        bridge.rethrow();
        throw; // unreachable: rethrow() always throws after an Abort
    } catch (...) {
        // A library error raised after the callback failed: the callback's error wins.
        if (bridge.aborted()) bridge.rethrow();
        throw;
    }
}

/// Parse "complete" / "superficial". @throw InputError naming @p where and the value
[[nodiscard]] Mode parseMode(const std::string& name, const char* where);

/// Frame patterns, ranges and plans (adf/io/frame_sequence.h).
void bindFrames(py::module_& m);
/// The VDB import/export part (plugins/openvdb); defined only when the plugin is built.
void bindVdb(py::module_& m);
/// The render part (src/render); defined only when the renderer is built.
void bindRender(py::module_& m);
/// The tet mesh part (plugins/tetgen); defined only when the plugin is built.
void bindTetgen(py::module_& m);

} // namespace adf::python
