// ADF to OpenVDB narrow-band level set: the ADF (Bastos & Celes 2008, section 3.4 query) is
// sampled at the voxel centres of the source's transform, 8^3 leaf block by 8^3 leaf block. A
// block is skipped when the distance at its centre proves that none of its voxels can be in the
// band (the reconstruction is Lipschitz and within its error bound of a true distance); the rest
// is filled by ADF queries, then signed flood fill gives every tile its inside/outside sign.

#include "detail.h"

#include <adf/core/error.h>
#include <adf/io/atomic_file.h>
#include <adf/openvdb/vdb.h>
#include <adf/query/query.h>

#include <openvdb/io/File.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <sstream>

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

    // Voxel centres inside the domain cube.
    const Box cube = adf.frame.box();
    const openvdb::Vec3d lo =
        xform->worldToIndex(openvdb::Vec3d(cube.min.x, cube.min.y, cube.min.z));
    const openvdb::Vec3d hi =
        xform->worldToIndex(openvdb::Vec3d(cube.max.x, cube.max.y, cube.max.z));
    const openvdb::Coord imin(int(std::ceil(lo[0] - 1e-6)), int(std::ceil(lo[1] - 1e-6)),
                              int(std::ceil(lo[2] - 1e-6)));
    const openvdb::Coord imax(int(std::floor(hi[0] + 1e-6)), int(std::floor(hi[1] + 1e-6)),
                              int(std::floor(hi[2] + 1e-6)));
    const double span = double(imax.x() - imin.x() + 1) * double(imax.y() - imin.y() + 1) *
                        double(imax.z() - imin.z() + 1);
    if (!(imax.x() >= imin.x() && imax.y() >= imin.y() && imax.z() >= imin.z()))
        throw InputError("exportLevelSet: the voxel size is larger than the ADF's domain");
    if (span > 4096.0 * 4096.0 * 4096.0)
        throw InputError("exportLevelSet: the export would span more than 4096^3 voxels; use a "
                         "larger voxel size");

    // Leaf-aligned blocks covering [imin, imax].
    auto floorDiv = [](int a) { return a >= 0 ? a / kLeafDim : -((-a + kLeafDim - 1) / kLeafDim); };
    const openvdb::Coord bmin(floorDiv(imin.x()), floorDiv(imin.y()), floorDiv(imin.z()));
    const openvdb::Coord bmax(floorDiv(imax.x()), floorDiv(imax.y()), floorDiv(imax.z()));
    const openvdb::Coord bdim = bmax - bmin + openvdb::Coord(1);
    const std::size_t nBlocks =
        std::size_t(bdim.x()) * std::size_t(bdim.y()) * std::size_t(bdim.z());

    // A block may hold band voxels unless |f(c)| is far enough: f is within absolute +
    // relative * |d| of a 1-Lipschitz d, so |f(p)| >= (1 - rel) (|f(c)| / (1 + rel) - r) - abs.
    const double rel = adf.options.mode == Mode::Superficial ? adf.bound.relative : 0.0;
    const double absErr = adf.bound.absolute;
    const double halfDiag = std::sqrt(3.0) * 0.5 * kLeafDim * vs;
    const double keepBelow = (1.0 + rel) * ((band + 2.0 * absErr + vs) / std::max(0.05, 1.0 - rel) +
                                            std::sqrt(3.0) * halfDiag);
    std::vector<double> centres(3 * nBlocks);
    for (std::size_t b = 0; b < nBlocks; ++b) {
        const int bx = bmin.x() + int(b % std::size_t(bdim.x()));
        const int by = bmin.y() + int((b / std::size_t(bdim.x())) % std::size_t(bdim.y()));
        const int bz = bmin.z() + int(b / (std::size_t(bdim.x()) * std::size_t(bdim.y())));
        const openvdb::Vec3d c = xform->indexToWorld(openvdb::Vec3d(
            (bx + 0.5) * kLeafDim - 0.5, (by + 0.5) * kLeafDim - 0.5, (bz + 0.5) * kLeafDim - 0.5));
        centres[3 * b] = c[0], centres[3 * b + 1] = c[1], centres[3 * b + 2] = c[2];
    }
    std::vector<double> dc(nBlocks);
    queryBatch(adf, QueryKind::Distance, centres.data(), nBlocks, dc.data());

    std::vector<std::size_t> work;
    for (std::size_t b = 0; b < nBlocks; ++b)
        if (!(std::abs(dc[b]) > keepBelow)) work.push_back(b);

    std::vector<std::unique_ptr<LeafT>> leaves(work.size());
    std::atomic<std::uint64_t> queries{0};
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, work.size()),
        [&](const tbb::blocked_range<std::size_t>& r) {
            Query q(adf);
            std::uint64_t n = 0;
            for (std::size_t w = r.begin(); w != r.end(); ++w) {
                const std::size_t b = work[w];
                const int bx = bmin.x() + int(b % std::size_t(bdim.x()));
                const int by = bmin.y() + int((b / std::size_t(bdim.x())) % std::size_t(bdim.y()));
                const int bz = bmin.z() + int(b / (std::size_t(bdim.x()) * std::size_t(bdim.y())));
                const openvdb::Coord origin(bx * kLeafDim, by * kLeafDim, bz * kLeafDim);
                auto leaf = std::make_unique<LeafT>(origin, background, false);
                bool any = false;
                for (openvdb::Index i = 0; i < LeafT::SIZE; ++i) {
                    const openvdb::Coord ijk = leaf->offsetToGlobalCoord(i);
                    if (ijk.x() < imin.x() || ijk.y() < imin.y() || ijk.z() < imin.z() ||
                        ijk.x() > imax.x() || ijk.y() > imax.y() || ijk.z() > imax.z())
                        continue;
                    const openvdb::Vec3d p = xform->indexToWorld(ijk);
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
            queries += n;
        });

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
    grid->insertMeta("adf_mode", openvdb::StringMetadata(modeName(adf.options.mode)));
    grid->insertMeta("adf_max_error", openvdb::DoubleMetadata(adf.options.maxError));
    grid->insertMeta("adf_error_bound", openvdb::DoubleMetadata(adf.bound.absolute));
    grid->insertMeta("adf_relative", openvdb::DoubleMetadata(adf.bound.relative));
    grid->insertMeta("adf_max_depth", openvdb::Int32Metadata(adf.options.maxDepth));
    grid->insertMeta("adf_depth", openvdb::Int32Metadata(adf.depth));
    grid->insertMeta("adf_isovalue", openvdb::DoubleMetadata(adf.options.isovalue));
    grid->insertMeta("adf_bound_exact", openvdb::BoolMetadata(adf.bound.exact));
    if (!adf.source.file.empty())
        grid->insertMeta("adf_source", openvdb::StringMetadata(adf.source.file));
    if (report) {
        report->gridName = grid->getName();
        report->voxelSize = vs;
        report->activeVoxels = grid->tree().activeVoxelCount();
        report->queries = queries + nBlocks;
        report->seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return grid;
}

ExportReport exportLevelSet(const Adf& adf, const std::string& outPath,
                            const ExportOptions& options) {
    ExportReport report;
    auto grid = toLevelSet(adf, options, &report);
    AtomicFile file(outPath);
    try {
        openvdb::io::File f(file.tempPath());
        f.write({grid});
        f.close();
    } catch (const openvdb::Exception& e) {
        throw IoError("exportLevelSet: cannot write " + outPath + ": " + e.what());
    }
    file.commit();
    return report;
}

} // namespace adf::vdb
