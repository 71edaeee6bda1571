#pragma once

#include <adf/pack/packed_adf.h>
#include <adf/query/probe_cache.h>

#include <adf/gpu/cell_search.h>

#include <cstddef>
#include <cstdint>
#include <memory>

namespace adf {

/// @brief Reconstruction over a packed ADF (paper section 3.4), mirroring the shader: the smallest
/// cell containing p is found by the linear search with coherence (resume from the last query's
/// cell: no probe for a leaf sibling of it, else from its level; cell_search.h's adf_searchNear),
/// then its 8 corner voxels are interpolated trilinearly. Not thread-safe (it holds the coherence
/// level and a cache of its last hash probes, ProbeCache): use one Query per thread.
class Query {
public:
    /// @param maxLevel  LOD cap: cells below this level are ignored (-1 = none)
    explicit Query(const Adf& adf, int maxLevel = -1);
    Query(const Query& other);
    Query& operator=(const Query& other);

    /// Located cell: the cell-table slot of its parent (ADF_ROOT_SLOT for the root), which holds
    /// its block and flags; its level and the point's position inside it.
    struct Cell {
        std::uint32_t slot = 0;
        int level = 0;
        Vec3 local{0.0};                    ///< position in the cell, each component in [0, 1]
        std::uint32_t coord[3] = {0, 0, 0}; ///< the cell's coordinates at its level
    };

    /// The smallest cell (or the cell at the LOD cap) containing unit-cube point @p u.
    [[nodiscard]] Cell locate(const Vec3& u);
    /// The same for the fixed point @p f (detail::toFixed of each component), without the
    /// position in the cell (Cell::local stays 0): what a ray's walk asks.
    [[nodiscard]] Cell find(const std::uint32_t f[3]);
    /// Signed distance at world point @p p, in world units. Points outside the domain are clamped
    /// onto its boundary.
    [[nodiscard]] double distance(const Vec3& p);
    /// Gradient of the cell's trilinear reconstruction at @p p (cell-local, C1 seams included).
    [[nodiscard]] Vec3 gradient(const Vec3& p);
    /// Smooth unit normal at @p p from the normal texture (paper section 4.3): the cell's 8
    /// corner normals, decoded, interpolated trilinearly and normalised. A distance-only ADF
    /// (no normal texture) takes it from the voxels of the cell's block instead (normals.h's
    /// adf_blockNormal), in float as the shader.
    [[nodiscard]] Vec3 normal(const Vec3& p);
    /// The same two at Cell::local of a cell already located (a ray caster's hit cell, whose
    /// search is done): the gradient in world units, the normal unit.
    [[nodiscard]] Vec3 gradient(const Cell& cell) const;
    [[nodiscard]] Vec3 normal(const Cell& cell) const;

    [[nodiscard]] int lastLevel() const { return mLevel; }
    /// Where the next search resumes (the last cell's level, its parent's slot and the point
    /// searched, whose bits tell whether the next point is in the same parent); a ray caster keeps
    /// the one of a ray's first cell for the next ray's, which enters nearby.
    struct Resume {
        int level = -1; ///< -1: none yet
        std::uint32_t slot = ADF_ROOT_SLOT;
        std::uint32_t fixed[3] = {0, 0, 0}; ///< the point searched
    };
    [[nodiscard]] Resume resume() const {
        return {mLevel, mSlot, {mFixed[0], mFixed[1], mFixed[2]}};
    }
    void resumeFrom(const Resume& r) {
        if (r.level < 0) return;
        mLevel = r.level;
        mSlot = r.slot;
        for (int a = 0; a < 3; ++a) mFixed[a] = r.fixed[a];
    }
    /// Hash probes made so far (for measuring coherence).
    [[nodiscard]] std::uint64_t probes() const { return mProbes; }
    /// Start every query from level 1 like the naive search (false) or from the last level.
    void setCoherent(bool coherent) { mCoherent = coherent; }

    /// Texel coordinate (unnormalised: the shader's texture() coordinate times texDim) of the
    /// point of @p cell, as located.
    [[nodiscard]] Vec3 texelCoord(const Cell& cell) const;
    /// Trilinear filter of the voxel texture at texel coordinate @p t (GL_LINEAR semantics:
    /// texel centres at integer + 0.5).
    [[nodiscard]] double filterVoxels(const Vec3& t) const;
    /// The 8 corner samples of @p cell as stored (world units), index dx | dy << 1 | dz << 2:
    /// the values distance() interpolates (for the ray caster's per-cell arithmetic).
    void corners(const Cell& cell, float out[8]) const;

private:
    /// The texels of a cell's 8 corners: corner k (dx | dy << 1 | dz << 2) at operator[](k).
    struct Texels {
        std::size_t base, dx, dy, dz;
        std::size_t operator[](int k) const {
            return base + (k & 1 ? dx : 0) + (k & 2 ? dy : 0) + (k & 4 ? dz : 0);
        }
    };
    /// Texel index of each of the 8 corners of @p cell.
    [[nodiscard]] Texels cornerTexels(const Cell& cell) const;
    /// The normal of a distance-only ADF at Cell::local of @p cell (adf_blockNormal), unit.
    [[nodiscard]] Vec3 fieldNormal(const Cell& cell) const;

    const Adf* mAdf;
    std::unique_ptr<ProbeCache> mCache; // the probes' answers (a copy gets its own)
    CachedHashView mView;               // the hash, with its moduli and mCache
    gpu::BlockGrid mGrid;               // the voxel blocks' tiling, with its divisors
    int mMaxLevel;
    int mLevel = 1;                      // level of the last cell located
    std::uint32_t mSlot = ADF_ROOT_SLOT; // and its parent's slot
    std::uint32_t mFixed[3] = {0, 0, 0}; // the point searched (fixed point)
    bool mCoherent = true;
    std::uint64_t mProbes = 0;
};

/// @brief What to compute in queryBatch.
enum class QueryKind { Distance, Gradient, Normal };

/// @brief Evaluate @p n points (xyz triples, world units) in parallel (TBB). Distance writes n
/// values to @p out, Gradient and Normal 3n. Non-finite points give NaN.
void queryBatch(const Adf& adf, QueryKind kind, const double* points, std::size_t n, double* out,
                int maxLevel = -1);

// Inline, as find and corners below: the ray casters' walk calls them once a cell (find is
// forced: GCC leaves it out of line, at 5% more instructions a frame).
#if defined(__GNUC__) || defined(__clang__)
#define ADF_QUERY_INLINE __attribute__((always_inline)) inline
#else
#define ADF_QUERY_INLINE inline
#endif
inline Query::Texels Query::cornerTexels(const Cell& cell) const {
    const auto level = std::uint32_t(cell.level);
    const std::size_t s = gpu::adf_cornerStride(level);
    const std::size_t base = mGrid.origin(mAdf->locatedBlock(cell.slot)) +
                             gpu::adf_cornerOffset(level, cell.coord[0]) +
                             gpu::adf_cornerOffset(level, cell.coord[1]) * mGrid.row +
                             gpu::adf_cornerOffset(level, cell.coord[2]) * mGrid.slice;
    return {base, s, s * mGrid.row, s * mGrid.slice};
}

inline void Query::corners(const Cell& cell, float out[8]) const {
    const Texels t = cornerTexels(cell);
    const float* voxels = mAdf->voxels.data();
    for (int k = 0; k < 8; ++k) out[k] = voxels[t[k]];
}

ADF_QUERY_INLINE Query::Cell Query::find(const std::uint32_t f[3]) {
    int level = mLevel;
    std::uint32_t slot = mSlot, flags = 0; // the flags are the GPU walk's; unused, not read
    if (mCoherent) {
        mProbes += gpu::adf_searchNear(mView, f[0], f[1], f[2], mFixed[0], mFixed[1], mFixed[2],
                                       mMaxLevel, level, slot, flags);
    } else {
        level = mMaxLevel < 1 ? mMaxLevel : 1;
        mProbes += gpu::adf_search(mView, f[0], f[1], f[2], mMaxLevel, level, slot, flags);
    }
    mLevel = level;
    mSlot = slot;
    for (int a = 0; a < 3; ++a) mFixed[a] = f[a];
    Cell cell;
    cell.slot = slot;
    cell.level = level;
    const int shift = int(ADF_MAX_LEVEL) - level;
    for (int a = 0; a < 3; ++a) cell.coord[a] = f[a] >> shift;
    return cell;
}

} // namespace adf
