// Frame sequences for Python (adf.frame_sequence, adf.distributed): the same patterns, ranges,
// plans and up-to-date rule as the `adf` program's, from adf/io/frame_sequence.h.

#include "bindings.h"

#include <adf/core/error.h>
#include <adf/core/memory.h>
#include <adf/io/frame_sequence.h>

#include <pybind11/stl.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace adf::python {

namespace {

py::list planFramesPy(const std::string& inputPattern, const std::string& outputPattern,
                      const std::optional<std::vector<std::int64_t>>& frames) {
    py::list out;
    for (const PlannedFrame& p : planFrames(inputPattern, outputPattern, frames))
        out.append(py::make_tuple(p.frame, p.input, p.output, p.upToDate));
    return out;
}

} // namespace

void bindFrames(py::module_& m) {
    m.def("plan_frames", &planFramesPy, py::arg("input_pattern"), py::arg("output_pattern"),
          py::arg("frames"));
    m.def("parse_frame_range", &parseFrameRange, py::arg("spec"));
    m.def("is_frame_pattern", &isFramePattern, py::arg("path"));
    m.def("is_up_to_date", &isUpToDate, py::arg("input"), py::arg("output"));
    m.def(
        "frame_path",
        [](const std::string& pattern, std::int64_t frame) {
            const std::optional<FramePattern> p = FramePattern::parse(pattern);
            if (!p) throw InputError("'" + pattern + "' holds no frame token (####, %04d or $F4)");
            return p->path(frame);
        },
        py::arg("pattern"), py::arg("frame"));
    m.def("choose_frame_jobs", &chooseFrameJobs, py::arg("cores"), py::arg("frames"),
          py::arg("largest_input_bytes"), py::arg("bytes_per_input_byte"),
          py::arg("available_bytes"));
    m.def("available_memory_bytes", &availableMemoryBytes);
}

} // namespace adf::python
