// The crossing tests and the grid of adf/mesh/triangle_grid.h. The remesher's test: pairs that
// cross are found, through a face, at a shared corner; neighbours in a flat patch, sharing a
// corner, an edge or nothing, are not (a false crossing blocks the remesher there). The
// simplifier's: a free edge through a face is found, a touch at a shared corner's fan is not. The
// grid returns every face near a box once, as it is now.

#include <adf/mesh/triangle_grid.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace adf {
namespace {

PlacedTriangle tri(std::uint32_t i, std::uint32_t j, std::uint32_t k, Vec3 a, Vec3 b, Vec3 c) {
    return {{i, j, k}, {a, b, c}};
}

TEST(TriangleCross, AFacePiercedByAnotherCrossesIt) {
    const PlacedTriangle flat = tri(0, 1, 2, {0, 0, 0}, {2, 0, 0}, {0, 2, 0});
    const PlacedTriangle through = tri(3, 4, 5, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {0.6, 0.4, 1});
    EXPECT_TRUE(trianglesCross(flat, through));
    EXPECT_TRUE(trianglesCross(through, flat));
    PlacedTriangle beside = through;
    for (Vec3& p : beside.p) p.x += 3.0;
    EXPECT_FALSE(trianglesCross(flat, beside));
    PlacedTriangle above = through;
    for (Vec3& p : above.p) p.z += 2.5;
    EXPECT_FALSE(trianglesCross(flat, above));
}

TEST(TriangleCross, ASharedCornerCountsOnlyBeyondIt) {
    const PlacedTriangle a = tri(0, 1, 2, {0, 0, 0}, {2, 0, 0}, {0, 2, 0});
    // Corner 0 shared; the other's far edge passes under a's interior and back up: a fold.
    const PlacedTriangle folded = tri(0, 3, 4, {0, 0, 0}, {1, 0.2, -0.5}, {0.2, 1, 0.5});
    EXPECT_TRUE(trianglesCross(a, folded));
    // The same corner, the other triangle standing apart.
    const PlacedTriangle apart = tri(0, 3, 4, {0, 0, 0}, {-1, -0.2, 0.5}, {-0.2, -1, -0.5});
    EXPECT_FALSE(trianglesCross(a, apart));
}

TEST(TriangleCross, FlatNeighboursDoNotCross) {
    // Patches of a triangulated 5 x 5 grid in nearly one plane, as on a flat face of fandisk
    // (points moved by up to 0.2 in the plane and 1e-9 off it, from a fixed linear congruential
    // sequence): neighbours share a corner, an edge or nothing, and none crosses another.
    std::uint64_t state = 12345;
    const auto next = [&state] { // in [-1, 1)
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return double(state >> 11) / double(1ull << 52) - 1.0;
    };
    constexpr int n = 5;
    for (int trial = 0; trial < 20; ++trial) {
        Vec3 p[n][n];
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                p[i][j] = Vec3(i + 0.2 * next(), j + 0.2 * next(), 1e-9 * next());
        std::vector<PlacedTriangle> patch;
        const auto id = [](int i, int j) { return std::uint32_t(i * n + j); };
        for (int i = 0; i + 1 < n; ++i)
            for (int j = 0; j + 1 < n; ++j) {
                patch.push_back(tri(id(i, j), id(i + 1, j), id(i + 1, j + 1), p[i][j], p[i + 1][j],
                                    p[i + 1][j + 1]));
                patch.push_back(tri(id(i, j), id(i + 1, j + 1), id(i, j + 1), p[i][j],
                                    p[i + 1][j + 1], p[i][j + 1]));
            }
        for (std::size_t x = 0; x < patch.size(); ++x)
            for (std::size_t y = 0; y < patch.size(); ++y) {
                if (x != y) {
                    EXPECT_FALSE(trianglesCross(patch[x], patch[y]))
                        << trial << ": " << x << ", " << y;
                }
            }
    }
    // A triangle sharing an edge is never reported, even folded flat onto its neighbour.
    const PlacedTriangle a = tri(0, 1, 2, Vec3(0.0), {1, 0, 0}, {0, 1, 0});
    const PlacedTriangle onto = tri(1, 2, 7, {1, 0, 0}, {0, 1, 0}, {0.1, 0.1, 0.0});
    EXPECT_FALSE(trianglesCross(a, onto));
}

TEST(TriangleCross, TheSimplifiersTestSkipsEdgesFromSharedCornersAndTouches) {
    const PlacedTriangle flat = tri(0, 1, 2, {0, 0, 0}, {2, 0, 0}, {0, 2, 0});
    const PlacedTriangle through = tri(3, 4, 5, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {0.6, 0.4, 1});
    EXPECT_TRUE(freeEdgeCrosses(flat, through));
    EXPECT_TRUE(freeEdgeCrosses(through, flat));
    // The same edge from a corner both share: never tested.
    const PlacedTriangle fromShared = tri(0, 4, 5, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {0.6, 0.4, 1});
    EXPECT_FALSE(freeEdgeCrosses(flat, fromShared));
    // An edge through a point of the other's edge: a touch, which the simplifier's strict test
    // lets pass and the remesher's closed one does not.
    const PlacedTriangle touching = tri(6, 7, 8, {1, 0, -1}, {1, 0, 1}, {1, -3, 0});
    EXPECT_FALSE(freeEdgeCrosses(flat, touching));
    EXPECT_TRUE(trianglesCross(flat, touching));
}

TEST(TriangleGrid, NearReturnsEveryOverlappingFaceOnce) {
    TriangleGrid grid(0.5);
    const PlacedTriangle small = tri(0, 1, 2, {0.1, 0.1, 0.1}, {0.3, 0.1, 0.1}, {0.1, 0.3, 0.1});
    const PlacedTriangle large = tri(3, 4, 5, {-1, -1, -1}, {2, -1, 0}, {-1, 2, 1});
    const PlacedTriangle far = tri(6, 7, 8, {5, 5, 5}, {5.2, 5, 5}, {5, 5.2, 5});
    grid.insert(0, small.box());
    grid.insert(1, large.box());
    grid.insert(2, far.box());
    grid.insert(1, large.box()); // again, as after a change
    std::vector<std::uint32_t> faces;
    grid.near(small.box(), faces);
    std::sort(faces.begin(), faces.end());
    EXPECT_EQ(faces, (std::vector<std::uint32_t>{0, 1}));
    grid.near(far.box(), faces);
    EXPECT_EQ(faces, (std::vector<std::uint32_t>{2}));
    grid.near(Box{Vec3(10.0), Vec3(11.0)}, faces);
    EXPECT_TRUE(faces.empty());
    grid.reset(0.25);
    grid.near(small.box(), faces);
    EXPECT_TRUE(faces.empty());
}

TEST(TriangleGrid, NearReturnsFacesAsTheyAreNow) {
    TriangleGrid grid(0.5);
    const PlacedTriangle here = tri(0, 1, 2, {0.1, 0.1, 0.1}, {0.3, 0.1, 0.1}, {0.1, 0.3, 0.1});
    const PlacedTriangle there = tri(0, 1, 2, {3.1, 3.1, 3.1}, {3.3, 3.1, 3.1}, {3.1, 3.3, 3.1});
    grid.insert(0, here.box());
    grid.insert(1, here.box());
    grid.insert(0, there.box()); // face 0 moved
    grid.remove(1);              // face 1 is gone
    std::vector<std::uint32_t> faces;
    grid.near(here.box(), faces);
    EXPECT_TRUE(faces.empty());
    grid.near(there.box(), faces);
    EXPECT_EQ(faces, (std::vector<std::uint32_t>{0}));
    // A box that shares the moved face's cells but not its box finds nothing.
    grid.near(Box{Vec3(3.4), Vec3(3.45)}, faces);
    EXPECT_TRUE(faces.empty());
}

} // namespace
} // namespace adf
