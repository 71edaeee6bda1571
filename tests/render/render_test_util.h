#pragma once

// Helpers of the render tests: small ADFs built once per process, exact ray intersections of the
// analytic shapes, image comparison and golden images.

#include <adf/adf.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/image.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>

namespace adf::test {

/// Small ADFs for the render tests, each built on first use and kept.
/// TorusField and RootOnlyField are Torus and RootOnly without a normal texture
/// (NormalSource::Field): the same trees and voxels.
enum class Shape {
    SphereComplete,
    SphereSuperficial,
    BoxComplete,
    Torus,
    Deep,
    Far,
    RootOnly,
    TorusField,
    RootOnlyField
};

inline const Vec3& farCenter() {
    static const Vec3 c(1.0e5, -2.0e5, 5.0e4);
    return c;
}

/// The half-space below a tilted plane through the origin, in the box [-1, 1]^3: an exact distance
/// that is linear, so that the root alone reconstructs it (Shape::RootOnly: an ADF whose root is
/// a leaf, with no slot in its cell table).
class TiltedPlane final : public DistanceField {
public:
    Box bounds() const override { return {Vec3(-1.0), Vec3(1.0)}; }
    std::string describe() const override { return "tilted plane"; }
    std::unique_ptr<FieldSampler> sampler() const override {
        struct S final : FieldSampler {
            double distance(const Vec3& p) override {
                return glm::dot(p, glm::normalize(Vec3(0.3, 0.2, 1.0)));
            }
        };
        return std::make_unique<S>();
    }
};

inline const Adf& testAdf(Shape shape) {
    static std::map<Shape, std::unique_ptr<Adf>> cache;
    auto& slot = cache[shape];
    if (slot) return *slot;
    BuildOptions o;
    o.mode = Mode::Complete;
    o.maxDepth = 6;
    o.samplesPerAxis = 5;
    std::unique_ptr<DistanceField> field;
    switch (shape) {
    case Shape::SphereComplete:
        field = makeSphere(Vec3(0.0), 1.0, 0.3);
        break;
    case Shape::SphereSuperficial:
        field = makeSphere(Vec3(0.0), 1.0, 0.3);
        o.mode = Mode::Superficial;
        break;
    case Shape::BoxComplete:
        field = makeBox(Vec3(0.0), Vec3(0.8, 0.55, 0.4), 0.3);
        break;
    case Shape::Torus:
    case Shape::TorusField:
        field = makeTorus(Vec3(0.0), 0.7, 0.3, 0.3);
        break;
    case Shape::Deep: // a tiny sphere in a big domain: the surface needs levels past 12
        field = makeSphere(Vec3(0.0), 0.004, 4.0);
        o.mode = Mode::Superficial;
        o.maxDepth = 14;
        o.maxError = 2e-5;
        break;
    case Shape::Far:
        field = makeSphere(farCenter(), 1.0, 0.3);
        break;
    case Shape::RootOnly:
    case Shape::RootOnlyField:
        field = std::make_unique<TiltedPlane>();
        break;
    }
    PackOptions pack;
    if (shape == Shape::TorusField || shape == Shape::RootOnlyField)
        pack.normals = NormalSource::Field;
    slot = std::make_unique<Adf>(buildAdf(*field, o, {}, pack));
    return *slot;
}

/// Radius / half extents of the shapes above.
constexpr double kSphereRadius = 1.0;
inline Vec3 boxHalf() {
    return {0.8, 0.55, 0.4};
}

/// Exact first intersection (t >= 0) of a world ray with a sphere; false if none.
inline bool raySphere(const Vec3& o, const Vec3& d, const Vec3& c, double r, double& t) {
    const Vec3 oc = o - c;
    const double b = glm::dot(oc, d);
    const double disc = b * b - (glm::dot(oc, oc) - r * r);
    if (disc < 0.0) return false;
    const double s = std::sqrt(disc);
    t = -b - s;
    if (t < 0.0) t = -b + s;
    return t >= 0.0;
}

/// Exact first intersection of a world ray with an axis-aligned box centred at the origin.
inline bool rayBox(const Vec3& o, const Vec3& d, const Vec3& half, double& t) {
    double t0 = -1e300, t1 = 1e300;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (std::abs(o[a]) > half[a]) return false;
            continue;
        }
        double u0 = (-half[a] - o[a]) / d[a], u1 = (half[a] - o[a]) / d[a];
        if (u0 > u1) std::swap(u0, u1);
        t0 = std::max(t0, u0);
        t1 = std::min(t1, u1);
    }
    if (t1 < std::max(t0, 0.0)) return false;
    t = t0 >= 0.0 ? t0 : t1;
    return true;
}

/// Exact box SDF (origin-centred).
inline double boxSdf(const Vec3& p, const Vec3& half) {
    const Vec3 q = glm::abs(p) - half;
    return glm::length(glm::max(q, Vec3(0.0))) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
}

/// Colour difference statistics of two RGBA8 images of the same size.
struct ImageDiff {
    double withinFraction = 0.0;    ///< pixels whose channels all differ by <= tolerance
    int maxDiff = 0;                ///< largest channel difference, 0..255
    std::vector<std::uint8_t> diff; ///< per-pixel max channel difference as a grey RGBA image
};

inline ImageDiff compareRgba(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b,
                             int tolerance) {
    ImageDiff r;
    const std::size_t n = std::min(a.size(), b.size()) / 4;
    std::size_t within = 0;
    r.diff.assign(n * 4, 255);
    for (std::size_t i = 0; i < n; ++i) {
        int m = 0;
        for (int k = 0; k < 4; ++k)
            m = std::max(m, std::abs(int(a[4 * i + k]) - int(b[4 * i + k])));
        if (m <= tolerance) ++within;
        r.maxDiff = std::max(r.maxDiff, m);
        const auto g = std::uint8_t(std::min(255, m * 8));
        r.diff[4 * i] = r.diff[4 * i + 1] = r.diff[4 * i + 2] = g;
    }
    r.withinFraction = n ? double(within) / double(n) : 0.0;
    if (a.size() != b.size()) r.withinFraction = 0.0;
    return r;
}

/// @brief What a morph render says of its pixels against the true morphed field @p truth(p, t).
struct MorphPixels {
    int hits = 0;       ///< pixels the tracer hit
    int offSurface = 0; ///< hits where |truth| exceeds the tracer's tolerance + the ADFs' bounds
    int crossed = 0;    ///< misses whose ray goes below -1.5 x that slack within @p reach
};

/// Render @p tracer's morph at @p t (second ADF set) from @p cam, size x size pixels, and count
/// (MorphPixels); a miss is sampled at @p steps points along @p reach.
MorphPixels checkMorphPixels(const render::CpuTracer& tracer, const Adf& a, const Adf& b,
                             const render::Camera& cam, double t, int size,
                             const std::function<double(const Vec3&, double)>& truth, double reach,
                             int steps);

/// Was the test program asked to refresh golden images (--update-golden or ADF_UPDATE_GOLDEN=1)?
bool updateGolden();

/// Compare @p image with tests/golden/<name>.png (99.5% of pixels within 2/255, none over 32/255).
/// On failure, write <name>.actual.png and <name>.diff.png to the test output folder and return a
/// message; with updateGolden(), write the golden instead. Returns "" on success.
std::string checkGolden(const render::Image& image, const std::string& name);

} // namespace adf::test
