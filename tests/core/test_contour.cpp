// contourAdf: the iso-surface of analytic ADFs (sphere, box, torus; plain and crack-free) as a
// closed oriented 2-manifold whose vertices lie on the ADF's iso-surface, enclosing the shape's
// volume, keeping the box's edges; adaptivity lowers the triangle count without breaking any of
// that; the isovalue moves the surface; bad options are refused.

#include "contour_test_util.h"

#include <adf/adf.h>
#include <adf/mesh/contour.h>
#include <adf/mesh/detail/leaf_lattice.h>
#include <adf/mesh/detail/leaf_query.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

using namespace adf;
using ::testing::HasSubstr;

namespace {

struct Shape {
    const char* name;
    double volume; ///< of makeShape(name)
    bool crackFree;
};

Adf buildShape(const std::string& name, bool crackFree, Mode mode = Mode::Superficial) {
    BuildOptions options;
    options.mode = mode;
    options.maxError = 1e-3;
    options.maxDepth = 7;
    options.crackFree = crackFree;
    return buildAdf(*makeShape(name), options);
}

class ContourShape : public ::testing::TestWithParam<Shape> {};

TEST_P(ContourShape, ClosedManifoldOnTheIsoSurfaceWithTheShapesVolume) {
    const Shape s = GetParam();
    const Adf adf = buildShape(s.name, s.crackFree);
    ContourReport report;
    const TriangleMesh mesh = contourAdf(adf, {}, &report);
    test::expectContourHolds(adf, mesh, report);
    // The volume of a surface within spacing of the true one: off by at most its area times
    // a tenth of the spacing (dual contouring's vertices sit on the surface, its facets cut
    // chords a fraction of a cell deep).
    const double tol = surfaceArea(mesh) * (adf.bound.absolute + 0.1 * report.spacing);
    EXPECT_NEAR(enclosedVolume(mesh), s.volume, tol) << s.name;
    EXPECT_EQ(report.latticeLevel, adf.depth);
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, ContourShape,
    ::testing::Values(Shape{"sphere", 4.0 / 3.0 * M_PI * 0.125, false},
                      Shape{"sphere", 4.0 / 3.0 * M_PI * 0.125, true},
                      Shape{"box", 0.8 * 0.6 * 0.4, false}, Shape{"box", 0.8 * 0.6 * 0.4, true},
                      Shape{"torus", 2.0 * M_PI* M_PI * 0.35 * 0.12 * 0.12, false},
                      Shape{"torus", 2.0 * M_PI* M_PI * 0.35 * 0.12 * 0.12, true}),
    [](const auto& p) {
        return std::string(p.param.name) + (p.param.crackFree ? "_crack_free" : "_plain");
    });

TEST(Contour, KeepsTheBoxsSharpEdges) {
    const Adf adf = buildShape("box", false);
    ContourReport report;
    const TriangleMesh mesh = contourAdf(adf, {}, &report);
    // The box's 12 edges, 2 * (0.8 + 0.6 + 0.4) * 2 long in all, cross a mesh edge per lattice
    // spacing; a marching surface would bevel them (normals 45 degrees apart).
    const double edgeLength = 4.0 * (0.8 + 0.6 + 0.4);
    EXPECT_GE(double(test::sharpEdges(mesh, 60.0).count), 0.5 * edgeLength / report.spacing);
    // The sphere has none.
    const Adf sphere = buildShape("sphere", false);
    EXPECT_EQ(test::sharpEdges(contourAdf(sphere), 30.0).count, 0u);
}

TEST(Contour, AdaptivityLowersTheTriangleCountAndTheGuaranteesHold) {
    for (const char* name : {"sphere", "box"}) {
        const Adf adf = buildShape(name, true);
        std::uint64_t previous = ~std::uint64_t(0), finest = 0;
        for (const double a : {0.0, 0.25, 0.5, 1.0}) {
            ContourOptions options;
            options.adaptivity = a;
            ContourReport report;
            const TriangleMesh mesh = contourAdf(adf, options, &report);
            SCOPED_TRACE(std::string(name) + " at adaptivity " + std::to_string(a));
            test::expectContourHolds(adf, mesh, report);
            EXPECT_LE(report.triangles, previous);
            previous = report.triangles;
            if (a == 0.0) finest = report.triangles;
        }
        // The lattice is as fine as the bound needs on the sphere, whose curvature then leaves
        // little to merge; the box's flat faces merge into a few large triangles.
        if (std::string(name) == "box") {
            EXPECT_LT(double(previous), 0.1 * double(finest));
        }
    }
}

TEST(Contour, TheIsovalueMovesTheSurface) {
    const Adf adf = buildShape("sphere", true, Mode::Complete);
    for (const double iso : {-0.1, 0.05}) {
        ContourOptions options;
        options.isovalue = iso;
        ContourReport report;
        const TriangleMesh mesh = contourAdf(adf, options, &report);
        test::expectContourHolds(adf, mesh, report);
        EXPECT_EQ(report.isovalue, iso);
        const double r = 0.5 + iso, volume = 4.0 / 3.0 * M_PI * r * r * r;
        EXPECT_NEAR(enclosedVolume(mesh), volume, 4 * M_PI * r * r * 0.2 * report.spacing);
    }
}

// The leaf-by-leaf evaluations give what a point query gives, bit for bit (so the meshes do not
// change): LeafQuery at random points, and LeafLattice at every node of a lattice as fine as the
// leaves, where a skipped leaf's node must take the query's side.
TEST(Contour, LeafEvaluationIsThePointQuerysBitForBit) {
    for (const bool crackFree : {false, true}) {
        const Adf adf = buildShape("torus", crackFree);
        Query q(adf);
        detail::LeafQuery leafQuery(adf);
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        for (int n = 0; n < 20000; ++n) {
            const Vec3 p = adf.frame.toWorld(Vec3(unit(rng), unit(rng), unit(rng)));
            ASSERT_EQ(leafQuery.distance(p), q.distance(p)) << "seed 11, point " << n;
            const Vec3 g = leafQuery.gradient(p), want = q.gradient(p);
            ASSERT_TRUE(g == want) << "seed 11, point " << n;
        }
        detail::IsoGrid grid;
        grid.frame = adf.frame;
        grid.level = adf.depth;
        grid.n = std::uint32_t(1) << grid.level;
        grid.spacing = adf.frame.size / double(grid.n);
        grid.isovalue = 0.0;
        const std::uint32_t blocks = std::max<std::uint32_t>(1, grid.n / 8);
        const detail::LeafLattice lattice(adf, grid, blocks);
        std::vector<float> values;
        std::uint64_t skipped = 0;
        for (std::uint32_t bz = 0; bz < blocks; ++bz)
            for (std::uint32_t by = 0; by < blocks; ++by)
                for (std::uint32_t bx = 0; bx < blocks; ++bx) {
                    const std::uint32_t block[3] = {bx, by, bz};
                    std::uint32_t lo[3], hi[3];
                    for (int a = 0; a < 3; ++a)
                        lo[a] = block[a] * 8, hi[a] = std::min(grid.n, lo[a] + 8);
                    lattice.sample(block, lo, hi, values);
                    std::size_t id = 0;
                    for (std::uint32_t k = lo[2]; k <= hi[2]; ++k)
                        for (std::uint32_t j = lo[1]; j <= hi[1]; ++j)
                            for (std::uint32_t i = lo[0]; i <= hi[0]; ++i, ++id) {
                                const float want = float(q.distance(grid.nodePosition(i, j, k)));
                                if (std::isinf(values[id])) {
                                    ++skipped;
                                    ASSERT_EQ(values[id] < 0, double(want) < grid.isovalue)
                                        << "node " << i << " " << j << " " << k;
                                } else {
                                    ASSERT_EQ(values[id], want)
                                        << "node " << i << " " << j << " " << k;
                                }
                            }
                }
        EXPECT_GT(skipped, 0u) << "no leaf was skipped: the test does not test that";
    }
}

TEST(Contour, RefusesBadOptions) {
    const Adf adf = buildShape("sphere", false);
    const auto message = [&](double adaptivity, double iso) {
        ContourOptions options;
        options.adaptivity = adaptivity;
        options.isovalue = iso;
        try {
            (void)contourAdf(adf, options);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_THAT(message(1.5, 0.0), HasSubstr("adaptivity must be in [0, 1], got 1.5"));
    EXPECT_THAT(message(-0.1, 0.0), HasSubstr("adaptivity must be in [0, 1]"));
    EXPECT_THAT(message(std::nan(""), 0.0), HasSubstr("adaptivity must be in [0, 1]"));
    EXPECT_THAT(message(0.0, INFINITY), HasSubstr("isovalue must be finite"));
    EXPECT_THAT(message(0.0, 5.0), HasSubstr("not closed inside the domain"));
    EXPECT_THAT(message(0.0, -5.0), HasSubstr("there is no iso-surface"));
}

} // namespace
