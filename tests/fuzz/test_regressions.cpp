// Inputs the fuzzers of tests/fuzz crashed on (or read wrongly), kept in tests/fuzz/regressions/
// <harness>/ and decoded here by the normal build, without the fuzzers: each must now fail with
// the clean error named, or decode to what it holds. README.md there says what each one was.

#include <adf/core/error.h>
#include <adf/mesh/mesh_io.h>
#include <adf/openvdb/level_set.h>
#include <adf/trace/scene.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

using ::testing::HasSubstr;

std::vector<char> readRegression(const std::string& relative) {
    const std::string path = std::string(ADF_FUZZ_REGRESSION_DIR) + "/" + relative;
    std::ifstream in(path, std::ios::binary);
    EXPECT_TRUE(in) << "cannot read " << path;
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string fileName(const std::string& relative) {
    return relative.substr(relative.find_last_of('/') + 1);
}

/// The message of the FormatError decoding @p relative as a mesh throws ("" if none).
std::string meshFormatError(const std::string& relative) {
    try {
        (void)adf::decodeMesh(readRegression(relative), fileName(relative));
    } catch (const adf::FormatError& e) {
        return e.what();
    }
    return "";
}

/// The message of the InputError parsing @p relative as a scene throws ("" if none).
std::string sceneInputError(const std::string& relative) {
    const std::vector<char> bytes = readRegression(relative);
    try {
        (void)adf::render::parseScene(std::string(bytes.begin(), bytes.end()), "s.json", "");
    } catch (const adf::InputError& e) {
        return e.what();
    }
    return "";
}

} // namespace

// Was std::length_error out of readPly: the header's last line had no newline, so the data began
// one byte past the end.
TEST(FuzzRegression, PlyHeaderWithoutFinalNewline) {
    EXPECT_THAT(meshFormatError("fuzz_mesh_ply/header_without_final_newline.ply"),
                HasSubstr("vertex element lacks x, y or z"));
}

// Was undefined behaviour (a double beyond int64's range cast to an index).
TEST(FuzzRegression, PlyFloatIndexBeyondInt64) {
    EXPECT_THAT(meshFormatError("fuzz_mesh_ply/float_index_beyond_int64.ply"),
                HasSubstr("face 0: vertex index 1000000015047466219876688855040.000000 is not an "
                          "integer"));
}

// The check above is for vertex indices only: other lists (texture coordinates) may be fractions.
TEST(FuzzRegression, PlyOtherListsMayHoldFractions) {
    const std::string text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 1\n"
                             "property list uchar int vertex_indices\n"
                             "property list uchar float texcoord\nend_header\n"
                             "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 2 0.5 0.25\n";
    const auto mesh = adf::decodeMesh({text.begin(), text.end()}, "t.ply");
    EXPECT_EQ(mesh.triangles.size(), 1u);
}

// Was a loop of 2^64 empty rows: an element without properties reads nothing per row.
TEST(FuzzRegression, PlyEmptyElementOfHugeCount) {
    const auto bytes = readRegression("fuzz_mesh_ply/empty_element_count_2pow64.ply");
    const adf::TriangleMesh mesh = adf::decodeMesh(bytes, "e.ply");
    EXPECT_EQ(mesh.points.size(), 3u);
    EXPECT_EQ(mesh.triangles.size(), 1u);
}

// Was std::terminate: nlohmann::json throws out_of_range (not parse_error) for 1e999.
TEST(FuzzRegression, SceneNumberBeyondDouble) {
    EXPECT_THAT(sceneInputError("fuzz_scene/number_overflow_1e999.json"),
                HasSubstr("scene s.json: is not valid JSON: [json.exception.out_of_range.406] "
                          "number overflow parsing '1e999'"));
}

// Was read as width 1: get<int>() wrapped 4294967297.
TEST(FuzzRegression, SceneIntegerBeyondInt) {
    EXPECT_THAT(sceneInputError("fuzz_scene/width_beyond_int.json"),
                HasSubstr("'image.width' is 4294967297; out of the range of an int"));
}

// Files that crash OpenVDB 10's own reader (tests/fuzz/openvdb_findings: a heap overflow and an
// absurd allocation in io::bloscFromStream, a leak in readTopology): the preflight refuses each
// as corrupt before OpenVDB reads it.
TEST(FuzzRegression, VdbFilesThatCrashOpenVdbAreCorrupt) {
    const std::filesystem::path dir =
        std::filesystem::path(ADF_FUZZ_REGRESSION_DIR).parent_path() / "openvdb_findings";
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".vdb") continue;
        ++files;
        const std::string name = entry.path().filename().string();
        try {
            (void)adf::vdb::importLevelSet(entry.path().string());
            ADD_FAILURE() << name << " was imported";
        } catch (const adf::FormatError& e) {
            EXPECT_THAT(e.what(), HasSubstr("importLevelSet: " + name + " is corrupt (grid "))
                << name;
        }
    }
    EXPECT_GE(files, 3);
}
