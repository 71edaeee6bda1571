// Reconstruction over the packed ADF (Bastos & Celes 2008, section 3.4 and the appendix): the
// linear search with coherence for the smallest cell containing p, then trilinear interpolation
// of the cell's 8 voxels. The search and the texel addressing are cell_search.h's and
// layout.h's (adf_search, adf_cornerTexel), which the shaders run too (common_query.glsl).

#include <adf/query/query.h>

#include <adf/detail/trilinear.h>
#include <adf/pack/normals.h>

#include <glm/geometric.hpp>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

namespace adf {

Query::Query(const Adf& adf, int maxLevel)
    : mAdf(&adf), mCache(std::make_unique<ProbeCache>()), mView(adf.hashView(), *mCache),
      mGrid(adf.blockDim.data()),
      mMaxLevel(maxLevel < 0 ? adf.depth : std::min(maxLevel, adf.depth)) {
    mLevel = std::min(1, mMaxLevel);
}

Query::Query(const Query& other) : Query(*other.mAdf) {
    *this = other;
}

Query& Query::operator=(const Query& other) {
    if (this == &other) return *this;
    mAdf = other.mAdf;
    *mCache = *other.mCache;
    mView = other.mView;
    mView.cache = mCache.get();
    mGrid = other.mGrid;
    mMaxLevel = other.mMaxLevel;
    mLevel = other.mLevel;
    mSlot = other.mSlot;
    for (int a = 0; a < 3; ++a) mFixed[a] = other.mFixed[a];
    mCoherent = other.mCoherent;
    mProbes = other.mProbes;
    return *this;
}

Query::Cell Query::locate(const Vec3& u) {
    const std::uint32_t f[3] = {detail::toFixed(u.x), detail::toFixed(u.y), detail::toFixed(u.z)};
    Cell cell = find(f);
    cell.local = Vec3(detail::cellFraction(u.x, cell.level, cell.coord[0]),
                      detail::cellFraction(u.y, cell.level, cell.coord[1]),
                      detail::cellFraction(u.z, cell.level, cell.coord[2]));
    return cell;
}

double Query::distance(const Vec3& p) {
    const Cell cell = locate(mAdf->frame.toUnit(p));
    const Texels t = cornerTexels(cell);
    double c[8];
    for (int k = 0; k < 8; ++k) c[k] = double(mAdf->voxels[t[k]]);
    return detail::trilinear(c, cell.local);
}

Vec3 Query::gradient(const Vec3& p) {
    return gradient(locate(mAdf->frame.toUnit(p)));
}

Vec3 Query::gradient(const Cell& cell) const {
    const Texels t = cornerTexels(cell);
    double c[8];
    for (int k = 0; k < 8; ++k) c[k] = double(mAdf->voxels[t[k]]);
    return detail::trilinearGradient(c, cell.local) / mAdf->frame.cellSize(cell.level);
}

Vec3 Query::normal(const Vec3& p) {
    return normal(locate(mAdf->frame.toUnit(p)));
}

Vec3 Query::fieldNormal(const Cell& cell) const {
    // in float, as the shader's adf_fieldNormal
    const auto level = std::uint32_t(cell.level);
    const std::size_t origin = mGrid.origin(mAdf->locatedBlock(cell.slot));
    const std::uint32_t stride = gpu::adf_cornerStride(level);
    std::uint32_t o[3];
    for (int a = 0; a < 3; ++a) o[a] = gpu::adf_cornerOffset(level, cell.coord[a]);
    float l[27] = {};
    for (std::uint32_t k = 0; k < 3; ++k)
        for (std::uint32_t j = 0; j < 3; ++j)
            for (std::uint32_t i = 0; i < 3; ++i)
                if ((i == 2) + (j == 2) + (k == 2) <= 1) // the 20 texels adf_blockNormal reads
                    l[i + 3 * j + 9 * k] =
                        mAdf->voxels[origin + gpu::adf_localTexel(i, o[0], stride) +
                                     gpu::adf_localTexel(j, o[1], stride) * mGrid.row +
                                     gpu::adf_localTexel(k, o[2], stride) * mGrid.slice];
    const glm::vec3 f(cell.local);
    glm::vec3 n;
    gpu::adf_blockNormal(l, o[0], o[1], o[2], stride, f.x, f.y, f.z, n.x, n.y, n.z);
    const double len = glm::length(Vec3(n));
    return len > 0 ? Vec3(n) / len : Vec3(0, 0, 1);
}

Vec3 Query::normal(const Cell& cell) const {
    if (!mAdf->hasNormalTexture()) return fieldNormal(cell);
    // in float, as the shader's adf_storedNormal: the corners are 8-bit octahedral codes
    const Texels t = cornerTexels(cell);
    glm::vec3 c[8];
    for (int k = 0; k < 8; ++k) c[k] = decodeNormal(mAdf->normals[t[k]]);
    const glm::vec3 f(cell.local);
    const auto lerp = [](const glm::vec3& a, const glm::vec3& b, float s) {
        return a + (b - a) * s;
    };
    const glm::vec3 y0 = lerp(lerp(c[0], c[1], f.x), lerp(c[2], c[3], f.x), f.y);
    const glm::vec3 y1 = lerp(lerp(c[4], c[5], f.x), lerp(c[6], c[7], f.x), f.y);
    const Vec3 n(lerp(y0, y1, f.z));
    const double len = glm::length(n);
    return len > 0 ? n / len : Vec3(0, 0, 1);
}

Vec3 Query::texelCoord(const Cell& cell) const {
    const std::uint32_t block = mAdf->locatedBlock(cell.slot);
    const auto level = std::uint32_t(cell.level);
    const Vec3 corner(gpu::adf_blockX(block, mAdf->blockDim[0]) +
                          gpu::adf_cornerOffset(level, cell.coord[0]),
                      gpu::adf_blockY(block, mAdf->blockDim[0], mAdf->blockDim[1]) +
                          gpu::adf_cornerOffset(level, cell.coord[1]),
                      gpu::adf_blockZ(block, mAdf->blockDim[0], mAdf->blockDim[1]) +
                          gpu::adf_cornerOffset(level, cell.coord[2]));
    return corner + double(gpu::adf_cornerStride(level)) * cell.local + 0.5;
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
