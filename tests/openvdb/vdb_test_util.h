#pragma once

// Helpers of the OpenVDB plugin tests: temporary folders, VDB files, spheres, exception messages.

#include <adf/openvdb/vdb.h>

#include <openvdb/io/File.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace adf::test {

inline const std::string kMeshes = ADF_TEST_MESH_DIR;

/// A fresh folder for the running test, removed by the destructor.
class TempDir {
public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        mPath = (std::filesystem::temp_directory_path() /
                 ("adf_vdb_" + std::string(info->test_suite_name()) + "_" + info->name()))
                    .string();
        std::filesystem::remove_all(mPath);
        std::filesystem::create_directories(mPath);
    }
    ~TempDir() { std::filesystem::remove_all(mPath); }
    [[nodiscard]] std::string file(const std::string& name) const { return mPath + "/" + name; }
    [[nodiscard]] const std::string& path() const { return mPath; }

private:
    std::string mPath;
};

inline void writeVdb(const std::string& path, const openvdb::GridPtrVec& grids) {
    vdb::initializeOpenVdb();
    openvdb::io::File f(path);
    f.write(grids);
    f.close();
}

/// A narrow-band level set of a sphere of @p radius world units at the origin, named @p name.
inline openvdb::FloatGrid::Ptr sphere(float radius = 10.f, float voxel = 0.5f,
                                      const char* name = "ls", float halfWidthVoxels = 3.f) {
    vdb::initializeOpenVdb();
    auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, openvdb::Vec3f(0.f),
                                                                      voxel, halfWidthVoxels);
    g->setName(name);
    return g;
}

template <typename Fn> std::string messageOf(Fn&& fn) {
    try {
        fn();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "(no exception)";
}

} // namespace adf::test
