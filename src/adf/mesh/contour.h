#pragma once

/// @file contour.h
/// @brief An ADF's iso-surface as a closed, consistently oriented 2-manifold triangle mesh:
/// dual contouring (Ju et al. 2002) with vertices placed by the ADF's distance and gradient,
/// merged up an octree as far as the adaptivity allows, and split where a vertex would make the
/// surface non-manifold (see contour.cpp); then, with a tolerance, simplified by error-bounded
/// edge collapse (simplify.h).

#include <adf/mesh/triangle_mesh.h>
#include <adf/pack/packed_adf.h>

#include <cstdint>
#include <limits>
#include <optional>

namespace adf {

/// @brief What contourAdf() extracts and how coarsely.
struct ContourOptions {
    double isovalue = std::numeric_limits<double>::quiet_NaN(); ///< world; NaN: the build's
    /// In [0, 1], as OpenVDB's volumeToMesh: 0 gives a vertex per crossed lattice cube (finest);
    /// a larger value merges cubes into octree cells while every surface point sampled in a cell
    /// lies within adaptivity x the ADF's absolute bound of its vertex's tangent planes; 1 is the
    /// coarsest the bound allows. Unset: 0, or 1 with a tolerance (simplification starts from the
    /// coarsest contour).
    std::optional<double> adaptivity;
    /// World units; NaN: none. If set, the contoured mesh is then simplified by edge collapse
    /// (simplify.h) while, at sample points of every triangle a collapse makes (vertices,
    /// centroid, a barycentric lattice of the finest cells' side), the field the ADF was built
    /// from stays within this of the isovalue, as the ADF's queries certify: the ADF's |f -
    /// isovalue| at most tolerance - its absolute bound. At least that bound.
    double tolerance = std::numeric_limits<double>::quiet_NaN();
};

/// @brief What contourAdf() made and the tolerance it held.
struct ContourReport {
    double isovalue = 0.0;
    int latticeLevel = 0; ///< the lattice has 2^latticeLevel cubes a side (the ADF's depth)
    double spacing = 0.0; ///< the lattice's spacing, world units
    /// Every vertex v has |f(v) - isovalue| <= tolerance, f the ADF's reconstruction (but for
    /// those counted in jumpVertices): the ADF's absolute bound plus a hundredth of the spacing.
    /// A vertex stays where the QEF puts it if within the bound (the ADF cannot tell it from the
    /// surface there: a crease it rounds keeps its corner); one farther off is moved by Newton
    /// steps to within a hundredth of the spacing. Simplified (ContourOptions::tolerance T set):
    /// the larger of that and T - the bound, which a moved vertex is within.
    double tolerance = 0.0;
    std::uint64_t crossedCubes = 0, crossedEdges = 0;
    std::uint64_t vertices = 0, triangles = 0;
    std::uint64_t splitClusters = 0; ///< vertices split so that the surface stays 2-manifold
    /// Vertices on a lattice edge where the reconstruction jumps across the isovalue (where cells
    /// of different sizes meet in an ADF that is not crack-free): there the ADF's values on the
    /// two sides bracket the isovalue, so the true field is within the ADF's bound of it.
    std::uint64_t jumpVertices = 0;
    double maxResidual = 0.0; ///< largest |f(v) - isovalue| over the other vertices (world)
    /// With a tolerance: the triangles before simplifying, the collapses made, and the largest
    /// |f - isovalue| over the sample points of every output triangle (world); the field the ADF
    /// was built from is within maxSampleResidual + the ADF's bound of the isovalue there.
    bool simplified = false;
    std::uint64_t contouredTriangles = 0, collapses = 0;
    double maxSampleResidual = 0.0;
    double seconds = 0.0;
};

/// @brief The iso-surface of @p adf as a closed triangle mesh: every edge of exactly two
/// triangles running it opposite ways, every vertex's triangles one fan, no triangle with a
/// repeated vertex, facing outward (counter-clockwise seen from where f > isovalue). Sharp edges
/// and corners are kept where the gradients say there is one.
/// @param report  if set, filled in
/// @throw InputError if adaptivity is not in [0, 1], the isovalue is not finite, the tolerance
/// is set but not finite or below the ADF's absolute bound, the inside
/// (f < isovalue) reaches the domain's boundary or there is no iso-surface
[[nodiscard]] TriangleMesh contourAdf(const Adf& adf, const ContourOptions& options = {},
                                      ContourReport* report = nullptr);

} // namespace adf
