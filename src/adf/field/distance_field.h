#pragma once

#include <adf/core/types.h>

#include <memory>
#include <optional>
#include <string>

namespace adf {

/// @brief A regular lattice on which a field is piecewise trilinear: node (i, j, k) sits at
/// origin + spacing * (i, j, k) in world units, and between the 8 nodes of a lattice cube the field
/// is the trilinear interpolation of their values (what OpenVDB's BoxSampler does on a grid).
struct Lattice {
    Vec3 origin{0.0};
    double spacing = 1.0;
};

/// @brief Per-thread evaluator of a DistanceField. Not thread-safe; make one per thread.
class FieldSampler {
public:
    virtual ~FieldSampler() = default;
    /// Signed distance at world point @p p (negative inside), in world units.
    virtual double distance(const Vec3& p) = 0;
    /// Value at lattice node (i, j, k); only called on fields that have a lattice().
    virtual double node(std::int64_t i, std::int64_t j, std::int64_t k) {
        (void)i, (void)j, (void)k;
        return 0.0;
    }
};

/// @brief The source the builder samples: a signed distance field over a box.
///
/// A field either has a lattice() (it is piecewise trilinear on it: the builder then checks its
/// error at every lattice node inside a cell, which bounds the error exactly) or it has none
/// (analytic fields: the builder checks a dense grid of points per cell, an estimate).
class DistanceField {
public:
    virtual ~DistanceField() = default;

    /// World box of interest: the surface and the margin around it that the ADF must cover.
    [[nodiscard]] virtual Box bounds() const = 0;
    /// A new sampler for the calling thread.
    [[nodiscard]] virtual std::unique_ptr<FieldSampler> sampler() const = 0;
    /// The lattice the field is trilinear on, if any.
    [[nodiscard]] virtual std::optional<Lattice> lattice() const { return std::nullopt; }
    /// Upper bound of |grad d|; 1 for an exact signed distance.
    [[nodiscard]] virtual double lipschitz() const { return 1.0; }
    /// World box outside which distance() is not a true distance (for example beyond a VDB's
    /// narrow band); empty box = valid everywhere.
    [[nodiscard]] virtual Box validBox() const { return {}; }
    /// Short human-readable description ("sphere r=1", "grid 'ls' from bunny.vdb").
    [[nodiscard]] virtual std::string describe() const = 0;
};

} // namespace adf
