// Reconstruction over the packed ADF (Bastos & Celes 2008, section 3.4 and the appendix): the
// linear search with coherence for the smallest cell containing p, then trilinear interpolation
// of the cell's 8 voxels. This is the CPU mirror of shaders' adf_query: the same keys, the same
// hash (layout.h), the same texel addressing.

#include <adf/query/query.h>

#include <adf/detail/trilinear.h>
#include <adf/pack/normals.h>

#include <glm/geometric.hpp>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

namespace adf {

Query::Query(const Adf& adf, int maxLevel)
    : mAdf(&adf), mMaxLevel(maxLevel < 0 ? adf.depth : std::min(maxLevel, adf.depth)) {
    mLevel = std::min(1, mMaxLevel);
}

bool Query::probe(int level, std::uint32_t& slot) {
    ++mProbes;
    const int shift = detail::kFixedBits - level;
    const std::uint32_t base = 1u << level;
    const std::uint32_t x = base + (mFixed[0] >> shift);
    const std::uint32_t y = base + (mFixed[1] >> shift);
    const std::uint32_t z = base + (mFixed[2] >> shift);
    const std::uint32_t lo = gpu::adf_keyLo(x, y), hi = gpu::adf_keyHi(y, z);
    const auto m = std::uint32_t(mAdf->cells.size());
    const auto r = std::uint32_t(mAdf->offsets.size());
    const std::uint32_t h0 = gpu::adf_hash0(lo, hi, mAdf->seed0, m);
    const std::uint32_t h1 = gpu::adf_hash1(lo, hi, mAdf->seed1, r);
    slot = gpu::adf_slot(h0, mAdf->offsets[h1], m);
    const gpu::AdfCell& cell = mAdf->cells[slot];
    return cell.keyLo == lo && cell.keyHi == hi;
}

Query::Cell Query::locate(const Vec3& u) {
    mFixed[0] = detail::toFixed(u.x);
    mFixed[1] = detail::toFixed(u.y);
    mFixed[2] = detail::toFixed(u.z);
    int level = mCoherent ? std::min(mLevel, mMaxLevel) : std::min(1, mMaxLevel);
    std::uint32_t slot = 0;
    if (probe(level, slot)) {
        // Descend while the cell has children and the LOD cap allows.
        std::uint32_t next = 0;
        while (!(mAdf->cells[slot].flags & ADF_CELL_LEAF) && level < mMaxLevel &&
               probe(level + 1, next)) {
            ++level;
            slot = next;
        }
    } else {
        // Ascend: the first cell found upwards is the smallest containing u (the tree is full).
        while (level > 0) {
            --level;
            if (probe(level, slot)) break;
        }
    }
    mLevel = level;
    Cell cell;
    cell.slot = slot;
    cell.level = level;
    const int shift = detail::kFixedBits - level;
    for (int a = 0; a < 3; ++a) cell.coord[a] = mFixed[a] >> shift;
    cell.local = Vec3(detail::cellFraction(u.x, level, cell.coord[0]),
                      detail::cellFraction(u.y, level, cell.coord[1]),
                      detail::cellFraction(u.z, level, cell.coord[2]));
    return cell;
}

namespace {

/// Texel index of corner @p k of the located cell.
struct Corners {
    std::size_t texel[8];
};

Corners cornerTexels(const Adf& adf, const Query::Cell& cell) {
    const std::uint32_t block = adf.cells[cell.slot].block;
    const auto dim = adf.texDim();
    const std::uint32_t x0 = gpu::adf_blockX(block, adf.blockDim[0]);
    const std::uint32_t y0 = gpu::adf_blockY(block, adf.blockDim[0], adf.blockDim[1]);
    const std::uint32_t z0 = gpu::adf_blockZ(block, adf.blockDim[0], adf.blockDim[1]);
    std::uint32_t o[3] = {0, 0, 0};
    std::uint32_t scale = 2;
    if (cell.level > 0) {
        for (int a = 0; a < 3; ++a) o[a] = cell.coord[a] & 1u;
        scale = 1;
    }
    Corners c;
    for (int k = 0; k < 8; ++k) {
        const std::size_t x = x0 + o[0] + scale * std::uint32_t(k & 1);
        const std::size_t y = y0 + o[1] + scale * std::uint32_t((k >> 1) & 1);
        const std::size_t z = z0 + o[2] + scale * std::uint32_t((k >> 2) & 1);
        c.texel[k] = (z * dim[1] + y) * dim[0] + x;
    }
    return c;
}

} // namespace

double Query::distance(const Vec3& p) {
    const Cell cell = locate(mAdf->frame.toUnit(p));
    const Corners t = cornerTexels(*mAdf, cell);
    double c[8];
    for (int k = 0; k < 8; ++k) c[k] = double(mAdf->voxels[t.texel[k]]);
    return detail::trilinear(c, cell.local);
}

Vec3 Query::gradient(const Vec3& p) {
    const Cell cell = locate(mAdf->frame.toUnit(p));
    const Corners t = cornerTexels(*mAdf, cell);
    double c[8];
    for (int k = 0; k < 8; ++k) c[k] = double(mAdf->voxels[t.texel[k]]);
    return detail::trilinearGradient(c, cell.local) / mAdf->frame.cellSize(cell.level);
}

Vec3 Query::normal(const Vec3& p) {
    const Cell cell = locate(mAdf->frame.toUnit(p));
    const Corners t = cornerTexels(*mAdf, cell);
    Vec3 n(0.0);
    for (int a = 0; a < 3; ++a) {
        double c[8];
        for (int k = 0; k < 8; ++k) c[k] = unpackNormal(mAdf->normals[t.texel[k]])[a];
        n[a] = detail::trilinear(c, cell.local);
    }
    const double len = glm::length(n);
    return len > 0 ? n / len : Vec3(0, 0, 1);
}

void Query::corners(const Cell& cell, float out[8]) const {
    const Corners t = cornerTexels(*mAdf, cell);
    for (int k = 0; k < 8; ++k) out[k] = mAdf->voxels[t.texel[k]];
}

Vec3 Query::texelCoord(const Cell& cell) const {
    const std::uint32_t block = mAdf->cells[cell.slot].block;
    const Vec3 origin(gpu::adf_blockX(block, mAdf->blockDim[0]),
                      gpu::adf_blockY(block, mAdf->blockDim[0], mAdf->blockDim[1]),
                      gpu::adf_blockZ(block, mAdf->blockDim[0], mAdf->blockDim[1]));
    if (cell.level == 0) return origin + 2.0 * cell.local + 0.5;
    const Vec3 octant(cell.coord[0] & 1u, cell.coord[1] & 1u, cell.coord[2] & 1u);
    return origin + octant + cell.local + 0.5;
}

double Query::filterVoxels(const Vec3& t) const {
    const auto dim = mAdf->texDim();
    const Vec3 s = t - 0.5;
    std::size_t idx[3][2];
    Vec3 f;
    for (int a = 0; a < 3; ++a) {
        const double fl = std::floor(s[a]);
        f[a] = s[a] - fl;
        const auto clampI = [&](double v) {
            return std::size_t(std::clamp(v, 0.0, double(dim[std::size_t(a)] - 1)));
        };
        idx[a][0] = clampI(fl);
        idx[a][1] = clampI(fl + 1);
    }
    double c[8];
    for (int k = 0; k < 8; ++k)
        c[k] = double(mAdf->voxels[(idx[2][(k >> 2) & 1] * dim[1] + idx[1][(k >> 1) & 1]) * dim[0] +
                                   idx[0][k & 1]]);
    return detail::trilinear(c, f);
}

void queryBatch(const Adf& adf, QueryKind kind, const double* points, std::size_t n, double* out,
                int maxLevel) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const auto& r) {
        Query q(adf, maxLevel);
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const Vec3 p(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
            const bool ok = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
            if (kind == QueryKind::Distance) {
                out[i] = ok ? q.distance(p) : nan;
                continue;
            }
            const Vec3 v = !ok                           ? Vec3(nan)
                           : kind == QueryKind::Gradient ? q.gradient(p)
                                                         : q.normal(p);
            out[3 * i] = v.x, out[3 * i + 1] = v.y, out[3 * i + 2] = v.z;
        }
    });
}

} // namespace adf
