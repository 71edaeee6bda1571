#pragma once

#include "camera.h"
#include "image.h"
#include "render_settings.h"
#include "trace_setup.h"

#include <adf/pack/packed_adf.h>

namespace adf::render {

/// @brief What one ray found.
struct RayHit {
    bool hit = false;
    double tUnit = 0.0; ///< ray parameter at the hit, unit-cube units along the unit direction
    Vec3 point{0.0};    ///< hit point, unit-cube coordinates
    Vec3 normal{0.0};   ///< shading normal (unit)
    int level = -1;     ///< level of the hit cell
    int iterations = 0; ///< queries made
};

/// @brief The CPU reference ray caster: the same sphere tracing as shaders/raycast.frag, on the
/// same packed arrays, through adf::Query (the core's mirror of the shader's cell search), in
/// double precision and in parallel (TBB). It checks the GL path and renders where there is no
/// OpenGL. Needs no context.
class CpuTracer {
public:
    /// Keeps a reference to @p adf, which must outlive the tracer.
    explicit CpuTracer(const Adf& adf);

    /// Render a frame with every AOV. @throw InputError as traceSetup does
    [[nodiscard]] Image render(const Camera& camera, const RenderSettings& settings, int width,
                               int height) const;

    /// Trace one ray of a prepared frame: from unit-cube @p origin along unit @p direction.
    [[nodiscard]] RayHit trace(const TraceSetup& setup, const Vec3& origin,
                               const Vec3& direction) const;

    /// Morph towards @p b (kept by reference) in frames where RenderSettings::morphT is set; see
    /// morphFrame for @p fitToA.
    void setMorph(const Adf& b, bool fitToA = false);
    [[nodiscard]] const MorphInput& morph() const { return mMorph; }

    /// Resume each cell search from the previous query's level (true, the paper's coherence,
    /// section 3.4) or start every one from the root like the naive search (false, to measure).
    void setCoherent(bool coherent) { mCoherent = coherent; }

    [[nodiscard]] const ValueRange& range() const { return mRange; }
    [[nodiscard]] const Adf& adf() const { return *mAdf; }

private:
    const Adf* mAdf;
    ValueRange mRange;
    MorphInput mMorph;
    bool mCoherent = true;
};

/// @brief Ray / box slab test against the box [@p boxMin, @p boxMax].
/// @return false if the ray misses it; else the entry and exit parameters
[[nodiscard]] bool intersectBox(const Vec3& origin, const Vec3& direction, const Vec3& boxMin,
                                const Vec3& boxMax, double& tNear, double& tFar);

/// @brief Ray / box slab test against the unit cube [0, 1]^3.
/// @return false if the ray misses it; else the entry and exit parameters (@p tNear may be < 0
///         when the origin is inside)
[[nodiscard]] bool intersectUnitCube(const Vec3& origin, const Vec3& direction, double& tNear,
                                     double& tFar);

} // namespace adf::render
