#pragma once

/// @file winding_number.h
/// @brief Generalised winding numbers of triangle meshes (Jacobson et al. 2013): inside/outside
/// for meshes that are open, have holes, overlap themselves or are a soup of triangles, made fast
/// by a hierarchy of triangle clusters (Barill et al. 2018).

#include <adf/core/types.h>
#include <adf/mesh/triangle_mesh.h>

#include <array>
#include <cstdint>
#include <vector>

namespace adf {

/// @brief The generalised winding number w(p) = (1/4 pi) sum over triangles of their signed solid
/// angle seen from p: 1 inside and 0 outside a closed, outward-facing surface (k inside k nested
/// layers), and a smooth value between them where the surface has holes; w >= 1/2 means inside.
/// Triangles are oriented counter-clockwise seen from outside; a flipped triangle counts
/// negatively.
///
/// at() walks a bounding volume hierarchy of the triangles (median splits, up to 8 triangles a
/// leaf): a cluster whose centre is farther from p than beta times its radius contributes its
/// second-order multipole expansion (Barill et al. 2018, section 3.2: the area-weighted normal
/// sum and its first moment about the area-weighted centroid), nearer clusters are summed exactly
/// (van Oosterom & Strackee's solid angle). The truncation error of one cluster's term is of the
/// order of (radius / distance)^2 < beta^-2 times the cluster's own solid angle over 4 pi; at the
/// default beta (kDefaultBeta) w stays within kDefaultTolerance of the exact sum
/// (tests/core/test_winding_number.cpp checks it on real meshes at random points).
class WindingNumbers {
public:
    /// Barill et al.'s default accuracy parameter.
    static constexpr double kDefaultBeta = 2.0;
    /// The largest |at(p) - exactWindingNumber(p)| the tests allow at kDefaultBeta (random points
    /// around and near the open CGAL meshes reach 0.053; the error falls about as beta^-3).
    static constexpr double kDefaultTolerance = 0.1;

    /// @brief The hierarchy of @p mesh's triangles (copied; @p mesh may go away).
    /// @param beta  accuracy: clusters are approximated only from beyond beta times their radius
    /// @throw InputError if @p beta is not finite or below 1, or a triangle names a missing point
    explicit WindingNumbers(const TriangleMesh& mesh, double beta = kDefaultBeta);

    /// @brief w(@p p), approximated as the class says (thread-safe).
    [[nodiscard]] double at(const Vec3& p) const;

    /// @brief An upper bound of |grad w| over the box @p box, per world unit: the sum over
    /// clusters of area / (2 pi d^3), d the distance from @p box to the cluster's bounding box
    /// (|grad| of the solid-angle kernel is at most 2 / r^3); infinity when @p box touches a
    /// triangle's bounding box or the bound exceeds @p cap (the walk stops early then).
    [[nodiscard]] double gradientBound(const Box& box, double cap) const;

    [[nodiscard]] double beta() const { return mBeta; }
    [[nodiscard]] std::size_t triangleCount() const { return mTriangles.size(); }

private:
    struct Node {
        Box box;                        ///< bounding box of the cluster's triangles
        Vec3 centre{0.0};               ///< area-weighted centroid: the expansion point
        double radius = 0.0;            ///< largest distance from centre to a vertex of the cluster
        double area = 0.0;              ///< sum of the triangles' areas
        Vec3 normalSum{0.0};            ///< sum of area * unit normal (first-order term)
        std::array<double, 9> moment{}; ///< sum of area * n_i (centroid - centre)_j, row-major
        std::uint32_t first = 0, count = 0; ///< leaf: its triangles in mTriangles
        std::uint32_t left = 0, right = 0;  ///< inner node: its children (count == 0)
    };

    std::uint32_t build(std::uint32_t first, std::uint32_t count, std::vector<Vec3>& centroids);
    void summarise(Node& node) const;

    double mBeta;
    std::vector<Vec3> mPoints;
    std::vector<std::array<std::uint32_t, 3>> mTriangles; ///< in the hierarchy's leaf order
    std::vector<Node> mNodes;                             ///< root first
};

/// @brief w(@p p) as the exact sum over every triangle of @p mesh: O(triangles) a point, the
/// reference WindingNumbers::at approximates.
[[nodiscard]] double exactWindingNumber(const TriangleMesh& mesh, const Vec3& p);

} // namespace adf
