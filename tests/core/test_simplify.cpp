// Simplification after contouring (contourAdf with a tolerance, simplifyOnAdf): on analytic ADFs
// (sphere, box, torus; plain and crack-free) the mesh stays a closed oriented 2-manifold without
// self-intersections, holds the stated distance at the certified sample points against the ADF
// and against the exact shape, stays near it densely between them, keeps the box's edges and has
// far fewer triangles than the coarsest contour, even at a tolerance that lets collapses cut
// through the torus's tube; bad tolerances and inputs are refused.

#include "contour_test_util.h"

#include <adf/adf.h>
#include <adf/mesh/contour.h>
#include <adf/mesh/simplify.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace adf;
using ::testing::HasSubstr;

namespace {

struct Shape {
    const char* name;
    bool crackFree;
};

Adf buildShape(const std::string& name, bool crackFree) {
    BuildOptions options;
    options.maxError = 1e-3;
    options.maxDepth = 7;
    options.crackFree = crackFree;
    return buildAdf(*makeShape(name), options);
}

double spacingOf(const Adf& adf) {
    return adf.frame.size / double(std::uint64_t(1) << adf.depth);
}

class SimplifyShape : public ::testing::TestWithParam<Shape> {};

TEST_P(SimplifyShape, ClosedManifoldWithinTheToleranceOfTheAdfAndTheShape) {
    const Shape s = GetParam();
    const Adf adf = buildShape(s.name, s.crackFree);
    const double spacing = spacingOf(adf), bound = adf.bound.absolute;
    const auto field = makeShape(s.name);
    const auto shape = field->sampler();
    Query q(adf);
    const double volume = std::abs(enclosedVolume(contourAdf(adf)));
    for (const double spacings : {0.5, 1.5}) {
        const double tolerance = bound + spacings * spacing;
        SCOPED_TRACE(std::string(s.name) + " at tolerance " + std::to_string(tolerance));
        ContourOptions options;
        options.tolerance = tolerance;
        ContourReport report;
        const TriangleMesh mesh = contourAdf(adf, options, &report);
        test::expectContourHolds(adf, mesh, report);
        EXPECT_TRUE(report.simplified);
        EXPECT_GT(report.collapses, 0u);
        EXPECT_LE(double(report.triangles), 0.5 * double(report.contouredTriangles));
        EXPECT_EQ(test::selfIntersections(mesh), 0u);
        // What is certified: at the sample points the ADF within tolerance - bound, so the shape
        // within the tolerance; the report's figure is the largest of them.
        const test::SurfaceDeviation onAdf = test::surfaceDeviation(
            mesh, spacing, [&](const Vec3& p) { return q.distance(p); }, /*seed=*/11);
        EXPECT_LE(onAdf.atSamples, tolerance - bound + 1e-12) << "seed 11";
        EXPECT_NEAR(report.maxSampleResidual, onAdf.atSamples, 1e-12);
        const test::SurfaceDeviation onShape = test::surfaceDeviation(
            mesh, spacing, [&](const Vec3& p) { return shape->distance(p); }, /*seed=*/12);
        EXPECT_LE(onShape.atSamples, tolerance) << "seed 12";
        // Between sample points the slope of a distance keeps the error within half a spacing
        // more (measured, not certified); the tolerance is used, so a bound four times tighter
        // is broken (the check can fail).
        EXPECT_LE(onAdf.dense, tolerance - bound + 0.5 * spacing) << "seed 11";
        EXPECT_LE(onShape.dense, tolerance + 0.5 * spacing) << "seed 12";
        EXPECT_GT(onAdf.atSamples, 0.25 * (tolerance - bound));
        // The volume of a surface within the tolerance of the finest contour's: off by at most
        // its area times that and the contour's own bound.
        EXPECT_NEAR(enclosedVolume(mesh), volume, surfaceArea(mesh) * (tolerance + bound));
    }
}

INSTANTIATE_TEST_SUITE_P(Shapes, SimplifyShape,
                         ::testing::Values(Shape{"sphere", true}, Shape{"box", true},
                                           Shape{"torus", true}, Shape{"torus", false}),
                         [](const auto& p) {
                             return std::string(p.param.name) +
                                    (p.param.crackFree ? "_crack_free" : "_plain");
                         });

TEST(Simplify, KeepsTheBoxsEdgesAndFlatFacesCollapse) {
    const Adf adf = buildShape("box", true);
    ContourOptions options;
    options.tolerance = adf.bound.absolute + spacingOf(adf);
    ContourReport report;
    const TriangleMesh mesh = contourAdf(adf, options, &report);
    // The box's 12 edges, 4 * (0.8 + 0.6 + 0.4) long in all, stay edges bent by more than 60
    // degrees for almost all of their length (the ADF rounds the corners within a cell).
    const double edgeLength = 4.0 * (0.8 + 0.6 + 0.4);
    EXPECT_GE(test::sharpEdges(mesh, 60.0).length, 0.9 * edgeLength);
    // Six flat faces need few triangles.
    EXPECT_LT(report.triangles, 600u);
}

TEST(Simplify, ALargeToleranceLeavesNoSelfIntersection) {
    // A tolerance above the torus's minor radius lets collapses cut through the tube: at 0.15,
    // triangles cross unless the collapses that make them are refused, as they are here.
    const Adf adf = buildShape("torus", true);
    for (const double tolerance : {0.15, 0.25}) {
        SCOPED_TRACE("tolerance " + std::to_string(tolerance));
        ContourOptions options;
        options.tolerance = tolerance;
        ContourReport report;
        const TriangleMesh mesh = contourAdf(adf, options, &report);
        test::expectContourHolds(adf, mesh, report);
        EXPECT_EQ(test::selfIntersections(mesh), 0u);
        EXPECT_LT(report.triangles, 400u);
    }
}

TEST(Simplify, RefusesBadTolerancesAndMeshes) {
    const Adf adf = buildShape("sphere", true);
    const auto message = [&](double tolerance) {
        ContourOptions options;
        options.tolerance = tolerance;
        try {
            (void)contourAdf(adf, options);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    for (const double bad : {0.5 * adf.bound.absolute, -1.0, double(INFINITY)})
        EXPECT_THAT(message(bad), HasSubstr("the tolerance must be at least the ADF's bound"));
    // An open mesh (one triangle) cannot be simplified as a closed one.
    TriangleMesh open;
    open.points = {Vec3(0.5, 0, 0), Vec3(0, 0.5, 0), Vec3(0, 0, 0.5)};
    open.triangles = {{0, 1, 2}};
    SimplifyOptions options;
    options.tolerance = 1.0;
    try {
        (void)simplifyOnAdf(open, adf, options);
        ADD_FAILURE() << "an open mesh was accepted";
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("must be a closed, consistently oriented 2-manifold"));
    }
}

} // namespace
