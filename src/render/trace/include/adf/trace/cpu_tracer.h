#pragma once

#include <adf/trace/camera.h>
#include <adf/trace/image.h>
#include <adf/trace/render_settings.h>
#include <adf/trace/trace_setup.h>

#include <adf/pack/packed_adf.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace adf::render {

/// @brief The scalar of the CPU tracer's per-cell arithmetic (shaders/include/adf/gpu/ray_cell.h).
enum class TracePrecision {
    Float, ///< the fast path, the shader's arithmetic (the default)
    Double ///< the reference the tests compare with
};

/// @brief What one ray found.
struct RayHit {
    bool hit = false;
    double tUnit = 0.0; ///< ray parameter at the hit, unit-cube units along the unit direction
    Vec3 point{0.0};    ///< hit point, unit-cube coordinates: on the reconstruction's zero set
    Vec3 normal{0.0};   ///< shading normal (unit)
    int level = -1;     ///< level of the hit cell
    int iterations = 0; ///< cells visited (morph: sphere-tracing steps)
};

/// @brief The CPU ray caster: the same cell walk as shaders/raycast_trace.glsl (the per-cell
/// arithmetic is shared, shaders/include/adf/gpu/ray_cell.h), on the same packed arrays, through
/// adf::Query (the core's mirror of the shader's cell search), in parallel (TBB). Hits are the
/// first zero of the reconstruction minus the isovalue along the ray, found exactly in the hit
/// cell; every skipped cell is proven empty. It checks the GL path and renders where there is no
/// OpenGL. Needs no context.
class CpuTracer {
public:
    /// Keeps a reference to @p adf, which must outlive the tracer.
    explicit CpuTracer(const Adf& adf);

    /// Render a frame with every AOV. @throw InputError as traceSetup does
    [[nodiscard]] Image render(const Camera& camera, const RenderSettings& settings, int width,
                               int height) const;
    /// The same into @p image, whose arrays are kept when they have the frame's size already (a
    /// viewer's or a sequence's frames reuse them: no allocation, no page faults, no clearing).
    /// Every AOV of every pixel is written.
    void render(const Camera& camera, const RenderSettings& settings, int width, int height,
                Image& image) const;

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
    /// The scalar of the per-cell arithmetic (float by default).
    void setPrecision(TracePrecision precision) { mPrecision = precision; }
    /// Skip certified empty space (empty_space.h: the sublevel box and the empty ancestors; the
    /// default) or walk every cell of the root cube (to measure; the hits are the same).
    void setSkipEmptySpace(bool skip) { mSkipEmptySpace = skip; }

    [[nodiscard]] const ValueRange& range() const { return mRange; }
    [[nodiscard]] const Adf& adf() const { return *mAdf; }

private:
    /// The walk's empty-level table for @p setup's isovalue (none for a morph).
    [[nodiscard]] std::shared_ptr<const EmptyTable> emptyLevelsFor(const TraceSetup& setup) const;

    const Adf* mAdf;
    ValueRange mRange;
    EmptyLevelsCache mEmpty;
    MorphInput mMorph;
    bool mCoherent = true;
    bool mSkipEmptySpace = true;
    TracePrecision mPrecision = TracePrecision::Float;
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
