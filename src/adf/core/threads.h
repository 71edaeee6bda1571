#pragma once

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <utility>

namespace adf {

/// @brief Run @p work with at most @p threads threads for the parallel loops it starts (TBB's, and
/// OpenVDB's, which are TBB's too), in an arena of its own; @p threads <= 0: TBB's default (every
/// core the process may use). Returns what @p work returns.
template <class Work> decltype(auto) withThreadLimit(int threads, Work&& work) {
    if (threads <= 0) return std::forward<Work>(work)();
    tbb::task_arena arena(threads);
    return arena.execute(std::forward<Work>(work));
}

/// @brief The threads TBB uses by default: the cores this process may run on (its affinity mask).
[[nodiscard]] inline int defaultThreadCount() {
    return tbb::info::default_concurrency();
}

} // namespace adf
