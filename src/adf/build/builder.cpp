// Top-down ADF construction (Bastos & Celes 2008, sections 2 and 4.2; Frisken et al. 2000).
//
// The octree grows level by level from the root cube. Every cell of the frontier is tested in
// parallel: its trilinear reconstruction from its 8 corner samples is compared with the field at
// check points inside it. A cell that passes becomes a leaf; one that fails is split and the 27
// samples its 8 children share are taken once (they become the cell's 3x3x3 voxel block).
//
// Why the bound is exact for lattice fields: the source is trilinear inside every lattice cube,
// and so is the reconstruction (a cell whose corners lie on nodes restricted to one lattice cube
// is trilinear there). Their difference is trilinear in each lattice cube, and a trilinear
// function reaches its extremes at the cube's corners, so checking every node in the cell bounds
// the error at every point of it. The same argument bounds min |d - iso| from below by its value
// at the nodes when d - iso keeps its sign, which makes the relative rule exact too.
//
// The argument needs only boxes on which the source is trilinear, not single lattice cubes: a
// field that is trilinear on a whole coarse box (a far field on a coarse lattice) is checked at
// that box's 8 corners. FieldSampler::forEachDefiningNode hands the builder such a set of nodes
// for a cell (every node, by default), so a check costs what defines the field in the cell, not
// the cell's volume in lattice cubes.

#include <adf/build/builder.h>

#include <adf/build/junctions.h>
#include <adf/build/quantize.h>
#include <adf/pack/perfect_hash.h>

#include <adf/core/error.h>
#include <adf/core/memory.h>
#include <adf/detail/trilinear.h>

#include <adf/gpu/layout.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <sstream>
#include <unordered_map>

namespace adf {

namespace {

bool isFinite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string num(double v) {
    std::ostringstream os;
    os.precision(6);
    os << v;
    return os.str();
}

/// What the subdivision loop needs to know about the field's lattice, in the frame's terms.
struct LatticeInfo {
    bool present = false;
    int depth = 0;            ///< level at which a cell is one lattice spacing
    std::int64_t origin[3]{}; ///< node index of the root cube's min corner
};

/// Everything one cell test reads, shared by all threads.
struct Context {
    const Frame* frame;
    const BuildOptions* options;
    LatticeInfo lattice;
    double absThreshold; ///< accept below this absolute error
    double relThreshold; ///< relative factor accepted (superficial)
    double safety;       ///< 1 for lattice fields, options.sampleSafety otherwise
    double lipschitz;    ///< bound of |grad d|, for the surface test
};

/// Result of testing one cell.
struct Verdict {
    bool pass = false;
    bool surface = false;
    double error = 0.0;        ///< largest error seen (the full maximum when measured to the end)
    double nearest = INFINITY; ///< smallest |d - iso| seen (the full minimum, likewise)
};

/// The largest float <= @p x (a float rounds to nearest, which may be above).
float floatBelow(double x) {
    const float f = float(x);
    return double(f) > x ? std::nextafter(f, -INFINITY) : f;
}

/// The texel (27 per block, blocks in order) that holds corner @p k (dx | dy << 1 | dz << 2) of
/// @p cell, a cell below the root.
std::size_t cornerTexel(const OctreeCell& cell, int k) {
    const int o = cell.coord.octant();
    return std::size_t(cell.block) * 27 +
           std::size_t(blockIndex((o & 1) + (k & 1), ((o >> 1) & 1) + ((k >> 1) & 1),
                                  ((o >> 2) & 1) + ((k >> 2) & 1)));
}

/// Test a cell against the policy. With @p measureAll the scan does not stop at the first failure,
/// so error is the cell's true maximum over its check points (used for capped leaves).
Verdict testCell(const Context& ctx, FieldSampler& sampler, const CellCoord& coord,
                 const double c[8], bool measureAll) {
    const Frame& frame = *ctx.frame;
    const BuildOptions& opt = *ctx.options;
    const double h = frame.cellSize(coord.level);
    const Vec3 cellMin = frame.origin + Vec3(coord.x, coord.y, coord.z) * h;
    const bool superficial = opt.mode == Mode::Superficial;

    Verdict v;
    if (superficial) {
        const double dc = sampler.distance(cellMin + Vec3(0.5 * h));
        v.surface =
            std::abs(dc - opt.isovalue) <= ctx.lipschitz * 0.5 * std::sqrt(3.0) * h * 1.0001;
    }
    const bool relativeApplies = superficial && !v.surface;
    double minAbs = INFINITY;
    bool failed = false;              // the cell misses max(absolute, relative * min |d - iso|)
    bool pointwise = relativeApplies; // every node so far within relative * its own |d - iso|

    auto check = [&](double f, const Vec3& frac) {
        const double e = std::abs(detail::trilinear(c, frac) - f);
        const double far = std::abs(f - opt.isovalue);
        minAbs = std::min(minAbs, far);
        v.error = std::max(v.error, e);
        const double allowed = relativeApplies
                                   ? std::max(ctx.absThreshold, ctx.relThreshold * minAbs)
                                   : ctx.absThreshold;
        if (!(e <= allowed)) failed = true;                    // NaN fails too
        if (!(e <= ctx.relThreshold * far)) pointwise = false; // and here
        return !(failed && !pointwise) || measureAll;          // keep scanning?
    };

    if (ctx.lattice.present) {
        const std::int64_t s = std::int64_t(1) << (ctx.lattice.depth - coord.level);
        const std::int64_t i0 = ctx.lattice.origin[0] + std::int64_t(coord.x) * s;
        const std::int64_t j0 = ctx.lattice.origin[1] + std::int64_t(coord.y) * s;
        const std::int64_t k0 = ctx.lattice.origin[2] + std::int64_t(coord.z) * s;
        const double inv = 1.0 / double(s);
        auto checkNode = [&](const NodeValue& n) {
            return check(n.value, Vec3(double(n.i - i0) * inv, double(n.j - j0) * inv,
                                       double(n.k - k0) * inv));
        };
        // A few nodes first (every half, then every quarter of the cell) so that a cell that will
        // be split costs at most 125 samples, most often fewer than 27, not a full pass. They are
        // a subset of the nodes checked below, so this shortcut only stops early; it never
        // accepts anything (and a node that fails with the running relative allowance fails with
        // any later one, which only shrinks).
        if (s >= 8) {
            for (const std::int64_t st : {s / 2, s / 4})
                for (std::int64_t k = 0; k <= s; k += st)
                    for (std::int64_t j = 0; j <= s; j += st)
                        for (std::int64_t i = 0; i <= s; i += st) {
                            if (st == s / 4 && i % (s / 2) == 0 && j % (s / 2) == 0 &&
                                k % (s / 2) == 0)
                                continue; // checked in the first round
                            if (!checkNode(NodeValue{i0 + i, j0 + j, k0 + k,
                                                     sampler.node(i0 + i, j0 + j, k0 + k)}))
                                goto done;
                        }
        }
        // Then the nodes that define the field in the cell (FieldSampler::forEachDefiningNode):
        // the cell is a union of boxes with visited corners on which the field is trilinear, and
        // the reconstruction is trilinear on the whole cell, so their difference is trilinear on
        // each box and its extremes are at visited nodes (see the top of this file).
        sampler.forEachDefiningNode(i0, j0, k0, s, checkNode);
    } else {
        const int n = opt.samplesPerAxis;
        const int half = (n - 1) / 2;
        const double inv = 1.0 / double(n - 1);
        for (int pass = 0; pass < 2; ++pass) {
            const int st = pass == 0 ? half : 1;
            for (int k = 0; k < n; k += st)
                for (int j = 0; j < n; j += st)
                    for (int i = 0; i < n; i += st) {
                        const Vec3 frac(i * inv, j * inv, k * inv);
                        if (!check(sampler.distance(cellMin + frac * h), frac)) goto done;
                    }
        }
    }
done:
    // The relative allowance shrinks as the scan finds smaller |d - iso|: re-check the maximum.
    if (!failed && relativeApplies &&
        !(v.error <= std::max(ctx.absThreshold, ctx.relThreshold * minAbs)))
        failed = true;
    v.pass = !failed || pointwise;
    v.nearest = minAbs;
    return v;
}

/// Sample the 27 points of a cell that is being split; its own 8 corners are copied so parent and
/// children agree exactly on shared voxels.
void sampleBlock(const Context& ctx, FieldSampler& sampler, const CellCoord& coord,
                 const double c[8], Block& block) {
    const Frame& frame = *ctx.frame;
    const double h = frame.cellSize(coord.level);
    const Vec3 cellMin = frame.origin + Vec3(coord.x, coord.y, coord.z) * h;
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) {
                float& out = block[std::size_t(blockIndex(i, j, k))];
                if (i != 1 && j != 1 && k != 1) {
                    out = float(c[(i / 2) | ((j / 2) << 1) | ((k / 2) << 2)]);
                } else if (ctx.lattice.present) {
                    const std::int64_t half = std::int64_t(1)
                                              << (ctx.lattice.depth - coord.level - 1);
                    out = float(sampler.node(ctx.lattice.origin[0] + (2 * coord.x + i) * half,
                                             ctx.lattice.origin[1] + (2 * coord.y + j) * half,
                                             ctx.lattice.origin[2] + (2 * coord.z + k) * half));
                } else {
                    out = float(sampler.distance(cellMin + Vec3(i, j, k) * (0.5 * h)));
                }
            }
}

/// Peak bytes a cell costs from subdivision to the packed ADF: the pointer cell (32 B) and an
/// eighth of a voxel block (13.5 B), the packed cell table (16.5 B), voxel and normal texels
/// (27 B), and the normal estimation's per-texel positions, vertices and normals (about 90 B),
/// rounded up for the vectors' growth.
constexpr double kPeakBytesPerCell = 256.0;

/// Refuse to grow the tree past what memory holds, before allocating it: the next level's cells
/// are known once the current level's verdicts are (@p splits: the cells that will split).
void guardMemory(const Octree& tree, std::uint64_t splits, int level, double budget) {
    if (budget <= 0.0) return; // unknown: no guard
    const double cells = double(tree.cells.size()) + 8.0 * double(splits);
    const double bytes = cells * kPeakBytesPerCell;
    if (bytes <= budget && cells < double(std::numeric_limits<std::int32_t>::max())) return;
    std::ostringstream s;
    s << "buildOctree: level " << level + 1 << " would bring the tree to " << std::uint64_t(cells)
      << " cells, about " << formatBytes(bytes) << " to build and pack, but " << formatBytes(budget)
      << " of memory is available"
      << (cells >= double(std::numeric_limits<std::int32_t>::max())
              ? " (and cells are indexed by 32-bit integers)"
              : "")
      << "; raise the max error or lower the max depth";
    throw InputError(s.str());
}

using Samplers = tbb::enumerable_thread_specific<std::unique_ptr<FieldSampler>>;

/// The cell that covers level-@p level cell (@p x, @p y, @p z) of the tree as it is: that cell, or
/// the leaf above it.
std::int32_t coveringCell(const Octree& tree, std::uint32_t x, std::uint32_t y, std::uint32_t z,
                          int level) {
    std::int32_t index = 0;
    for (int l = 0; l < level && !tree.cells[std::size_t(index)].isLeaf(); ++l) {
        const int shift = level - l - 1;
        index = tree.cells[std::size_t(index)].firstChild +
                int(((x >> shift) & 1u) | (((y >> shift) & 1u) << 1) | (((z >> shift) & 1u) << 2));
    }
    return index;
}

/// Constrain the T-junctions of the block of @p cell, a cell that splits, in @p block (its 27
/// samples of the field). The descent decides the tree level by level, so when a cell at level l
/// splits, every leaf of level l or coarser is known, and those are the only leaves a sample of
/// its block can hang on (a vertex of the level-l grid is never inside a face of a finer cell).
/// A sample on the cell's boundary that lies inside a face or an edge of the coarsest leaf
/// around it takes that leaf's trilinear interpolation of its own (constrained) corners: the rule
/// of junctions.h, so every block holding the sample gives it the same value and the
/// reconstruction is continuous across every face. Ties between leaves of one level are broken by
/// index; they share the face or edge the sample lies on and interpolate the same corners there.
void constrainBlock(const Octree& tree, const std::vector<Block>& fitted, const OctreeCell& cell,
                    Block& block) {
    const int level = cell.coord.level;
    const std::uint32_t side = 1u << level;
    // The 26 neighbours at this level (-1: outside the domain), and whether each is a leaf.
    std::int32_t around[27];
    for (int n = 0; n < 27; ++n) {
        const int d[3] = {n % 3 - 1, (n / 3) % 3 - 1, n / 9 - 1};
        const std::int64_t x = std::int64_t(cell.coord.x) + d[0],
                           y = std::int64_t(cell.coord.y) + d[1],
                           z = std::int64_t(cell.coord.z) + d[2];
        around[n] = -1;
        if (n == 13 || x < 0 || y < 0 || z < 0 || x >= side || y >= side || z >= side) continue;
        const std::int32_t c =
            coveringCell(tree, std::uint32_t(x), std::uint32_t(y), std::uint32_t(z), level);
        const OctreeCell& covering = tree.cells[std::size_t(c)];
        if (covering.coord.level < level || (covering.flags & ADF_CELL_LEAF)) around[n] = c;
    }
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) {
                const int p[3] = {i, j, k};
                int ones = 0;
                for (int a = 0; a < 3; ++a) ones += p[a] == 1;
                if (ones == 0 || ones == 3) continue; // the cell's corners and centre
                // The neighbours that touch the sample: along each axis, the cell's own column
                // and, where the sample is on a side, the one beyond it.
                std::int32_t best = -1;
                for (int n = 0; n < 27; ++n) {
                    if (around[n] < 0) continue;
                    const int d[3] = {n % 3 - 1, (n / 3) % 3 - 1, n / 9 - 1};
                    bool touches = true;
                    for (int a = 0; a < 3; ++a)
                        touches = touches && (d[a] == 0 || d[a] == p[a] - 1);
                    if (!touches) continue;
                    const OctreeCell& c = tree.cells[std::size_t(around[n])];
                    if (best < 0 || c.coord.level < tree.cells[std::size_t(best)].coord.level ||
                        (c.coord.level == tree.cells[std::size_t(best)].coord.level &&
                         around[n] < best))
                        best = around[n];
                }
                if (best < 0) continue;
                const OctreeCell& leaf = tree.cells[std::size_t(best)];
                // The sample's position in units of the child level, and its fraction in the leaf.
                const int shift = level + 1 - leaf.coord.level;
                const std::uint32_t leafSide = 1u << shift;
                const std::uint32_t q[3] = {2 * cell.coord.x + std::uint32_t(i),
                                            2 * cell.coord.y + std::uint32_t(j),
                                            2 * cell.coord.z + std::uint32_t(k)};
                const std::uint32_t lo[3] = {leaf.coord.x << shift, leaf.coord.y << shift,
                                             leaf.coord.z << shift};
                if (q[0] % leafSide == 0 && q[1] % leafSide == 0 && q[2] % leafSide == 0)
                    continue; // a corner of the leaf: no T-junction
                double c[8];
                cellCorners(fitted, leaf, c);
                const Vec3 f(double(q[0] - lo[0]) / leafSide, double(q[1] - lo[1]) / leafSide,
                             double(q[2] - lo[2]) / leafSide);
                block[std::size_t(blockIndex(i, j, k))] = float(detail::trilinear(c, f));
            }
}

/// The subdivision loop, shared by the first descent and the crack-free rounds.
struct Growth {
    Octree& tree;
    const Context& ctx;
    Samplers& samplers;
    double memoryBudget;      ///< what this process may still allocate (0: unknown)
    double cappedError = 0.0; ///< largest error of a leaf at max depth that missed the policy
    std::uint64_t capped = 0; ///< such leaves
    /// Crack-free descent: the blocks as the cells below them were tested, T-junctions
    /// constrained (constrainBlock); empty otherwise.
    std::vector<Block> fitted;
    /// Crack-free descent: leaves at max depth that pass with their samples but not with their
    /// constrained corners; conform() splits the leaves they hang on.
    std::vector<std::int32_t> blocked;
    /// Leaves split so that every leaf keeps the bound with its decoded corners (quantizeVoxels).
    std::uint64_t splitForCodes = 0;

    /// The blocks the cells' corners are read from.
    [[nodiscard]] const std::vector<Block>& corners() const {
        return fitted.empty() ? tree.blocks : fitted;
    }

    /// Test the cells of @p frontier (split them untested if @p split) and grow the tree below
    /// those that fail, a generation at a time, until every new cell is a leaf. With @p constrain
    /// (the crack-free descent, which must grow level by level from the root), the blocks of the
    /// cells that split are constrained as they are made.
    void grow(std::vector<std::int32_t> frontier, bool split, bool constrain,
              const ProgressFn& progress) {
        const BuildOptions& opt = *ctx.options;
        while (!frontier.empty()) {
            const std::size_t count = frontier.size();
            int level = 0;
            for (const std::int32_t i : frontier)
                level = std::max(level, tree.cells[std::size_t(i)].coord.level);
            std::vector<Verdict> verdicts(count);
            std::vector<Block> newBlocks(count);
            std::vector<char> isBlocked(constrain ? count : 0, 0);
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 64), [&](const auto& r) {
                auto& s = *samplers.local();
                for (std::size_t n = r.begin(); n != r.end(); ++n) {
                    const OctreeCell& cell = tree.cells[std::size_t(frontier[n])];
                    const bool atCap = cell.coord.level >= opt.maxDepth;
                    double c[8];
                    cellCorners(corners(), cell, c);
                    if (split)
                        verdicts[n].surface = (cell.flags & ADF_CELL_SURFACE) != 0;
                    else
                        verdicts[n] = testCell(ctx, s, cell.coord, c, atCap);
                    double own[8]; // the field's samples at the corners
                    if (fitted.empty())
                        std::copy(c, c + 8, own);
                    else
                        cellCorners(tree.blocks, cell, own);
                    if (constrain && atCap && !verdicts[n].pass && !std::equal(c, c + 8, own)) {
                        // Constrained corners made a leaf that cannot split miss the policy:
                        // keep the verdict of its own samples, and let conform() split the
                        // leaves its corners hang on.
                        const Verdict plain = testCell(ctx, s, cell.coord, own, true);
                        if (plain.pass || plain.error < verdicts[n].error) {
                            verdicts[n] = plain;
                            isBlocked[n] = 1;
                        }
                    }
                    if (!verdicts[n].pass && !atCap)
                        sampleBlock(ctx, s, cell.coord, own, newBlocks[n]);
                }
            });
            std::uint64_t splits = 0;
            for (std::size_t n = 0; n < count; ++n)
                splits += !verdicts[n].pass &&
                          tree.cells[std::size_t(frontier[n])].coord.level < opt.maxDepth;
            guardMemory(tree, splits, level, memoryBudget);
            for (std::size_t n = 0; n < count; ++n) {
                OctreeCell& cell = tree.cells[std::size_t(frontier[n])];
                const Verdict& v = verdicts[n];
                cell.flags = std::uint8_t(v.surface ? ADF_CELL_SURFACE : 0u);
                if (v.pass || cell.coord.level >= opt.maxDepth) {
                    cell.flags |= ADF_CELL_LEAF;
                    cell.error = float(v.error);
                    cell.nearest = floatBelow(v.nearest);
                    if (!v.pass) {
                        cell.flags |= ADF_CELL_CAPPED;
                        // Sampled errors are trusted to the same safety margin as accepted ones.
                        cappedError = std::max(cappedError, v.error / ctx.safety);
                        ++capped;
                    }
                    if (constrain && isBlocked[n]) blocked.push_back(frontier[n]);
                }
            }
            // The children are tested with the corners their parent was tested with, and, in
            // the descent, with the T-junctions of its block constrained.
            std::vector<Block> newFitted;
            if (!fitted.empty()) {
                newFitted.resize(count);
                tbb::parallel_for(std::size_t(0), count, [&](std::size_t n) {
                    const OctreeCell& cell = tree.cells[std::size_t(frontier[n])];
                    if (cell.flags & ADF_CELL_LEAF) return;
                    double c[8];
                    cellCorners(fitted, cell, c);
                    newFitted[n] = newBlocks[n];
                    for (int k = 0; k < 8; ++k)
                        newFitted[n][std::size_t(blockIndex(2 * (k & 1), 2 * ((k >> 1) & 1),
                                                            2 * ((k >> 2) & 1)))] = float(c[k]);
                    if (constrain) constrainBlock(tree, fitted, cell, newFitted[n]);
                });
            }
            std::vector<std::int32_t> next;
            for (std::size_t n = 0; n < count; ++n) {
                OctreeCell& cell = tree.cells[std::size_t(frontier[n])];
                if (cell.flags & ADF_CELL_LEAF) continue;
                const auto block = std::int32_t(tree.blocks.size());
                tree.blocks.push_back(newBlocks[n]);
                if (!fitted.empty()) fitted.push_back(newFitted[n]);
                cell.firstChild = std::int32_t(tree.cells.size());
                const CellCoord coord = cell.coord; // the push_backs below may move `cell`
                for (int o = 0; o < 8; ++o) {
                    OctreeCell child;
                    child.coord = coord.child(o);
                    child.block = block;
                    next.push_back(std::int32_t(tree.cells.size()));
                    tree.cells.push_back(child);
                    tree.depth = std::max(tree.depth, child.coord.level);
                }
            }
            frontier.swap(next);
            split = false;
            if (progress) progress("subdivide", double(level + 1) / double(opt.maxDepth + 1));
        }
    }
};

/// Put the cells back in breadth-first order (cells[0] the root, children after their parents
/// level by level), which cells split after the first descent break.
void orderLevelByLevel(Octree& tree) {
    std::vector<OctreeCell> out;
    out.reserve(tree.cells.size());
    out.push_back(tree.cells[0]);
    for (std::size_t i = 0; i < out.size(); ++i) {
        if (out[i].isLeaf()) continue;
        const std::int32_t first = out[i].firstChild;
        out[i].firstChild = std::int32_t(out.size());
        for (int o = 0; o < 8; ++o) out.push_back(tree.cells[std::size_t(first + o)]);
    }
    tree.cells.swap(out);
}

/// Crack-free reconstruction, the repair after the constrained descent. The descent gives every
/// T-junction its coarser leaf's interpolation as the blocks are made (constrainBlock), so each
/// cell is tested once, with the corners it keeps. What it cannot fix is a leaf at max depth that
/// a constraint makes miss the policy (Growth::blocked): only splitting the leaf it hangs on
/// helps there. conform() does that and keeps the invariant: every leaf has passed with the
/// corners it has now (or, capped at max depth, is no worse than with its own samples).
///
/// Each round gives every T-junction the trilinear interpolation of the coarsest leaf it lies on,
/// coarsest leaves first (junctions.h), from the field's samples in tree.blocks. A leaf whose
/// corners differ from those it was tested with (Growth::fitted) is tested again, exactly as in
/// the descent; where it now misses the policy, the larger leaves it hangs on are split (their
/// children are tested as usual) and the round starts again. Every round splits leaves above
/// max depth, so the rounds end; at worst the neighbourhood is refined to the constrained leaf's
/// level, where it has no T-junction left.
void conform(Growth& g, const ProgressFn& progress) {
    Octree& tree = g.tree;
    const BuildOptions& opt = *g.ctx.options;
    std::vector<char> forced(tree.cells.size(), 0);
    for (const std::int32_t b : g.blocked) forced[std::size_t(b)] = 1;
    for (;;) {
        const Junctions j = findJunctions(tree);
        std::vector<double> value(j.vertices.size());
        for (std::size_t t = 27; t < j.texelVertex.size(); ++t) // block 0: the root's own
            value[j.texelVertex[t]] = double(tree.blocks[t / 27][t % 27]);
        resolveHanging(tree, j, value, [](const double c[8], const Vec3& f) {
            return double(float(detail::trilinear(c, f))); // what the texture will hold
        });
        std::vector<std::int32_t> host(j.vertices.size(), -1);
        for (const auto& group : j.byLevel)
            for (const auto& h : group) host[h.vertex] = h.leaf;

        // Leaves whose corners changed since they were tested, and the blocked ones.
        struct Changed {
            std::int32_t cell = -1;
            std::array<std::uint32_t, 8> vertex{}; ///< the vertices of its corners
            double delta = 0.0;                    ///< the largest change of a corner
            bool moved = false;
        };
        std::vector<Changed> all(tree.cells.size());
        tbb::parallel_for(std::size_t(1), tree.cells.size(), [&](std::size_t i) {
            const OctreeCell& cell = tree.cells[i];
            if (!cell.isLeaf()) return;
            Changed& c = all[i];
            c.cell = std::int32_t(i);
            c.moved = forced[i] != 0;
            for (int k = 0; k < 8; ++k) {
                const std::size_t t = cornerTexel(cell, k);
                c.vertex[std::size_t(k)] = j.texelVertex[t];
                const double delta =
                    std::abs(value[j.texelVertex[t]] - double(g.fitted[t / 27][t % 27]));
                c.moved = c.moved || delta != 0.0;
                c.delta = std::max(c.delta, delta);
            }
        });
        std::vector<Changed> changed;
        for (const Changed& c : all)
            if (c.moved) changed.push_back(c);
        std::vector<Verdict> verdicts(changed.size());
        std::vector<char> fails(changed.size(), 0);
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, changed.size(), 64), [&](const auto& r) {
                auto& s = *g.samplers.local();
                for (std::size_t n = r.begin(); n != r.end(); ++n) {
                    const OctreeCell& cell = tree.cells[std::size_t(changed[n].cell)];
                    const bool atCap = cell.coord.level >= opt.maxDepth;
                    double c[8];
                    for (int k = 0; k < 8; ++k) c[k] = value[changed[n].vertex[std::size_t(k)]];
                    // The new reconstruction differs from the one tested by the trilinear
                    // interpolation of the corners' changes, so by at most the largest change:
                    // a leaf whose measured error (its maximum over the nodes that define the
                    // field, so everywhere for a lattice field) plus that change is within the
                    // absolute allowance passes without a scan. The float error is rounded up.
                    const double worst = double(cell.error) * (1.0 + 1e-6) + changed[n].delta;
                    if (!(cell.flags & ADF_CELL_CAPPED) && !forced[std::size_t(changed[n].cell)] &&
                        worst <= g.ctx.absThreshold) {
                        verdicts[n] = Verdict{true, (cell.flags & ADF_CELL_SURFACE) != 0, worst,
                                              double(cell.nearest)};
                        continue;
                    }
                    verdicts[n] = testCell(g.ctx, s, cell.coord, c, atCap);
                    if (verdicts[n].pass) continue;
                    if (!atCap) {
                        fails[n] = 1;
                        continue;
                    }
                    // A leaf at max depth cannot be split: it fails only if constraining made it
                    // worse than its own samples.
                    double own[8];
                    cellCorners(tree.blocks, cell, own);
                    fails[n] = verdicts[n].error > testCell(g.ctx, s, cell.coord, own, true).error;
                }
            });
        std::vector<std::int32_t> split;
        for (std::size_t n = 0; n < changed.size(); ++n) {
            if (!fails[n]) continue;
            for (int k = 0; k < 8; ++k) {
                const std::uint32_t v = changed[n].vertex[std::size_t(k)];
                if (host[v] >= 0) split.push_back(host[v]);
            }
        }
        // Every leaf tested now holds these corners.
        tbb::parallel_for(std::size_t(1), tree.blocks.size(), [&](std::size_t b) {
            for (std::size_t s = 0; s < 27; ++s)
                g.fitted[b][s] = float(value[j.texelVertex[b * 27 + s]]);
        });
        for (std::size_t n = 0; n < changed.size(); ++n) {
            OctreeCell& cell = tree.cells[std::size_t(changed[n].cell)];
            cell.error = float(verdicts[n].error);
            cell.nearest = floatBelow(verdicts[n].nearest);
            if (cell.flags & ADF_CELL_CAPPED)
                g.cappedError = std::max(g.cappedError, verdicts[n].error / g.ctx.safety);
        }
        if (split.empty()) { // every leaf passes with its corners: they are the ADF's
            tree.blocks.swap(g.fitted);
            g.fitted.clear();
            if (progress) progress("crack-free", 1.0);
            return;
        }
        std::sort(split.begin(), split.end());
        split.erase(std::unique(split.begin(), split.end()), split.end());
        g.grow(split, true, false, {});
        orderLevelByLevel(tree);
        forced.assign(tree.cells.size(), 0);
    }
}

/// The share of the bound the descent leaves unused when voxels may be stored as codes, so that a
/// leaf has room for the rounding of its corners (quantizeVoxels): about the change of a corner
/// rounded to 16 bits in a leaf some tens of bound sizes wide. Floats need none.
double quantizationMargin(int voxelBits) {
    return voxelBits == int(ADF_VOXEL_BITS_FLOAT) ? 0.0 : 0x1p-10;
}

/// The voxels as codes of @p bits bits, checked: what every leaf's error is with its decoded
/// corners, and which leaves miss the policy with them.
struct DecodedCheck {
    QuantizedBlocks codes;
    std::vector<double> error;         ///< per cell: a leaf's error with its decoded corners
    std::vector<std::int32_t> failing; ///< the leaves that miss the policy with them
    bool cappedWorse = false; ///< a capped leaf would claim more than the floats (unfixable)
};

/// Quantise @p g's tree to @p bits bits and test every leaf with its decoded corners.
///
/// Why the bound still holds for what is stored: a leaf's decoded reconstruction differs from the
/// one it was accepted with by the trilinear interpolation of its corners' changes, so by at most
/// the largest change delta at every point (trilinear weights are >= 0 and sum to 1). Every error
/// at a check point therefore grows by at most delta, and the leaf passes without a scan when:
/// - its measured error (its maximum over the nodes that define the field, so everywhere for a
///   lattice field) plus delta is within the absolute allowance, as in conform(); or
/// - the relative rule applies to it (superficial, not a surface cell) and either its error plus
///   delta is within relative * its smallest |d - iso| (the min rule, which the test accepts), or
///   delta is within the relative allowance's margin (quantizationMargin) times that smallest
///   |d - iso|. The descent accepted the leaf against the allowances less that margin, by the
///   min rule (error <= (1 - m) max(A, R min|d - iso|)) or point by point (error_i <= (1 - m) R
///   |d_i - iso|); adding delta <= m R min|d - iso| keeps each within the full allowance.
/// Every other leaf is tested again with its decoded corners, exactly as it was first tested. The
/// float error is rounded up and the smallest |d - iso| down (OctreeCell::nearest). A capped
/// leaf cannot be split: its measured error plus its change must stay within the bound the floats
/// would claim (@p claimed), so codes never loosen the bound.
DecodedCheck checkDecoded(Growth& g, const Junctions& junctions, int bits, double claimed) {
    const Octree& tree = g.tree;
    const BuildOptions& opt = *g.ctx.options;
    DecodedCheck out{quantizeBlocks(tree, junctions, bits), {}, {}, false};
    const QuantizedBlocks& q = out.codes;
    // Leaves are checked against the whole bound, not the descent's (quantizationMargin).
    Context full = g.ctx;
    full.absThreshold = opt.maxError * full.safety;
    full.relThreshold = opt.relative * full.safety;
    const double margin = quantizationMargin(opt.voxelBits);
    // Whether a leaf passes with corners moved by at most delta, without a scan (see above).
    auto passesUnscanned = [&](const OctreeCell& cell, double delta) {
        const double worst = double(cell.error) * (1.0 + 1e-6) + delta;
        if (worst <= full.absThreshold) return true;
        if (opt.mode != Mode::Superficial || (cell.flags & ADF_CELL_SURFACE)) return false;
        const double nearest = double(cell.nearest);
        return worst <= full.relThreshold * nearest ||
               delta * (1.0 + 1e-6) <= margin * full.relThreshold * nearest;
    };
    out.error.assign(tree.cells.size(), 0.0);
    std::vector<char> fails(tree.cells.size(), 0);
    std::atomic<bool> cappedWorse{false};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tree.cells.size(), 64),
                      [&](const auto& r) {
                          auto& s = *g.samplers.local();
                          for (std::size_t n = r.begin(); n != r.end(); ++n) {
                              const OctreeCell& cell = tree.cells[n];
                              if (!cell.isLeaf()) continue;
                              double c[8], own[8];
                              cellCorners(q.blocks, cell, c);
                              cellCorners(tree.blocks, cell, own);
                              double delta = 0.0;
                              for (int k = 0; k < 8; ++k)
                                  delta = std::max(delta, std::abs(c[k] - own[k]));
                              const double worst = double(cell.error) * (1.0 + 1e-6) + delta;
                              if (cell.flags & ADF_CELL_CAPPED) {
                                  if (worst / full.safety > claimed) cappedWorse = true;
                                  out.error[n] = worst;
                                  continue;
                              }
                              if (passesUnscanned(cell, delta)) {
                                  out.error[n] = worst;
                                  continue;
                              }
                              const Verdict v = testCell(full, s, cell.coord, c, false);
                              fails[n] = !v.pass;
                              out.error[n] = v.error;
                          }
                      });
    out.cappedWorse = cappedWorse;
    for (std::size_t n = 0; n < fails.size(); ++n)
        if (fails[n]) out.failing.push_back(std::int32_t(n));
    return out;
}

/// The leaves to split so that the leaves of @p check that miss the policy with their decoded
/// corners may meet it: each such leaf above max depth (its children's own errors are smaller,
/// and those of a lattice field's finest leaves are zero), and, for one at max depth, the leaves
/// that set its corners' rounding: the coarsest leaf holding a corner as one of its own (whose
/// step the corner is rounded to), or the leaf a T-junction corner is interpolated on.
std::vector<std::int32_t> leavesToSplit(const Octree& tree, const Junctions& junctions,
                                        const DecodedCheck& check) {
    const int maxDepth = tree.options.maxDepth;
    std::vector<std::int32_t> split;
    bool atCap = false;
    for (const std::int32_t n : check.failing) {
        if (tree.cells[std::size_t(n)].coord.level < maxDepth)
            split.push_back(n);
        else
            atCap = true;
    }
    if (atCap) {
        const std::size_t vertices = junctions.vertices.size();
        std::vector<std::int32_t> setter(vertices, -1); // per vertex: the leaf of coarsest step
        auto cornerVertex = [&](const OctreeCell& cell, int k) {
            return junctions.texelVertex[cornerTexel(cell, k)];
        };
        auto step = [&](std::int32_t leaf) {
            return check.codes.decode[std::size_t(tree.cells[std::size_t(leaf)].block)].step;
        };
        for (std::size_t n = 1; n < tree.cells.size(); ++n) {
            if (!tree.cells[n].isLeaf()) continue;
            for (int k = 0; k < 8; ++k) {
                std::int32_t& s = setter[cornerVertex(tree.cells[n], k)];
                if (s < 0 || step(std::int32_t(n)) > step(s)) s = std::int32_t(n);
            }
        }
        for (const auto& group : junctions.byLevel)
            for (const auto& h : group) setter[h.vertex] = h.leaf;
        for (const std::int32_t n : check.failing) {
            const OctreeCell& cell = tree.cells[std::size_t(n)];
            if (cell.coord.level < maxDepth) continue;
            for (int k = 0; k < 8; ++k) {
                const std::int32_t s = setter[cornerVertex(cell, k)];
                if (s > 0 && s != n && tree.cells[std::size_t(s)].coord.level < maxDepth)
                    split.push_back(s);
            }
        }
    }
    std::sort(split.begin(), split.end());
    split.erase(std::unique(split.begin(), split.end()), split.end());
    return split;
}

/// The field's own samples at every texel of @p tree's blocks but the root's (whose texels are its
/// corners' interpolation): what the blocks held before T-junctions were constrained.
std::vector<Block> fieldBlocks(const Octree& tree, const Context& ctx, Samplers& samplers) {
    std::vector<Block> out(tree.blocks.size());
    out[0] = tree.blocks[0];
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, tree.cells.size(), 64), [&](const auto& r) {
            auto& s = *samplers.local();
            for (std::size_t n = r.begin(); n != r.end(); ++n) {
                const OctreeCell& cell = tree.cells[n];
                if (cell.isLeaf()) continue;
                const CellCoord& cc = cell.coord;
                double c[8];
                for (int k = 0; k < 8; ++k) {
                    const std::uint32_t p[3] = {cc.x + std::uint32_t(k & 1),
                                                cc.y + std::uint32_t((k >> 1) & 1),
                                                cc.z + std::uint32_t((k >> 2) & 1)};
                    if (ctx.lattice.present) {
                        const std::int64_t st = std::int64_t(1) << (ctx.lattice.depth - cc.level);
                        c[k] = s.node(ctx.lattice.origin[0] + p[0] * st,
                                      ctx.lattice.origin[1] + p[1] * st,
                                      ctx.lattice.origin[2] + p[2] * st);
                    } else {
                        const double h = ctx.frame->cellSize(cc.level);
                        c[k] = s.distance(ctx.frame->origin + Vec3(p[0], p[1], p[2]) * h);
                    }
                    c[k] = double(float(c[k])); // as a block stores it
                }
                sampleBlock(ctx, s, cc, c,
                            out[std::size_t(tree.cells[std::size_t(cell.firstChild)].block)]);
            }
        });
    return out;
}

/// Split the leaves @p split of @p g's tree (their children are tested as in the descent) and, in
/// a crack-free octree, give the new T-junctions their leaves' interpolation and every position
/// that is no T-junction any more the field's own sample (conform).
void splitLeaves(Growth& g, const std::vector<std::int32_t>& split) {
    const bool crackFree = g.ctx.options->crackFree;
    if (crackFree) { // as the descent leaves them for conform(): tested corners and samples
        g.fitted = fieldBlocks(g.tree, g.ctx, g.samplers);
        g.fitted.swap(g.tree.blocks);
    }
    g.grow(split, true, false, {});
    orderLevelByLevel(g.tree);
    if (crackFree) {
        std::vector<std::int32_t> blocked;
        blocked.swap(g.blocked); // conform() starts from these; they were resolved before
        conform(g, {});
        g.blocked.swap(blocked);
    }
}

/// Rounds of splitting after which codes of a width are given up for the next width.
constexpr int kMaxSplitRounds = 8;
/// The growth in cells (and so in blocks, one per 8 cells) past which splitting for codes of a
/// width is given up: 8-bit codes save 27 of a block's about 140 bytes (codes, decode, normals,
/// cell slot, hash) over 16-bit ones, so past that growth they would save little or nothing.
constexpr double kMaxSplitGrowth = 0.15;

/// The voxels as codes (quantize.h) of the fewest bits BuildOptions::voxelBits allows with which
/// every leaf meets the policy with its decoded corners (checkDecoded); floats if none does.
/// Returns the bits chosen.
///
/// With 8 bits a leaf's corners move by up to half the step of the coarsest block that holds them
/// (about 1/250 of the widest block of that level), which leaves accepted near their allowance
/// have no room for: those leaves are split (at max depth, the coarser leaves that set their
/// corners' rounding) and the codes made again, until every leaf passes; 16 bits, tried next,
/// go the same way. Each round splits leaves above max depth, so the rounds end; they stop early
/// (and the tree goes back to what it was) when a leaf cannot be fixed by splitting, after
/// kMaxSplitRounds, or when the cells added would cost more than narrower codes save
/// (kMaxSplitGrowth).
int quantizeVoxels(Growth& g) {
    Octree& tree = g.tree;
    const BuildOptions& opt = *g.ctx.options;
    std::vector<int> tries;
    if (opt.voxelBits == 0 || opt.voxelBits == int(ADF_VOXEL_BITS_8))
        tries = {int(ADF_VOXEL_BITS_8), int(ADF_VOXEL_BITS_16)};
    else if (opt.voxelBits == int(ADF_VOXEL_BITS_16))
        tries = {int(ADF_VOXEL_BITS_16)};
    // What the floats would claim: codes are kept only if they claim no more.
    const double claimed = std::max(opt.maxError, g.cappedError);
    std::optional<Junctions> junctions; // of the tree as it is
    for (const int bits : tries) {
        // The tree as the descent left it, restored if this width is given up after splits.
        std::optional<Octree> before;
        const double cappedBefore = g.cappedError;
        const std::uint64_t cappedCountBefore = g.capped;
        const std::size_t cellsBefore = tree.cells.size();
        for (int round = 0;; ++round) {
            if (!junctions) junctions = findJunctions(tree);
            DecodedCheck check = checkDecoded(g, *junctions, bits, claimed);
            if (check.failing.empty() && !check.cappedWorse) {
                for (std::size_t n = 0; n < tree.cells.size(); ++n)
                    if (tree.cells[n].isLeaf()) tree.cells[n].error = float(check.error[n]);
                tree.blocks = std::move(check.codes.blocks);
                tree.decode = std::move(check.codes.decode);
                tree.voxelBits = bits;
                if (before) { // split leaves: count the capped ones as the tree now has them
                    g.cappedError = cappedBefore;
                    g.capped = 0;
                    for (const OctreeCell& cell : tree.cells)
                        if (cell.isLeaf() && (cell.flags & ADF_CELL_CAPPED)) {
                            ++g.capped;
                            g.cappedError =
                                std::max(g.cappedError, double(cell.error) / g.ctx.safety);
                        }
                }
                return bits;
            }
            std::vector<std::int32_t> split;
            if (!check.cappedWorse && round < kMaxSplitRounds)
                split = leavesToSplit(tree, *junctions, check);
            const double grown = double(tree.cells.size() + 8 * split.size()) / double(cellsBefore);
            if (split.empty() || grown > 1.0 + kMaxSplitGrowth) break;
            if (!before) before = tree;
            splitLeaves(g, split);
            g.splitForCodes += split.size();
            junctions.reset();
        }
        if (before) {
            junctions.reset();
            tree = std::move(*before);
            g.cappedError = cappedBefore;
            g.capped = cappedCountBefore;
            g.splitForCodes = 0;
        }
    }
    return int(ADF_VOXEL_BITS_FLOAT);
}

} // namespace

Frame chooseFrame(const Box& b, const std::optional<Lattice>& lat, int& maxDepth,
                  const std::string& what) {
    if (!isFinite(b.min) || !isFinite(b.max) || b.isEmpty())
        throw InputError("buildOctree: the field '" + what +
                         "' has an empty or non-finite bounding box");
    const double extent = std::max(b.size().x, std::max(b.size().y, b.size().z));
    if (lat) {
        const double s = lat->spacing;
        if (!(std::isfinite(s) && s > 0.0) || !isFinite(lat->origin))
            throw InputError("buildOctree: the field '" + what + "' has a bad lattice spacing " +
                             num(s));
        int depth = std::max(1, int(std::ceil(std::log2(extent / s) - 1e-9)));
        for (;; ++depth) {
            if (depth > int(ADF_MAX_LEVEL))
                throw InputError("buildOctree: the field '" + what + "' spans " + num(extent / s) +
                                 " lattice spacings, more than 2^" + std::to_string(ADF_MAX_LEVEL) +
                                 " (the deepest ADF level)");
            const double side = double(std::int64_t(1) << depth);
            Vec3 lo;
            bool covers = true;
            for (int a = 0; a < 3; ++a) {
                const double c = (b.center()[a] - lat->origin[a]) / s;
                lo[a] = std::floor(c - side / 2);
                covers = covers && lo[a] * s + lat->origin[a] <= b.min[a] &&
                         (lo[a] + side) * s + lat->origin[a] >= b.max[a];
            }
            if (!covers) continue;
            if (maxDepth <= 0 || maxDepth > depth) maxDepth = depth;
            return Frame{lat->origin + lo * s, side * s};
        }
    }
    if (maxDepth <= 0) maxDepth = 8;
    return Frame{b.center() - Vec3(extent / 2), extent};
}

Frame chooseFrame(const DistanceField& field, int& maxDepth) {
    const std::optional<Frame> domain = field.domain();
    if (!domain) return chooseFrame(field.bounds(), field.lattice(), maxDepth, field.describe());
    if (!isFinite(domain->origin) || !(std::isfinite(domain->size) && domain->size > 0.0))
        throw InputError("buildOctree: the field '" + field.describe() + "' has a bad domain");
    if (const auto lat = field.lattice()) {
        const double levels = std::log2(domain->size / lat->spacing);
        const int depth = int(std::lround(levels));
        if (std::abs(levels - depth) > 1e-9 || depth < 1 || depth > int(ADF_MAX_LEVEL))
            throw InputError("buildOctree: the domain of the field '" + field.describe() +
                             "' is not 2^D lattice spacings wide (D in 1.." +
                             std::to_string(ADF_MAX_LEVEL) + ")");
        if (maxDepth <= 0 || maxDepth > depth) maxDepth = depth;
    } else if (maxDepth <= 0) {
        maxDepth = 8;
    }
    return *domain;
}

void validateOptions(BuildOptions& o, const Frame& frame) {
    auto bad = [](const std::string& what) { throw InputError("buildOctree: " + what); };
    if (o.mode != Mode::Complete && o.mode != Mode::Superficial)
        bad("mode is not complete or superficial");
    if (o.maxError == 0.0) o.maxError = frame.size * 1e-3;
    if (!(std::isfinite(o.maxError) && o.maxError > 0.0))
        bad("max error must be a positive finite number of world units, got " + num(o.maxError));
    if (o.maxError > frame.size)
        bad("max error " + num(o.maxError) + " is larger than the domain (" + num(frame.size) +
            ")");
    if (o.mode == Mode::Superficial && !(o.relative > 0.0 && o.relative < 1.0))
        bad("relative must be in (0, 1) for a superficial ADF, got " + num(o.relative));
    if (o.mode == Mode::Complete) o.relative = 0.0;
    if (o.maxDepth < 1 || o.maxDepth > int(ADF_MAX_LEVEL))
        bad("max depth must be in 1.." + std::to_string(ADF_MAX_LEVEL) + ", got " +
            std::to_string(o.maxDepth));
    if (!std::isfinite(o.isovalue)) bad("isovalue must be finite");
    if (o.samplesPerAxis < 3 || o.samplesPerAxis > 65 || o.samplesPerAxis % 2 == 0)
        bad("samples per axis must be odd and in 3..65, got " + std::to_string(o.samplesPerAxis));
    if (o.voxelBits != 0 && o.voxelBits != int(ADF_VOXEL_BITS_8) &&
        o.voxelBits != int(ADF_VOXEL_BITS_16) && o.voxelBits != int(ADF_VOXEL_BITS_FLOAT))
        bad("voxel bits must be 0 (the fewest that keep the bound), 8, 16 or 32, got " +
            std::to_string(o.voxelBits));
    if (!(o.sampleSafety > 0.0 && o.sampleSafety <= 1.0))
        bad("sample safety must be in (0, 1], got " + num(o.sampleSafety));
}

Octree buildOctree(const DistanceField& field, const BuildOptions& options,
                   const ProgressFn& progress) {
    const auto start = std::chrono::steady_clock::now();
    Octree tree;
    tree.options = options;
    int depthLimit = options.maxDepth;
    tree.frame = chooseFrame(field, depthLimit);
    tree.options.maxDepth = depthLimit;
    validateOptions(tree.options, tree.frame);
    const BuildOptions& opt = tree.options;

    Context ctx{&tree.frame, &opt, {}, 0.0, 0.0, 1.0, field.lipschitz()};
    if (!(std::isfinite(ctx.lipschitz) && ctx.lipschitz > 0.0))
        throw InputError("buildOctree: the field '" + field.describe() +
                         "' reports a non-positive Lipschitz bound");
    if (const auto lat = field.lattice()) {
        ctx.lattice.present = true;
        ctx.lattice.depth = int(std::lround(std::log2(tree.frame.size / lat->spacing)));
        for (int a = 0; a < 3; ++a)
            ctx.lattice.origin[a] =
                std::llround((tree.frame.origin[a] - lat->origin[a]) / lat->spacing);
    } else {
        ctx.safety = opt.sampleSafety;
    }
    ctx.absThreshold = opt.maxError * ctx.safety * (1.0 - quantizationMargin(opt.voxelBits));
    ctx.relThreshold = opt.relative * ctx.safety * (1.0 - quantizationMargin(opt.voxelBits));

    tbb::enumerable_thread_specific<std::unique_ptr<FieldSampler>> samplers(
        [&field] { return field.sampler(); });

    // Root and its 2x2x2 corners, stretched over block 0 by trilinear interpolation.
    {
        auto& s = *samplers.local();
        double c[8];
        for (int k = 0; k < 8; ++k)
            c[k] = ctx.lattice.present
                       ? s.node(ctx.lattice.origin[0] + ((k & 1) << ctx.lattice.depth),
                                ctx.lattice.origin[1] + (((k >> 1) & 1) << ctx.lattice.depth),
                                ctx.lattice.origin[2] + (((k >> 2) & 1) << ctx.lattice.depth))
                       : s.distance(tree.frame.origin +
                                    Vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1) * tree.frame.size);
        for (double v : c)
            if (!std::isfinite(v))
                throw InputError("buildOctree: the field '" + field.describe() +
                                 "' is not finite at a corner of the domain");
        Block root{};
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j)
                for (int i = 0; i < 3; ++i)
                    root[std::size_t(blockIndex(i, j, k))] =
                        float(detail::trilinear(c, Vec3(i, j, k) * 0.5));
        tree.blocks.push_back(root);
        tree.cells.push_back(OctreeCell{});
    }

    Growth growth{tree, ctx, samplers, double(availableMemoryBytes()), 0.0, 0, {}, {}};
    if (opt.crackFree) growth.fitted = tree.blocks;
    growth.grow({0}, false, opt.crackFree, progress);
    if (opt.crackFree) {
        if (growth.blocked.empty()) {
            tree.blocks.swap(growth.fitted);
            growth.fitted.clear();
        } else {
            conform(growth, progress);
        }
    }

    const int voxelBits = quantizeVoxels(growth);

    ErrorBound& bound = tree.bound;
    bound.absolute = std::max(opt.maxError, growth.cappedError);
    bound.relative = opt.mode == Mode::Superficial ? opt.relative : 0.0;
    bound.exact = ctx.lattice.present;
    bound.cappedLeaves = growth.capped;
    std::ostringstream how;
    if (bound.exact)
        how << "checked at every source lattice node in every cell; source and reconstruction are "
               "trilinear between nodes, so the bound holds at every point";
    else
        how << "estimate: checked at " << opt.samplesPerAxis
            << "^3 points per cell, accepted below " << opt.sampleSafety << " x the bound";
    if (opt.crackFree)
        how << "; crack-free: every T-junction takes its coarser leaf's interpolation as the tree "
               "grows, and every leaf is checked with the corners it keeps";
    if (!growth.blocked.empty())
        how << "; the larger leaves that " << growth.blocked.size()
            << " constrained leaves at max depth hang on were split";
    if (voxelBits != int(ADF_VOXEL_BITS_FLOAT))
        how << "; voxels stored as " << voxelBits
            << "-bit codes, every leaf checked with its decoded corners";
    if (growth.splitForCodes)
        how << " (" << growth.splitForCodes
            << " leaves split so that they meet the bound with them)";
    if (growth.capped)
        how << "; " << growth.capped << " leaves at max depth " << opt.maxDepth
            << " missed the policy and raise the absolute bound to " << num(bound.absolute);
    bound.how = how.str();
    tree.timings.subdivide =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return tree;
}

} // namespace adf
