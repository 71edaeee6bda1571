// The builder's promise, checked densely against the source: for each policy and several
// analytic fields, at >= 100,000 points uniform in the domain and >= 100,000 near the surface.

#include "core_test_util.h"

#include <adf/adf.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

using namespace adf;
using ::testing::HasSubstr;

namespace {

struct Case {
    const char* shape;
    Mode mode;
    double maxError;
    int maxDepth;
};

std::string name(const Case& c) {
    return std::string(c.shape) + "_" + modeName(c.mode);
}

class BoundProperty : public ::testing::TestWithParam<Case> {};

TEST_P(BoundProperty, ClaimedBoundHoldsUniformAndNearSurface) {
    const Case c = GetParam();
    const auto field = makeShape(c.shape);
    BuildOptions options;
    options.mode = c.mode;
    options.maxError = c.maxError;
    options.maxDepth = c.maxDepth;
    const Adf adf = buildAdf(*field, options);
    ASSERT_EQ(adf.bound.cappedLeaves, 0u) << "raise max depth for this case";
    EXPECT_DOUBLE_EQ(adf.bound.absolute, c.maxError);
    EXPECT_EQ(adf.bound.relative, c.mode == Mode::Superficial ? 0.1 : 0.0);

    test::expectClaimedBoundDensely(adf, *field, 4 * c.maxError, 7);
}

INSTANTIATE_TEST_SUITE_P(Shapes, BoundProperty,
                         ::testing::Values(Case{"sphere", Mode::Complete, 2e-3, 10},
                                           Case{"sphere", Mode::Superficial, 1e-3, 10},
                                           Case{"box", Mode::Complete, 2e-3, 10},
                                           Case{"box", Mode::Superficial, 1e-3, 10},
                                           Case{"torus", Mode::Complete, 2e-3, 10},
                                           Case{"torus", Mode::Superficial, 1e-3, 10},
                                           Case{"plate", Mode::Superficial, 1e-3, 10},
                                           Case{"capsule", Mode::Complete, 2e-3, 10}),
                         [](const auto& p) { return name(p.param); });

// With a lattice the bound is exact: no sampling slack is needed, and it still holds everywhere.
TEST(BuildLattice, BoundIsExactOnPiecewiseTrilinearSource) {
    const auto torus = makeTorus(Vec3(0.1, -0.2, 0.05), 0.6, 0.2, 0.15);
    const test::LatticeField grid(*torus, 0.02);
    for (Mode mode : {Mode::Complete, Mode::Superficial}) {
        BuildOptions options;
        options.mode = mode;
        options.maxError = 0.0005;
        options.maxDepth = 0; // derive: the finest cell is one lattice spacing
        // 16-bit codes round far below the tolerance of the node check below (8-bit codes and
        // their exact bound: test_quantize.cpp).
        options.voxelBits = ADF_VOXEL_BITS_16;
        const Adf adf = buildAdf(grid, options);
        EXPECT_TRUE(adf.bound.exact);
        EXPECT_NEAR(adf.frame.cellSize(adf.options.maxDepth), 0.02, 1e-12);
        // Domain corners land on lattice nodes.
        const Vec3 idx = (adf.frame.origin - grid.lattice()->origin) / 0.02;
        EXPECT_NEAR(idx.x, std::round(idx.x), 1e-6);
        EXPECT_NEAR(idx.z, std::round(idx.z), 1e-6);
        const auto pts = test::uniformPoints(adf.frame.box(), 150000, 11);
        const auto near = test::nearSurfacePoints(*torus, adf.frame.box(), 100000, 0.01, 12);
        const auto r1 = test::checkClaimedBound(adf, grid, pts);
        const auto r2 = test::checkClaimedBound(adf, grid, near);
        EXPECT_EQ(r1.violations, 0u) << modeName(mode) << ", seed 11: " << r1.describe();
        EXPECT_EQ(r2.violations, 0u) << modeName(mode) << ", seed 12: " << r2.describe();
        // Every leaf at the finest level reproduces the source samples exactly.
        auto s = grid.sampler();
        Query q(adf);
        int exactNodes = 0;
        for (int n = 0; n < 2000; ++n) {
            const Vec3 p = near[std::size_t(n)];
            const Vec3 node = glm::round((p - grid.lattice()->origin) / 0.02);
            const Vec3 pn = grid.lattice()->origin + node * 0.02;
            const double got = q.distance(pn);
            if (q.lastLevel() != adf.options.maxDepth) continue;
            EXPECT_NEAR(got, s->distance(pn), 1e-6);
            ++exactNodes;
        }
        EXPECT_GT(exactNodes, 100);
    }
}

TEST(BuildSuperficial, SmallerThanCompleteAndRefinesOnlyNearSurface) {
    const auto field = makeShape("torus");
    BuildOptions options;
    options.maxError = 1e-3;
    options.maxDepth = 10;
    options.mode = Mode::Complete;
    const Adf complete = buildAdf(*field, options);
    options.mode = Mode::Superficial;
    const Adf superficial = buildAdf(*field, options);
    EXPECT_LT(superficial.cellCount * 2, complete.cellCount)
        << superficial.cellCount << " vs " << complete.cellCount;
}

TEST(BuildDeep, Depth15SmallFeatureHasUniqueIdentifiers) {
    // A tiny sphere in a large domain: the tree must reach level 15 around it.
    const auto field = makeSphere(Vec3(0.123, -0.2, 0.31), 2e-4, 0.5);
    BuildOptions options;
    options.mode = Mode::Superficial;
    options.maxError = 2e-6;
    options.maxDepth = 16;
    const Octree tree = buildOctree(*field, options);
    EXPECT_GE(tree.depth, 15);
    std::set<std::uint64_t> ids;
    for (const auto& c : tree.cells) {
        const std::uint32_t base = 1u << c.coord.level;
        EXPECT_TRUE(
            ids.insert(cellKey(base + c.coord.x, base + c.coord.y, base + c.coord.z)).second);
    }
    const Adf adf = packOctree(tree, *field);
    Query q(adf);
    const auto near = test::nearSurfacePoints(
        *field, Box{Vec3(0.123, -0.2, 0.31) - 4e-4, Vec3(0.123, -0.2, 0.31) + 4e-4}, 20000, 1e-5,
        21);
    int deep = 0;
    for (const Vec3& p : near) {
        EXPECT_NEAR(q.distance(p), tree.sample(p), 0.0);
        deep += q.lastLevel() >= 15;
    }
    EXPECT_GT(deep, 1000);
    const auto r = test::checkClaimedBound(adf, *field, near);
    EXPECT_EQ(r.violations, 0u) << "seed 21: " << r.describe();
}

TEST(BuildCapped, BoundReportsWhatHoldsWhenDepthIsTooShallow) {
    const auto field = makeShape("box");
    BuildOptions options;
    options.mode = Mode::Complete;
    options.maxError = 1e-5;
    options.maxDepth = 4;
    const Adf adf = buildAdf(*field, options);
    EXPECT_GT(adf.bound.cappedLeaves, 0u);
    EXPECT_GT(adf.bound.absolute, options.maxError);
    EXPECT_THAT(adf.bound.how, HasSubstr("max depth 4"));
    const auto pts = test::uniformPoints(adf.frame.box(), 100000, 31);
    const auto r = test::checkClaimedBound(adf, *field, pts);
    EXPECT_EQ(r.violations, 0u) << "seed 31: " << r.describe();
}

TEST(BuildOptionsCheck, BadOptionsAreRejectedWithTheirName) {
    const auto field = makeShape("sphere");
    auto expectThrow = [&](BuildOptions o, const std::string& what) {
        try {
            (void)buildOctree(*field, o);
            ADD_FAILURE() << "no error for " << what;
        } catch (const InputError& e) {
            EXPECT_THAT(e.what(), HasSubstr(what));
        }
    };
    BuildOptions o;
    o.maxError = -1;
    expectThrow(o, "max error");
    o = {};
    o.maxError = std::nan("");
    expectThrow(o, "max error");
    o = {};
    o.maxDepth = 21;
    expectThrow(o, "max depth");
    o = {};
    o.relative = 1.5;
    expectThrow(o, "relative");
    o = {};
    o.samplesPerAxis = 4;
    expectThrow(o, "samples per axis");
    o = {};
    o.isovalue = INFINITY;
    expectThrow(o, "isovalue");
    EXPECT_THROW((void)makeSphere(Vec3(0.0), -1.0, 0.1), InputError);
    EXPECT_THROW((void)makeShape("teapot"), InputError);
}

// The catalogue is what makeShape does: each shape's defaults give the field of makeShape(name),
// a parameter given replaces its default, and a parameter the shape does not take or a wrong
// count of numbers is refused with the shape's own parameters named.
TEST(AnalyticShapes, CatalogueDefaultsAreMakeShapes) {
    const Vec3 p(0.11, -0.07, 0.05), centre(0.2, 0.0, -0.1);
    for (const auto& [name, params] : shapeCatalogue()) {
        SCOPED_TRACE(name);
        std::map<std::string, std::vector<double>> sizes;
        for (const ShapeParameter& q : params)
            if (q.name != "a" && q.name != "b") sizes[q.name] = q.defaults;
        EXPECT_EQ(makeShape(name, centre, sizes)->sampler()->distance(p),
                  makeShape(name, centre)->sampler()->distance(p));
    }
    EXPECT_NEAR(
        makeShape("sphere", Vec3(0.0), {{"radius", {0.25}}})->sampler()->distance(Vec3(0.5, 0, 0)),
        0.25, 1e-12);
    try {
        (void)makeShape("box", Vec3(0.0), {{"radius", {1.0}}});
        FAIL() << "a box took a radius";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("a box takes half_size; 'radius' does not apply"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW((void)makeShape("box", Vec3(0.0), {{"half_size", {1.0, 2.0}}}), InputError);
    EXPECT_THROW((void)makeShape("sphere", Vec3(0.0), {{"radius", {-1.0}}}), InputError);
}

TEST(BuildProgress, ReportsEveryLevelInOrder) {
    const auto field = makeShape("sphere");
    for (const bool crackFree : {false, true}) {
        BuildOptions options;
        options.maxDepth = 6;
        options.crackFree = crackFree;
        options.voxelBits = ADF_VOXEL_BITS_16; // 8-bit codes may split leaves after the descent
        std::vector<double> seen;
        std::vector<std::string> after; // stages reported after the descent
        const Octree tree = buildOctree(*field, options, [&](const char* stage, double f) {
            if (std::string(stage) == "subdivide" && after.empty())
                seen.push_back(f);
            else
                after.push_back(std::string(stage) + " " + std::to_string(f));
        });
        // One report as each level is done, the root's first: level l at (l + 1) /
        // (maxDepth + 1); then, crack-free, one when the repair of leaves at max depth is done.
        ASSERT_GE(tree.depth, 3) << "too shallow a tree to tell a skipped level";
        ASSERT_EQ(seen.size(), std::size_t(tree.depth) + 1)
            << "one report per level, levels 0.." << tree.depth;
        for (std::size_t l = 0; l < seen.size(); ++l)
            EXPECT_DOUBLE_EQ(seen[l], double(l + 1) / double(tree.options.maxDepth + 1))
                << "report " << l << " is not level " << l << "'s";
        const bool repaired = tree.bound.how.find("hang on were split") != std::string::npos;
        EXPECT_EQ(after, repaired ? std::vector<std::string>{"crack-free 1.000000"}
                                  : std::vector<std::string>{})
            << (crackFree ? "crack-free" : "plain");
        EXPECT_EQ(repaired, crackFree) << "the sphere at depth 6 has leaves to repair";
    }
}

} // namespace
