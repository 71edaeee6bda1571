// contourAdf on a real CAD mesh's ADF (fandisk at 96 voxels, plain and crack-free): a closed
// oriented 2-manifold on the ADF's iso-surface, enclosing the mesh's volume, and keeping fandisk's
// sharp edges, at every adaptivity.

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

INSTANTIATE_TEST_SUITE_P(Fandisk, ContourFandisk, ::testing::Bool(),
                         [](const auto& p) { return p.param ? "crack_free" : "plain"; });

} // namespace
