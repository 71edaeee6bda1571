// Generalised winding numbers: the hierarchy against the exact sum, closed meshes against a ray
// parity count, and the gradient bound against finite differences, on the CGAL meshes.

#include "../test_util.h"

#include <adf/core/error.h>
#include <adf/mesh/mesh_io.h>
#include <adf/mesh/winding_number.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

namespace adf {
namespace {

using test::kMeshes;
using test::messageOf;
using ::testing::HasSubstr;

Box boundsOf(const TriangleMesh& m) {
    Box b{m.points[0], m.points[0]};
    for (const Vec3& p : m.points) b.min = glm::min(b.min, p), b.max = glm::max(b.max, p);
    return b;
}

/// Random points in @p box grown by @p grow of its size on every side.
std::vector<Vec3> randomPoints(const Box& box, double grow, int count, unsigned seed) {
    std::mt19937 rng(seed);
    const Vec3 lo = box.min - grow * box.size(), hi = box.max + grow * box.size();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Vec3> out;
    for (int i = 0; i < count; ++i) out.push_back(lo + Vec3(u(rng), u(rng), u(rng)) * (hi - lo));
    return out;
}

/// Crossings of the ray from @p p along a fixed irrational direction with @p m's triangles
/// (Moller-Trumbore): odd = inside a closed mesh, whatever its orientation.
int crossings(const TriangleMesh& m, const Vec3& p) {
    const Vec3 dir = glm::normalize(Vec3(1.0, 0.3183098861837907, 0.2718281828459045));
    int n = 0;
    for (const auto& t : m.triangles) {
        const Vec3 a = m.points[t[0]], e1 = m.points[t[1]] - a, e2 = m.points[t[2]] - a;
        const Vec3 h = glm::cross(dir, e2);
        const double det = glm::dot(e1, h);
        if (std::abs(det) < 1e-300) continue;
        const Vec3 s = p - a;
        const double u = glm::dot(s, h) / det;
        if (u < 0.0 || u > 1.0) continue;
        const Vec3 q = glm::cross(s, e1);
        const double v = glm::dot(dir, q) / det;
        if (v < 0.0 || u + v > 1.0) continue;
        if (glm::dot(e2, q) / det > 0.0) ++n;
    }
    return n;
}

/// The CGAL meshes with boundary or non-manifold edges (decided by meshTopology, not by name)
/// of at most @p maxTriangles triangles.
std::vector<std::string> openMeshes(std::size_t maxTriangles) {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(kMeshes)) {
        const std::string path = e.path().string();
        if (!isMeshPath(path)) continue;
        TriangleMesh m;
        try {
            m = readMesh(path);
        } catch (const std::exception&) {
            continue; // the data holds deliberately broken files (test_mesh_io.cpp)
        }
        if (m.triangles.size() <= maxTriangles && !meshTopology(m).isClosed()) out.push_back(path);
    }
    std::sort(out.begin(), out.end());
    return out;
}

TEST(WindingNumber, ClosedMeshIsOneInsideZeroOutside) {
    for (const char* name : {"knot1.off", "fandisk.off", "sphere.ply"}) {
        const TriangleMesh m = readMesh(kMeshes + "/" + name);
        ASSERT_TRUE(meshTopology(m).isClosed()) << name;
        const WindingNumbers w(m);
        int inside = 0;
        for (const Vec3& p : randomPoints(boundsOf(m), 0.1, 400, /*seed=*/11)) {
            const bool in = crossings(m, p) % 2 == 1;
            inside += in;
            const double exact = exactWindingNumber(m, p);
            // An orientation the file may have either way: |w| is 1 inside.
            ASSERT_NEAR(std::abs(exact), in ? 1.0 : 0.0, 1e-6)
                << name << ", seed 11, " << p.x << " " << p.y << " " << p.z;
            ASSERT_NEAR(w.at(p), exact, WindingNumbers::kDefaultTolerance)
                << name << ", seed 11, " << p.x << " " << p.y << " " << p.z;
        }
        EXPECT_GT(inside, 10) << name; // the points test both sides
        EXPECT_LT(inside, 390) << name;
    }
}

TEST(WindingNumber, HierarchyMatchesExactSumOnOpenMeshes) {
    const std::vector<std::string> open = openMeshes(60000);
    ASSERT_GE(open.size(), 5u) << "the CGAL data should hold open meshes";
    double worstOfAll = 0.0;
    for (const std::string& path : open) {
        const TriangleMesh m = readMesh(path);
        const WindingNumbers w(m);
        double worst = 0.0;
        // Half the points near the surface (at vertices, nudged), where the exact near field
        // matters, half anywhere around the mesh.
        std::vector<Vec3> points = randomPoints(boundsOf(m), 0.2, 60, /*seed=*/5);
        std::mt19937 rng(5);
        const double nudge = 1e-3 * longestSide(m);
        std::normal_distribution<double> g(0.0, nudge);
        for (int i = 0; i < 60; ++i)
            points.push_back(m.points[rng() % m.points.size()] + Vec3(g(rng), g(rng), g(rng)));
        for (const Vec3& p : points)
            worst = std::max(worst, std::abs(w.at(p) - exactWindingNumber(m, p)));
        EXPECT_LE(worst, WindingNumbers::kDefaultTolerance) << path << ", seed 5";
        worstOfAll = std::max(worstOfAll, worst);
    }
    std::printf("[ figures  ] %zu open meshes: largest |fast - exact| %.4f at beta %g\n",
                open.size(), worstOfAll, WindingNumbers::kDefaultBeta);
}

TEST(WindingNumber, LargerBetaIsMoreAccurate) {
    const TriangleMesh m = readMesh(kMeshes + "/elephant-with-holes.off");
    const std::vector<Vec3> points = randomPoints(boundsOf(m), 0.1, 200, /*seed=*/3);
    double err[2] = {0.0, 0.0};
    const double betas[2] = {1.5, 4.0};
    for (int k = 0; k < 2; ++k) {
        const WindingNumbers w(m, betas[k]);
        for (const Vec3& p : points) err[k] += std::abs(w.at(p) - exactWindingNumber(m, p));
    }
    EXPECT_LT(err[1], 0.5 * err[0]) << "seed 3";
    EXPECT_GT(err[0], 0.0) << "beta 1.5 approximates some clusters";
}

TEST(WindingNumber, GradientBoundHoldsByFiniteDifferences) {
    const TriangleMesh m = readMesh(kMeshes + "/elephant-with-holes.off");
    const WindingNumbers w(m, 8.0); // accurate enough for differences
    const Box b = boundsOf(m);
    const double h = 0.05 * longestSide(m), step = 1e-4 * longestSide(m);
    int bounded = 0;
    for (const Vec3& c : randomPoints(b, 0.5, 200, /*seed=*/9)) {
        const Box box{c - Vec3(h), c + Vec3(h)};
        const double bound = w.gradientBound(box, 1e30);
        if (!std::isfinite(bound)) continue;
        ++bounded;
        Vec3 grad;
        for (int a = 0; a < 3; ++a) {
            Vec3 d(0.0);
            d[a] = step;
            grad[a] = (w.at(c + d) - w.at(c - d)) / (2.0 * step);
        }
        EXPECT_LE(glm::length(grad), bound * 1.01 + 1e-9) << "seed 9, " << c.x << " " << c.y;
    }
    EXPECT_GT(bounded, 50); // most boxes are off the surface
    // A box on the surface has no finite bound; a low cap stops the walk.
    EXPECT_TRUE(std::isinf(w.gradientBound(Box{m.points[0], m.points[0]}, 1e30)));
    EXPECT_TRUE(std::isinf(w.gradientBound(Box{b.max + b.size(), b.max + 2.0 * b.size()}, 0.0)));
}

TEST(WindingNumberBadInput, BetaAndIndices) {
    TriangleMesh m;
    m.points = {Vec3(0.0), Vec3(1.0, 0.0, 0.0), Vec3(0.0, 1.0, 0.0)};
    m.triangles = {{0, 1, 2}};
    EXPECT_THAT(messageOf([&] { (void)WindingNumbers(m, 0.5); }),
                HasSubstr("beta must be a finite number >= 1, not 0.5"));
    EXPECT_THROW((void)WindingNumbers(m, std::nan("")), InputError);
    m.triangles.push_back({0, 1, 7});
    EXPECT_THAT(messageOf([&] { (void)WindingNumbers(m); }),
                HasSubstr("triangle 1 names point 7 of 3"));
    EXPECT_THROW((void)exactWindingNumber(m, Vec3(0.0)), InputError);
    EXPECT_EQ(WindingNumbers(TriangleMesh{}).at(Vec3(0.0)), 0.0);
}

} // namespace
} // namespace adf
