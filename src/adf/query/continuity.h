#pragma once

#include <adf/pack/packed_adf.h>

#include <cstdint>

namespace adf {

/// @brief How continuous a packed ADF's reconstruction is across the faces between its leaves.
struct Continuity {
    double largestJump = 0.0;    ///< world units: the largest jump of the distance anywhere
    std::uint64_t junctions = 0; ///< leaf corners where leaves of different sizes meet
    std::uint64_t cracked = 0;   ///< of those, the ones where the leaves disagree
};

/// @brief Measure the cracks of @p adf exactly: at every leaf corner, the spread of the values
/// that the leaves around it reconstruct there. On a face shared by two leaves both are bilinear
/// over the smaller face, so their difference takes its extremes at that face's corners, which
/// are leaf corners: the largest spread is the largest jump anywhere. Runs in parallel.
[[nodiscard]] Continuity measureContinuity(const Adf& adf);

/// @brief The largest jump a crack-free ADF may still have: constrained corners are stored as
/// floats, so they differ from the exact interpolation by rounding, 4 ulps of its largest value.
[[nodiscard]] double crackTolerance(const Adf& adf);

} // namespace adf
