// Packing an octree for the GPU (Bastos & Celes 2008, section 3): the 3x3x3 sibling blocks are
// tiled into one float 3D texture, the cells go into the perfect-hash cell table keyed by
// S(l, p) = 2^l + floor(2^l p), and the smooth normals into a second texture of the same layout.

#include <adf/pack/pack.h>

#include <adf/build/builder.h>
#include <adf/build/junctions.h>
#include <adf/core/error.h>
#include <adf/pack/normals.h>
#include <adf/pack/perfect_hash.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace adf {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// Near-cubic tiling of @p blocks blocks, each side at most ADF_MAX_TEXTURE_SIDE texels.
std::array<std::uint32_t, 3> tileBlocks(std::size_t blocks) {
    const std::uint32_t maxSide = ADF_MAX_TEXTURE_SIDE / ADF_BLOCK_SIDE;
    const auto nx = std::uint32_t(std::ceil(std::cbrt(double(blocks)) - 1e-9));
    const auto ny = std::uint32_t(std::ceil(std::sqrt(double(blocks) / nx) - 1e-9));
    const auto nz = std::uint32_t((blocks + std::size_t(nx) * ny - 1) / (std::size_t(nx) * ny));
    if (nx > maxSide || ny > maxSide || nz > maxSide)
        throw InputError("packOctree: " + std::to_string(blocks) +
                         " voxel blocks do not fit a 3D texture of " +
                         std::to_string(ADF_MAX_TEXTURE_SIDE) +
                         " texels a side; use a larger max error or a smaller max depth");
    return {std::max(nx, 1u), std::max(ny, 1u), std::max(nz, 1u)};
}

} // namespace

const char* normalSourceName(NormalSource source) {
    return source == NormalSource::Field ? "field" : "stored";
}

NormalSource parseNormalSource(const std::string& name, const std::string& what) {
    if (name == "stored") return NormalSource::Stored;
    if (name == "field") return NormalSource::Field;
    throw InputError(what + " is '" + name + "'; expected stored or field");
}

Adf packOctree(const Octree& tree, const DistanceField& field, const ProgressFn& progress,
               const PackOptions& pack) {
    Adf adf;
    adf.frame = tree.frame;
    adf.options = tree.options;
    adf.bound = tree.bound;
    adf.timings = tree.timings;
    adf.source.description = field.describe();
    adf.depth = tree.depth;
    adf.cellCount = tree.cells.size();

    // Smooth normals (paper 4.3), or only the count of distinct voxel positions they would have.
    auto t0 = std::chrono::steady_clock::now();
    const bool storeNormals = pack.normals == NormalSource::Stored;
    const BlockNormals normals =
        storeNormals ? computeNormals(tree, field, progress) : BlockNormals{};
    adf.uniqueVoxels =
        storeNormals ? normals.uniqueVertices : std::uint64_t(findJunctions(tree).vertices.size());
    adf.timings.normals = secondsSince(t0);

    // Voxel texture: block b at block-grid position (b % nx, b / nx % ny, b / nx / ny).
    t0 = std::chrono::steady_clock::now();
    adf.blockCount = std::uint32_t(tree.blocks.size());
    adf.blockDim = tileBlocks(tree.blocks.size());
    const auto dim = adf.texDim();
    const std::size_t texels = std::size_t(dim[0]) * dim[1] * dim[2];
    adf.voxels.assign(texels, 0.f);
    if (storeNormals) adf.normals.assign(texels, packNormal(Vec3(0, 0, 1)));
    tbb::parallel_for(std::size_t(0), tree.blocks.size(), [&](std::size_t b) {
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j)
                for (int i = 0; i < 3; ++i) {
                    const std::size_t t = adf.blockTexel(std::uint32_t(b), i, j, k);
                    const std::size_t s = std::size_t(blockIndex(i, j, k));
                    adf.voxels[t] = tree.blocks[b][s];
                    if (storeNormals) adf.normals[t] = packNormal(normals.texels[b * 27 + s]);
                }
    });
    // Codes keep the tree's decode; the padding blocks decode to 0 (offset 0, step 1, code 0).
    adf.voxelBits = tree.voxelBits;
    if (tree.voxelBits != int(ADF_VOXEL_BITS_FLOAT)) {
        adf.decode.assign(std::size_t(adf.blockDim[0]) * adf.blockDim[1] * adf.blockDim[2],
                          gpu::AdfBlockDecode{0.f, 1.f});
        std::copy(tree.decode.begin(), tree.decode.end(), adf.decode.begin());
    }
    adf.timings.pack = secondsSince(t0);
    if (progress) progress("pack", 1.0);

    // Perfect spatial hash over the cells that have children: each slot holds its children's
    // block and flags (layout.h), so a leaf costs no slot of its own.
    t0 = std::chrono::steady_clock::now();
    adf.rootFlags = tree.cells[0].flags;
    std::vector<std::uint32_t> parents;
    for (std::size_t i = 0; i < tree.cells.size(); ++i)
        if (!tree.cells[i].isLeaf()) parents.push_back(std::uint32_t(i));
    std::vector<std::uint64_t> keys(parents.size());
    tbb::parallel_for(std::size_t(0), parents.size(),
                      [&](std::size_t i) { keys[i] = cellKey(tree.cells[parents[i]].coord); });
    const PerfectHash hash = buildPerfectHash(keys);
    adf.seed0 = hash.seed0;
    adf.seed1 = hash.seed1;
    adf.offsets = hash.offsets;
    adf.cells.assign(hash.tableSize, gpu::AdfCell{0, 0, 0, 0});
    for (std::size_t i = 0; i < parents.size(); ++i) {
        const OctreeCell& c = tree.cells[parents[i]];
        gpu::AdfCell& slot = adf.cells[hash.slots[i]];
        slot.keyLo = std::uint32_t(keys[i] & 0xFFFFFFFFu);
        slot.keyHi = std::uint32_t(keys[i] >> 32);
        slot.block = std::uint32_t(tree.cells[std::size_t(c.firstChild)].block);
        slot.flags = std::uint32_t(c.coord.level) << ADF_CELL_LEVEL_SHIFT;
        for (std::uint32_t o = 0; o < 8; ++o) {
            const std::uint32_t f = tree.cells[std::size_t(c.firstChild) + o].flags;
            slot.flags |= ((f & ADF_CELL_LEAF) ? 1u : 0u) << (ADF_CHILD_LEAF_SHIFT + o);
            slot.flags |= ((f & ADF_CELL_SURFACE) ? 1u : 0u) << (ADF_CHILD_SURFACE_SHIFT + o);
            slot.flags |= ((f & ADF_CELL_CAPPED) ? 1u : 0u) << (ADF_CHILD_CAPPED_SHIFT + o);
        }
    }
    adf.timings.hash = secondsSince(t0);
    if (progress) progress("hash", 1.0);
    return adf;
}

Adf buildAdf(const DistanceField& field, const BuildOptions& options, const ProgressFn& progress,
             const PackOptions& pack) {
    const Octree tree = buildOctree(field, options, progress);
    return packOctree(tree, field, progress, pack);
}

} // namespace adf
