#pragma once

// Test support, not API (tests/reference, not installed): the oracle of the ray casters' tests
// and of bench/false_misses.cpp.

#include <adf/trace/cpu_tracer.h>
#include <adf/trace/trace_setup.h>

#include <adf/pack/packed_adf.h>

#include <cstdint>

namespace adf::render {

/// @brief The brute-force reference of the cell walk (certified stepping): the first
/// zero of the reconstruction minus the isovalue along a ray, found without the walk's shortcuts.
/// The ray is marched in double in steps of at most @p stepUnit (unit-cube units; a fraction of
/// the finest cell), the cell is searched afresh at every step (no coherence), and on every step's
/// piece of its cell the cubic of ray_cell.h is solved for its first root; there is no Lipschitz
/// skip and no face nudge (a step that reaches its cell's exit ends there, and the next starts
/// 1e-9 beyond it). Morph frames are not covered.
/// @return the unit-cube ray parameter of the first root, or -1 if the ray has none in the cube
[[nodiscard]] double referenceHit(const Adf& adf, const TraceSetup& setup, const Vec3& origin,
                                  const Vec3& direction, double stepUnit);

/// @brief A frame's rays traced by a CpuTracer and by referenceHit.
struct MissCount {
    std::uint64_t rays = 0;
    std::uint64_t referenceHits = 0; ///< rays the reference hits
    std::uint64_t tracerHits = 0;    ///< rays the tracer hits
    /// Rays the reference hits and the tracer misses or hits more than the slack behind: a surface
    /// the tracer stepped over (which certified stepping promises never happens).
    std::uint64_t falseMisses = 0;
    /// Rays the tracer hits more than the slack in front of the reference's first root, or where
    /// the reference finds none (a root the reference's gaps hid, or a tracer error).
    std::uint64_t extraHits = 0;
    double maxDepthDiffUnit = 0.0; ///< largest |t tracer - t reference| over rays both hit
};

/// @brief Count the false misses of @p tracer on every pixel ray of @p setup (parallel, TBB).
/// @param stepUnit   referenceHit's step
/// @param slackUnit  how far (unit-cube units) the two hits may differ by rounding
[[nodiscard]] MissCount countFalseMisses(const CpuTracer& tracer, const TraceSetup& setup,
                                         double stepUnit, double slackUnit);

} // namespace adf::render
