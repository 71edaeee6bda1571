// ADF to OpenVDB narrow-band level set: the ADF (Bastos & Celes 2008, section 3.4 query) is
// sampled at the voxel centres of the source's transform, 8^3 leaf block by 8^3 leaf block.
// Boxes of blocks are skipped, from the whole domain down to single blocks, when the distance at
// their centre proves that none of their voxels can be in the band (the reconstruction is
// Lipschitz and within its error bound of a true distance); the blocks left are filled by ADF
// queries, then signed flood fill gives every tile its inside/outside sign.

#include "detail.h"

#include <adf/core/error.h>
#include <adf/core/memory.h>
#include <adf/openvdb/vdb.h>
#include <adf/query/query.h>

#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

namespace adf::vdb {

namespace {

using LeafT = openvdb::FloatTree::LeafNodeType;
constexpr int kLeafDim = int(LeafT::DIM); // 8

openvdb::math::Transform::Ptr exportTransform(const Adf& adf, const ExportOptions& options,
                                              double& voxelSize) {
    if (options.voxelSize > 0.0) {
        if (!(options.voxelSize >= 1e-5 && options.voxelSize <= 1e5))
            throw InputError("exportLevelSet: voxel size must be in [1e-5, 1e5]");
        voxelSize = options.voxelSize;
        auto x = openvdb::math::Transform::createLinearTransform(voxelSize);
        x->postTranslate(
            openvdb::Vec3d(adf.frame.origin.x, adf.frame.origin.y, adf.frame.origin.z));
        return x;
    }
    if (const auto indexToWorld = VdbProvenance::readFrom(adf.source).indexToWorld) {
        openvdb::Mat4d m;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) m(r, c) = (*indexToWorld)[std::size_t(r * 4 + c)];
        auto x = openvdb::math::Transform::createLinearTransform(m);
        voxelSize = x->voxelSize()[0];
        if (!x->hasUniformScale() || !(voxelSize > 0.0))
            throw InputError("exportLevelSet: the ADF's source transform is not a uniform scale");
        return x;
    }
    voxelSize = adf.frame.cellSize(std::max(adf.depth, 1));
    auto x = openvdb::math::Transform::createLinearTransform(voxelSize);
    x->postTranslate(openvdb::Vec3d(adf.frame.origin.x, adf.frame.origin.y, adf.frame.origin.z));
    return x;
}

/// The voxel centres inside the domain cube, as an inclusive range of index coordinates.
struct VoxelRange {
    openvdb::Coord min, max;
    /// True if voxel @p ijk is in the range.
    [[nodiscard]] bool contains(const openvdb::Coord& ijk) const {
        return ijk.x() >= min.x() && ijk.y() >= min.y() && ijk.z() >= min.z() &&
               ijk.x() <= max.x() && ijk.y() <= max.y() && ijk.z() <= max.z();
    }
};

/// @throw InputError if the domain spans indices beyond OpenVDB's 32-bit coordinates, or holds no
///        voxel centre
VoxelRange domainVoxels(const Adf& adf, const openvdb::math::Transform& xform) {
    const Box cube = adf.frame.box();
    const openvdb::Vec3d lo =
        xform.worldToIndex(openvdb::Vec3d(cube.min.x, cube.min.y, cube.min.z));
    const openvdb::Vec3d hi =
        xform.worldToIndex(openvdb::Vec3d(cube.max.x, cube.max.y, cube.max.z));
    constexpr int kMaxIndex = 1 << 30; // OpenVDB's coordinates are 32-bit
    for (int a = 0; a < 3; ++a)
        if (!(lo[a] > -kMaxIndex && hi[a] < kMaxIndex))
            throw InputError("exportLevelSet: the ADF's domain spans voxel indices beyond 2^30 at "
                             "this voxel size; use a larger voxel size");
    const openvdb::Coord imin(int(std::ceil(lo[0] - 1e-6)), int(std::ceil(lo[1] - 1e-6)),
                              int(std::ceil(lo[2] - 1e-6)));
    const openvdb::Coord imax(int(std::floor(hi[0] + 1e-6)), int(std::floor(hi[1] + 1e-6)),
                              int(std::floor(hi[2] + 1e-6)));
    if (!(imax.x() >= imin.x() && imax.y() >= imin.y() && imax.z() >= imin.z()))
        throw InputError("exportLevelSet: the voxel size is larger than the ADF's domain");
    return {imin, imax};
}

/// The 8^3 leaf blocks that may hold band voxels, culled from the top down: a box of leaf-aligned
/// blocks is dropped when the distance at the centre c of its voxel centres proves that none
/// of them is in the band, else split in two along each axis, down to single blocks. The
/// queries follow the surface, not the cube (a 32768^3 domain has 4096^3 blocks).
/// The proof: f is within absolute + relative * |d| of the source d, whose gradient is at most
/// L = sqrt(3) long (a level set whose values change by at most a voxel between neighbours
/// along each axis), so with r the distance from c to the farthest voxel centre p of the box,
/// |d(c)| >= (|f(c)| - abs) / (1 + rel), |d(p)| >= |d(c)| - L r and
/// |f(p)| >= (1 - rel) |d(p)| - abs: |f(p)| >= band when
/// |f(c)| >= (1 + rel) ((band + abs) / (1 - rel) + L r) + abs. keepBelow adds abs and a voxel
/// inside the bracket instead of abs outside it (more, as (1 + rel) / (1 - rel) >= 1), a margin
/// for float rounding; the floor of 0.05 on 1 - rel keeps it finite (relative < 0.95 in
/// practice, 0.1 by default).
/// @param queries  incremented by the distance queries the cull made
std::vector<openvdb::Coord> bandBlocks(const Adf& adf, const openvdb::math::Transform& xform,
                                       const VoxelRange& voxels, double band, double vs,
                                       std::uint64_t& queries) {
    struct BlockBox {
        openvdb::Coord lo, hi; // block indices, inclusive
    };
    const auto blockOf = [](int v) { return int(detail::floorDiv(v, kLeafDim)); };
    const double rel = adf.options.mode == Mode::Superficial ? adf.bound.relative : 0.0;
    const double absErr = adf.bound.absolute;
    auto keepBelow = [&](double r) {
        return (1.0 + rel) *
               ((band + 2.0 * absErr + vs) / std::max(0.05, 1.0 - rel) + std::sqrt(3.0) * r);
    };
    const openvdb::Coord &imin = voxels.min, &imax = voxels.max;
    std::vector<BlockBox> round{
        {openvdb::Coord(blockOf(imin.x()), blockOf(imin.y()), blockOf(imin.z())),
         openvdb::Coord(blockOf(imax.x()), blockOf(imax.y()), blockOf(imax.z()))}};
    std::vector<openvdb::Coord> work; // blocks to fill
    while (!round.empty()) {
        std::vector<double> centres(3 * round.size()), reach(round.size()), dc(round.size());
        for (std::size_t b = 0; b < round.size(); ++b) {
            openvdb::Vec3d first, last; // the box's voxel centres inside the domain, index space
            for (int a = 0; a < 3; ++a) {
                first[a] = double(std::max(round[b].lo[a] * kLeafDim, imin[a]));
                last[a] = double(std::min(round[b].hi[a] * kLeafDim + kLeafDim - 1, imax[a]));
            }
            const openvdb::Vec3d c = xform.indexToWorld(0.5 * (first + last));
            centres[3 * b] = c[0], centres[3 * b + 1] = c[1], centres[3 * b + 2] = c[2];
            reach[b] = 0.5 * (last - first).length() * vs;
        }
        queryBatch(adf, QueryKind::Distance, centres.data(), round.size(), dc.data());
        queries += round.size();
        std::vector<BlockBox> next;
        for (std::size_t b = 0; b < round.size(); ++b) {
            if (std::abs(dc[b]) > keepBelow(reach[b])) continue;
            const BlockBox& box = round[b];
            if (box.lo == box.hi) {
                work.push_back(box.lo);
                continue;
            }
            // Halves along each axis (one part where the box is one block thick).
            openvdb::Coord from[2], to[2];
            int parts[3];
            for (int a = 0; a < 3; ++a) {
                const int mid = box.lo[a] + (box.hi[a] - box.lo[a]) / 2;
                parts[a] = box.lo[a] == box.hi[a] ? 1 : 2;
                from[0][a] = box.lo[a], to[0][a] = parts[a] == 1 ? box.hi[a] : mid;
                from[1][a] = mid + 1, to[1][a] = box.hi[a];
            }
            for (int z = 0; z < parts[2]; ++z)
                for (int y = 0; y < parts[1]; ++y)
                    for (int x = 0; x < parts[0]; ++x)
                        next.push_back({openvdb::Coord(from[x].x(), from[y].y(), from[z].z()),
                                        openvdb::Coord(to[x].x(), to[y].y(), to[z].z())});
        }
        round.swap(next);
    }
    return work;
}

/// @throw InputError if @p blocks leaves would not fit in the memory available
void requireMemoryFor(std::size_t blocks) {
    const double leafBytes = double(blocks) * double(sizeof(LeafT));
    const double available = double(availableMemoryBytes());
    if (available > 0.0 && leafBytes > available)
        throw InputError("exportLevelSet: the band spans " + std::to_string(blocks) +
                         " leaf blocks, about " + formatBytes(leafBytes) + ", but " +
                         formatBytes(available) +
                         " of memory is available; use a larger voxel size or a narrower band");
}

/// One leaf per block of @p work, its voxels inside the domain queried: those within @p band
/// active, the others inactive at -+background; none where no voxel is in the band.
/// @param queries  incremented by the distance queries made
std::vector<std::unique_ptr<LeafT>> fillLeaves(const Adf& adf,
                                               const openvdb::math::Transform& xform,
                                               const VoxelRange& voxels,
                                               const std::vector<openvdb::Coord>& work, double band,
                                               float background, std::uint64_t& queries) {
    std::vector<std::unique_ptr<LeafT>> leaves(work.size());
    std::atomic<std::uint64_t> made{0};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, work.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          Query q(adf);
                          std::uint64_t n = 0;
                          for (std::size_t w = r.begin(); w != r.end(); ++w) {
                              const openvdb::Coord origin(work[w].x() * kLeafDim,
                                                          work[w].y() * kLeafDim,
                                                          work[w].z() * kLeafDim);
                              auto leaf = std::make_unique<LeafT>(origin, background, false);
                              bool any = false;
                              for (openvdb::Index i = 0; i < LeafT::SIZE; ++i) {
                                  const openvdb::Coord ijk = leaf->offsetToGlobalCoord(i);
                                  if (!voxels.contains(ijk)) continue;
                                  const openvdb::Vec3d p = xform.indexToWorld(ijk);
                                  const double d = q.distance(Vec3(p[0], p[1], p[2]));
                                  ++n;
                                  if (std::abs(d) < band) {
                                      leaf->setValueOn(i, float(d));
                                      any = true;
                                  } else {
                                      leaf->setValueOff(i, d < 0 ? -background : background);
                                  }
                              }
                              if (any) leaves[w] = std::move(leaf);
                          }
                          made += n;
                      });
    queries += made;
    return leaves;
}

/// Record in @p grid's metadata how @p adf was built and what it bounds.
void insertAdfMetadata(openvdb::FloatGrid& grid, const Adf& adf) {
    grid.insertMeta("adf_mode", openvdb::StringMetadata(modeName(adf.options.mode)));
    grid.insertMeta("adf_max_error", openvdb::DoubleMetadata(adf.options.maxError));
    grid.insertMeta("adf_error_bound", openvdb::DoubleMetadata(adf.bound.absolute));
    grid.insertMeta("adf_relative", openvdb::DoubleMetadata(adf.bound.relative));
    grid.insertMeta("adf_max_depth", openvdb::Int32Metadata(adf.options.maxDepth));
    grid.insertMeta("adf_depth", openvdb::Int32Metadata(adf.depth));
    grid.insertMeta("adf_isovalue", openvdb::DoubleMetadata(adf.options.isovalue));
    grid.insertMeta("adf_bound_exact", openvdb::BoolMetadata(adf.bound.exact));
    if (!adf.source.file.empty())
        grid.insertMeta("adf_source", openvdb::StringMetadata(adf.source.file));
}

} // namespace

openvdb::FloatGrid::Ptr toLevelSet(const Adf& adf, const ExportOptions& options,
                                   ExportReport* report) {
    initializeOpenVdb();
    const auto t0 = std::chrono::steady_clock::now();
    if (!(options.halfWidthVoxels >= 1.0 && options.halfWidthVoxels <= 1000.0))
        throw InputError("exportLevelSet: the half width must be in [1, 1000] voxels");
    if (adf.cells.empty() || adf.voxels.empty())
        throw InputError("exportLevelSet: the ADF is empty");
    double vs = 0.0;
    auto xform = exportTransform(adf, options, vs);
    const double band = options.halfWidthVoxels * vs;
    const auto background = float(band);
    const VoxelRange voxels = domainVoxels(adf, *xform);
    std::uint64_t queries = 0;
    const std::vector<openvdb::Coord> work = bandBlocks(adf, *xform, voxels, band, vs, queries);
    requireMemoryFor(work.size());
    std::vector<std::unique_ptr<LeafT>> leaves =
        fillLeaves(adf, *xform, voxels, work, band, background, queries);

    auto grid = openvdb::FloatGrid::create(background);
    grid->setTransform(xform);
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    const std::string sourceGrid = VdbProvenance::readFrom(adf.source).gridName;
    grid->setName(!options.gridName.empty() ? options.gridName
                  : !sourceGrid.empty()     ? sourceGrid
                                            : std::string("adf"));
    for (auto& leaf : leaves)
        if (leaf) grid->tree().addLeaf(leaf.release());
    openvdb::tools::signedFloodFill(grid->tree());
    openvdb::tools::pruneLevelSet(grid->tree());
    grid->setSaveFloatAsHalf(false);
    insertAdfMetadata(*grid, adf);
    if (report) {
        report->gridName = grid->getName();
        report->voxelSize = vs;
        report->activeVoxels = grid->tree().activeVoxelCount();
        report->queries = queries;
        report->seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return grid;
}

ExportReport exportLevelSet(const Adf& adf, const std::string& outPath,
                            const ExportOptions& options) {
    ExportReport report;
    detail::writeGridFile(toLevelSet(adf, options, &report), outPath, "exportLevelSet");
    return report;
}

} // namespace adf::vdb
