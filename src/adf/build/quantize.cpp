// Quantised voxel blocks (quantize.h): the texels of a block as 8- or 16-bit codes of a decode
// that is affine and constant over the block, so that the texture unit still reconstructs a cell
// from one filtered fetch (Bastos & Celes 2008, section 3: filtering commutes with the decode).
//
// Why decoding is exact: every value is m * 2^e with e the exponent of its block's step and
// |m| < 2^23 (a step is at least 2^-22 of the largest |value| of its level), an offset is k * 2^e
// and a code n < 2^16, so offset + step * n = (k + n) * 2^e is computed in float without rounding.
// A vertex rounded to a coarser power of two is a multiple of every finer one, so each block that
// holds it has an integer code for it.

#include <adf/build/quantize.h>

#include <adf/build/junctions.h>
#include <adf/core/error.h>
#include <adf/detail/trilinear.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace adf {

namespace {

/// Texel @p s of the root's block is one of the root's corners (the others hold its
/// interpolation, not samples of their own).
bool isRootCorner(std::size_t s) {
    return s % 3 != 1 && (s / 3) % 3 != 1 && s / 9 != 1;
}

/// The smallest e with 2^e >= @p x > 0.
int ceilLog2(double x) {
    int e = 0;
    const double m = std::frexp(x, &e); // x = m 2^e, m in [0.5, 1)
    return m == 0.5 ? e - 1 : e;
}

/// @p v rounded to the nearest multiple of 2^@p e.
double roundTo(double v, int e) {
    return std::ldexp(std::round(std::ldexp(v, -e)), e);
}

} // namespace

QuantizedBlocks quantizeBlocks(const Octree& tree, int bits) {
    return quantizeBlocks(tree, findJunctions(tree), bits);
}

QuantizedBlocks quantizeBlocks(const Octree& tree, const Junctions& j, int bits) {
    if (bits != int(ADF_VOXEL_BITS_8) && bits != int(ADF_VOXEL_BITS_16))
        throw InputError("quantizeBlocks: voxel codes have 8 or 16 bits, not " +
                         std::to_string(bits));
    const double maxCode = double(gpu::adf_voxelMaxCode(std::uint32_t(bits)));
    const std::size_t blocks = tree.blocks.size();
    // The level of the cells whose corners each block holds (the root's block: level 0).
    std::vector<int> level(blocks, 0);
    for (const OctreeCell& c : tree.cells)
        if (!c.isLeaf())
            level[std::size_t(tree.cells[std::size_t(c.firstChild)].block)] = c.coord.level + 1;
    const std::size_t levels = std::size_t(tree.depth) + 1;

    // Each level's step from its widest block, with room for a few codes of rounding to coarser
    // steps (and, at the root, for corners on multiples of 8 steps).
    std::vector<double> range(levels, 0.0), magnitude(levels, 0.0);
    for (std::size_t b = 0; b < blocks; ++b) {
        const auto [lo, hi] = std::minmax_element(tree.blocks[b].begin(), tree.blocks[b].end());
        const std::size_t l = std::size_t(level[b]);
        range[l] = std::max(range[l], double(*hi) - double(*lo));
        magnitude[l] = std::max({magnitude[l], std::abs(double(*lo)), std::abs(double(*hi))});
    }
    std::vector<int> exponent(levels);
    for (std::size_t l = 0; l < levels; ++l) {
        const double headroom = l == 0 ? 24.0 : 4.0;
        const double want = std::max({range[l] / (maxCode - headroom), magnitude[l] * 0x1p-22,
                                      double(std::numeric_limits<float>::min())});
        exponent[l] = ceilLog2(want);
    }

    const std::size_t vertices = j.vertices.size();
    // The texels that are a leaf's corners: only they are reconstructed from, so only they must
    // agree between blocks; the others (corners of cells with children) are rounded on their own.
    std::vector<char> leafCorner(blocks * 27, 0);
    for (const OctreeCell& c : tree.cells) {
        if (!c.isLeaf()) continue;
        const int o = c.coord.level == 0 ? 0 : c.coord.octant();
        const int scale = c.coord.level == 0 ? 2 : 1;
        for (int k = 0; k < 8; ++k)
            leafCorner[std::size_t(c.block) * 27 +
                       std::size_t(blockIndex((o & 1) + scale * (k & 1),
                                              ((o >> 1) & 1) + scale * ((k >> 1) & 1),
                                              ((o >> 2) & 1) + scale * ((k >> 2) & 1)))] = 1;
    }
    // A texel's step: its level's, 8 of them for the root's corners.
    auto texelExponent = [&](std::size_t b) {
        return exponent[std::size_t(level[b])] + (b == 0 ? 3 : 0);
    };
    for (int round = 0; round < 64; ++round) {
        // Every leaf corner once, to the coarsest step of the blocks that hold it as one (or, for
        // a T-junction no leaf has as a corner, of any block that holds it).
        constexpr int kNone = std::numeric_limits<int>::min();
        std::vector<int> vertexExponent(vertices, kNone), anyExponent(vertices, kNone);
        std::vector<double> value(vertices, 0.0);
        for (std::size_t b = 0; b < blocks; ++b)
            for (std::size_t s = 0; s < 27; ++s) {
                if (b == 0 && !isRootCorner(s)) continue;
                const std::uint32_t v = j.texelVertex[b * 27 + s];
                const int e = texelExponent(b);
                anyExponent[v] = std::max(anyExponent[v], e);
                if (leafCorner[b * 27 + s]) {
                    vertexExponent[v] = std::max(vertexExponent[v], e);
                    value[v] = double(tree.blocks[b][s]);
                }
            }
        // A vertex that no block stores (the root block's non-corner texels are skipped) keeps
        // its value: it is never decoded.
        const auto rounded = [&](double x, std::uint32_t v) {
            return vertexExponent[v] == kNone ? x : roundTo(x, vertexExponent[v]);
        };
        tbb::parallel_for(std::size_t(0), vertices, [&](std::size_t v) {
            if (vertexExponent[v] == kNone) vertexExponent[v] = anyExponent[v];
            value[v] = rounded(value[v], std::uint32_t(v));
        });
        // A T-junction takes its leaf's interpolation of the decoded corners, then its rounding.
        if (tree.options.crackFree)
            resolveHanging(tree, j, value, [&](const double c[8], const Vec3& f, std::uint32_t v) {
                return rounded(detail::trilinear(c, f), v);
            });

        QuantizedBlocks q;
        q.bits = bits;
        q.blocks.resize(blocks);
        q.decode.resize(blocks);
        std::vector<char> overflow(blocks, 0);
        tbb::parallel_for(std::size_t(0), blocks, [&](std::size_t b) {
            double v[27];
            for (std::size_t s = 0; s < 27; ++s)
                if (leafCorner[b * 27 + s])
                    v[s] = value[j.texelVertex[b * 27 + s]];
                else if (b != 0 || isRootCorner(s))
                    v[s] = roundTo(double(tree.blocks[b][s]), texelExponent(b));
            if (b ==
                0) { // the root's interpolation: multiples of one step, as its corners are of 8
                double c[8];
                for (int k = 0; k < 8; ++k)
                    c[k] = v[blockIndex(2 * (k & 1), 2 * ((k >> 1) & 1), 2 * ((k >> 2) & 1))];
                for (std::size_t s = 0; s < 27; ++s)
                    if (!isRootCorner(s))
                        v[s] = detail::trilinear(
                            c, Vec3(double(s % 3), double((s / 3) % 3), double(s / 9)) * 0.5);
            }
            const double step = std::ldexp(1.0, exponent[std::size_t(level[b])]);
            const double offset = *std::min_element(v, v + 27);
            gpu::AdfBlockDecode& d = q.decode[b];
            d.offset = float(offset);
            d.step = float(step);
            for (std::size_t s = 0; s < 27; ++s) {
                const double code = (v[s] - offset) / step;
                if (code > maxCode) overflow[b] = 1;
                q.blocks[b][s] = gpu::adf_decodeVoxel(d.offset, d.step, float(code));
            }
        });
        std::vector<char> grow(levels, 0);
        for (std::size_t b = 0; b < blocks; ++b)
            if (overflow[b]) grow[std::size_t(level[b])] = 1;
        if (std::find(grow.begin(), grow.end(), 1) != grow.end()) {
            for (std::size_t l = 0; l < levels; ++l) exponent[l] += grow[l];
            continue;
        }
        for (std::size_t b = 1; b < blocks; ++b)
            q.largestStep = std::max(q.largestStep, double(q.decode[b].step));
        return q;
    }
    throw std::logic_error("quantizeBlocks: the steps did not settle");
}

} // namespace adf
