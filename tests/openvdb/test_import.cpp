// Importing VDB level sets: every rejection has its message, double grids are accepted, and the
// band extension covers the domain, keeps the band's values and is accurate.

#include "vdb_test_util.h"

#include <adf/core/error.h>
#include <adf/openvdb/vdb.h>

#include <openvdb/math/Maps.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace adf;
using namespace adf::test;
using ::testing::AllOf;
using ::testing::AnyOf;
using ::testing::HasSubstr;

namespace {

openvdb::FloatGrid::Ptr sphere(float radius = 10.f, float voxel = 0.5f, const char* name = "ls") {
    vdb::initializeOpenVdb();
    auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, openvdb::Vec3f(0.f),
                                                                      voxel, 3.f);
    g->setName(name);
    return g;
}

std::string importMessage(const std::string& path, const std::string& grid = {},
                          const vdb::ExtendOptions& extend = {}) {
    return messageOf([&] { (void)vdb::importLevelSet(path, grid, extend); });
}

} // namespace

TEST(ImportBadInput, NotAVdbFile) {
    TempDir dir;
    std::ofstream(dir.file("text.vdb")) << "this is not a VDB file\n";
    EXPECT_THAT(importMessage(dir.file("text.vdb")),
                HasSubstr("importLevelSet: text.vdb is not a VDB file or is truncated"));
    EXPECT_THROW((void)vdb::importLevelSet(dir.file("text.vdb")), FormatError);
    EXPECT_THROW((void)vdb::importLevelSet(dir.file("missing.vdb")), IoError);
    EXPECT_THAT(importMessage(dir.file("missing.vdb")), HasSubstr("no such file"));
}

TEST(ImportBadInput, TruncatedFileAtManyLengths) {
    TempDir dir;
    writeVdb(dir.file("full.vdb"), {sphere()});
    std::ifstream in(dir.file("full.vdb"), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 1000u);
    for (std::size_t len : {std::size_t(0), std::size_t(7), std::size_t(64), std::size_t(300),
                            bytes.size() / 2, bytes.size() - 100}) {
        const std::string path = dir.file("cut.vdb");
        std::ofstream(path, std::ios::binary | std::ios::trunc)
            .write(bytes.data(), std::streamsize(len));
        const std::string m = importMessage(path);
        EXPECT_THAT(m, HasSubstr("cut.vdb")) << "length " << len;
        EXPECT_THAT(m, AnyOf(HasSubstr("truncated"), HasSubstr("not a VDB"))) << "length " << len;
    }
}

TEST(ImportBadInput, GridSelection) {
    TempDir dir;
    auto fog = sphere(5.f, 0.5f, "density");
    fog->setGridClass(openvdb::GRID_FOG_VOLUME);
    writeVdb(dir.file("two.vdb"), {sphere(10.f, 0.5f, "a"), sphere(8.f, 0.5f, "b"), fog});
    EXPECT_THAT(importMessage(dir.file("two.vdb")),
                AllOf(HasSubstr("two.vdb holds 2 level sets ('a', 'b')"), HasSubstr("--grid")));
    EXPECT_THAT(importMessage(dir.file("two.vdb"), "c"),
                AllOf(HasSubstr("has no grid 'c'"), HasSubstr("'a', 'b'")));
    EXPECT_THAT(importMessage(dir.file("two.vdb"), "density"),
                HasSubstr("grid 'density' in two.vdb is a fog volume; expected a level set"));
    writeVdb(dir.file("fog.vdb"), {fog});
    EXPECT_THAT(importMessage(dir.file("fog.vdb")),
                AllOf(HasSubstr("fog.vdb holds no level set"), HasSubstr("'density' (float, fog")));
    // Named, the right one is read.
    const vdb::ImportedField b = vdb::importLevelSet(dir.file("two.vdb"), "b");
    EXPECT_EQ(b.source.gridName, "b");
    EXPECT_DOUBLE_EQ(b.source.voxelSize, 0.5);
}

TEST(ImportBadInput, ClassesAndValueTypes) {
    TempDir dir;
    auto unknown = sphere(5.f, 0.5f, "plain");
    unknown->setGridClass(openvdb::GRID_UNKNOWN);
    auto vec = openvdb::Vec3SGrid::create();
    vec->setName("velocity");
    vec->setGridClass(openvdb::GRID_LEVEL_SET);
    vec->tree().setValue(openvdb::Coord(0), openvdb::Vec3s(1.f));
    auto ints = openvdb::Int32Grid::create();
    ints->setName("ids");
    ints->setGridClass(openvdb::GRID_LEVEL_SET);
    ints->tree().setValue(openvdb::Coord(0), 3);
    writeVdb(dir.file("mixed.vdb"), {unknown, vec, ints});
    EXPECT_THAT(importMessage(dir.file("mixed.vdb"), "plain"),
                HasSubstr("grid 'plain' in mixed.vdb is of class 'unknown'; expected a level set"));
    EXPECT_THAT(importMessage(dir.file("mixed.vdb"), "velocity"),
                HasSubstr("grid 'velocity' in mixed.vdb holds vec3s values; expected a float or "
                          "double level set"));
    EXPECT_THAT(importMessage(dir.file("mixed.vdb"), "ids"), HasSubstr("holds int32 values"));
    EXPECT_THROW((void)vdb::importLevelSet(dir.file("mixed.vdb"), "ids"), InputError);
}

TEST(Import, DoubleGridIsConverted) {
    TempDir dir;
    auto d = openvdb::tools::createLevelSetSphere<openvdb::DoubleGrid>(6.0, openvdb::Vec3d(1.0),
                                                                       0.25, 3.0);
    d->setName("dbl");
    writeVdb(dir.file("double.vdb"), {d});
    const vdb::ImportedField f = vdb::importLevelSet(dir.file("double.vdb"));
    EXPECT_EQ(f.source.gridName, "dbl");
    auto s = f.field->sampler();
    EXPECT_NEAR(s->distance(Vec3(1.0 + 6.0, 1.0, 1.0)), 0.0, 0.02);
    // The centre, 24 voxels inside the 3-voxel band: fast sweeping is first-order accurate there.
    EXPECT_NEAR(s->distance(Vec3(1.0, 1.0, 1.0)), -6.0, 1.5 * 0.25);
}

TEST(ImportBadInput, Transforms) {
    TempDir dir;
    auto nonUniform = sphere(5.f, 0.5f, "stretched");
    nonUniform->setTransform(std::make_shared<openvdb::math::Transform>(
        std::make_shared<openvdb::math::ScaleMap>(openvdb::Vec3d(0.5, 1.0, 0.5))));
    auto rotated = sphere(5.f, 0.5f, "rotated");
    rotated->transform().postRotate(0.3, openvdb::math::Z_AXIS);
    auto frustum = sphere(5.f, 0.5f, "frustum");
    frustum->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(-10), openvdb::Vec3d(10)), 0.5, 10.0, 0.5));
    auto huge = sphere(5.f, 0.5f, "huge");
    huge->setTransform(openvdb::math::Transform::createLinearTransform(1e6));
    writeVdb(dir.file("xf.vdb"), {nonUniform, rotated, frustum, huge});
    EXPECT_THAT(importMessage(dir.file("xf.vdb"), "stretched"),
                HasSubstr("grid 'stretched' in xf.vdb has non-uniform voxels (0.5 x 1 x 0.5)"));
    EXPECT_THAT(importMessage(dir.file("xf.vdb"), "rotated"), HasSubstr("rotated"));
    EXPECT_THAT(importMessage(dir.file("xf.vdb"), "frustum"), HasSubstr("non-linear"));
    EXPECT_THAT(importMessage(dir.file("xf.vdb"), "huge"),
                HasSubstr("has voxel size 1e+06; expected one in [1e-5, 1e5]"));
    // OpenVDB itself refuses scale maps below ~1.4e-5, so the small end is checked on meshes.
    vdb::TriangleMesh tri;
    tri.points = {{0.f, 0.f, 0.f}, {1.f, 0.f, 0.f}, {0.f, 1.f, 0.f}};
    tri.triangles = {{0u, 1u, 2u}};
    EXPECT_THAT(messageOf([&] { (void)vdb::meshToLevelSet(tri, 1e-6); }),
                HasSubstr("voxel size 1e-06 is outside [1e-5, 1e5]"));
}

TEST(ImportBadInput, EmptyAndNonFinite) {
    TempDir dir;
    auto empty = openvdb::FloatGrid::create(1.5f);
    empty->setName("nothing");
    empty->setGridClass(openvdb::GRID_LEVEL_SET);
    auto nan = sphere(5.f, 0.5f, "nan");
    nan->tree().setValueOn(openvdb::Coord(10, 0, 0), std::numeric_limits<float>::quiet_NaN());
    auto inf = sphere(5.f, 0.5f, "inf");
    inf->tree().setValueOn(openvdb::Coord(0, 10, 0), std::numeric_limits<float>::infinity());
    writeVdb(dir.file("bad.vdb"), {empty, nan, inf});
    EXPECT_THAT(importMessage(dir.file("bad.vdb"), "nothing"),
                HasSubstr("grid 'nothing' in bad.vdb is empty"));
    EXPECT_THAT(
        importMessage(dir.file("bad.vdb"), "nan"),
        HasSubstr("grid 'nan' in bad.vdb holds a non-finite value (nan) at voxel [10, 0, 0]"));
    EXPECT_THAT(importMessage(dir.file("bad.vdb"), "inf"), HasSubstr("non-finite value (inf)"));
}

TEST(ImportBadInput, NoExtensionRefusesClampedValues) {
    vdb::ExtendOptions none;
    none.method = vdb::ExtendMethod::None;
    const std::string m = messageOf([&] { (void)vdb::levelSetField(sphere(), none, "test"); });
    EXPECT_THAT(m, AllOf(HasSubstr("grid 'ls' in test holds true distances only within its band"),
                         HasSubstr("refusing to build from clamped values")));
}

TEST(ImportBadInput, IsovalueWithoutSurface) {
    vdb::ExtendOptions extend;
    extend.isovalue = -50.0; // deeper than the sphere's centre (-10)
    EXPECT_THAT(messageOf([&] { (void)vdb::levelSetField(sphere(), extend, "test"); }),
                HasSubstr("isovalue -50 of grid 'ls' in test names no surface"));
}

// The extension covers the frame, keeps the band's values and is close to the true distance.
TEST(Extend, CoversDomainKeepsBandAndIsAccurate) {
    const float r = 12.f; // voxels; r = 20 gives the figures in plugins/openvdb/README.md
    auto src = sphere(r, 1.f, "s");
    for (const vdb::ExtendMethod method :
         {vdb::ExtendMethod::FastSweeping, vdb::ExtendMethod::Exact}) {
        vdb::ExtendOptions options;
        options.method = method;
        const auto t0 = std::chrono::steady_clock::now();
        const vdb::ImportedField f = vdb::levelSetField(src, options, "test");
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const char* name = vdb::extendMethodName(method);
        auto ext = vdb::extendedGrid(*f.field);
        ASSERT_TRUE(ext) << name;
        // Domain covered.
        const Box valid = f.field->validBox();
        const Box cube = f.frame.box();
        for (int a = 0; a < 3; ++a) {
            EXPECT_LE(valid.min[a], cube.min[a]) << name;
            EXPECT_GE(valid.max[a], cube.max[a]) << name;
        }
        // Band kept bit for bit.
        auto acc = ext->getConstAccessor();
        std::uint64_t changed = 0;
        for (auto it = src->tree().cbeginValueOn(); it; ++it)
            if (acc.getValue(it.getCoord()) != *it) ++changed;
        EXPECT_EQ(changed, 0u) << name;
        // Accuracy against the analytic distance, over every voxel of the domain.
        double maxErr = 0.0, sumErr = 0.0, maxRel = 0.0;
        std::uint64_t n = 0;
        const openvdb::CoordBBox box(
            openvdb::Coord(int(cube.min.x), int(cube.min.y), int(cube.min.z)),
            openvdb::Coord(int(cube.max.x), int(cube.max.y), int(cube.max.z)));
        for (auto ijk = box.begin(); ijk; ++ijk) {
            const openvdb::Vec3d p = ext->indexToWorld(*ijk);
            const double want = p.length() - r;
            const double err = std::abs(double(acc.getValue(*ijk)) - want);
            maxErr = std::max(maxErr, err);
            if (std::abs(want) > 4.0) maxRel = std::max(maxRel, err / std::abs(want));
            sumErr += err;
            ++n;
        }
        std::cout << "[ figures  ] extension " << name << " of a sphere r=" << r << " voxels over "
                  << n << " voxels: max error " << maxErr << " voxels, mean " << sumErr / double(n)
                  << ", max relative (|d| > 4) " << maxRel << ", " << seconds << " s\n";
        // Measured (r = 12): fast sweeping max 0.99 voxels, mean 0.083, relative 8.2%; exact max
        // 0.30, mean 0.020, relative 3.3% (README.md has r = 20).
        const bool exact = method == vdb::ExtendMethod::Exact;
        EXPECT_LT(maxErr, exact ? 0.5 : 1.5) << name;
        EXPECT_LT(sumErr / double(n), exact ? 0.03 : 0.25) << name;
        EXPECT_LT(maxRel, exact ? 0.06 : 0.12) << name;
    }
}
