// Perfect spatial hashing after Lefebvre & Hoppe 2006 ("Perfect spatial hashing"), in one
// dimension: keys are first spread over an offset table by h1; each offset-table entry (a bucket
// of keys) then receives the displacement that moves all of its keys onto free cell-table slots.
// Buckets are placed from the largest down, which is what makes a load near 1 reachable. The
// hash functions are those of layout.h, so the shader computes exactly the same slots.

#include <adf/pack/perfect_hash.h>

#include <adf/core/error.h>

#include <adf/gpu/hash.h>
#include <adf/gpu/layout.h>

#include <algorithm>
#include <numeric>

namespace adf {

namespace {
std::uint32_t lo(std::uint64_t k) {
    return std::uint32_t(k & 0xFFFFFFFFu);
}
std::uint32_t hi(std::uint64_t k) {
    return std::uint32_t(k >> 32);
}
} // namespace

std::uint64_t cellKey(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    return std::uint64_t(gpu::adf_keyLo(x, y)) | (std::uint64_t(gpu::adf_keyHi(y, z)) << 32);
}

std::array<std::uint32_t, 3> cellKeyComponents(std::uint64_t key) {
    std::array<std::uint32_t, 3> k{};
    gpu::adf_keyXYZ(lo(key), hi(key), k[0], k[1], k[2]);
    return k;
}

std::uint32_t PerfectHash::slot(std::uint64_t key) const {
    const auto r = std::uint32_t(offsets.size());
    const gpu::AdfHashView view{nullptr,
                                offsets.data(),
                                tableSize,
                                r,
                                seed0,
                                seed1,
                                gpu::adf_divisor(tableSize ? tableSize : 1u),
                                gpu::adf_divisor(r ? r : 1u),
                                false};
    return gpu::adf_hashSlot(view, lo(key), hi(key));
}

PerfectHash buildPerfectHash(const std::vector<std::uint64_t>& keys) {
    const std::size_t n = keys.size();
    if (n >= (std::size_t(1) << 30))
        throw InputError("buildPerfectHash: " + std::to_string(n) +
                         " cells is too many (max 2^30)");
    {
        std::vector<std::uint64_t> sorted(keys);
        std::sort(sorted.begin(), sorted.end());
        if (!sorted.empty() && sorted.front() == 0)
            throw InputError("buildPerfectHash: key 0 is reserved for empty slots");
        if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
            throw InputError("buildPerfectHash: duplicate keys");
    }
    PerfectHash hash;
    hash.tableSize = std::uint32_t(std::max<std::size_t>(1, n + n / 32 + 1));
    std::size_t tableR = std::max<std::size_t>(1, n / 2 + 1);
    const std::uint32_t m = hash.tableSize;

    // Two keys of one bucket with the same h0 can never be separated by a displacement; such a
    // draw of seeds is thrown away before any placement (it happens in about 2 of 3 draws at this
    // bucket size, and costs one pass over the keys). Only a failed placement grows the offset
    // table.
    for (std::uint32_t attempt = 0;; ++attempt) {
        if (attempt > 1000) throw InputError("buildPerfectHash: no perfect hash found"); // not seen
        const auto r = std::uint32_t(tableR);
        hash.seed0 = gpu::adf_mix(0x5EED0000u + attempt);
        hash.seed1 = gpu::adf_mix(0xB0C4E700u + attempt);
        std::vector<std::uint32_t> h0(n), bucketOf(n);
        std::vector<std::uint32_t> bucketSize(r, 0);
        for (std::size_t i = 0; i < n; ++i) {
            h0[i] = gpu::adf_hash0(lo(keys[i]), hi(keys[i]), hash.seed0, m);
            bucketOf[i] = gpu::adf_hash1(lo(keys[i]), hi(keys[i]), hash.seed1, r);
            ++bucketSize[bucketOf[i]];
        }
        // Keys grouped by bucket (counting sort), buckets ordered by size, largest first.
        std::vector<std::uint32_t> bucketStart(r + 1, 0);
        for (std::uint32_t b = 0; b < r; ++b) bucketStart[b + 1] = bucketStart[b] + bucketSize[b];
        std::vector<std::uint32_t> members(n), fill(bucketStart.begin(), bucketStart.end() - 1);
        for (std::size_t i = 0; i < n; ++i) members[fill[bucketOf[i]]++] = std::uint32_t(i);
        bool separable = true;
        for (std::uint32_t b = 0; b < r && separable; ++b)
            for (std::uint32_t a = bucketStart[b] + 1; a < bucketStart[b + 1] && separable; ++a)
                for (std::uint32_t c = bucketStart[b]; c < a && separable; ++c)
                    separable = h0[members[a]] != h0[members[c]];
        if (!separable) continue;
        std::vector<std::uint32_t> order(r);
        std::iota(order.begin(), order.end(), 0u);
        std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
            return bucketSize[a] > bucketSize[b];
        });

        std::vector<std::uint8_t> used(m, 0);
        hash.offsets.assign(r, 0);
        bool ok = true;
        for (std::uint32_t b : order) {
            const std::uint32_t size = bucketSize[b];
            if (size == 0) break;
            const std::uint32_t* mem = members.data() + bucketStart[b];
            bool placed = false;
            std::uint32_t offset = gpu::adf_mix(b ^ hash.seed1) % m;
            for (std::uint32_t tries = 0; tries < m && !placed;
                 ++tries, offset = (offset + 1) % m) {
                placed = true;
                for (std::uint32_t a = 0; a < size && placed; ++a) {
                    const std::uint32_t s = gpu::adf_slot(h0[mem[a]], offset, m);
                    if (used[s]) placed = false;
                }
                if (placed) {
                    hash.offsets[b] = offset;
                    for (std::uint32_t a = 0; a < size; ++a)
                        used[gpu::adf_slot(h0[mem[a]], offset, m)] = 1;
                }
            }
            if (!placed) {
                ok = false;
                break;
            }
        }
        if (!ok) {
            tableR = tableR + tableR / 4 + 1;
            continue;
        }
        hash.slots.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            hash.slots[i] = gpu::adf_slot(h0[i], hash.offsets[bucketOf[i]], m);
        return hash;
    }
}

} // namespace adf
