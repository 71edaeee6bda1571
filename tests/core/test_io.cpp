// The .adf file: bit-exact round trip, and every kind of damage rejected with a clear message.

#include <adf/adf.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace adf;
using ::testing::HasSubstr;

namespace {

Adf smallAdf() {
    const auto field = makeShape("capsule");
    BuildOptions o;
    o.maxDepth = 3;
    o.maxError = 0.01;
    return buildAdf(*field, o);
}

std::string decodeError(const std::vector<std::uint8_t>& bytes) {
    try {
        (void)decodeAdf(bytes, "x.adf");
    } catch (const FormatError& e) {
        return e.what();
    }
    return "";
}

std::filesystem::path tempDir() {
    auto d = std::filesystem::temp_directory_path() /
             ("adf-test-io-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
              "-" + std::to_string(std::rand()));
    std::filesystem::create_directories(d);
    return d;
}

TEST(AdfFile, SaveLoadIsBitExact) {
    // A complete ADF of ~150,000 cells: large enough for a perfect hash that needed several
    // draws of seeds.
    const auto field = makeShape("torus");
    BuildOptions o;
    o.mode = Mode::Complete;
    o.maxError = 1e-3;
    Adf adf = buildAdf(*field, o);
    EXPECT_GT(adf.cellCount, 100000u);
    adf.source.file = "torus.vdb";
    adf.source.gridName = "ls";
    adf.source.indexToWorld[0] = adf.source.indexToWorld[5] = adf.source.indexToWorld[10] = 0.5;
    adf.source.indexToWorld[15] = 1;
    const auto dir = tempDir();
    const std::string path = (dir / "t.adf").string();
    saveAdf(adf, path);
    const Adf back = loadAdf(path);
    EXPECT_EQ(encodeAdf(back), encodeAdf(adf));
    EXPECT_EQ(back.voxels, adf.voxels);
    EXPECT_EQ(back.normals, adf.normals);
    EXPECT_EQ(back.source.gridName, "ls");
    EXPECT_EQ(back.bound.how, adf.bound.how);
    // Same answers.
    Query q1(adf), q2(back);
    for (int i = 0; i < 1000; ++i) {
        const Vec3 p(std::sin(i) * 0.5, std::cos(i * 1.3) * 0.5, std::sin(i * 0.7) * 0.5);
        EXPECT_EQ(q1.distance(p), q2.distance(p));
    }
    // No temporary file is left beside it.
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 1);
    std::filesystem::remove_all(dir);
}

TEST(AdfFile, EveryTruncationIsRejected) {
    const auto bytes = encodeAdf(smallAdf());
    ASSERT_LT(bytes.size(), 200000u) << "keep this file small: the test decodes every prefix";
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
        const std::string e = decodeError(cut);
        ASSERT_FALSE(e.empty()) << "prefix of " << n << " bytes was accepted";
        ASSERT_THAT(e, HasSubstr("x.adf")) << e;
        if (n >= 8) {
            ASSERT_THAT(e, HasSubstr("truncated")) << "at " << n << ": " << e;
        }
    }
    EXPECT_EQ(decodeError(bytes), "");
}

TEST(AdfFile, EveryFlippedByteIsRejected) {
    const auto bytes = encodeAdf(smallAdf());
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        auto bad = bytes;
        bad[i] ^= 0x5A;
        ASSERT_FALSE(decodeError(bad).empty()) << "flipped byte " << i << " was accepted";
    }
}

TEST(AdfFile, MagicVersionAndTrailingBytesHaveTheirOwnMessages) {
    auto bytes = encodeAdf(smallAdf());
    auto bad = bytes;
    bad[0] = 'X';
    EXPECT_THAT(decodeError(bad), HasSubstr("bad magic"));
    bad = bytes;
    bad[8] = 99; // version
    EXPECT_THAT(decodeError(bad), HasSubstr("format version 99 is not supported"));
    bad = bytes;
    bad.push_back(0);
    EXPECT_THAT(decodeError(bad), HasSubstr("trailing bytes"));
    bad = bytes;
    std::swap(bad[12], bad[15]); // endianness tag, byte-reversed
    std::swap(bad[13], bad[14]);
    EXPECT_THAT(decodeError(bad), HasSubstr("big-endian"));
    EXPECT_THAT(decodeError({}), HasSubstr("truncated"));
}

TEST(AdfFile, ConsistentButWrongContentIsRejected) {
    // A payload whose checksums were recomputed after damage: the semantic checks catch it.
    Adf adf = smallAdf();
    Adf bad = adf;
    for (auto& c : bad.cells)
        if (c.keyLo | c.keyHi) {
            c.block = bad.blockCount + 5;
            break;
        }
    EXPECT_THAT(decodeError(encodeAdf(bad)), HasSubstr("voxel block that does not exist"));
    bad = adf;
    bad.voxels[3] = std::nanf("");
    EXPECT_THAT(decodeError(encodeAdf(bad)), HasSubstr("not finite"));
    bad = adf;
    bad.offsets[0] = std::uint32_t(bad.cells.size());
    EXPECT_THAT(decodeError(encodeAdf(bad)), HasSubstr("offset points outside"));
    bad = adf;
    bad.frame.size = -1;
    EXPECT_THAT(decodeError(encodeAdf(bad)), HasSubstr("domain"));
    bad = adf;
    bad.cellCount += 1;
    EXPECT_THAT(decodeError(encodeAdf(bad)), HasSubstr("cell count"));
}

TEST(AdfFile, MissingFileAndUnwritablePathAreIoErrors) {
    EXPECT_THROW((void)loadAdf("/nonexistent/file.adf"), IoError);
    try {
        saveAdf(smallAdf(), "/nonexistent/dir/out.adf");
        ADD_FAILURE();
    } catch (const IoError& e) {
        EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/out.adf"));
    }
    const auto dir = tempDir();
    EXPECT_THROW(saveAdf(smallAdf(), dir.string()), InputError); // a folder
    std::filesystem::remove_all(dir);
}

TEST(AdfFile, AtomicFileRemovesTemporaryWhenNotCommitted) {
    const auto dir = tempDir();
    const std::string path = (dir / "x.bin").string();
    std::string temp;
    {
        AtomicFile f(path);
        temp = f.tempPath();
        std::ofstream(temp) << "partial";
        EXPECT_TRUE(std::filesystem::exists(temp));
    }
    EXPECT_FALSE(std::filesystem::exists(temp));
    EXPECT_FALSE(std::filesystem::exists(path));
    std::filesystem::remove_all(dir);
}

} // namespace
