// The .adf file: bit-exact round trip, every kind of damage rejected with a clear message; the
// content digest.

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

// --- A hand-made ADF ----------------------------------------------------------------------

/// An ADF made by hand, not by the builder, so that its bytes change only when the file layout
/// does: every field holds a distinct value, and it is the smallest valid ADF (the root alone).
/// The content digest's tests change it field by field; the layout digest hashes its bytes.
Adf layoutProbe() {
    Adf a;
    a.frame.origin = Vec3(-0.5, -0.25, 0.125);
    a.frame.size = 1.5;
    a.options.mode = Mode::Complete;
    a.options.maxError = 0.01;
    a.options.relative = 0.25;
    a.options.maxDepth = 2;
    a.options.isovalue = 0.5;
    a.options.samplesPerAxis = 7;
    a.options.sampleSafety = 0.75;
    a.bound.absolute = 0.02;
    a.bound.relative = 0.125;
    a.bound.exact = true;
    a.bound.cappedLeaves = 3;
    a.bound.how = "how";
    a.timings = {1.0, 2.0, 3.0, 4.0, 5.0};
    a.source.description = "description";
    a.source.file = "file.vdb";
    a.source.gridName = "grid";
    a.source.voxelSize = 0.0625;
    a.source.extension = "fast-sweeping:4";
    for (std::size_t i = 0; i < 16; ++i) a.source.indexToWorld[i] = 1.0 + double(i) / 8;
    a.depth = 0;
    a.cellCount = 1;
    a.uniqueVoxels = 8;
    a.seed0 = 0x01234567u;
    a.seed1 = 0x89ABCDEFu;
    const std::uint64_t root = cellKey(1, 1, 1); // one slot, one offset: it is where the hash says
    a.cells = {gpu::AdfCell{std::uint32_t(root), std::uint32_t(root >> 32), 0, ADF_CELL_LEAF}};
    a.offsets = {0};
    a.blockDim = {1, 1, 1};
    a.blockCount = 1;
    for (int i = 0; i < 27; ++i) {
        a.voxels.push_back(0.25f * float(i) - 3.0f);
        a.normals.push_back(0x01020304u * std::uint32_t(i + 1));
    }
    return a;
}

// --- Content digest ------------------------------------------------------------------------

TEST(ContentDigest, Fnv1a64KnownValues) {
    // Reference values of the FNV-1a 64 definition (http://www.isthe.com/chongo/tech/comp/fnv/).
    EXPECT_EQ(fnv1a64("", 0), 0xCBF29CE484222325ull);
    EXPECT_EQ(fnv1a64("a", 1), 0xAF63DC4C8601EC8Cull);
    EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171F73967E8ull);
    EXPECT_EQ(fnv1a64("bar", 3, fnv1a64("foo", 3)), 0x85944171F73967E8ull);
    EXPECT_EQ(digestHex(0xAF63DC4C8601EC8Cull), "af63dc4c8601ec8c");
    EXPECT_EQ(digestHex(1), "0000000000000001");
}

TEST(ContentDigest, EveryFactCountsButTimingsAndPaths) {
    const Adf base = layoutProbe();
    const std::uint64_t d0 = contentDigest(base);
    // Not part of what the ADF is: when it was built and where its files were.
    Adf same = base;
    same.timings = {9.0, 9.0, 9.0, 9.0, 9.0};
    same.source.file = "/elsewhere/other.vdb";
    same.source.description = "level set 'grid' from /elsewhere/other.vdb";
    EXPECT_EQ(contentDigest(same), d0);
    // Everything else is.
    using Change = void (*)(Adf&);
    const std::pair<const char*, Change> changes[] = {
        {"frame origin", [](Adf& a) { a.frame.origin.y += 1e-9; }},
        {"frame size", [](Adf& a) { a.frame.size *= 2; }},
        {"mode", [](Adf& a) { a.options.mode = Mode::Superficial; }},
        {"max error", [](Adf& a) { a.options.maxError *= 2; }},
        {"relative", [](Adf& a) { a.options.relative = 0.5; }},
        {"max depth", [](Adf& a) { a.options.maxDepth = 3; }},
        {"isovalue", [](Adf& a) { a.options.isovalue = 0; }},
        {"samples per axis", [](Adf& a) { a.options.samplesPerAxis = 9; }},
        {"sample safety", [](Adf& a) { a.options.sampleSafety = 0.9; }},
        {"bound", [](Adf& a) { a.bound.absolute = 0.03; }},
        {"bound relative", [](Adf& a) { a.bound.relative = 0.25; }},
        {"bound exact", [](Adf& a) { a.bound.exact = false; }},
        {"capped leaves", [](Adf& a) { a.bound.cappedLeaves = 0; }},
        {"bound statement", [](Adf& a) { a.bound.how = "who"; }},
        {"grid name", [](Adf& a) { a.source.gridName = "other"; }},
        {"voxel size", [](Adf& a) { a.source.voxelSize = 1; }},
        {"extension", [](Adf& a) { a.source.extension = "exact"; }},
        {"transform", [](Adf& a) { a.source.indexToWorld[7] = 0; }},
        {"depth", [](Adf& a) { a.depth = 1; }},
        {"cell count", [](Adf& a) { a.cellCount = 2; }},
        {"unique voxels", [](Adf& a) { a.uniqueVoxels = 9; }},
        {"seed0", [](Adf& a) { a.seed0 ^= 1; }},
        {"seed1", [](Adf& a) { a.seed1 ^= 1; }},
        {"cells", [](Adf& a) { a.cells[0].flags ^= ADF_CELL_SURFACE; }},
        {"offsets", [](Adf& a) { a.offsets.push_back(0); }},
        {"block dims",
         [](Adf& a) {
             a.blockDim = {1, 1, 2};
         }},
        {"block count", [](Adf& a) { a.blockCount = 2; }},
        {"voxels", [](Adf& a) { a.voxels[26] = std::nextafter(a.voxels[26], 0.f); }},
        {"normals", [](Adf& a) { a.normals[13] ^= 1u; }},
        {"string boundary",
         [](Adf& a) { a.source.gridName = "gri", a.source.extension = "d" + a.source.extension; }},
    };
    for (const auto& [name, change] : changes) {
        Adf a = base;
        change(a);
        EXPECT_NE(contentDigest(a), d0) << name << " does not change the digest";
    }
}

} // namespace
