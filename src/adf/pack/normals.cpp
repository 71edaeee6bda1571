// Smooth normal texture (Bastos & Celes 2008, section 4.3).
//
// Step 1: a normal at every distinct voxel position, by central differences of the source field
// (one lattice spacing for lattice fields, half the finest cell otherwise).
// Step 2: a vertex that lies on a face or an edge of a larger leaf without being one of its
// corners (a T-junction) takes the trilinear interpolation of that leaf's corner normals. Doing
// the coarsest leaves first makes the result consistent: the corners of a leaf are either final
// or lie on an even coarser leaf, which was handled before. After this, the normals on both
// sides of a face between leaves of different size interpolate the same values, so shading has
// no C1 seams there.

#include <adf/pack/normals.h>

#include <adf/build/junctions.h>

#include <adf/detail/trilinear.h>

#include <adf/gpu/layout.h>

#include <glm/geometric.hpp>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace adf {

namespace {

Vec3 safeNormalize(const Vec3& g) {
    const double len = glm::length(g);
    return len > 1e-300 && std::isfinite(len) ? g / len : Vec3(0, 0, 1);
}

} // namespace

std::uint16_t packNormal(const Vec3& n) {
    const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
    if (!(l1 > 0.0) || !std::isfinite(l1)) return packNormal(Vec3(0, 0, 1));
    // Octahedral coordinates: project onto |x| + |y| + |z| = 1, fold the lower half outwards.
    double u = n.x / l1, v = n.y / l1;
    if (n.z < 0.0) {
        const double fu = (1.0 - std::abs(v)) * (u >= 0.0 ? 1.0 : -1.0);
        const double fv = (1.0 - std::abs(u)) * (v >= 0.0 ? 1.0 : -1.0);
        u = fu, v = fv;
    }
    const Vec3 want = glm::normalize(n);
    std::uint16_t best = 0;
    double bestDot = -2.0;
    for (int du = 0; du < 2; ++du)
        for (int dv = 0; dv < 2; ++dv) {
            const auto code = [](double c, int up) {
                const double q = std::clamp(c, -1.0, 1.0) * 127.0;
                return std::uint32_t(std::int32_t(up ? std::ceil(q) : std::floor(q)) & 255);
            };
            const auto bits = std::uint16_t(code(u, du) | (code(v, dv) << 8));
            const double d = glm::dot(unpackNormal(bits), want);
            if (d > bestDot) bestDot = d, best = bits;
        }
    return best;
}

BlockNormals computeNormals(const Octree& tree, const DistanceField& field,
                            const ProgressFn& progress) {
    const Junctions j = findJunctions(tree);
    if (progress) progress("normals", 0.2);

    // Step 1: central differences.
    const auto lattice = field.lattice();
    const double delta = lattice ? lattice->spacing : 0.5 * tree.frame.cellSize(tree.depth);
    std::vector<Vec3> normal(j.vertices.size());
    tbb::enumerable_thread_specific<std::unique_ptr<FieldSampler>> samplers(
        [&field] { return field.sampler(); });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, j.vertices.size(), 256),
                      [&](const auto& r) {
                          auto& s = *samplers.local();
                          for (std::size_t v = r.begin(); v != r.end(); ++v) {
                              const Vec3 p = tree.frame.toWorld(j.unit(std::uint32_t(v)));
                              Vec3 g;
                              for (int a = 0; a < 3; ++a) {
                                  Vec3 d(0.0);
                                  d[a] = delta;
                                  g[a] = s.distance(p + d) - s.distance(p - d);
                              }
                              normal[v] = safeNormalize(g);
                          }
                      });
    if (progress) progress("normals", 0.6);

    // Step 2: T-junctions, coarsest leaves first.
    resolveHanging(tree, j, normal, [](const Vec3 c[8], const Vec3& f) {
        Vec3 n(0.0);
        for (int a = 0; a < 3; ++a) {
            double cs[8];
            for (int k = 0; k < 8; ++k) cs[k] = c[k][a];
            n[a] = detail::trilinear(cs, f);
        }
        return safeNormalize(n);
    });
    if (progress) progress("normals", 1.0);

    BlockNormals out;
    out.uniqueVertices = j.vertices.size();
    out.texels.resize(j.texelVertex.size());
    tbb::parallel_for(std::size_t(0), j.texelVertex.size(),
                      [&](std::size_t t) { out.texels[t] = normal[j.texelVertex[t]]; });
    return out;
}

} // namespace adf
