#pragma once

// Internal helpers shared by the builder, the pointer octree and the packed query, so that every
// reconstruction in the core uses the same arithmetic and packed / unpacked queries agree bit for
// bit.

#include <adf/core/types.h>

#include <adf/gpu/layout.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace adf::detail {

/// Fixed-point resolution of unit-cube positions: 2^ADF_MAX_LEVEL steps per side.
constexpr int kFixedBits = int(ADF_MAX_LEVEL);
constexpr std::uint32_t kFixedMax = (std::uint32_t(1) << kFixedBits) - 1;

/// Trilinear interpolation of 8 corner values (index dx | dy << 1 | dz << 2) at fraction @p f.
inline double trilinear(const double c[8], const Vec3& f) {
    const double x00 = c[0] + (c[1] - c[0]) * f.x;
    const double x10 = c[2] + (c[3] - c[2]) * f.x;
    const double x01 = c[4] + (c[5] - c[4]) * f.x;
    const double x11 = c[6] + (c[7] - c[6]) * f.x;
    const double y0 = x00 + (x10 - x00) * f.y;
    const double y1 = x01 + (x11 - x01) * f.y;
    return y0 + (y1 - y0) * f.z;
}

/// Gradient of the trilinear interpolant with respect to the fraction @p f.
inline Vec3 trilinearGradient(const double c[8], const Vec3& f) {
    const double gx = ((c[1] - c[0]) * (1 - f.y) + (c[3] - c[2]) * f.y) * (1 - f.z) +
                      ((c[5] - c[4]) * (1 - f.y) + (c[7] - c[6]) * f.y) * f.z;
    const double gy = ((c[2] - c[0]) * (1 - f.x) + (c[3] - c[1]) * f.x) * (1 - f.z) +
                      ((c[6] - c[4]) * (1 - f.x) + (c[7] - c[5]) * f.x) * f.z;
    const double gz = ((c[4] - c[0]) * (1 - f.x) + (c[5] - c[1]) * f.x) * (1 - f.y) +
                      ((c[6] - c[2]) * (1 - f.x) + (c[7] - c[3]) * f.x) * f.y;
    return {gx, gy, gz};
}

/// Unit-cube point to fixed point (floor of u 2^kFixedBits), clamped into the cube; float or
/// double. No floor is called: the scaling by a power of two is exact, floor(s) > 0 iff s >= 1,
/// floor(s) >= kFixedMax iff s >= kFixedMax, and in between the conversion's truncation is the
/// floor, so float and double agree on any float u.
template <typename R> inline std::uint32_t toFixed(R u) {
    const R s = u * R(std::uint32_t(1) << kFixedBits);
    if (!(s >= R(1))) return 0; // also catches NaN
    return s >= R(kFixedMax) ? kFixedMax : std::uint32_t(s);
}

/// Fraction of unit coordinate @p u inside the level-@p level cell of coordinate @p coord.
inline double cellFraction(double u, int level, std::uint32_t coord) {
    const double f = u * double(std::uint64_t(1) << level) - double(coord);
    return std::clamp(f, 0.0, 1.0);
}

} // namespace adf::detail
