// The packed form: perfect hash, voxel blocks, packed query against the pointer octree, smooth
// normals, coherence and LOD.

#include "core_test_util.h"

#include <adf/adf.h>
#include <adf/detail/trilinear.h>
#include <adf/pack/normals.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cstdio>
#include <random>
#include <set>
#include <unordered_set>

using namespace adf;

namespace {

struct Built {
    std::unique_ptr<DistanceField> field;
    Octree tree;
    Adf adf;
};

Built build(const char* shape, Mode mode, double maxError, int depth = 9, bool crackFree = true) {
    Built b;
    b.field = makeShape(shape);
    BuildOptions o;
    o.mode = mode;
    o.maxError = maxError;
    o.maxDepth = depth;
    o.crackFree = crackFree;
    b.tree = buildOctree(*b.field, o);
    b.adf = packOctree(b.tree, *b.field);
    return b;
}

/// The largest angle between a unit normal and its 16-bit octahedral code (packNormal).
constexpr double kOctMaxErrorRadians = 0.65 * M_PI / 180.0;

std::uint64_t keyOf(const CellCoord& c) {
    const std::uint32_t base = 1u << c.level;
    return cellKey(base + c.x, base + c.y, base + c.z);
}

TEST(PerfectHash, EveryCellWithChildrenFoundNoCollisionsOtherKeysRejected) {
    const Built b = build("torus", Mode::Complete, 1e-3);
    const Adf& adf = b.adf;
    std::set<std::uint32_t> slots;
    std::unordered_set<std::uint64_t> keys; // of the cells that have children
    // Where the readers look (adf_hashSlot), apart from where the packer put each key.
    const gpu::AdfHashView view = adf.hashView();
    const auto slotOf = [&](std::uint64_t k) {
        return gpu::adf_hashSlot(view, std::uint32_t(k), std::uint32_t(k >> 32));
    };
    std::size_t parents = 0;
    for (const auto& c : b.tree.cells) {
        if (c.isLeaf()) continue;
        ++parents;
        const std::uint64_t k = keyOf(c.coord);
        keys.insert(k);
        const std::uint32_t s = slotOf(k);
        ASSERT_EQ(adf.cells[s].keyLo, std::uint32_t(k));
        ASSERT_EQ(adf.cells[s].keyHi, std::uint32_t(k >> 32));
        EXPECT_EQ(gpu::adf_cellLevel(adf.cells[s].flags), std::uint32_t(c.coord.level));
        for (std::uint32_t o = 0; o < 8; ++o) {
            const OctreeCell& child = b.tree.cells[std::size_t(c.firstChild) + o];
            EXPECT_EQ(adf.cells[s].block, std::uint32_t(child.block));
            EXPECT_EQ(gpu::adf_childFlags(adf.cells[s].flags, o), std::uint32_t(child.flags));
        }
        EXPECT_TRUE(slots.insert(s).second) << "two cells share slot " << s;
    }
    EXPECT_EQ(slots.size(), parents);
    EXPECT_EQ(1 + 8 * parents, b.tree.cells.size());
    EXPECT_LE(double(adf.cells.size()), 1.05 * double(parents) + 2);

    // 1,000,000 keys of cells without children (leaves, or cells that do not exist), at every
    // level the tree has and one below.
    std::mt19937_64 rng(99);
    std::size_t rejected = 0, tried = 0;
    while (tried < 1000000) {
        const int level = int(rng() % std::uint64_t(b.adf.depth + 2));
        const std::uint32_t mask = (1u << level) - 1;
        const CellCoord c{std::uint32_t(rng()) & mask, std::uint32_t(rng()) & mask,
                          std::uint32_t(rng()) & mask, level};
        const std::uint64_t k = keyOf(c);
        if (keys.count(k)) continue;
        ++tried;
        const std::uint32_t s = slotOf(k);
        rejected += !(adf.cells[s].keyLo == std::uint32_t(k) &&
                      adf.cells[s].keyHi == std::uint32_t(k >> 32));
    }
    EXPECT_EQ(rejected, tried) << "seed 99";
}

TEST(PerfectHash, BuildsForManyKeySetSizes) {
    std::mt19937_64 rng(5);
    for (std::size_t n : {1u, 2u, 7u, 100u, 5000u, 200000u, 1000000u}) {
        std::unordered_set<std::uint64_t> set;
        while (set.size() < n) set.insert((rng() & 0x7FFFFFFFFFFFFFFFull) | 1);
        const std::vector<std::uint64_t> keys(set.begin(), set.end());
        const PerfectHash h = buildPerfectHash(keys);
        std::set<std::uint32_t> slots;
        for (std::size_t i = 0; i < n; ++i) {
            EXPECT_EQ(h.slot(keys[i]), h.slots[i]);
            EXPECT_LT(h.slots[i], h.tableSize);
            slots.insert(h.slots[i]);
        }
        EXPECT_EQ(slots.size(), n) << "collision with " << n << " keys";
        EXPECT_LE(h.offsets.size(), std::size_t(h.tableSize)) << n << " keys";
    }
    EXPECT_THROW((void)buildPerfectHash({3, 3}), InputError);
    EXPECT_THROW((void)buildPerfectHash({0, 3}), InputError);
}

TEST(VoxelBlocks, SiblingsShareVoxelsAndCornersReadBackExactly) {
    // The paper's reconstruction, whose texels are the field's samples (a crack-free one's
    // T-junctions hold interpolations instead: test_crack_free.cpp).
    const Built b = build("box", Mode::Superficial, 1e-3, 9, false);
    const Adf& adf = b.adf;
    EXPECT_LT(adf.replicationRatio(), 8.0);
    std::uint64_t leaves = 0;
    for (const auto& c : b.tree.cells) leaves += c.isLeaf();
    // Naive storage keeps 8 voxels a leaf; blocks keep fewer per distinct position.
    EXPECT_LT(double(adf.blockCount) * 27.0, 8.0 * double(leaves));
    const auto dim = adf.texDim();
    for (std::uint32_t d : dim) EXPECT_LE(d, ADF_MAX_TEXTURE_SIDE);
    EXPECT_GE(std::uint64_t(adf.blockDim[0]) * adf.blockDim[1] * adf.blockDim[2], adf.blockCount);

    // Every cell's 8 corners: the field at the corner (non-root) and the texel in its block.
    EXPECT_NE(adf.voxelBits, int(ADF_VOXEL_BITS_FLOAT)) << "the codes' rounding is not tested";
    // Voxel codes round a sample once, to the coarsest step of the blocks that hold it as a
    // leaf's corner, or to its own block's (quantize.h): by at most half the largest step.
    double rounding = 0.0;
    for (const gpu::AdfBlockDecode& d : adf.decode) rounding = std::max(rounding, 0.5 * d.step);
    auto s = b.field->sampler();
    for (const auto& c : b.tree.cells) {
        const std::uint32_t x0 = gpu::adf_blockX(std::uint32_t(c.block), adf.blockDim[0]);
        const std::uint32_t y0 =
            gpu::adf_blockY(std::uint32_t(c.block), adf.blockDim[0], adf.blockDim[1]);
        const std::uint32_t z0 =
            gpu::adf_blockZ(std::uint32_t(c.block), adf.blockDim[0], adf.blockDim[1]);
        const int o = c.coord.level == 0 ? 0 : c.coord.octant();
        const int scale = c.coord.level == 0 ? 2 : 1;
        const double h = adf.frame.cellSize(c.coord.level);
        for (int k = 0; k < 8; ++k) {
            const int dx = k & 1, dy = (k >> 1) & 1, dz = (k >> 2) & 1;
            const std::size_t tx = x0 + std::size_t((o & 1) + scale * dx);
            const std::size_t ty = y0 + std::size_t(((o >> 1) & 1) + scale * dy);
            const std::size_t tz = z0 + std::size_t(((o >> 2) & 1) + scale * dz);
            const float texel = adf.voxels[(tz * dim[1] + ty) * dim[0] + tx];
            const Vec3 corner =
                adf.frame.origin + (Vec3(c.coord.x, c.coord.y, c.coord.z) + Vec3(dx, dy, dz)) * h;
            ASSERT_NEAR(texel, s->distance(corner), 1e-6 + rounding)
                << "cell level " << c.coord.level << " corner " << k;
        }
    }
}

// The searches and the block addresses divide by constants with multiplications (layout.h,
// AdfDivisor): the same quotients and remainders as / and % for every divisor size, at the ends
// of the 32-bit range and at random.
TEST(Layout, DivisionByConstantsIsExact) {
    std::mt19937 rng(5);
    std::vector<std::uint32_t> divisors = {
        1u,     2u,     3u,          5u,          7u,          641u,        1000u,      65535u,
        65536u, 65537u, 0x7FFFFFFFu, 0x80000000u, 0x80000001u, 0xFFFFFFFEu, 0xFFFFFFFFu};
    for (int i = 0; i < 200; ++i) divisors.push_back(std::uint32_t(rng()) >> (rng() % 32) | 1u);
    for (const std::uint32_t d : divisors) {
        const gpu::AdfDivisor q = gpu::adf_divisor(d);
        std::vector<std::uint32_t> xs = {0u,          1u,          d - 1u,
                                         d,           d + 1u,      0xFFFFFFFFu,
                                         0xFFFFFFFEu, 0x80000000u, (0xFFFFFFFFu / d) * d - 1u};
        for (int i = 0; i < 2000; ++i) xs.push_back(std::uint32_t(rng()));
        for (const std::uint32_t x : xs) {
            ASSERT_EQ(gpu::adf_div(q, x), x / d) << x << " / " << d;
            ASSERT_EQ(gpu::adf_mod(q, x), x % d) << x << " % " << d;
        }
    }
    // adf_blockOrigin is adf_blockX/Y/Z for every block of a tiling
    const std::uint32_t dim[3] = {37, 11, 5};
    const gpu::AdfDivisor bx = gpu::adf_divisor(dim[0]), by = gpu::adf_divisor(dim[1]);
    for (std::uint32_t b = 0; b < dim[0] * dim[1] * dim[2]; ++b) {
        std::uint32_t x = 0, y = 0, z = 0;
        gpu::adf_blockOrigin(b, bx, by, x, y, z);
        ASSERT_EQ(x, gpu::adf_blockX(b, dim[0]));
        ASSERT_EQ(y, gpu::adf_blockY(b, dim[0], dim[1]));
        ASSERT_EQ(z, gpu::adf_blockZ(b, dim[0], dim[1]));
    }
}

// On the GPU bits 8-23 of a slot's flags hold its empty-space entry (layout.h, adf_gpuFlags); the
// search reads the leaf bits and the level there as on the CPU, so those must pass unchanged.
TEST(Layout, GpuFlagsHoldTheEmptyEntryAndKeepTheLeafBitsAndLevel) {
    std::mt19937 rng(11);
    for (int i = 0; i < 10000; ++i) {
        const std::uint32_t flags = std::uint32_t(rng()) & 0x1FFFFFFFu,
                            entry = std::uint32_t(rng());
        const std::uint32_t g = gpu::adf_gpuFlags(flags, entry);
        ASSERT_EQ(gpu::adf_gpuEmptyEntry(g), entry & ADF_GPU_EMPTY_MASK) << "seed 11, " << i;
        ASSERT_EQ(gpu::adf_cellLevel(g), gpu::adf_cellLevel(flags)) << "seed 11, " << i;
        for (std::uint32_t o = 0; o < 8; ++o)
            ASSERT_EQ(gpu::adf_childFlags(g, o) & ADF_CELL_LEAF,
                      gpu::adf_childFlags(flags, o) & ADF_CELL_LEAF)
                << "seed 11, " << i << ", octant " << o;
    }
}

// Query's search probes through a ProbeCache (src/adf/query/probe_cache.h): a probe answers as the
// plain hash does, and the cache then holds that answer for the key.
TEST(PackedQuery, ProbeCacheHoldsWhatTheHashAnswers) {
    const Built b = build("torus", Mode::Superficial, 1e-3);
    ProbeCache cache{};
    const gpu::AdfHashView plain = b.adf.hashView();
    const CachedHashView cached(plain, cache);
    std::mt19937 rng(13);
    for (int i = 0; i < 20000; ++i) {
        const std::uint32_t f[3] = {std::uint32_t(rng()) >> 12, std::uint32_t(rng()) >> 12,
                                    std::uint32_t(rng()) >> 12}; // ADF_MAX_LEVEL bits
        const std::uint32_t level = std::uint32_t(rng()) % std::uint32_t(b.adf.depth);
        std::uint32_t want = 0, got = 0;
        const bool wantFound = gpu::adf_probe(plain, level, f[0], f[1], f[2], false, want);
        const bool gotFound = gpu::adf_probe(cached, level, f[0], f[1], f[2], false, got);
        ASSERT_EQ(gotFound, wantFound) << "seed 13, " << i;
        ASSERT_EQ(got, want) << "seed 13, " << i; // the slot the hash names, found or not
        std::uint32_t k[3];
        for (int a = 0; a < 3; ++a) k[a] = (1u << level) + (f[a] >> (ADF_MAX_LEVEL - level));
        std::uint32_t slot = 0;
        bool found = !wantFound;
        ASSERT_TRUE(adf_recallProbe(cached, k[0], k[1], k[2], gpu::adf_keyLo(k[0], k[1]),
                                    gpu::adf_keyHi(k[1], k[2]), slot, found))
            << "seed 13, " << i;
        ASSERT_EQ(found, wantFound) << "seed 13, " << i;
        ASSERT_EQ(slot, got) << "seed 13, " << i;
    }
}

TEST(PackedQuery, EqualsPointerOctreeBitForBit) {
    for (Mode mode : {Mode::Complete, Mode::Superficial}) {
        const Built b = build("torus", mode, 1e-3);
        Query q(b.adf);
        const auto pts = test::uniformPoints(b.adf.frame.box(), 100000, 3);
        for (const Vec3& p : pts) ASSERT_EQ(q.distance(p), b.tree.sample(p)) << "seed 3";
        // And with an LOD cap at every level.
        for (int cap = 0; cap <= b.adf.depth; ++cap) {
            Query lod(b.adf, cap);
            for (std::size_t i = 0; i < 2000; ++i) {
                ASSERT_EQ(lod.distance(pts[i]), b.tree.sample(pts[i], cap)) << "cap " << cap;
                ASSERT_LE(lod.lastLevel(), cap);
            }
        }
        // The GL_LINEAR-style filter at the cell's texel coordinate gives the same value.
        for (std::size_t i = 0; i < 20000; ++i) {
            const Query::Cell cell = q.locate(b.adf.frame.toUnit(pts[i]));
            EXPECT_NEAR(q.filterVoxels(q.texelCoord(cell)), b.tree.sample(pts[i]), 1e-6);
        }
    }
}

TEST(PackedQuery, CoherenceGivesSameAnswersWithFewerProbes) {
    const Built b = build("torus", Mode::Superficial, 1e-3);
    Query coherent(b.adf), naive(b.adf);
    naive.setCoherent(false);
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    for (int ray = 0; ray < 200; ++ray) {
        const Vec3 a(u(rng), u(rng), u(rng)), z(u(rng), u(rng), u(rng));
        for (int i = 0; i <= 200; ++i) {
            const Vec3 p = a + (z - a) * (i / 200.0);
            ASSERT_EQ(coherent.distance(p), naive.distance(p));
        }
    }
    EXPECT_LT(coherent.probes(), naive.probes());
}

/// The cell containing unit point @p u found the plain way, apart from layout.h's search: from the
/// root down, each level's slot probed by the perfect hash with its identifier checked.
Query::Cell cellFromTheRoot(const Adf& adf, const Vec3& u) {
    const std::uint32_t f[3] = {detail::toFixed(u.x), detail::toFixed(u.y), detail::toFixed(u.z)};
    Query::Cell c;
    c.slot = ADF_ROOT_SLOT;
    for (;;) {
        const std::uint32_t shift = ADF_MAX_LEVEL - std::uint32_t(c.level);
        for (int a = 0; a < 3; ++a) c.coord[a] = f[a] >> shift;
        const bool leaf =
            c.slot == ADF_ROOT_SLOT
                ? (adf.rootFlags & ADF_CELL_LEAF) != 0
                : (gpu::adf_childFlags(adf.cells[c.slot].flags,
                                       gpu::adf_octant(c.coord[0], c.coord[1], c.coord[2])) &
                   ADF_CELL_LEAF) != 0;
        if (leaf) return c;
        const std::uint32_t base = 1u << std::uint32_t(c.level);
        const std::uint32_t x = base + c.coord[0], y = base + c.coord[1], z = base + c.coord[2];
        const std::uint32_t lo = gpu::adf_keyLo(x, y), hi = gpu::adf_keyHi(y, z);
        const std::uint32_t m = std::uint32_t(adf.cells.size());
        const std::uint32_t r = std::uint32_t(adf.offsets.size());
        c.slot = gpu::adf_slot(gpu::adf_hash0(lo, hi, adf.seed0, m),
                               adf.offsets[gpu::adf_hash1(lo, hi, adf.seed1, r)], m);
        EXPECT_EQ(adf.cells[c.slot].keyLo, lo);
        EXPECT_EQ(adf.cells[c.slot].keyHi, hi);
        ++c.level;
    }
}

// The coherent search (cell_search.h's adf_searchNear: a sibling told by the bits the points share,
// one loop of one probe a level, down without identifier reads) finds the cell that the search
// from level 1 finds, and the cell found from the root the plain way (cellFromTheRoot), slot
// included, for steps to neighbours as a ray makes them and for jumps anywhere; so does an ADF
// whose root is a leaf, which has no slot to probe.
TEST(PackedQuery, CoherentSearchFindsTheSameCellAsTheSearchFromTheTop) {
    std::vector<Built> adfs;
    adfs.push_back(build("torus", Mode::Superficial, 1e-3));
    adfs.push_back(build("sphere", Mode::Complete, 1e-3, 7));
    adfs.push_back(build("sphere", Mode::Complete, 1.19)); // the root alone meets the bound
    ASSERT_NE(adfs.back().adf.rootFlags & ADF_CELL_LEAF, 0u);
    ASSERT_EQ(adfs.front().adf.rootFlags & ADF_CELL_LEAF, 0u);
    for (const Built& b : adfs) {
        Query coherent(b.adf), naive(b.adf);
        naive.setCoherent(false);
        std::mt19937 rng(29);
        std::uniform_real_distribution<double> u(0.0, 1.0), step(-0.004, 0.004);
        Vec3 p(0.5);
        for (int i = 0; i < 40000; ++i) {
            if (i % 100 == 0)
                p = Vec3(u(rng), u(rng), u(rng)); // a jump
            else
                p = glm::clamp(p + Vec3(step(rng), step(rng), step(rng)), Vec3(0.0), Vec3(1.0));
            const Query::Cell c = coherent.locate(p), n = naive.locate(p);
            const Query::Cell r = cellFromTheRoot(b.adf, p);
            ASSERT_EQ(c.level, n.level) << i;
            ASSERT_EQ(c.slot, n.slot) << i;
            ASSERT_EQ(c.level, r.level) << i;
            ASSERT_EQ(c.slot, r.slot) << i;
            for (int a = 0; a < 3; ++a) {
                ASSERT_EQ(c.coord[a], n.coord[a]) << i;
                ASSERT_EQ(c.coord[a], r.coord[a]) << i;
            }
        }
        EXPECT_LE(coherent.probes(), naive.probes());
    }
}

TEST(PackedQuery, GradientMatchesFiniteDifferencesInsideCells) {
    const Built b = build("sphere", Mode::Complete, 1e-3);
    Query q(b.adf);
    const auto pts = test::uniformPoints(b.adf.frame.box(), 2000, 23);
    for (const Vec3& p : pts) {
        const Vec3 g = q.gradient(p);
        const double h = 1e-7;
        Vec3 fd;
        for (int a = 0; a < 3; ++a) {
            Vec3 e(0.0);
            e[a] = h;
            fd[a] = (q.distance(p + e) - q.distance(p - e)) / (2 * h);
        }
        EXPECT_NEAR(glm::length(g - fd), 0.0, 1e-3) << "seed 23";
    }
}

// Paper 4.3: normals from the texture are unit and continuous across faces between leaves, where
// cell-local gradients jump. Continuous to within the normals' quantisation: where a small leaf
// meets a larger one, its corner on the larger leaf's face holds the interpolated normal encoded
// once more, so the two sides differ by up to two encoding errors.
TEST(SmoothNormals, UnitAndContinuousAcrossCellFaces) {
    const Built b = build("torus", Mode::Superficial, 2e-3);
    Query q(b.adf);
    auto s = b.field->sampler();
    std::mt19937 rng(41);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double smoothJump = 0, cellJump = 0, worstAngle = 0;
    int faces = 0;
    const auto near = test::nearSurfacePoints(*b.field, b.adf.frame.box(), 20000, 0.0, 43);
    for (const Vec3& p : near) {
        // Snap the point onto the face of its leaf that is normal to a random axis.
        (void)q.distance(p);
        const int level = q.lastLevel();
        const double h = b.adf.frame.cellSize(level);
        const int axis = int(rng() % 3);
        Vec3 f = p;
        f[axis] =
            b.adf.frame.origin[axis] + std::round((p[axis] - b.adf.frame.origin[axis]) / h) * h;
        if (f[axis] <= b.adf.frame.origin[axis] ||
            f[axis] >= b.adf.frame.origin[axis] + b.adf.frame.size)
            continue;
        Vec3 e(0.0);
        e[axis] = 1e-9 * b.adf.frame.size;
        const Vec3 n1 = q.normal(f - e), n2 = q.normal(f + e);
        EXPECT_NEAR(glm::length(n1), 1.0, 1e-9);
        smoothJump = std::max(smoothJump, glm::length(n1 - n2));
        const Vec3 g1 = glm::normalize(q.gradient(f - e)), g2 = glm::normalize(q.gradient(f + e));
        cellJump = std::max(cellJump, glm::length(g1 - g2));
        // And the smooth normal points where the true gradient does.
        Vec3 g;
        for (int a = 0; a < 3; ++a) {
            Vec3 d(0.0);
            d[a] = 1e-6;
            g[a] = s->distance(f + d) - s->distance(f - d);
        }
        worstAngle =
            std::max(worstAngle, std::acos(std::clamp(glm::dot(glm::normalize(g), n1), -1.0, 1.0)));
        ++faces;
    }
    ASSERT_GT(faces, 10000);
    EXPECT_LT(smoothJump, 2 * kOctMaxErrorRadians)
        << "largest normal jump across a face (seed 41/43)";
    EXPECT_GT(cellJump, 10 * smoothJump) << "cell gradients should show the C1 seams";
    EXPECT_LT(worstAngle, 0.1) << "radians from the true normal";
}

TEST(SmoothNormals, OctahedralEncodingIsWithinItsQuantisation) {
    // 16-bit octahedral codes: the best of the 4 nearest codes is within half a diagonal of the
    // 1/127 grid; on the sphere that is at most 0.65 degree (measured: 0.63).
    std::mt19937 rng(3);
    std::normal_distribution<double> g;
    double worst = 0.0;
    for (int i = 0; i < 200000; ++i) {
        const Vec3 n = glm::normalize(Vec3(g(rng), g(rng), g(rng)));
        const Vec3 back = unpackNormal(packNormal(n));
        EXPECT_NEAR(glm::length(back), 1.0, 1e-12);
        worst = std::max(worst, std::acos(std::clamp(glm::dot(back, n), -1.0, 1.0)));
    }
    EXPECT_LT(worst, kOctMaxErrorRadians) << "seed 3";
    // The axes and the folds are exact: +-x, +-y, +-z.
    for (const Vec3& n : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0),
                          Vec3(0, 0, 1), Vec3(0, 0, -1)})
        EXPECT_LT(glm::length(unpackNormal(packNormal(n)) - n), 1e-6);
    EXPECT_EQ(packNormal(Vec3(0.0)), packNormal(Vec3(0, 0, 1)));
}

// A distance-only ADF (NormalSource::Field) takes its smooth normal from the voxels of the cell's
// block (normals.h's adf_blockNormal): unit, near the true normal (a cell-wide difference of the
// reconstruction, so less near than the stored normals, which are the source's own), continuous
// across the faces between the 8 cells of a block, whose corner slopes they share. Same tree,
// same voxels: only the normal differs.
TEST(FieldNormals, UnitNearTheTrueNormalAndContinuousInsideABlock) {
    const Built b = build("torus", Mode::Superficial, 2e-3);
    PackOptions pack;
    pack.normals = NormalSource::Field;
    const Adf bare = packOctree(b.tree, *b.field, {}, pack);
    ASSERT_FALSE(bare.hasNormalTexture());
    ASSERT_EQ(bare.voxels, b.adf.voxels);
    Query q(bare), qs(b.adf);
    auto s = b.field->sampler();
    std::mt19937 rng(47);
    double worst = 0, sum = 0, worstStored = 0, innerJump = 0;
    int n = 0, inner = 0;
    for (const Vec3& p : test::nearSurfacePoints(*b.field, b.adf.frame.box(), 20000, 0.0, 49)) {
        const Vec3 nf = q.normal(p);
        EXPECT_NEAR(glm::length(nf), 1.0, 1e-9);
        Vec3 g;
        for (int a = 0; a < 3; ++a) {
            Vec3 d(0.0);
            d[a] = 1e-6;
            g[a] = s->distance(p + d) - s->distance(p - d);
        }
        g = glm::normalize(g);
        const double angle = std::acos(std::clamp(glm::dot(g, nf), -1.0, 1.0));
        worst = std::max(worst, angle);
        sum += angle;
        worstStored =
            std::max(worstStored, std::acos(std::clamp(glm::dot(g, qs.normal(p)), -1.0, 1.0)));
        ++n;
        // The face between two siblings: the middle plane of their parent, normal to an axis.
        (void)q.distance(p);
        const int level = q.lastLevel();
        if (level < 1) continue;
        const double hp = b.adf.frame.cellSize(level - 1);
        const int axis = int(rng() % 3);
        Vec3 f = p;
        const double o = b.adf.frame.origin[axis];
        f[axis] = o + (std::floor((p[axis] - o) / hp) + 0.5) * hp;
        Vec3 e(0.0);
        e[axis] = 1e-9 * b.adf.frame.size;
        (void)q.distance(f - e);
        if (q.lastLevel() != level) continue;
        (void)q.distance(f + e);
        if (q.lastLevel() != level) continue;
        innerJump = std::max(innerJump, glm::length(q.normal(f - e) - q.normal(f + e)));
        ++inner;
    }
    ASSERT_GT(n, 15000);
    ASSERT_GT(inner, 5000);
    RecordProperty("mean_degrees", std::to_string(sum / n * 180 / M_PI));
    RecordProperty("max_degrees", std::to_string(worst * 180 / M_PI));
    RecordProperty("stored_max_degrees", std::to_string(worstStored * 180 / M_PI));
    EXPECT_LT(sum / n, 0.02) << "mean radians from the true normal (seed 47/49)";
    EXPECT_LT(worst, 0.2) << "radians from the true normal (seed 47/49)";
    EXPECT_LT(worstStored, 0.02) << "the stored normals are the source's own";
    EXPECT_LT(innerJump, 1e-5) << "largest normal jump across a face inside a block";
}

/// Forwards to a field and counts the samplers made: one per thread that sampled, per stage.
class CountingField final : public DistanceField {
public:
    explicit CountingField(const DistanceField& f) : mField(f) {}
    Box bounds() const override { return mField.bounds(); }
    std::unique_ptr<FieldSampler> sampler() const override {
        ++mSamplers;
        return mField.sampler();
    }
    std::optional<Lattice> lattice() const override { return mField.lattice(); }
    double lipschitz() const override { return mField.lipschitz(); }
    Box validBox() const override { return mField.validBox(); }
    std::string describe() const override { return mField.describe(); }
    int takeSamplerCount() const { return mSamplers.exchange(0); }

private:
    const DistanceField& mField;
    mutable std::atomic<int> mSamplers{0};
};

/// Runs @p fn on exactly @p threads threads (oversubscribing a smaller machine).
template <typename Fn> auto onThreads(int threads, Fn&& fn) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    tbb::task_arena arena(threads);
    return arena.execute(std::forward<Fn>(fn));
}

// Determinism: the same field and options give the same ADF whatever the thread count or the
// run. One thread and 2 and 8 threads, twice each, must give one content digest.
TEST(Determinism, SameDigestForAnyThreadCountAndRun) {
    struct Case {
        const char* shape;
        Mode mode;
        double maxError;
        int maxDepth;
    };
    for (const Case& c :
         {Case{"torus", Mode::Superficial, 2e-3, 8}, Case{"capsule", Mode::Complete, 3e-3, 7}}) {
        const auto shape = makeShape(c.shape);
        const CountingField field(*shape);
        BuildOptions o;
        o.mode = c.mode;
        o.maxError = c.maxError;
        o.maxDepth = c.maxDepth;
        const Adf one = onThreads(1, [&] { return buildAdf(field, o); });
        EXPECT_EQ(field.takeSamplerCount(), 2) << "one sampler for the build, one for the normals";
        ASSERT_GT(one.cellCount, 5000u) << "too small to be split over threads";
        const std::string want = digestHex(contentDigest(one));
        int samplers = 0; // over the runs below: more than 2 a run where threads shared the work
        for (const int threads : {2, 8}) {
            for (int run = 0; run < 2; ++run) {
                const Adf many = onThreads(threads, [&] { return buildAdf(field, o); });
                samplers += field.takeSamplerCount();
                EXPECT_EQ(digestHex(contentDigest(many)), want)
                    << c.shape << ", " << threads << " threads, run " << run;
                EXPECT_EQ(many.voxels, one.voxels) << c.shape << ", " << threads << " threads";
                EXPECT_EQ(many.normals, one.normals) << c.shape << ", " << threads << " threads";
            }
        }
        EXPECT_GT(samplers, 2 * 4) << c.shape << ": the builds ran on one thread only";
        std::printf("%s: %llu cells, digest %s, %d samplers in 4 threaded builds\n", c.shape,
                    static_cast<unsigned long long>(one.cellCount), want.c_str(), samplers);
    }
}

} // namespace
