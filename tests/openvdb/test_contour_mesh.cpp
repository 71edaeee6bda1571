// contourAdf on a real CAD mesh's ADF (fandisk at 96 voxels, plain and crack-free): a closed
// oriented 2-manifold on the ADF's iso-surface, enclosing the mesh's volume, and keeping fandisk's
// sharp edges, at every adaptivity; simplified to a tolerance, it stays one, within the tolerance
// of the source level set at the certified sample points, without self-intersections, and keeps the
// creases the contour had.

#include "../core/contour_test_util.h"

#include <adf/mesh/mesh_io.h>
#include <adf/openvdb/level_set.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

using namespace adf;

namespace {

const std::string kFandisk = std::string(ADF_TEST_MESH_DIR) + "/fandisk.off";

Adf convertFandisk(bool crackFree) {
    vdb::ConvertOptions options;
    options.mesh.resolution = 96;
    options.build.maxDepth = 0;
    options.build.crackFree = crackFree;
    return vdb::convertFile(kFandisk, options).adf;
}

class ContourFandisk : public ::testing::TestWithParam<bool> {};

TEST_P(ContourFandisk, ClosedManifoldWithTheMeshsVolumeAndSharpEdges) {
    const Adf adf = convertFandisk(GetParam());
    const TriangleMesh source = readMesh(kFandisk);
    const double volume = std::abs(enclosedVolume(source));
    // Fandisk's creases: the mesh's edges bent by more than 60 degrees.
    const double creases = test::sharpEdges(source, 60.0).length;
    ASSERT_GT(creases, 0.0);
    std::uint64_t previous = ~std::uint64_t(0);
    for (const double a : {0.0, 0.5, 1.0}) {
        SCOPED_TRACE("adaptivity " + std::to_string(a));
        ContourOptions options;
        options.adaptivity = a;
        ContourReport report;
        const TriangleMesh mesh = contourAdf(adf, options, &report);
        test::expectContourHolds(adf, mesh, report);
        EXPECT_NEAR(enclosedVolume(mesh), volume,
                    surfaceArea(mesh) * (adf.bound.absolute + 0.1 * report.spacing));
        EXPECT_LE(report.triangles, previous);
        previous = report.triangles;
        // The creases survive as mesh edges bent by more than 60 degrees, for 15% of their
        // length at least (about a quarter measured) (the ADF rounds a crease within a finest cell,
        // and the edges of a crease that runs across the lattice zig-zag; a marching surface bevels
        // every crease into edges bent by about half its angle).
        const double sharp = test::sharpEdges(mesh, 60.0).length;
        std::printf("  adaptivity %.2f: %llu triangles, sharp edges %.2f long (creases %.2f)\n", a,
                    static_cast<unsigned long long>(report.triangles), sharp, creases);
        EXPECT_GE(sharp, 0.15 * creases);
    }
}

TEST(SimplifyFandisk, WithinTheToleranceOfTheSourceKeepingTheCreases) {
    const Adf adf = convertFandisk(true);
    const vdb::ImportedField imported = vdb::reimportSource(adf);
    const auto source = imported.field->sampler();
    const double voxel = adf.source.voxelSize, bound = adf.bound.absolute;
    ContourOptions coarsest;
    coarsest.adaptivity = 1.0;
    ContourReport contourReport;
    const TriangleMesh contoured = contourAdf(adf, coarsest, &contourReport);
    const double spacing = contourReport.spacing;
    const double tolerance = 1.5 * voxel;
    ContourOptions options;
    options.tolerance = tolerance;
    ContourReport report;
    const TriangleMesh mesh = contourAdf(adf, options, &report);
    test::expectContourHolds(adf, mesh, report);
    EXPECT_EQ(report.contouredTriangles, contourReport.triangles);
    EXPECT_LE(double(report.triangles), 0.5 * double(contourReport.triangles));
    EXPECT_EQ(test::selfIntersections(mesh), 0u);
    Query q(adf);
    const test::SurfaceDeviation onAdf = test::surfaceDeviation(
        mesh, spacing, [&](const Vec3& p) { return q.distance(p); }, /*seed=*/21);
    EXPECT_LE(onAdf.atSamples, tolerance - bound + 1e-12) << "seed 21";
    const test::SurfaceDeviation onSource = test::surfaceDeviation(
        mesh, spacing, [&](const Vec3& p) { return source->distance(p); }, /*seed=*/22);
    EXPECT_LE(onSource.atSamples, tolerance) << "seed 22";
    EXPECT_LE(onSource.dense, tolerance + 0.5 * spacing) << "seed 22";
    // The creases: the share of fandisk's crease length (edges bent by more than 60 degrees)
    // along which, within two voxels, the mesh has an edge bent by at least 3/4 of the crease's
    // angle, no smaller than the contour's (collapses along a crease keep it; across one, the
    // quadrics of the two faces price them last and the tolerance stops them).
    const TriangleMesh fandisk = readMesh(kFandisk);
    const double keptBefore = test::creaseKept(fandisk, contoured, 60.0, 0.75, 2 * voxel, voxel);
    const double keptAfter = test::creaseKept(fandisk, mesh, 60.0, 0.75, 2 * voxel, voxel);
    std::printf("  tolerance %.2f voxels: %llu triangles (contour %llu), crease length kept %.2f "
                "(contour %.2f)\n",
                tolerance / voxel, static_cast<unsigned long long>(report.triangles),
                static_cast<unsigned long long>(contourReport.triangles), keptAfter, keptBefore);
    EXPECT_GE(keptAfter, keptBefore);
    EXPECT_GE(keptAfter, 0.9);
}

INSTANTIATE_TEST_SUITE_P(Fandisk, ContourFandisk, ::testing::Bool(),
                         [](const auto& p) { return p.param ? "crack_free" : "plain"; });

} // namespace
