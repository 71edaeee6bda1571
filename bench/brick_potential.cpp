// Where an ADF's voxel blocks lie, and what dense bricks of the finest lattice would save: for
// each brick side of 4, 8 and 16 finest cells, (a) the subtrees of that side refined to the finest
// level throughout (every cell of them a leaf at the deepest level), and (b) the subtrees whose
// blocks hold more texels than a dense brick of (side + 1)^3 texels would, with the texels and the
// cell-table slots left if each such subtree were one brick.
//
//   adf_brick_potential FILE.adf [FILE.adf ...]

#include <adf/adf.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <unordered_map>
#include <vector>

using namespace adf;

namespace {

std::uint64_t key(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
    return (x << 42) | (y << 21) | z;
}

void report(const char* path) {
    const Adf adf = loadAdf(path);
    const std::vector<PackedCell> cells = adf.decodeCells();
    int depth = 0;
    std::uint64_t blocks = 0; // one a cell that has children
    for (const PackedCell& c : cells) {
        depth = std::max(depth, c.level);
        blocks += !c.isLeaf();
    }
    std::printf("%s: %zu cells, depth %d, %llu blocks (%llu texels)\n", path, cells.size(), depth,
                static_cast<unsigned long long>(blocks),
                static_cast<unsigned long long>(27 * blocks));
    for (int k = 2; k <= 4 && k <= depth; ++k) {
        const int top = depth - k;
        // Per subtree rooted at level `top`: its blocks, and whether a leaf above the deepest
        // level (or a missing cell) breaks it.
        std::unordered_map<std::uint64_t, std::uint64_t> subBlocks;
        std::unordered_map<std::uint64_t, std::uint64_t> finest;
        for (const PackedCell& c : cells) {
            if (c.level < top) continue;
            const int s = c.level - top;
            const std::uint64_t id = key(c.coord[0] >> s, c.coord[1] >> s, c.coord[2] >> s);
            if (!c.isLeaf())
                ++subBlocks[id];
            else if (c.level == depth)
                ++finest[id];
        }
        const std::uint64_t side = (std::uint64_t(1) << k) + 1, brick = side * side * side;
        const std::uint64_t full = std::uint64_t(1) << (3 * k);
        std::uint64_t fullCount = 0, fullBlocks = 0, cheaper = 0, cheaperBlocks = 0;
        for (const auto& [id, n] : subBlocks) {
            const auto f = finest.find(id);
            if (f != finest.end() && f->second == full) ++fullCount, fullBlocks += n;
            if (27 * n > brick) ++cheaper, cheaperBlocks += n;
        }
        const auto texels = [&](std::uint64_t replaced, std::uint64_t bricks) {
            return 27 * (blocks - replaced) + brick * bricks;
        };
        std::printf("  %2d^3 cells, full: %llu subtrees, %.1f%% of the blocks, texels x%.3f\n",
                    1 << k, static_cast<unsigned long long>(fullCount),
                    100.0 * double(fullBlocks) / double(blocks),
                    double(texels(fullBlocks, fullCount)) / double(27 * blocks));
        std::printf("  %2d^3 cells, where a brick is smaller: %llu subtrees, %.1f%% of the blocks, "
                    "texels x%.3f, slots %llu -> %llu\n",
                    1 << k, static_cast<unsigned long long>(cheaper),
                    100.0 * double(cheaperBlocks) / double(blocks),
                    double(texels(cheaperBlocks, cheaper)) / double(27 * blocks),
                    static_cast<unsigned long long>(blocks),
                    static_cast<unsigned long long>(blocks - cheaperBlocks + cheaper));
    }
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: adf_brick_potential FILE.adf [FILE.adf ...]\n");
        return 1;
    }
    try {
        for (int i = 1; i < argc; ++i) report(argv[i]);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "adf_brick_potential: error: %s\n", e.what());
        return 2;
    }
    return 0;
}
