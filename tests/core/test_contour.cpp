// contourAdf: the iso-surface of analytic ADFs (sphere, box, torus; plain and crack-free) as a
// closed oriented 2-manifold whose vertices lie on the ADF's iso-surface, enclosing the shape's
// volume, keeping the box's edges; adaptivity lowers the triangle count without breaking any of
// that; the isovalue moves the surface; bad options are refused.

#include "contour_test_util.h"

#include <adf/adf.h>
#include <adf/mesh/contour.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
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
