// Quantised voxel blocks (BuildOptions::voxelBits, src/adf/build/quantize.h): every voxel is
// exactly what its code decodes to, the claimed bound still holds densely (exactly on a lattice
// source), crack-free ADFs stay continuous up to half a code's step at T-junctions and exactly
// elsewhere, and the .adf file keeps the codes.

#include "core_test_util.h"

#include <adf/adf.h>
#include <adf/build/quantize.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace adf;
using ::testing::HasSubstr;

namespace {

struct Case {
    const char* shape;
    Mode mode;
    double maxError;
    int bits;
};

std::string caseName(const Case& c) {
    return std::string(c.shape) + "_" + modeName(c.mode) + "_" + std::to_string(c.bits);
}

Adf build(const DistanceField& field, const Case& c, bool crackFree = true) {
    BuildOptions options;
    options.mode = c.mode;
    options.maxError = c.maxError;
    options.maxDepth = 10;
    options.crackFree = crackFree;
    options.voxelBits = c.bits;
    return buildAdf(field, options);
}

/// Every voxel of @p adf is its block's decode of an integer code, every step a power of two.
void expectExactCodes(const Adf& adf) {
    ASSERT_NE(adf.voxelBits, int(ADF_VOXEL_BITS_FLOAT));
    ASSERT_EQ(adf.decode.size(), std::size_t(adf.blockDim[0]) * adf.blockDim[1] * adf.blockDim[2]);
    for (std::uint32_t b = 0; b < adf.blockCount; ++b) {
        int e = 0;
        ASSERT_EQ(std::frexp(adf.decode[b].step, &e), 0.5f) << "block " << b;
    }
    const std::vector<std::uint16_t> codes = adf.voxelCodes(); // throws for a non-code
    const std::vector<float> again = decodeVoxels(adf, codes);
    ASSERT_EQ(again.size(), adf.voxels.size());
    EXPECT_EQ(std::memcmp(again.data(), adf.voxels.data(), again.size() * sizeof(float)), 0)
        << "decoding the codes does not give the voxels back bit for bit";
    const auto maxCode = gpu::adf_voxelMaxCode(std::uint32_t(adf.voxelBits));
    for (const std::uint16_t c : codes) ASSERT_LE(c, maxCode);
}

class Quantized : public ::testing::TestWithParam<Case> {};

TEST_P(Quantized, CodesDecodeExactlyAndTheBoundHoldsDensely) {
    const Case c = GetParam();
    const auto field = makeShape(c.shape);
    const Adf adf = build(*field, c);
    Case floats = c;
    floats.bits = int(ADF_VOXEL_BITS_FLOAT);
    const Adf reference = build(*field, floats);
    EXPECT_EQ(reference.voxelBits, int(ADF_VOXEL_BITS_FLOAT));
    EXPECT_TRUE(reference.decode.empty());
    // The fewest bits from the requested on that keep the bound: never floats on these shapes.
    ASSERT_NE(adf.voxelBits, int(ADF_VOXEL_BITS_FLOAT)) << adf.bound.how;
    EXPECT_GE(adf.voxelBits, c.bits);
    EXPECT_THAT(adf.bound.how, HasSubstr("-bit codes, every leaf checked"));
    expectExactCodes(adf);
    // About the same tree (the descent leaves a sliver of the bound for the codes' rounding, and
    // for 8-bit codes the leaves that miss the bound with them are split), fewer voxel bytes.
    EXPECT_GE(adf.cellCount, reference.cellCount);
    EXPECT_LE(double(adf.cellCount),
              (adf.voxelBits == int(ADF_VOXEL_BITS_8) ? 1.2 : 1.02) * double(reference.cellCount));
    EXPECT_LT(adf.voxelBytes(), reference.voxelBytes());
    EXPECT_DOUBLE_EQ(adf.bound.absolute, c.maxError);
    test::expectClaimedBoundDensely(adf, *field, 4 * c.maxError, 41);

    // Crack-free: nothing beyond rounding, exactly measured; the rounding is codes', at most half
    // a step; and an ADF whose corners disagree by more is caught.
    const Continuity cont = measureContinuity(adf);
    EXPECT_GT(cont.junctions, 0u);
    EXPECT_LE(cont.largestExcess, 0.0) << "largest jump " << cont.largestJump;
    Adf broken = adf;
    for (std::size_t i = 0; i < broken.voxels.size(); ++i)
        broken.voxels[i] += float(1e-2 * c.maxError * double(i % 7));
    EXPECT_GT(measureContinuity(broken).largestExcess, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Shapes, Quantized,
                         ::testing::Values(Case{"sphere", Mode::Superficial, 1e-3, 8},
                                           Case{"box", Mode::Complete, 4e-3, 16},
                                           Case{"torus", Mode::Superficial, 1e-3, 16},
                                           Case{"capsule", Mode::Complete, 2e-3, 8}),
                         [](const auto& p) { return caseName(p.param); });

// Blocks of one level decode a shared leaf corner alike, bit for bit, so faces between leaves of
// one level have no jump at all; only T-junctions may round.
TEST(QuantizedContinuity, SameLevelFacesHaveNoJump) {
    const auto field = makeShape("torus");
    const Adf adf = build(*field, Case{"torus", Mode::Superficial, 1e-3, 16});
    ASSERT_EQ(adf.voxelBits, int(ADF_VOXEL_BITS_16));
    Query q(adf);
    std::uint64_t faces = 0;
    const double hair = 1e-9;
    for (const PackedCell& c : adf.decodeCells()) {
        if (!c.isLeaf() || c.level < 2) continue;
        // The face at +x, if the leaf on its other side has the same level.
        const double h = 1.0 / double(1u << c.level);
        const Vec3 mid((c.coord[0] + 1) * h, (c.coord[1] + 0.5) * h, (c.coord[2] + 0.5) * h);
        if (mid.x + hair >= 1.0) continue;
        const Query::Cell other = q.locate(mid + Vec3(hair, 0, 0));
        if (other.level != c.level || adf.locatedBlock(other.slot) == c.block) continue;
        ++faces;
        const Vec3 p = adf.frame.origin + mid * adf.frame.size;
        const Vec3 e(hair * adf.frame.size, 0, 0);
        // At the face's corners the two leaves read the same texel values, so the jump is the
        // rounding of two interpolations to double, far below a code's step.
        ASSERT_NEAR(q.distance(p - e), q.distance(p + e), 1e-8 * adf.frame.size)
            << "leaf at level " << c.level;
        if (faces > 2000) break;
    }
    EXPECT_GT(faces, 100u) << "too few faces between blocks of one level were tested";
}

// On a lattice source the re-test of every leaf with its decoded corners is as exact as the
// descent's: no violation anywhere.
TEST(QuantizedLattice, BoundIsExactOnPiecewiseTrilinearSource) {
    const auto torus = makeTorus(Vec3(0.1, -0.2, 0.05), 0.6, 0.2, 0.15);
    const test::LatticeField grid(*torus, 0.02);
    std::uint64_t bytes[2] = {};
    for (const int bits : {8, 16}) {
        BuildOptions options;
        options.maxError = 0.0005;
        options.maxDepth = 0;
        options.voxelBits = bits;
        const Adf adf = buildAdf(grid, options);
        EXPECT_TRUE(adf.bound.exact);
        ASSERT_EQ(adf.voxelBits, bits) << adf.bound.how; // 8 bits hold, with leaves split
        bytes[bits == 8 ? 0 : 1] = adf.totalBytes();
        expectExactCodes(adf);
        EXPECT_LE(measureContinuity(adf).largestExcess, 0.0) << bits;
        const auto pts = test::uniformPoints(adf.frame.box(), 150000, 51);
        const auto near = test::nearSurfacePoints(*torus, adf.frame.box(), 100000, 0.01, 52);
        const auto r1 = test::checkClaimedBound(adf, grid, pts);
        const auto r2 = test::checkClaimedBound(adf, grid, near);
        EXPECT_EQ(r1.violations, 0u) << bits << ": " << r1.describe();
        EXPECT_EQ(r2.violations, 0u) << bits << ": " << r2.describe();
    }
    EXPECT_LT(bytes[0], bytes[1]) << "8-bit codes and the leaves split for them save nothing";
}

/// @p tree packed with its blocks quantised to @p bits bits and not checked again.
Adf packUnchecked(Octree tree, const DistanceField& field, int bits) {
    QuantizedBlocks q = quantizeBlocks(tree, bits);
    tree.blocks = std::move(q.blocks);
    tree.decode = std::move(q.decode);
    tree.voxelBits = bits;
    return packOctree(tree, field);
}

// The re-test is what keeps the bound: the tree as the descent left it, stored with 8-bit codes
// and not checked again, breaks it; the builder splits the leaves that miss it with their decoded
// corners and keeps 8 bits with the bound.
TEST(QuantizedBound, EightBitsUncheckedBreakTheBoundTheBuilderKeepsBySplitting) {
    const auto torus = makeTorus(Vec3(0.1, -0.2, 0.05), 0.6, 0.2, 0.15);
    const test::LatticeField lattice(*torus, 0.02);
    const DistanceField* field = &lattice;
    BuildOptions options;
    options.maxError = 0.0005;
    options.maxDepth = 0;
    options.voxelBits = ADF_VOXEL_BITS_8;
    const Adf adf = buildAdf(*field, options);
    ASSERT_EQ(adf.voxelBits, int(ADF_VOXEL_BITS_8)) << adf.bound.how;
    EXPECT_THAT(adf.bound.how, HasSubstr("leaves split so that they meet the bound"));
    EXPECT_DOUBLE_EQ(adf.bound.absolute, options.maxError);
    options.voxelBits = ADF_VOXEL_BITS_FLOAT;
    const Adf unchecked = packUnchecked(buildOctree(*field, options), *field, ADF_VOXEL_BITS_8);
    EXPECT_GT(adf.cellCount, unchecked.cellCount) << "no leaf was split for the 8-bit codes";
    // Both reconstructions and the source are trilinear between lattice nodes, so the nodes near
    // the surface are where either misses the bound if it does anywhere there.
    std::vector<Vec3> nodes;
    const Box box = lattice.bounds();
    auto s = lattice.sampler();
    for (double z = box.min.z; z <= box.max.z; z += 0.02)
        for (double y = box.min.y; y <= box.max.y; y += 0.02)
            for (double x = box.min.x; x <= box.max.x; x += 0.02)
                if (std::abs(s->distance(Vec3(x, y, z))) < 0.05) nodes.emplace_back(x, y, z);
    ASSERT_GT(nodes.size(), 10000u);
    EXPECT_EQ(test::checkClaimedBound(adf, *field, nodes).violations, 0u);
    EXPECT_GT(test::checkClaimedBound(unchecked, *field, nodes).violations, 0u)
        << "8-bit codes met the bound unchecked: the re-test and the splits are not shown to "
           "matter";
}

// An explicit width is kept: 16 bits split nothing and store 16-bit codes.
TEST(QuantizedOptions, SixteenBitsAreKeptWhenAsked) {
    const auto field = makeShape("sphere");
    BuildOptions options;
    options.mode = Mode::Complete;
    options.maxError = 1e-3;
    options.maxDepth = 10;
    options.voxelBits = ADF_VOXEL_BITS_16;
    const Adf adf = buildAdf(*field, options);
    EXPECT_EQ(adf.voxelBits, int(ADF_VOXEL_BITS_16));
    EXPECT_THAT(adf.bound.how, ::testing::Not(HasSubstr("leaves split so that")));
}

TEST(QuantizedOptions, BadBitsAreRefused) {
    const auto field = makeShape("sphere");
    BuildOptions options;
    options.voxelBits = 12;
    try {
        (void)buildAdf(*field, options);
        ADD_FAILURE() << "12 voxel bits were accepted";
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("voxel bits must be 0 (the fewest that keep the bound), "
                                        "8, 16 or 32, got 12"));
    }
    Octree tree;
    EXPECT_THROW((void)quantizeBlocks(tree, 32), InputError);
}

// --- The file ------------------------------------------------------------------------------

/// @p bytes with the 4 bytes at @p at of section TEXR replaced by @p value and the checksums
/// made right again, so that the reader gets past the checksum to the field itself.
std::vector<std::uint8_t> patchTexture(std::vector<std::uint8_t> bytes, std::size_t at,
                                       std::uint32_t value) {
    const std::size_t entry = 24 + 2 * 24; // header, then the third section's entry
    std::uint64_t offset = 0, size = 0;
    std::memcpy(&offset, bytes.data() + entry + 8, 8);
    std::memcpy(&size, bytes.data() + entry + 16, 8);
    std::memcpy(bytes.data() + offset + at, &value, 4);
    const std::uint32_t crc = crc32(bytes.data() + offset, std::size_t(size));
    std::memcpy(bytes.data() + entry + 4, &crc, 4);
    const std::uint32_t tableCrc = crc32(bytes.data() + 24, 3 * 24); // the header's last word
    std::memcpy(bytes.data() + 20, &tableCrc, 4);
    return bytes;
}

using test::decodeError;

TEST(QuantizedFile, CodesRoundTripAndBadTexturesAreRefused) {
    const auto field = makeShape("sphere");
    BuildOptions options;
    options.voxelBits = ADF_VOXEL_BITS_FLOAT;
    const Octree tree = buildOctree(*field, options);
    for (const int bits : {8, 16}) {
        const Adf adf = packUnchecked(tree, *field, bits);
        ASSERT_EQ(adf.voxelBits, bits);
        const auto bytes = encodeAdf(adf);
        const Adf back = decodeAdf(bytes, "q.adf");
        EXPECT_EQ(back.voxelBits, bits);
        EXPECT_EQ(back.options.voxelBits, int(ADF_VOXEL_BITS_FLOAT));
        EXPECT_EQ(back.voxels, adf.voxels);
        EXPECT_EQ(contentDigest(back), contentDigest(adf));
        EXPECT_EQ(encodeAdf(back), bytes);
        // The file holds the codes, not the floats.
        Adf floats = adf;
        floats.voxelBits = int(ADF_VOXEL_BITS_FLOAT);
        floats.decode.clear();
        const auto floatBytes = encodeAdf(floats);
        EXPECT_LT(bytes.size(), floatBytes.size());

        // TEXR: 3 block-grid sides and the block count (16 bytes), the bits, the normals'
        // encoding, then the decode.
        EXPECT_THAT(decodeError(patchTexture(bytes, 16, 12)),
                    HasSubstr("voxels of 12 bits (expected 8, 16 or 32)"));
        EXPECT_THAT(decodeError(patchTexture(bytes, 24 + 4, 0)), // block 0's step
                    HasSubstr("a voxel block's decode is not a finite offset and a positive step"));
        EXPECT_THAT(decodeError(patchTexture(bytes, 24, 0x7F800000u)), // an infinite offset
                    HasSubstr("a voxel block's decode is not a finite offset"));
        // Cut anywhere, the file is refused.
        for (std::size_t n = 0; n < bytes.size(); n += 97) {
            const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
            ASSERT_FALSE(decodeError(cut).empty()) << "prefix of " << n << " bytes was accepted";
        }
    }
}

} // namespace
