#pragma once

#include <functional>

namespace adf {

/// @brief Progress report for long work: @p fraction in [0, 1] of the stage named @p stage
/// ("subdivide", "pack", "hash", "normals", ...). Called from the calling thread only.
using ProgressFn = std::function<void(const char* stage, double fraction)>;

} // namespace adf
