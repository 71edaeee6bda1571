#pragma once

#include <adf/core/types.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

namespace adf {

/// @brief A regular lattice on which a field is piecewise trilinear: node (i, j, k) sits at
/// origin + spacing * (i, j, k) in world units, and between the 8 nodes of a lattice cube the field
/// is the trilinear interpolation of their values (what OpenVDB's BoxSampler does on a grid).
struct Lattice {
    Vec3 origin{0.0};
    double spacing = 1.0;
};

/// @brief A lattice node and the field's value there, as handed to a NodeVisitor.
struct NodeValue {
    std::int64_t i, j, k; ///< lattice indices
    double value;         ///< the field at the node, world units
};

/// @brief A non-owning reference to a callable `bool(const NodeValue&)` (return false to stop):
/// what FieldSampler::forEachDefiningNode calls, without std::function's allocation.
class NodeVisitor {
public:
    template <typename F,
              typename = std::enable_if_t<!std::is_same_v<std::decay_t<F>, NodeVisitor>>>
    NodeVisitor(F& f) // NOLINT(google-explicit-constructor): a visitor is made from a lambda
        : mObject(&f), mCall([](void* o, const NodeValue& n) { return (*static_cast<F*>(o))(n); }) {
    }
    bool operator()(const NodeValue& n) const { return mCall(mObject, n); }

private:
    void* mObject;
    bool (*mCall)(void*, const NodeValue&);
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
    /// @brief Visit nodes that define the field inside the lattice cube [i0, i0 + n] x
    /// [j0, j0 + n] x [k0, k0 + n] (n lattice spacings a side, a power of two, i0, j0, k0
    /// multiples of n), stopping as soon as @p visit returns false.
    ///
    /// The contract that makes the builder's check exact: the cube is the union of boxes whose 8
    /// corners are all visited and on each of which the field is trilinear. A node may be visited
    /// more than once. The default visits every node of the cube (the field is trilinear on every
    /// lattice cube); a field that is trilinear on coarser boxes over most of its domain (a far
    /// field on a coarse lattice) visits only their corners there, so a check costs what defines
    /// the field, not the cube's volume.
    /// @return false if @p visit stopped the walk
    virtual bool forEachDefiningNode(std::int64_t i0, std::int64_t j0, std::int64_t k0,
                                     std::int64_t n, NodeVisitor visit) {
        for (std::int64_t k = k0; k <= k0 + n; ++k)
            for (std::int64_t j = j0; j <= j0 + n; ++j)
                for (std::int64_t i = i0; i <= i0 + n; ++i)
                    if (!visit(NodeValue{i, j, k, node(i, j, k)})) return false;
        return true;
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
    /// The ADF domain cube the field was prepared for (an importer that extended a band over it
    /// decides it once, with chooseFrame); the builder then uses it as is. None: the builder
    /// chooses the cube from bounds() and lattice().
    [[nodiscard]] virtual std::optional<Frame> domain() const { return std::nullopt; }
    /// Upper bound of |grad d|; 1 for an exact signed distance.
    [[nodiscard]] virtual double lipschitz() const { return 1.0; }
    /// World box outside which distance() is not a true distance (for example beyond a VDB's
    /// narrow band); empty box = valid everywhere.
    [[nodiscard]] virtual Box validBox() const { return {}; }
    /// Short human-readable description ("sphere r=1", "grid 'ls' from bunny.vdb").
    [[nodiscard]] virtual std::string describe() const = 0;
};

} // namespace adf
