// Empty-space skipping of the cell walk (src/render/trace/include/adf/trace/empty_space.h): what it
// skips holds no point of the reconstruction at or below the value, checked at many points against
// adf::Query (the reconstruction the walk draws), and skipping changes no hit while visiting fewer
// cells.

#include "render_test_util.h"

#include <adf/trace/camera.h>
#include <adf/trace/cpu_tracer.h>
#include <adf/trace/empty_space.h>
#include <adf/trace/trace_setup.h>

#include <adf/gpu/ray_cell.h>

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>

using namespace adf;
using namespace adf::render;
using adf::test::Shape;

namespace {

const Shape kShapes[] = {Shape::SphereComplete, Shape::SphereSuperficial, Shape::BoxComplete,
                         Shape::Torus};

/// Values to test: the isovalue 0 and offsets across the ADF's range.
std::vector<double> valuesOf(const ValueRange& range) {
    return {0.0, range.min + 0.25 * (range.max - range.min), 0.1 * range.max, range.min + 1e-6};
}

/// Calls @p check(shape, adf, range, query, v) for every test shape and value.
template <typename Check> void forEachShapeAndValue(Check check) {
    for (const Shape shape : kShapes) {
        const Adf& adf = test::testAdf(shape);
        const ValueRange range = voxelRange(adf);
        Query query(adf);
        for (const double v : valuesOf(range)) check(shape, adf, range, query, v);
    }
}

TEST(EmptySpace, SublevelBoxHoldsEveryPointAtOrBelowItsValue) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    forEachShapeAndValue(
        [&](Shape shape, const Adf& adf, const ValueRange& range, Query& query, double v) {
            const Box box = range.sublevel.at(v);
            std::size_t below = 0;
            for (int i = 0; i < 100000; ++i) {
                const Vec3 p(u(rng), u(rng), u(rng));
                if (query.distance(adf.frame.toWorld(p)) > v) continue;
                ++below;
                ASSERT_TRUE(box.contains(p)) << "value " << v << " at (" << p.x << ", " << p.y
                                             << ", " << p.z << ") is outside its sublevel box";
            }
            if (v != 0.0) return;
            EXPECT_GT(below, 0u);
            // it is worth having: the surface's box is well inside the root cube (0.15-0.54 of its
            // volume for these shapes)
            const Vec3 side = box.size();
            std::printf("  shape %d: the isovalue's box is %.3f of the cube\n", int(shape),
                        side.x * side.y * side.z);
            EXPECT_LT(side.x * side.y * side.z, 0.75) << "shape " << int(shape);
            EXPECT_TRUE(range.sublevel.at(range.min - 1.0).isEmpty());
        });
}

TEST(EmptySpace, SkippedCubesHoldNoPointAtOrBelowTheIsovalue) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    forEachShapeAndValue(
        [&](Shape shape, const Adf& adf, const ValueRange& range, Query& query, double iso) {
            const EmptyTable levels = emptyLevels(range.subtrees, iso);
            ASSERT_EQ(levels.size(), adf.cells.size());
            // every distinct cube the table names (empty ancestors, and leaves whose corners all
            // exceed the isovalue; a cell with children is left whole only at an LOD cap, where
            // the reconstruction is its corners'), densely sampled
            std::set<std::tuple<int, std::uint32_t, std::uint32_t, std::uint32_t>> cubes;
            std::size_t ancestors = 0, cells = 0;
            for (const PackedCell& c : adf.decodeCells()) {
                if (c.slot == ADF_ROOT_SLOT) continue;
                const std::uint16_t e = levels[c.slot];
                if (c.isLeaf() &&
                    gpu::adf_emptyChild(e, gpu::adf_octant(c.coord[0], c.coord[1], c.coord[2]))) {
                    cubes.insert({c.level, c.coord[0], c.coord[1], c.coord[2]});
                    ++cells;
                }
                if (gpu::adf_emptyLevel(e) == ADF_NO_SKIP) continue;
                const int l = int(gpu::adf_emptyLevel(e));
                ASSERT_LT(l, c.level);
                const std::uint32_t shift = std::uint32_t(c.level - l);
                cubes.insert({l, c.coord[0] >> shift, c.coord[1] >> shift, c.coord[2] >> shift});
                ++ancestors;
            }
            if (iso == 0.0) {
                EXPECT_GT(ancestors, 0u) << "shape " << int(shape);
                EXPECT_GT(cells, 0u) << "shape " << int(shape);
            }
            for (const auto& [l, x, y, z] : cubes) {
                const double side = 1.0 / double(1u << l);
                for (int i = 0; i < 200; ++i) {
                    const Vec3 p((x + u(rng)) * side, (y + u(rng)) * side, (z + u(rng)) * side);
                    ASSERT_GT(query.distance(adf.frame.toWorld(p)), iso)
                        << "a skipped level-" << l << " cube holds a point at or below " << iso;
                }
            }
        });
}

TEST(EmptySpace, SkippingChangesNoHitAndVisitsFewerCells) {
    for (const Shape shape : kShapes) {
        const Adf& adf = test::testAdf(shape);
        for (const View view : {View::Front, View::Iso}) {
            const Camera cam = cameraFor(surfaceBox(adf), view);
            CpuTracer skipping(adf), walking(adf);
            skipping.setPrecision(TracePrecision::Double);
            walking.setPrecision(TracePrecision::Double);
            walking.setSkipEmptySpace(false);
            const Image a = skipping.render(cam, {}, 96, 96);
            const Image b = walking.render(cam, {}, 96, 96);
            double cellsA = 0.0, cellsB = 0.0;
            for (std::size_t i = 0; i < a.pixelCount(); ++i) {
                ASSERT_EQ(a.isHit(i), b.isHit(i)) << "pixel " << i;
                if (a.isHit(i)) {
                    EXPECT_NEAR(a.depth[i], b.depth[i], 1e-5 * adf.frame.size);
                }
                cellsA += a.iterations[i];
                cellsB += b.iterations[i];
            }
            std::printf("  shape %d view %d: %.2f cells a ray skipping, %.2f walking\n", int(shape),
                        int(view), cellsA / double(a.pixelCount()),
                        cellsB / double(b.pixelCount()));
            EXPECT_LT(cellsA, 0.8 * cellsB);
        }
    }
}

} // namespace
