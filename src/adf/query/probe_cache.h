#pragma once

#include <adf/gpu/hash.h>

#include <cstdint>

namespace adf {

/// @brief The answers of the last hash probes of one CPU search (adf::Query owns one; the shaders
/// have none). A probe is two hashes, two reductions and two dependent loads, and a frame's
/// neighbouring rays probe the same cells, so most probes are answered here (a 256-entry
/// direct-mapped table). An entry holds a key and what adf_probe found for it: the slot and
/// whether the key is there (bit 31 of keyHi, which a key never sets). Zeroed it holds nothing: a
/// key's components hold their level's base bit, so keyLo is never 0.
struct ProbeCache {
    static constexpr std::uint32_t kSize = 256u;
    std::uint32_t keyLo[kSize], keyHi[kSize], slot[kSize];
    /// The entry of the key of components (@p x, @p y, @p z).
    static std::uint32_t index(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
        return (x ^ (y * 7u) ^ (z * 13u)) & (kSize - 1u);
    }
};

/// @brief The hash arrays of a packed ADF with the ProbeCache of the search that reads them: the
/// volume the shared search (cell_search.h) reads for adf::Query. The accessors are
/// gpu::AdfHashView's; the two below keep and recall the probes' answers.
struct CachedHashView : gpu::AdfHashView {
    ProbeCache* cache; ///< never null
    CachedHashView(const gpu::AdfHashView& view, ProbeCache& probeCache)
        : gpu::AdfHashView(view), cache(&probeCache) {}
};

/// The answer of the last probe of the key (@p keyLo, @p keyHi) of components (@p x, @p y, @p z)
/// if @p v's cache holds it: true, with @p slot and @p found (the key is in the table) set.
inline bool adf_recallProbe(const CachedHashView& v, std::uint32_t x, std::uint32_t y,
                            std::uint32_t z, std::uint32_t keyLo, std::uint32_t keyHi,
                            std::uint32_t& slot, bool& found) {
    const std::uint32_t entry = ProbeCache::index(x, y, z);
    if (v.cache->keyLo[entry] != keyLo || (v.cache->keyHi[entry] & 0x7FFFFFFFu) != keyHi)
        return false;
    slot = v.cache->slot[entry];
    found = (v.cache->keyHi[entry] >> 31u) != 0u;
    return true;
}

/// Keep the answer of a probe of the key (@p keyLo, @p keyHi) of components (@p x, @p y, @p z)
/// in @p v's cache, in place of what its entry held.
inline void adf_rememberProbe(const CachedHashView& v, std::uint32_t x, std::uint32_t y,
                              std::uint32_t z, std::uint32_t keyLo, std::uint32_t keyHi,
                              std::uint32_t slot, bool found) {
    const std::uint32_t entry = ProbeCache::index(x, y, z);
    v.cache->keyLo[entry] = keyLo;
    v.cache->keyHi[entry] = keyHi | (found ? 0x80000000u : 0u);
    v.cache->slot[entry] = slot;
}

} // namespace adf
