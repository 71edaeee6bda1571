#pragma once

#include <adf/build/octree.h>
#include <adf/core/progress.h>
#include <adf/field/distance_field.h>

#include <optional>
#include <string>

namespace adf {

/// @brief Choose the ADF's cubic domain for @p field and clamp @p maxDepth to what helps.
///
/// For a field with a lattice, the cube's corners sit on lattice nodes and its side is
/// spacing * 2^D with D the smallest depth whose finest cell is one lattice spacing and whose cube
/// covers bounds(): leaf corners at the finest level then land on source samples, so the finest
/// level reproduces the source exactly. Otherwise the cube is centred on bounds() with the side of
/// its longest edge.
/// A field that knows its domain() (an importer decided it when it extended the field over it) gets
/// that cube, and only @p maxDepth is clamped.
/// @throw InputError if the bounds are empty or not finite
[[nodiscard]] Frame chooseFrame(const DistanceField& field, int& maxDepth);

/// @brief The same rule from a box and an optional lattice, for importers that decide the domain
/// before the field exists. @p what names the field in messages.
[[nodiscard]] Frame chooseFrame(const Box& bounds, const std::optional<Lattice>& lattice,
                                int& maxDepth, const std::string& what);

/// @brief Build an ADF octree top-down (paper sections 2 and 4.2).
///
/// Starting from the root cube, a cell is subdivided while its trilinear reconstruction from its
/// 8 corner samples misses the field by more than the policy allows:
/// - complete: |error| <= maxError everywhere in the cell;
/// - superficial: a cell that may meet the iso-surface (|d(centre) - iso| <= L * half diagonal)
///   is held to maxError; any other cell is kept as a leaf only if its error is below
///   max(maxError, relative * min |d - iso|) over its check points (the paper's 10% rule, taken
///   over all the cell's check points, a superset of its children's corners), or below
///   relative * |d - iso| at each check point (the same rule point by point). Either gives
///   |error(p)| <= max(maxError, relative * |d(p) - iso|) at every point p of the cell: d - iso
///   keeps its sign in the cell, and error and d are trilinear between check points.
///
/// The error is checked, for fields with a lattice, at the lattice nodes that define the field in
/// the cell (FieldSampler::forEachDefiningNode: every node, or the corners of larger boxes on
/// which the field is trilinear): both the source and the reconstruction are trilinear between
/// them, so the bound then holds at every point, exactly. Cells that will be split are usually
/// rejected after 125 of those samples. A field with a domain() gets that cube as the root. For
/// other fields it is checked at samplesPerAxis^3 points per cell and a cell is accepted below
/// sampleSafety * bound, which the returned ErrorBound reports as an estimate. Cells at maxDepth
/// that still miss the policy are kept; their measured error raises ErrorBound::absolute so that
/// the bound reported is the one that holds.
///
/// With crackFree (the default), the paper's C0 cracks are removed as the tree grows: the descent
/// goes level by level, so when a cell splits every larger leaf is known, and each sample of its
/// block that lies on a face or an edge of a larger leaf (a T-junction) takes that leaf's
/// interpolation. The reconstruction is then continuous across every face (up to float
/// rounding), and every cell is tested with the corners it keeps, so the bound reported holds for
/// the constrained reconstruction. Invariant: every leaf passes the policy with its constrained
/// corners. A leaf at max depth that cannot (it cannot split) has the larger leaves it hangs on
/// split instead, in rounds that test again what changed, until none is left.
///
/// Runs in parallel (TBB). @p progress is called after each level.
/// @throw InputError on out-of-range options (the message names the option) or a bad field
[[nodiscard]] Octree buildOctree(const DistanceField& field, const BuildOptions& options,
                                 const ProgressFn& progress = {});

/// @brief Check @p options, filling defaults that depend on @p frame (maxError = 0).
/// @throw InputError naming the first bad option
void validateOptions(BuildOptions& options, const Frame& frame);

} // namespace adf
