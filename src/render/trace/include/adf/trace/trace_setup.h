#pragma once

#include <adf/trace/camera.h>
#include <adf/trace/empty_space.h>
#include <adf/trace/render_settings.h>

#include <adf/pack/packed_adf.h>

namespace adf::render {

/// @brief The distances an ADF holds: the smallest and largest stored voxel (world units), and
/// where its reconstruction can reach each value (empty_space.h: the cell walk's empty-space
/// skipping).
struct ValueRange {
    double min = 0.0;
    double max = 0.0;
    SublevelBoxes sublevel;
    SubtreeMinima subtrees;
};

/// @brief Scan the voxel blocks in use (padding blocks excluded) for their smallest and largest
/// values, and the leaves for their smallest corners. One pass over the voxels and one over the
/// cells: renderers compute it once per ADF.
[[nodiscard]] ValueRange voxelRange(const Adf& adf);

/// @brief Where the second ADF of a morph sits in the first one's unit cube: a point u of A's
/// unit cube is u * scale + offset in B's, and a distance of B (its world units) times
/// distanceScale is one in A's world units.
struct MorphFrame {
    double scale = 1.0;
    Vec3 offset{0.0};
    double distanceScale = 1.0;
};

/// @brief The frame of a morph from @p a to @p b: their world frames as they are (the default:
/// both come from the same world, for example two VDB transforms), or with @p fitToA, B's surface
/// box moved and uniformly scaled onto A's (centres matched, longest sides equal).
[[nodiscard]] MorphFrame morphFrame(const Adf& a, const Adf& b, bool fitToA);

/// @brief The second ADF of a morph, as the ray casters hold it.
struct MorphInput {
    const Adf* adf = nullptr; ///< B, or none
    ValueRange range;         ///< voxelRange(B)
    MorphFrame frame;         ///< morphFrame(A, B, ...)
};

/// @brief Everything a ray needs, computed once per frame in double precision on the CPU and
/// shared by the GL and CPU tracers.
///
/// Rays are marched in the ADF's unit cube (the root cell is [0, 1]^3): the camera is carried into
/// it here, in double, so an ADF far from the world origin renders as stably as one at the origin
/// (the shader then works with numbers of order 1 only).
struct TraceSetup {
    int width = 0, height = 0;
    Vec3 eye{0.0};              ///< eye, unit-cube coordinates
    Vec3 forward{0.0};          ///< unit view direction
    Vec3 right{0.0};            ///< camera right times tan(fov / 2) * aspect
    Vec3 up{0.0};               ///< camera up times tan(fov / 2)
    Vec3 toLight{0.0};          ///< unit direction towards the (camera-attached) light
    double frameSize = 1.0;     ///< world edge of the root cube
    double isovalue = 0.0;      ///< iso-surface drawn, world units (voxel values are world units)
    double toleranceUnit = 0.0; ///< morphs and shadow rays: near the surface below this
                                ///< (distance - isovalue) / frameSize
    double stepScale = 1.0;     ///< 1 for complete ADFs, 1 - relative for superficial ones
    int maxIterations = 128;
    int maxLevel = 0; ///< deepest level searched (the LOD cap, or ADF_MAX_LEVEL)
    double nearUnit = 0.0, farUnit = 1.0; ///< clip planes for the depth buffer, unit-cube units
    Effects effects = 0;                  ///< the effect set of the frame
    Vec3 boxMin{0.0}, boxMax{1.0}; ///< the ray's box, unit cube of A: the sublevel box of the
                                   ///< isovalue (SublevelBoxes) within the cube; a morph: both
                                   ///< cubes' union; with a LOD cap, the cube
    double morphT = 0.0;           ///< morph weight of B
    MorphFrame morph;              ///< where B sits (morph only)
    double frameSizeB = 1.0;       ///< world side of B's root cube (morph only)
    double shadowSoftness = 0.0;   ///< soft shadows: the penumbra's k
    double shadowStartUnit = 0.0;  ///< soft shadows: the shadow ray starts this far along the
                                   ///< normal (and the light) from the hit, unit-cube units
    int aoSamples = 0;             ///< ambient occlusion: heights sampled along the normal
    double aoStepUnit = 0.0;       ///< ambient occlusion: between heights, unit-cube units

    /// Unit-cube direction (not normalised) of the ray through the centre of pixel (x, y), row 0 at
    /// the top.
    [[nodiscard]] Vec3 pixelDirection(int x, int y) const;
};

/// @brief The effects a frame of @p adf with @p settings uses.
/// @param aovs  also write depth, normal, level and iteration outputs
[[nodiscard]] Effects effectsFor(const Adf& adf, const RenderSettings& settings, bool aovs);

/// @brief Prepare a frame.
///
/// The cell walk of the ray casters needs no tolerance (ray_cell.h). Morphs and shadow rays
/// sphere-trace with one: settings.toleranceWorld, or by default max(1.5 * bound.absolute,
/// 1e-5 * root side); it must exceed the error bound so that sphere tracing cannot step over a
/// feature thinner than the error (paper section 4.1). Superficial morphs step by
/// (1 - bound.relative) * distance (paper section 4.2).
/// For a morph the tolerance is the larger of both ADFs' and the step is safe for complete ADFs:
/// (1 - t) dA + t dB is 1-Lipschitz like each true distance, and its reconstruction misses it by at
/// most (1 - t) eA + t eB < tolerance. Superficial inputs step by (1 - max relative) * distance,
/// which is not guaranteed where one field's relative error meets the other's opposite sign.
/// Soft shadows start their ray 3 tolerances off the surface and count it blocked below one
/// tolerance; ambient occlusion samples settings.ao->samples heights up to its radius.
/// @param range  voxelRange(adf)
/// @param morph  the second ADF when settings.morphT is set
/// @throw InputError if the image size, camera, iteration cap, LOD level or tolerance is bad, if
///        the shadow softness or the occlusion's samples or radius are out of range, if shadows or
///        occlusion are asked of a morph (not implemented), if
///        the isovalue lies outside @p range (no surface of that value exists in the ADF; the
///        message says which values do), or if a morph is asked for without a second ADF or with
///        t outside [0, 1]
[[nodiscard]] TraceSetup traceSetup(const Adf& adf, const ValueRange& range, const Camera& camera,
                                    const RenderSettings& settings, int width, int height,
                                    bool aovs, const MorphInput& morph = {});

} // namespace adf::render
