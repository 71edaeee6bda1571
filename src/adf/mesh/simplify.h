#pragma once

/// @file simplify.h
/// @brief Error-bounded simplification of a closed triangle mesh on an ADF's iso-surface:
/// quadric edge collapse (Garland & Heckbert 1997) that keeps the mesh a closed, consistently
/// oriented 2-manifold and every triangle it makes within a distance of the ADF's iso-surface
/// checked by the ADF's own queries (see simplify.cpp).

#include <adf/mesh/triangle_mesh.h>
#include <adf/pack/packed_adf.h>

#include <cstdint>

namespace adf {

/// @brief What simplifyOnAdf() may do.
struct SimplifyOptions {
    double isovalue = 0.0; ///< world units: the iso-surface the mesh approximates
    /// World units: the largest |phi - isovalue| allowed at the sample points, phi the field the
    /// ADF was built from. The ADF differs from phi by at most its absolute bound b, so a collapse
    /// is taken only where the ADF's |f - isovalue| <= tolerance - b at every sample point of
    /// every triangle it makes. At least b.
    double tolerance = 0.0;
    /// World units: the most distance between neighbouring sample points of a triangle (its
    /// vertices, centroid and a barycentric lattice this fine); 0 takes the side of the ADF's
    /// finest cells.
    double sampleSpacing = 0.0;
};

/// @brief What simplifyOnAdf() did.
struct SimplifyReport {
    std::uint64_t trianglesBefore = 0, trianglesAfter = 0;
    std::uint64_t collapses = 0;
    /// Largest |f - isovalue| of the ADF over the sample points of every output triangle (world),
    /// those the input already had included: |phi - isovalue| <= maxSampleResidual + the ADF's
    /// bound holds at every one of them.
    double maxSampleResidual = 0.0;
    double sampleSpacing = 0.0; ///< world units, as used
};

/// @brief Collapse edges of @p mesh, cheapest quadric error first, while it stays a closed,
/// consistently oriented 2-manifold (link condition; no triangle turned by more than 60 degrees
/// or made degenerate), crosses no triangle it leaves, and every triangle a collapse makes has |f -
/// isovalue| <= tolerance - b at its sample points, f the reconstruction of @p adf and b its
/// absolute bound. Triangles it does not touch are left as they are.
/// @param report  if set, filled in
/// @throw InputError if @p mesh is not a closed, consistently oriented 2-manifold without
/// degenerate triangles, or the tolerance is not finite or below the ADF's bound
[[nodiscard]] TriangleMesh simplifyOnAdf(const TriangleMesh& mesh, const Adf& adf,
                                         const SimplifyOptions& options,
                                         SimplifyReport* report = nullptr);

} // namespace adf
