// Per-frame ray set-up shared by the GL and CPU ray casters (Bastos & Celes 2008, section 4):
// the camera carried into the ADF's unit cube in double precision, the hit tolerance (greater
// than the error bound, section 4.1), the step scale of superficial ADFs (section 4.2) and the
// effect set compiled for the frame.

#include <adf/trace/trace_setup.h>

#include <adf/core/error.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace adf::render {

ValueRange voxelRange(const Adf& adf) {
    float lo = std::numeric_limits<float>::infinity();
    float hi = -lo;
    const gpu::BlockGrid grid(adf.blockDim.data());
    for (std::uint32_t b = 0; b < adf.blockCount; ++b) {
        const std::size_t base = grid.origin(b);
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j)
                for (int i = 0; i < 3; ++i) {
                    const std::size_t t = base + std::size_t(i) + j * grid.row + k * grid.slice;
                    if (t >= adf.voxels.size()) continue;
                    lo = std::min(lo, adf.voxels[t]);
                    hi = std::max(hi, adf.voxels[t]);
                }
    }
    if (!(lo <= hi)) return {};
    return {double(lo), double(hi), sublevelBoxes(adf), subtreeMinima(adf)};
}

Vec3 TraceSetup::pixelDirection(int x, int y) const {
    const double ndcX = 2.0 * (double(x) + 0.5) / double(width) - 1.0;
    const double ndcY = 1.0 - 2.0 * (double(y) + 0.5) / double(height);
    return forward + ndcX * right + ndcY * up;
}

Effects effectsFor(const Adf& adf, const RenderSettings& settings, bool aovs) {
    Effects e = 0;
    const double iso = settings.isovalue.value_or(adf.options.isovalue);
    if (iso != 0.0) e |= kEffectOffset;
    const bool lod = settings.maxLevel >= 0 && settings.maxLevel < adf.depth;
    if (lod) e |= kEffectLod;
    if ((lod && settings.maxLevel == 0) || (adf.rootFlags & ADF_CELL_LEAF) || settings.morphT)
        e |= kEffectRootCells;
    if (settings.color == ColorMode::Level) e |= kEffectLevelColor;
    if (settings.color == ColorMode::Iterations) e |= kEffectIterationColor;
    if (settings.normals == NormalMode::Cell) e |= kEffectCellNormals;
    if (settings.normals == NormalMode::Smooth && !adf.hasNormalTexture()) e |= kEffectFieldNormals;
    if (adf.options.mode == Mode::Superficial) e |= kEffectScaledStep;
    if (aovs) e |= kEffectAovs;
    if (settings.morphT) e |= kEffectMorph;
    if (settings.boundsCheck) e |= kEffectBoundsCheck;
    if (settings.shadows) e |= kEffectSoftShadows;
    if (settings.ao) e |= kEffectAo;
    return e;
}

MorphFrame morphFrame(const Adf& a, const Adf& b, bool fitToA) {
    // World of A: x = originA + u * sizeA. B's world point for x: x, or with fitToA
    // cB + (x - cA) / s, where s scales B's surface box onto A's.
    double s = 1.0;
    Vec3 cA(0.0), cB(0.0);
    if (fitToA) {
        const Box boxA = surfaceBox(a), boxB = surfaceBox(b);
        const Vec3 sa = boxA.size(), sb = boxB.size();
        const double la = std::max(sa.x, std::max(sa.y, sa.z));
        const double lb = std::max(sb.x, std::max(sb.y, sb.z));
        if (!(la > 0.0 && lb > 0.0)) throw InputError("morph: a volume has an empty surface box");
        s = la / lb;
        cA = boxA.center();
        cB = boxB.center();
    }
    MorphFrame f;
    f.scale = a.frame.size / (s * b.frame.size);
    f.offset = (cB + (a.frame.origin - cA) / s - b.frame.origin) / b.frame.size;
    f.distanceScale = s;
    return f;
}

namespace {

/// @throw InputError if the image size, camera, iteration cap or LOD level is out of range
void validateFrameRequest(const Camera& camera, const RenderSettings& settings, int width,
                          int height) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw InputError("render: image size " + std::to_string(width) + "x" +
                         std::to_string(height) + " is outside 1..16384 pixels a side");
    validateCamera(camera);
    if (settings.maxIterations < 1 || settings.maxIterations > 100000)
        throw InputError("render: max iterations " + std::to_string(settings.maxIterations) +
                         " is outside 1..100000");
    if (settings.maxLevel < -1 || settings.maxLevel > int(ADF_MAX_LEVEL))
        throw InputError("render: LOD level " + std::to_string(settings.maxLevel) +
                         " is outside 0.." + std::to_string(ADF_MAX_LEVEL) + " (-1 = none)");
}

/// The relative error bound of a superficial ADF (0 for a complete one).
double relativeBound(const Adf& adf) {
    if (adf.options.mode != Mode::Superficial) return 0.0;
    return adf.bound.relative > 0.0 ? adf.bound.relative : adf.options.relative;
}

/// What the field drawn holds: its values and error bounds, those of (1 - t) dA + t dB in a morph.
struct DrawnField {
    ValueRange held;
    double bound = 0.0;    ///< absolute error bound, world units
    double relative = 0.0; ///< relative error bound (superficial inputs), 0 if none
};

/// @throw InputError if a morph has no second ADF or t is outside [0, 1]
DrawnField drawnField(const Adf& adf, const ValueRange& range, const RenderSettings& settings,
                      const MorphInput& morph) {
    DrawnField f{range, adf.bound.absolute, relativeBound(adf)};
    if (!settings.morphT) return f;
    const double t = *settings.morphT;
    if (!morph.adf) throw InputError("render: a morph needs a second ADF");
    if (!(t >= 0.0 && t <= 1.0))
        throw InputError("render: morph t " + std::to_string(t) + " is outside [0, 1]");
    const double k = morph.frame.distanceScale;
    f.held.min = (1.0 - t) * range.min + t * k * morph.range.min;
    f.held.max = (1.0 - t) * range.max + t * k * morph.range.max;
    f.bound = std::max(f.bound, k * morph.adf->bound.absolute);
    f.relative = std::max(f.relative, relativeBound(*morph.adf));
    return f;
}

/// The hit tolerance of morphs and shadow rays, world units: settings.toleranceWorld, or by
/// default max(1.5 * bound, 1e-5 * root side).
/// @throw InputError if the given tolerance is not finite and greater than @p bound
double hitToleranceWorld(const RenderSettings& settings, double bound, double frameSize) {
    const double tolWorld = settings.toleranceWorld;
    if (tolWorld == 0.0) return std::max(1.5 * bound, 1e-5 * frameSize);
    if (!(tolWorld > bound) || !std::isfinite(tolWorld)) {
        std::ostringstream os;
        os << "render: hit tolerance " << tolWorld << " must be finite and greater than the ADF's "
           << "error bound " << bound << " (sphere tracing could miss the surface)";
        throw InputError(os.str());
    }
    return tolWorld;
}

/// The eye, the pixel rays' basis and the light direction, in @p adf's unit cube.
/// @throw InputError if the light direction is zero or not finite
void setCameraRays(TraceSetup& s, const Adf& adf, const Camera& camera,
                   const RenderSettings& settings) {
    s.eye = adf.frame.toUnit(camera.eye);
    const Vec3 target = adf.frame.toUnit(camera.target);
    s.forward = glm::normalize(target - s.eye);
    const Vec3 right = glm::normalize(glm::cross(s.forward, camera.up));
    const Vec3 up = glm::cross(right, s.forward);
    const double tanHalf = std::tan(0.5 * camera.fovYDegrees * M_PI / 180.0);
    s.right = right * (tanHalf * double(s.width) / double(s.height));
    s.up = up * tanHalf;
    if (settings.toLight) {
        const Vec3 l = *settings.toLight; // uniform scaling keeps directions in the unit cube
        const double len = glm::length(l);
        if (!(std::isfinite(len) && len > 0.0))
            throw InputError("render: the light direction must be a finite, nonzero vector");
        s.toLight = l / len;
    } else {
        s.toLight = glm::normalize(-s.forward + 0.45 * up + 0.30 * right);
    }
}

/// Where the morph's second ADF sits; the ray's box becomes the union of both cubes.
void placeSecondAdf(TraceSetup& s, double t, const MorphInput& morph) {
    s.morphT = t;
    s.morph = morph.frame;
    s.frameSizeB = morph.adf->frame.size;
    // B's cube in A's unit coordinates.
    const Vec3 bMin = -morph.frame.offset / morph.frame.scale;
    const Vec3 bMax = (Vec3(1.0) - morph.frame.offset) / morph.frame.scale;
    s.boxMin = glm::min(Vec3(0.0), bMin);
    s.boxMax = glm::max(Vec3(1.0), bMax);
}

/// Soft shadows and ambient occlusion, from s.toleranceUnit.
/// @throw InputError if either is asked of a morph, or its softness, samples or radius are out
///        of range
void setShadowsAndOcclusion(TraceSetup& s, const Adf& adf, const RenderSettings& settings) {
    if ((settings.shadows || settings.ao) && settings.morphT)
        throw InputError("render: soft shadows and ambient occlusion are not implemented for "
                         "morphs");
    if (settings.shadows) {
        const double k = settings.shadows->softness;
        if (!(k > 0.0 && k <= 1000.0))
            throw InputError("render: shadow softness " + std::to_string(k) +
                             " is outside (0, 1000]");
        s.shadowSoftness = k;
        s.shadowStartUnit = 3.0 * s.toleranceUnit;
    }
    if (settings.ao) {
        const AmbientOcclusion& ao = *settings.ao;
        if (ao.samples < 1 || ao.samples > 16)
            throw InputError("render: ambient occlusion samples " + std::to_string(ao.samples) +
                             " are outside 1..16");
        double radius = ao.radiusWorld;
        if (radius == 0.0) {
            const Vec3 side = surfaceBox(adf).size();
            radius = 0.05 * std::max(side.x, std::max(side.y, side.z));
        }
        if (!(radius > 0.0 && radius <= s.frameSize))
            throw InputError("render: ambient occlusion radius " + std::to_string(radius) +
                             " must be positive and at most the root cube's side");
        s.aoSamples = ao.samples;
        s.aoStepUnit = radius / s.frameSize / ao.samples;
    }
}

/// The depth buffer's clip planes: just outside the ray's box, seen from the eye.
void setClipPlanes(TraceSetup& s) {
    double zMin = std::numeric_limits<double>::infinity(), zMax = -zMin;
    for (int c = 0; c < 8; ++c) {
        const Vec3 corner((c & 1) ? s.boxMax.x : s.boxMin.x, (c & 2) ? s.boxMax.y : s.boxMin.y,
                          (c & 4) ? s.boxMax.z : s.boxMin.z);
        const double z = glm::dot(corner - s.eye, s.forward);
        zMin = std::min(zMin, z);
        zMax = std::max(zMax, z);
    }
    s.farUnit = std::max(zMax * 1.01, 1e-6);
    s.nearUnit = std::max(zMin * 0.99, s.farUnit * 1e-5);
}

} // namespace

TraceSetup traceSetup(const Adf& adf, const ValueRange& range, const Camera& camera,
                      const RenderSettings& settings, int width, int height, bool aovs,
                      const MorphInput& morph) {
    validateFrameRequest(camera, settings, width, height);
    const double iso = settings.isovalue.value_or(adf.options.isovalue);
    const DrawnField field = drawnField(adf, range, settings, morph);
    if (!std::isfinite(iso) || iso <= field.held.min || iso >= field.held.max) {
        std::ostringstream os;
        os << "render: isovalue " << iso << " is outside the distances this ADF holds, ("
           << field.held.min << ", " << field.held.max
           << ") world units: no surface of that value exists in its domain";
        throw InputError(os.str());
    }
    const double size = adf.frame.size;
    const double tolWorld = hitToleranceWorld(settings, field.bound, size);

    TraceSetup s;
    s.width = width;
    s.height = height;
    setCameraRays(s, adf, camera, settings);
    s.frameSize = size;
    s.isovalue = iso;
    s.toleranceUnit = tolWorld / size;
    if (field.relative > 0.0) s.stepScale = std::clamp(1.0 - field.relative, 0.05, 1.0);
    if (settings.morphT) placeSecondAdf(s, *settings.morphT, morph);
    setShadowsAndOcclusion(s, adf, settings);
    s.maxIterations = settings.maxIterations;
    s.maxLevel = settings.maxLevel >= 0 ? settings.maxLevel : int(ADF_MAX_LEVEL);
    setClipPlanes(s);
    // The cell walk's rays are clipped to the isovalue's sublevel box (after the clip planes,
    // which stay those of the cube), widened by one fixed-point step of the cell search so that
    // rounding at its faces cannot matter. With a LOD cap the walk stops at coarser cells than
    // the leaves the box was made of, and keeps the whole cube.
    if (!settings.morphT && !(settings.maxLevel >= 0 && settings.maxLevel < adf.depth)) {
        const Box box = range.sublevel.at(iso);
        const Vec3 pad(1.0 / double(1u << ADF_MAX_LEVEL));
        s.boxMin = glm::max(box.min - pad, Vec3(0.0));
        s.boxMax = glm::min(box.max + pad, Vec3(1.0));
    }
    s.effects = effectsFor(adf, settings, aovs);
    if (settings.morphT && morph.adf && settings.normals == NormalMode::Smooth &&
        !morph.adf->hasNormalTexture())
        s.effects |= kEffectFieldNormalsB;
    if (field.relative > 0.0) s.effects |= kEffectScaledStep;
    return s;
}

} // namespace adf::render
