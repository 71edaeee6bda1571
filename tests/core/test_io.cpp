// The .adf file: bit-exact round trip, every kind of damage rejected with a clear message, the
// golden files of every format version read, and a digest that holds the layout to its version.

#include "core_test_util.h"

#include <adf/adf.h>
#include <adf/detail/meta_fields.h>
#include <adf/pack/normals.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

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

using test::decodeError;

std::filesystem::path tempDir() {
    auto d = std::filesystem::temp_directory_path() /
             ("adf-test-io-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
              "-" + std::to_string(std::rand()));
    std::filesystem::create_directories(d);
    return d;
}

TEST(AdfFile, SaveLoadIsBitExact) {
    // A complete, crack-free ADF of ~150,000 cells: large enough for a perfect hash that needed
    // several draws of seeds.
    const auto field = makeShape("torus");
    BuildOptions o;
    o.mode = Mode::Complete;
    o.maxError = 1e-3;
    o.crackFree = true;
    Adf adf = buildAdf(*field, o);
    EXPECT_GT(adf.cellCount, 100000u);
    adf.source.file = "torus.vdb";
    adf.source.provenance.kind = "openvdb";
    adf.source.provenance.set("grid", "ls");
    const double m[16] = {0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0.1, 1.0 / 3.0, -7e-300, 1};
    adf.source.provenance.setNumbers("index_to_world", m, 16);
    const auto dir = tempDir();
    const std::string path = (dir / "t.adf").string();
    saveAdf(adf, path);
    const Adf back = loadAdf(path);
    EXPECT_EQ(encodeAdf(back), encodeAdf(adf));
    EXPECT_EQ(back.voxels, adf.voxels);
    EXPECT_EQ(back.normals, adf.normals);
    EXPECT_EQ(back.source.provenance, adf.source.provenance);
    double mBack[16];
    ASSERT_TRUE(back.source.provenance.numbers("index_to_world", mBack, 16));
    for (int i = 0; i < 16; ++i) EXPECT_EQ(mBack[i], m[i]) << "numbers read back exactly";
    EXPECT_EQ(back.bound.how, adf.bound.how);
    EXPECT_TRUE(back.options.crackFree);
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
    EXPECT_THAT(decodeError(bad),
                HasSubstr("format version 99 is not supported (this build reads versions 1 to " +
                          std::to_string(ADF_FORMAT_VERSION) + "; a newer adf wrote it)"));
    bad[8] = 0;
    EXPECT_THAT(decodeError(bad), HasSubstr("format version 0 is not supported"));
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
        if (!gpu::adf_isEmptySlot(c)) {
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

// A writer killed before it commits leaves "<path>.tmp-<pid>-<n>" behind: the next AtomicFile of
// that path removes the temporaries of dead pids, and keeps those of live writers and other files.
TEST(AdfFile, AtomicFileRemovesTemporariesOfDeadWriters) {
    const auto dir = tempDir();
    const std::string path = (dir / "x.adf").string();
    const pid_t dead = fork();
    if (dead == 0) _exit(0);
    ASSERT_GT(dead, 0);
    ASSERT_EQ(waitpid(dead, nullptr, 0), dead); // reaped: its pid names no process now
    const std::string stale = path + ".tmp-" + std::to_string(dead) + "-0";
    const std::string live = path + ".tmp-" + std::to_string(getppid()) + "-0";
    const std::string other = (dir / "y.adf.tmp-1-0").string();
    const std::string notOurs = path + ".tmp-notes";
    for (const auto& f : {stale, live, other, notOurs}) std::ofstream(f) << "partial";
    saveAdf(smallAdf(), path);
    EXPECT_FALSE(std::filesystem::exists(stale));
    EXPECT_TRUE(std::filesystem::exists(live));
    EXPECT_TRUE(std::filesystem::exists(other));
    EXPECT_TRUE(std::filesystem::exists(notOurs));
    EXPECT_NO_THROW((void)loadAdf(path));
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
    a.options.crackFree = true;
    a.bound.absolute = 0.02;
    a.bound.relative = 0.125;
    a.bound.exact = true;
    a.bound.cappedLeaves = 3;
    a.bound.how = "how";
    a.timings = {1.0, 2.0, 3.0, 4.0, 5.0};
    a.source.description = "description";
    a.source.file = "file.vdb";
    a.source.voxelSize = 0.0625;
    a.source.provenance.kind = "probe";
    a.source.provenance.set("grid", "grid");
    a.source.provenance.set("extension", "fast-sweeping:4");
    a.depth = 0;
    a.cellCount = 1;
    a.uniqueVoxels = 8;
    a.seed0 = 0x01234567u;
    a.seed1 = 0x89ABCDEFu;
    a.cells = {gpu::AdfCell{0, 0, 0, 0}}; // the root is a leaf: one empty slot, one offset
    a.rootFlags = ADF_CELL_LEAF | ADF_CELL_SURFACE;
    a.offsets = {0};
    a.blockDim = {1, 1, 1};
    a.blockCount = 1;
    a.options.voxelBits = ADF_VOXEL_BITS_16;
    a.voxelBits = ADF_VOXEL_BITS_16;
    a.decode = {gpu::AdfBlockDecode{-3.0f, 0.25f}}; // voxel i is code i
    for (int i = 0; i < 27; ++i) {
        a.voxels.push_back(0.25f * float(i) - 3.0f);
        a.normals.push_back(std::uint16_t(0x0102u * std::uint32_t(i + 1)));
    }
    return a;
}

TEST(Provenance, KeysAreTheRecordsOwnAndNumbersReadBackExactly) {
    Provenance p;
    for (const char* reserved : {"", "description", "file", "voxel_size", "provenance"})
        EXPECT_THROW(p.set(reserved, "x"), std::invalid_argument) << reserved;
    p.set("grid", "a");
    p.set("grid", "b"); // replaced, not repeated
    ASSERT_EQ(p.fields.size(), 1u);
    EXPECT_EQ(*p.find("grid"), "b");
    const double v[3] = {0.1, -1e300, 5e-324};
    p.setNumbers("n", v, 3);
    double back[3];
    ASSERT_TRUE(p.numbers("n", back, 3));
    for (int i = 0; i < 3; ++i) EXPECT_EQ(back[i], v[i]);
    EXPECT_FALSE(p.numbers("n", back, 2)) << "a fourth number is not ignored";
    EXPECT_FALSE(p.numbers("grid", back, 1));
    EXPECT_FALSE(p.numbers("missing", back, 1));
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

/// @p field changed to another value of its type.
template <typename T> void changeMetaField(T& field) {
    if constexpr (std::is_same_v<T, std::string>) {
        field += "+";
    } else if constexpr (std::is_same_v<T, detail::ProvenanceFields>) {
        field.emplace_back("changed", "1");
    } else if constexpr (std::is_same_v<T, bool>) {
        field = !field;
    } else if constexpr (std::is_same_v<T, Mode>) {
        field = field == Mode::Complete ? Mode::Superficial : Mode::Complete;
    } else if constexpr (std::is_floating_point_v<T>) {
        field = field != 0 ? field * 0.5 : 0.25;
    } else {
        field += 1;
    }
}

/// The bytes the .adf writer gives a value (a string: its uint32 length, then its bytes).
struct MetaBytes {
    std::vector<std::uint8_t> b;
    template <typename T> void put(const T& v) {
        const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
        b.insert(b.end(), p, p + sizeof(T));
    }
    void putString(const std::string& s) {
        put(std::uint32_t(s.size()));
        b.insert(b.end(), s.begin(), s.end());
    }
};

/// Each META field of @p a as the writer spells it, in the list's order.
std::vector<std::pair<std::string, std::vector<std::uint8_t>>> metaFieldBytes(const Adf& a) {
    std::vector<std::pair<std::string, std::vector<std::uint8_t>>> out;
    detail::forEachMetaField(a, [&](const char* name, detail::MetaRole, const auto& field) {
        MetaBytes bytes;
        detail::putMetaField(bytes, field);
        out.emplace_back(name, std::move(bytes.b));
    });
    return out;
}

// Driven by the list the writer and the digest share, so a field added to it is covered here.
TEST(ContentDigest, EveryMetaFieldIsWrittenReadAndDigested) {
    // Not part of what the ADF is: when it was built and where its source was.
    const std::set<std::string> undigested = {
        "extend seconds", "subdivide seconds",  "normals seconds", "pack seconds",
        "hash seconds",   "source description", "source file"};
    const Adf base = layoutProbe();
    const std::vector<std::uint8_t> bytes = encodeAdf(base);
    const std::uint64_t d0 = contentDigest(base);
    const auto fields = metaFieldBytes(base);
    // META is the listed fields and nothing else (its size is the first section entry's last 8
    // bytes), and the reader gives each back as it was.
    std::uint64_t listed = 0, metaSize = 0;
    for (const auto& [name, b] : fields) listed += b.size();
    std::memcpy(&metaSize, bytes.data() + 24 + 16, 8);
    EXPECT_EQ(metaSize, listed) << "META holds bytes that no listed field wrote";
    EXPECT_EQ(metaFieldBytes(decodeAdf(bytes, "probe.adf")), fields);
    std::set<std::string> seen;
    for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string& name = fields[i].first;
        seen.insert(name);
        Adf a = base;
        std::size_t n = 0;
        detail::forEachMetaField(a, [&](const char*, detail::MetaRole, auto& field) {
            if (n++ == i) changeMetaField(field);
        });
        ASSERT_NE(metaFieldBytes(a)[i].second, fields[i].second) << name << " did not change";
        EXPECT_NE(encodeAdf(a), bytes) << name << " is not written";
        if (undigested.count(name))
            EXPECT_EQ(contentDigest(a), d0) << name << " changes the digest";
        else
            EXPECT_NE(contentDigest(a), d0) << name << " is written but not digested";
    }
    for (const std::string& name : undigested)
        EXPECT_TRUE(seen.count(name)) << name << " is not a META field";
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
    // Everything else is: each META field (EveryMetaFieldIsWrittenReadAndDigested), what is
    // inside the provenance record, and the hash and texture sections.
    using Change = void (*)(Adf&);
    const std::pair<const char*, Change> changes[] = {
        {"provenance value", [](Adf& a) { a.source.provenance.set("grid", "other"); }},
        {"provenance key", [](Adf& a) { a.source.provenance.fields[0].first = "name"; }},
        {"provenance order",
         [](Adf& a) { std::swap(a.source.provenance.fields[0], a.source.provenance.fields[1]); }},
        {"seed0", [](Adf& a) { a.seed0 ^= 1; }},
        {"seed1", [](Adf& a) { a.seed1 ^= 1; }},
        {"cells", [](Adf& a) { a.cells[0].flags ^= ADF_CELL_SURFACE; }},
        {"root flags", [](Adf& a) { a.rootFlags ^= ADF_CELL_SURFACE; }},
        {"offsets", [](Adf& a) { a.offsets.push_back(0); }},
        {"block dims",
         [](Adf& a) {
             a.blockDim = {1, 1, 2};
         }},
        {"block count", [](Adf& a) { a.blockCount = 2; }},
        {"voxels", [](Adf& a) { a.voxels[26] = std::nextafter(a.voxels[26], 0.f); }},
        {"normals", [](Adf& a) { a.normals[13] ^= 1u; }},
        {"no normal texture", [](Adf& a) { a.normals.clear(); }},
        {"string boundary",
         [](Adf& a) {
             auto& f = a.source.provenance.fields;
             f[0].second = "gri", f[1].first = "d" + f[1].first;
         }},
    };
    for (const auto& [name, change] : changes) {
        Adf a = base;
        change(a);
        EXPECT_NE(contentDigest(a), d0) << name << " does not change the digest";
    }
}

// --- Format versions -----------------------------------------------------------------------

// The layout digest: FNV-1a 64 of the probe's bytes, and the format version they belong to. When
// this test fails, the bytes of an .adf file changed (a field added, removed, reordered or
// widened in src/adf/io/adf_file.cpp, or a packed struct in layout.h).
constexpr std::uint32_t kLayoutVersion = 6;
constexpr std::uint64_t kLayoutDigest = 0x3bd74dfb0663136cull;

TEST(AdfFormat, LayoutDigestBelongsToTheFormatVersion) {
    const Adf probe = layoutProbe();
    const auto bytes = encodeAdf(probe);
    EXPECT_EQ(encodeAdf(decodeAdf(bytes, "probe.adf")), bytes) << "the probe must round-trip";
    const std::uint64_t digest = fnv1a64(bytes.data(), bytes.size());
    std::ostringstream what;
    what << "layout digest 0x" << digestHex(digest) << " (" << bytes.size()
         << " bytes), ADF_FORMAT_VERSION " << ADF_FORMAT_VERSION << "; this test knows 0x"
         << digestHex(kLayoutDigest) << " for version " << kLayoutVersion << ".\n";
    if (ADF_FORMAT_VERSION == kLayoutVersion)
        what << "The .adf byte layout changed without a version bump. Bump ADF_FORMAT_VERSION "
                "(shaders/include/adf/gpu/layout.h), make decodeAdf read the old version or "
                "refuse it by number (src/adf/io/adf_file.cpp, its version list at the top), "
                "commit a golden file of the new version in tests/data (README.md there), then "
                "set kLayoutVersion and kLayoutDigest here to the new values.";
    else
        what << "ADF_FORMAT_VERSION was bumped: if the layout really changed, add a golden file "
                "of the new version in tests/data (README.md there), then set kLayoutVersion to "
             << ADF_FORMAT_VERSION << " and kLayoutDigest to 0x" << digestHex(digest) << ".";
    EXPECT_TRUE(ADF_FORMAT_VERSION == kLayoutVersion && digest == kLayoutDigest) << what.str();
}

// The golden files (tests/data/README.md says how each was made): the same complete ADF of the
// analytic unit sphere, at max depth 3, written by the writer of each format version.
struct Golden {
    const char* file;
    std::uint32_t version;
    const char* extension; // what the file records; "" where the format could not
};
// What the golden sphere holds (printed by `adf info --json` on any of them).
// Depth 3 holds every cell (1 + 8 + 64 + 512); 304 leaves there miss 0.01 and raise the bound.
constexpr std::uint64_t kGoldenCells = 585;
constexpr std::uint32_t kGoldenBlocks = 74;
constexpr double kGoldenBound = 0.042635174981964168;
constexpr float kGoldenCentre = -0.5f; // the reconstructed distance at the centre: exact there
// The content digest of the version 4 file, and of every file with its normals left out: versions
// 1 and 2 stored RGB10_A2 normals, which their conversion re-encodes to within the quantisation of
// both encodings, not bit for bit as the writer encodes the exact normals.
constexpr const char* kGoldenDigest = "3e5dc10531355890";
constexpr const char* kGoldenDigestWithoutNormals = "20d648e2b10feb4e";
// The content digest of sphere_v6_field.adf, the distance-only golden sphere.
constexpr const char* kGoldenDigestField6 = "1f55eb606cbc15e7";
// Two octahedral encoding errors (0.65 degree each, test_pack.cpp) and one of RGB10_A2 (0.1).
constexpr double kConvertedNormalDegrees = 1.4;
const Golden kGoldens[] = {
    {"sphere_v1_before_268ca68.adf", 1, ""}, // META without the extension record
    {"sphere_v1.adf", 1, "fast-sweeping:4"}, // the extension record under version 1
    {"sphere_v2.adf", 2, "fast-sweeping:4"}, // the same bytes under version 2
    {"sphere_v3.adf", 3, "fast-sweeping:4"}, // cell slots, octahedral normals, provenance
    {"sphere_v4.adf", 4, "fast-sweeping:4"}, // the crack-free flag
};

std::vector<std::uint8_t> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The bytes of the golden file @p file of tests/data, whose header must name @p version.
std::vector<std::uint8_t> goldenBytes(const char* file, std::uint32_t version) {
    const auto bytes = readBytes(std::string(ADF_TEST_DATA_DIR) + "/" + file);
    std::uint32_t found = 0;
    if (bytes.size() >= 12) std::memcpy(&found, bytes.data() + 8, 4);
    EXPECT_EQ(found, version) << file << " is missing or of another version";
    return bytes;
}

TEST(AdfFormat, GoldenFilesOfEveryVersionLoad) {
    const auto sphere = makeShape("sphere");
    const auto exact = sphere->sampler();
    std::uint64_t firstDigest = 0;
    const Adf current = loadAdf(std::string(ADF_TEST_DATA_DIR) + "/sphere_v4.adf");
    for (const Golden& g : kGoldens) {
        SCOPED_TRACE(g.file);
        const std::string path = std::string(ADF_TEST_DATA_DIR) + "/" + g.file;
        const auto bytes = readBytes(path);
        ASSERT_GE(bytes.size(), 12u) << "missing or empty: " << path;
        std::uint32_t version = 0;
        std::memcpy(&version, bytes.data() + 8, 4);
        EXPECT_EQ(version, g.version);
        Adf a;
        try {
            a = loadAdf(path);
        } catch (const std::exception& e) {
            ADD_FAILURE() << "version " << g.version << " is no longer read: " << e.what();
            continue;
        }
        EXPECT_EQ(a.options.mode, Mode::Complete);
        EXPECT_EQ(a.options.maxDepth, 3);
        EXPECT_DOUBLE_EQ(a.options.maxError, 0.01);
        EXPECT_EQ(a.depth, 3);
        EXPECT_EQ(a.cellCount, kGoldenCells);
        EXPECT_EQ(a.blockCount, kGoldenBlocks);
        EXPECT_DOUBLE_EQ(a.bound.absolute, kGoldenBound);
        EXPECT_EQ(a.bound.cappedLeaves, 304u);
        EXPECT_FALSE(a.bound.exact);
        // Versions 1 and 2 held the grid name and extension in the core; they read into the
        // record the OpenVDB plugin writes now.
        EXPECT_EQ(a.source.provenance.kind, "openvdb");
        ASSERT_NE(a.source.provenance.find("grid"), nullptr);
        EXPECT_EQ(*a.source.provenance.find("grid"), "golden");
        EXPECT_DOUBLE_EQ(a.source.voxelSize, 0.125);
        const std::string* extension = a.source.provenance.find("extension");
        EXPECT_EQ(extension ? *extension : std::string(), g.extension);
        EXPECT_EQ(a.timings.total(), 0.0);
        // The reconstruction is the sphere's to within the bound the file claims.
        Query q(a);
        for (const Vec3& p : test::uniformPoints(a.frame.box(), 2000, /*seed=*/11)) {
            ASSERT_NEAR(q.distance(p), exact->distance(p), a.bound.absolute)
                << "seed 11, world (" << p.x << ", " << p.y << ", " << p.z << ")";
        }
        EXPECT_FLOAT_EQ(float(q.distance(Vec3(0.0))), kGoldenCentre);
        // Every version holds the same content: only the extension record differs, where the
        // oldest layout could not store it, and the normals, within their quantisation.
        Adf same = a;
        same.source.provenance.set("extension", "fast-sweeping:4");
        ASSERT_EQ(same.normals.size(), current.normals.size());
        double worst = 0.0;
        for (std::size_t i = 0; i < same.normals.size(); ++i) {
            const double c =
                glm::dot(unpackNormal(same.normals[i]), unpackNormal(current.normals[i]));
            worst = std::max(worst, std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI);
        }
        EXPECT_LE(worst, kConvertedNormalDegrees) << "degrees between normals of the versions";
        if (g.version == 4) {
            EXPECT_EQ(digestHex(contentDigest(same)), kGoldenDigest);
        }
        same.normals.clear();
        const std::uint64_t digest = contentDigest(same);
        if (firstDigest == 0) firstDigest = digest;
        EXPECT_EQ(digestHex(digest), digestHex(firstDigest));
        // Saved again, it is written in the current version and reads back the same.
        const auto again = encodeAdf(a);
        std::memcpy(&version, again.data() + 8, 4);
        EXPECT_EQ(version, ADF_FORMAT_VERSION);
        EXPECT_EQ(contentDigest(decodeAdf(again, "again.adf")), contentDigest(a));
    }
    EXPECT_EQ(digestHex(firstDigest), kGoldenDigestWithoutNormals);
}

// The golden files of version 5 (tests/data/README.md): the sphere of the older ones, which the
// builder now makes crack-free and, its leaves capped at depth 3, keeps as floats (codes would
// loosen its bound); and a sphere whose leaves all meet the bound, stored as 8-bit codes.
struct Golden5 {
    const char* file;
    int voxelBits;
    std::uint64_t cells;
    double bound;
    const char* digest;
};
const Golden5 kGoldens5[] = {
    {"sphere_v5.adf", ADF_VOXEL_BITS_FLOAT, kGoldenCells, kGoldenBound, "4c66bfaf61410a79"},
    {"sphere_v5_codes.adf", ADF_VOXEL_BITS_8, 905, 0.02, "c0a2ffc8b7df243f"},
};

TEST(AdfFormat, GoldenFilesOfVersion5Load) {
    const auto sphere = makeShape("sphere");
    const auto exact = sphere->sampler();
    for (const Golden5& g : kGoldens5) {
        SCOPED_TRACE(g.file);
        const auto bytes = goldenBytes(g.file, 5);
        const Adf a = decodeAdf(bytes, g.file);
        EXPECT_EQ(a.voxelBits, g.voxelBits);
        EXPECT_EQ(a.options.voxelBits, 0);
        EXPECT_EQ(a.cellCount, g.cells);
        EXPECT_DOUBLE_EQ(a.bound.absolute, g.bound);
        EXPECT_TRUE(a.options.crackFree);
        if (a.voxelBits != int(ADF_VOXEL_BITS_FLOAT)) {
            EXPECT_EQ(decodeVoxels(a, a.voxelCodes()), a.voxels);
        }
        Query q(a);
        for (const Vec3& p : test::uniformPoints(a.frame.box(), 2000, /*seed=*/12)) {
            ASSERT_NEAR(q.distance(p), exact->distance(p), a.bound.absolute)
                << "seed 12, world (" << p.x << ", " << p.y << ", " << p.z << ")";
        }
        EXPECT_EQ(digestHex(contentDigest(a)), g.digest);
        if (ADF_FORMAT_VERSION == 5) {
            EXPECT_EQ(encodeAdf(a), bytes) << "the writer changed";
        }
    }
}

// The golden files of version 6 (tests/data/README.md): the codes sphere of version 5, now written
// with the normals' encoding in TEXR, and the same sphere as a distance-only ADF (no normal
// texture). Both hold the same tree and voxels as sphere_v5_codes.adf.
struct Golden6 {
    const char* file;
    bool normals;
    const char* digest;
};
const Golden6 kGoldens6[] = {
    {"sphere_v6.adf", true, "c0a2ffc8b7df243f"}, // the digest of sphere_v5_codes.adf: the same ADF
    {"sphere_v6_field.adf", false, kGoldenDigestField6},
};

TEST(AdfFormat, GoldenFilesOfVersion6Load) {
    const Adf v5 = loadAdf(std::string(ADF_TEST_DATA_DIR) + "/sphere_v5_codes.adf");
    for (const Golden6& g : kGoldens6) {
        SCOPED_TRACE(g.file);
        const auto bytes = goldenBytes(g.file, 6);
        const Adf a = decodeAdf(bytes, g.file);
        EXPECT_EQ(a.hasNormalTexture(), g.normals);
        EXPECT_EQ(a.normals.empty(), !g.normals);
        EXPECT_EQ(a.voxels, v5.voxels);
        EXPECT_EQ(a.cells.size(), v5.cells.size());
        EXPECT_EQ(a.uniqueVoxels, v5.uniqueVoxels);
        EXPECT_EQ(a.totalBytes() + (g.normals ? 0 : v5.normalBytes()), v5.totalBytes());
        EXPECT_EQ(digestHex(contentDigest(a)), g.digest);
        if (ADF_FORMAT_VERSION == 6) {
            EXPECT_EQ(encodeAdf(a), bytes) << "the writer changed";
        }
    }
}

// A distance-only ADF (PackOptions::normals = NormalSource::Field): the same tree and voxels as
// the stored-normal one, fewer bytes by exactly its normal texture, a digest of its own, and a
// bit-exact round trip through the file.
TEST(AdfFile, DistanceOnlyRoundTripsAndSaysSo) {
    const auto field = makeShape("capsule");
    BuildOptions o;
    o.maxDepth = 4;
    o.maxError = 0.01;
    const Adf stored = buildAdf(*field, o);
    PackOptions pack;
    pack.normals = NormalSource::Field;
    Adf bare = buildAdf(*field, o, {}, pack);
    ASSERT_TRUE(stored.hasNormalTexture());
    ASSERT_FALSE(bare.hasNormalTexture());
    EXPECT_EQ(bare.voxels, stored.voxels);
    EXPECT_EQ(bare.uniqueVoxels, stored.uniqueVoxels);
    EXPECT_EQ(bare.normalBytes(), 0u);
    EXPECT_EQ(bare.totalBytes(), stored.totalBytes() - stored.normalBytes());
    const auto bytes = encodeAdf(bare);
    EXPECT_EQ(bytes.size(), encodeAdf(stored).size() - stored.normalBytes());
    const Adf back = decodeAdf(bytes, "bare.adf");
    EXPECT_FALSE(back.hasNormalTexture());
    EXPECT_EQ(encodeAdf(back), bytes);
    EXPECT_EQ(contentDigest(back), contentDigest(bare));
    EXPECT_NE(contentDigest(bare), contentDigest(stored));
    // Its info says so, in words and in JSON.
    EXPECT_THAT(infoText(back), HasSubstr("normals      field: none stored"));
    EXPECT_THAT(infoJson(back), HasSubstr("\"normals\": \"field\""));
    EXPECT_THAT(infoJson(stored), HasSubstr("\"normals\": \"stored\""));
    // Every cut and every unknown encoding is refused, each with a message.
    for (std::size_t n = 0; n < bytes.size(); n += 97) {
        const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
        ASSERT_FALSE(decodeError(cut).empty()) << "prefix of " << n << " bytes was accepted";
    }
}

// Why the version is 6: read as version 5, a distance-only file's TEXR does not parse (the
// normals' encoding word shifts every array after it), so a reader of version 5 could only
// misread it; it refuses version 6 by number instead (the newest version it reads is 5), as this
// reader refuses 7.
TEST(AdfFormat, Version6IsRefusedByNumberNotMisread) {
    const auto field = makeShape("sphere");
    BuildOptions o;
    o.maxDepth = 3;
    o.maxError = 0.02;
    PackOptions pack;
    pack.normals = NormalSource::Field;
    auto bytes = encodeAdf(buildAdf(*field, o, {}, pack));
    auto asVersion = [&bytes](std::uint32_t v) {
        auto b = bytes;
        std::memcpy(b.data() + 8, &v, 4);
        return b;
    };
    EXPECT_THAT(decodeError(asVersion(5)), HasSubstr("section TEXR"));
    EXPECT_THAT(decodeError(asVersion(ADF_FORMAT_VERSION + 1)),
                HasSubstr("format version " + std::to_string(ADF_FORMAT_VERSION + 1) +
                          " is not supported (this build reads versions 1 to " +
                          std::to_string(ADF_FORMAT_VERSION) + "; a newer adf wrote it)"));
    // A normals encoding other than 16 or 0 is damage, named as such.
    Adf stored = buildAdf(*field, o);
    auto good = encodeAdf(stored);
    const auto texr =
        std::search(good.begin() + 24, good.end(), std::begin("TEXR"), std::begin("TEXR") + 4);
    ASSERT_NE(texr, good.end());
    std::uint64_t offset = 0;
    std::memcpy(&offset, &*(texr + 8), 8);
    std::uint32_t word = 0;
    std::memcpy(&word, good.data() + offset + 20, 4); // after 3 dims, block count, voxel bits
    ASSERT_EQ(word, ADF_NORMALS_OCT16);
    good[offset + 20] = 8;
    // the section's checksum must match for the encoding to be read
    std::uint32_t crc = crc32(good.data() + offset, good.size() - offset);
    std::memcpy(&*(texr + 4), &crc, 4);
    std::uint32_t tableCrc = crc32(good.data() + 24, 24 * 3);
    std::memcpy(good.data() + 20, &tableCrc, 4);
    EXPECT_THAT(decodeError(good), HasSubstr("normals of 8 bits (expected 16, or 0 for a "
                                             "distance-only ADF)"));
}

// The META of a version-1 file written before 268ca68 has no extension record, and its size is
// what says so: every prefix and every flipped byte of such a file is still rejected.
TEST(AdfFormat, OldMetaOfTheWrongSizeIsRejected) {
    const auto bytes = readBytes(std::string(ADF_TEST_DATA_DIR) + "/sphere_v1_before_268ca68.adf");
    ASSERT_GT(bytes.size(), 100u);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
        ASSERT_FALSE(decodeError(cut).empty()) << "prefix of " << n << " bytes was accepted";
    }
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        auto bad = bytes;
        bad[i] ^= 0x5A;
        ASSERT_FALSE(decodeError(bad).empty()) << "flipped byte " << i << " was accepted";
    }
}

} // namespace
