#pragma once

#include <adf/field/distance_field.h>

#include <memory>

namespace adf {

/// @brief Exact signed distance fields of simple shapes, for tests, demos and benchmarks.
/// Each one's bounds() is the shape's bounding box grown by @p margin on every side.
/// @throw InputError on non-positive or non-finite sizes.
[[nodiscard]] std::unique_ptr<DistanceField> makeSphere(const Vec3& center, double radius,
                                                        double margin);
/// Box with sharp edges and corners, half extents @p halfSize.
[[nodiscard]] std::unique_ptr<DistanceField> makeBox(const Vec3& center, const Vec3& halfSize,
                                                     double margin);
/// Torus around the z axis: ring radius @p major, tube radius @p minor.
[[nodiscard]] std::unique_ptr<DistanceField> makeTorus(const Vec3& center, double major,
                                                       double minor, double margin);
/// Thin square plate in the xy plane: side @p side, thickness @p thickness (a thin feature).
[[nodiscard]] std::unique_ptr<DistanceField> makePlate(const Vec3& center, double side,
                                                       double thickness, double margin);
/// Capsule from @p a to @p b with radius @p radius.
[[nodiscard]] std::unique_ptr<DistanceField> makeCapsule(const Vec3& a, const Vec3& b,
                                                         double radius, double margin);

/// @brief Make a shape by name: "sphere", "box", "torus", "plate", "capsule", each of unit size
/// centred at @p center (plus @p offset of the whole scene). @throw InputError on unknown names.
[[nodiscard]] std::unique_ptr<DistanceField> makeShape(const std::string& name,
                                                       const Vec3& center = Vec3(0.0));

} // namespace adf
