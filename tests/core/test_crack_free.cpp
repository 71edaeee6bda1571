// Crack-free reconstruction (BuildOptions::crackFree): the distance is continuous across every
// face between leaves of different sizes, the claimed bound still holds densely, and the exact
// crack measure (measureContinuity) agrees with jumps sampled independently across faces.

#include "core_test_util.h"

#include <adf/adf.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <random>

using namespace adf;

namespace {

/// The largest jump of the packed reconstruction sampled across leaf faces: @p n random points
/// on random faces of random leaves, each queried a hair inside and a hair outside the face.
double sampledFaceJump(const Adf& adf, int n, std::uint32_t seed) {
    std::vector<PackedCell> leaves;
    for (const PackedCell& c : adf.decodeCells())
        if (c.isLeaf()) leaves.push_back(c);
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::size_t> pick(0, leaves.size() - 1);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Query q(adf);
    double worst = 0.0;
    const double hair = 1e-9 * adf.frame.size;
    for (int i = 0; i < n; ++i) {
        const PackedCell& c = leaves[pick(rng)];
        const int axis = int(rng() % 3), side = int(rng() % 2);
        Vec3 f(u(rng), u(rng), u(rng));
        f[axis] = side;
        const double h = adf.frame.cellSize(c.level);
        Vec3 p = adf.frame.origin + (Vec3(c.coord[0], c.coord[1], c.coord[2]) + f) * h;
        Vec3 e(0.0);
        e[axis] = hair;
        if ((p - e)[axis] <= adf.frame.origin[axis] ||
            (p + e)[axis] >= adf.frame.origin[axis] + adf.frame.size)
            continue; // a face on the domain's boundary has no other side
        // The distance is 1-Lipschitz and the reconstruction's gradient at most a few times
        // that: over 2 hairs it moves by ~1e-8 of a cell, far below any crack.
        worst = std::max(worst, std::abs(q.distance(p + e) - q.distance(p - e)));
    }
    return worst;
}

struct Case {
    const char* shape;
    Mode mode;
    double maxError;
};

class CrackFree : public ::testing::TestWithParam<Case> {};

TEST_P(CrackFree, NoJumpAcrossFacesAndTheBoundStillHolds) {
    const Case c = GetParam();
    const auto field = makeShape(c.shape);
    BuildOptions options;
    options.mode = c.mode;
    options.maxError = c.maxError;
    options.maxDepth = 10;
    options.crackFree = false;
    const Adf cracked = buildAdf(*field, options);
    options.crackFree = true;
    const Adf adf = buildAdf(*field, options);
    EXPECT_FALSE(cracked.options.crackFree);
    EXPECT_TRUE(adf.options.crackFree);

    // Without the constraint the paper's reconstruction has cracks, and both measures see them.
    const Continuity before = measureContinuity(cracked);
    EXPECT_GT(before.cracked, 0u);
    EXPECT_GT(before.largestJump, 0.05 * c.maxError);
    EXPECT_GT(sampledFaceJump(cracked, 20000, 3), 0.01 * c.maxError);
    EXPECT_LE(sampledFaceJump(cracked, 20000, 3), before.largestJump * (1 + 1e-6) + 1e-12)
        << "a sampled jump exceeds the exact measure";

    // With it, what is left is rounding (of floats, and of voxel codes at T-junctions), measured
    // exactly and sampled.
    const Continuity after = measureContinuity(adf);
    EXPECT_GT(after.junctions, 0u) << "no leaves of different sizes: nothing was tested";
    EXPECT_LE(after.largestExcess, 0.0) << "largest jump " << after.largestJump;
    EXPECT_LE(sampledFaceJump(adf, 20000, 3), after.largestJump + 1e-8 * adf.frame.size);
    // What `adf check` relies on: a crack-free ADF whose stored corners disagree (copies of one
    // position in different blocks) is caught.
    // Copies moved by whole code steps, beyond any rounding the measure allows.
    double unit = 1e-3 * c.maxError;
    for (const auto& d : adf.decode) unit = std::max(unit, double(d.step));
    Adf broken = adf;
    for (std::size_t i = 0; i < broken.voxels.size(); ++i)
        broken.voxels[i] += float(unit * double(i % 7));
    EXPECT_GT(measureContinuity(broken).largestExcess, 0.0);

    // The bound is checked again after constraining: it holds densely, as claimed.
    EXPECT_EQ(adf.bound.cappedLeaves, 0u);
    EXPECT_DOUBLE_EQ(adf.bound.absolute, c.maxError);
    test::expectClaimedBoundDensely(adf, *field, 4 * c.maxError, 21);
}

INSTANTIATE_TEST_SUITE_P(Shapes, CrackFree,
                         ::testing::Values(Case{"sphere", Mode::Superficial, 1e-3},
                                           Case{"box", Mode::Complete, 2e-3},
                                           Case{"torus", Mode::Superficial, 1e-3},
                                           Case{"capsule", Mode::Complete, 2e-3}),
                         [](const auto& p) {
                             return std::string(p.param.shape) + "_" + modeName(p.param.mode);
                         });

// Where the depth runs out, a constrained leaf at max depth cannot be split to meet the policy:
// the larger leaves it hangs on are split instead (the repair rounds), and the result is still
// continuous and within the bound it claims.
TEST(CrackFreeRepair, LeavesAtMaxDepthSplitTheLeavesTheyHangOn) {
    const auto field = makeShape("sphere");
    BuildOptions options;
    options.maxDepth = 5;
    options.crackFree = true;
    const Adf adf = buildAdf(*field, options);
    EXPECT_NE(adf.bound.how.find("at max depth hang on were split"), std::string::npos)
        << "the repair did not run: " << adf.bound.how;
    EXPECT_LE(measureContinuity(adf).largestExcess, 0.0);
    test::expectClaimedBoundDensely(adf, *field, 4 * adf.bound.absolute, 23);
}

// On a lattice source the check after constraining is as exact as the descent's.
TEST(CrackFreeLattice, BoundIsExactOnPiecewiseTrilinearSource) {
    const auto torus = makeTorus(Vec3(0.1, -0.2, 0.05), 0.6, 0.2, 0.15);
    const test::LatticeField grid(*torus, 0.02);
    for (Mode mode : {Mode::Complete, Mode::Superficial}) {
        BuildOptions options;
        options.mode = mode;
        options.maxError = 0.0005;
        options.maxDepth = 0;
        options.crackFree = true;
        const Adf adf = buildAdf(grid, options);
        EXPECT_TRUE(adf.bound.exact);
        EXPECT_LE(measureContinuity(adf).largestExcess, 0.0) << modeName(mode);
        const auto pts = test::uniformPoints(adf.frame.box(), 150000, 31);
        const auto near = test::nearSurfacePoints(*torus, adf.frame.box(), 100000, 0.01, 32);
        const auto r1 = test::checkClaimedBound(adf, grid, pts);
        const auto r2 = test::checkClaimedBound(adf, grid, near);
        EXPECT_EQ(r1.violations, 0u) << modeName(mode) << ": " << r1.describe();
        EXPECT_EQ(r2.violations, 0u) << modeName(mode) << ": " << r2.describe();
    }
}

// The constraint rounds split cells in an order that must not depend on the threads.
TEST(CrackFreeDeterminism, SameDigestOnOneThreadAndMany) {
    const auto field = makeShape("torus");
    BuildOptions options;
    options.maxError = 1e-3;
    options.crackFree = true;
    std::string many, one;
    {
        const Adf adf = buildAdf(*field, options);
        many = digestHex(contentDigest(adf));
        EXPECT_EQ(digestHex(contentDigest(buildAdf(*field, options))), many);
    }
    {
        tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        one = digestHex(contentDigest(buildAdf(*field, options)));
    }
    EXPECT_EQ(one, many);
}

} // namespace
