// shaders/include/adf/gpu/hash.h
//
// The perfect spatial hash of the packed cell table (Lefebvre & Hoppe 2006, in one dimension;
// Bastos & Celes 2008, section 3.3), written once for C++17 and GLSL 4.50 like layout.h: the
// mixing of a key, its two hashes and its slot, which the packer, the .adf reader, the CPU query
// and the shaders all compute with these functions.
//
// The functions that read a packed ADF are written over accessors, which each language provides
// (as PNanoVDB does with its buffer macros): ADF_VOLUME is the type that names one packed ADF, and
//   AdfCell adf_cellAt(ADF_VOLUME v, uint slot)   uint adf_offsetAt(ADF_VOLUME v, uint i)
//   uint adf_cellCount(ADF_VOLUME v)              uint adf_offsetCount(ADF_VOLUME v)
//   uint adf_seed0(ADF_VOLUME v)                  uint adf_seed1(ADF_VOLUME v)
//   uint adf_reduceCells(ADF_VOLUME v, uint x)    uint adf_reduceOffsets(ADF_VOLUME v, uint x)
//   bool adf_rootLeaf(ADF_VOLUME v)               (the root has no children)
// In C++ such a function is a template on the volume type (ADF_VOLUME_T) and AdfHashView below
// provides them; a type derived from it may add a cache of probe answers (adf_recallProbe,
// adf_rememberProbe: adf::CachedHashView, src/adf/query/probe_cache.h). GLSL declares them here
// and common_query.glsl defines them over its buffers and uniforms.
// clang-format off
#ifndef ADF_GPU_HASH_H
#define ADF_GPU_HASH_H

// Needs layout.h before it in GLSL.
#ifdef __cplusplus
#include <adf/gpu/layout.h>
namespace adf::gpu {
#define ADF_VOLUME_T template <typename AdfView>
#define ADF_VOLUME const AdfView&
#else
#define ADF_VOLUME_T
#define ADF_VOLUME int
#endif

/// murmur3's 32-bit finaliser: a cheap mixer with full avalanche.
ADF_FN uint adf_mix(uint h) {
    h ^= h >> 16u;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13u;
    h *= 0xC2B2AE35u;
    h ^= h >> 16u;
    return h;
}

/// The two hashes of a key before they are reduced to a table's size (adf_hash0, adf_hash1).
ADF_FN uint adf_mix0(uint keyLo, uint keyHi, uint seed) { return adf_mix(keyLo ^ adf_mix(keyHi ^ seed)); }
ADF_FN uint adf_mix1(uint keyLo, uint keyHi, uint seed) { return adf_mix((keyLo * 0x9E3779B1u) ^ adf_mix(keyHi + seed)); }

/// h0: the cell-table position before displacement, in [0, m).
ADF_FN uint adf_hash0(uint keyLo, uint keyHi, uint seed, uint m) { return adf_mix0(keyLo, keyHi, seed) % m; }

/// h1: the offset-table entry of the key, in [0, r).
ADF_FN uint adf_hash1(uint keyLo, uint keyHi, uint seed, uint r) { return adf_mix1(keyLo, keyHi, seed) % r; }

/// The perfect hash (Lefebvre & Hoppe 2006, in one dimension): h(k) = (h0(k) + offsets[h1(k)]) mod m.
/// @p offset is offsets[adf_hash1(...)], which is < m (the .adf reader checks it), as h0 is: so
/// the sum is < 2m and the modulo one subtraction.
ADF_FN uint adf_slot(uint h0, uint offset, uint m) { uint s = h0 + offset; return s >= m ? s - m : s; }

#ifdef __cplusplus
/// The hash arrays of one packed ADF as the search reads them (adf::Adf::hashView).
struct AdfHashView {
    const AdfCell* cells;
    const uint* offsets;
    uint cellCount, offsetCount, seed0, seed1;
    AdfDivisor cellDiv, offsetDiv; // by cellCount and offsetCount
    bool rootLeaf = false;         // the root has no children (adf::Adf::rootFlags)
};
ADF_FN AdfCell adf_cellAt(const AdfHashView& v, uint slot) { return v.cells[slot]; }
/// x mod cellCount and x mod offsetCount, without a division (AdfDivisor).
ADF_FN uint adf_reduceCells(const AdfHashView& v, uint x) { return adf_mod(v.cellDiv, x); }
ADF_FN uint adf_reduceOffsets(const AdfHashView& v, uint x) { return adf_mod(v.offsetDiv, x); }
ADF_FN uint adf_offsetAt(const AdfHashView& v, uint i) { return v.offsets[i]; }
ADF_FN uint adf_cellCount(const AdfHashView& v) { return v.cellCount; }
ADF_FN uint adf_offsetCount(const AdfHashView& v) { return v.offsetCount; }
ADF_FN uint adf_seed0(const AdfHashView& v) { return v.seed0; }
ADF_FN uint adf_seed1(const AdfHashView& v) { return v.seed1; }
ADF_FN bool adf_rootLeaf(const AdfHashView& v) { return v.rootLeaf; }
/// A probe's answer kept from before (adf_probe): none here; a view with a cache overloads this.
/// True with @p slot and @p found set if the key (@p x, @p y, @p z; @p keyLo, @p keyHi) was kept.
ADF_FN bool adf_recallProbe(const AdfHashView&, uint, uint, uint, uint, uint, uint&, bool&) { return false; }
/// Keep a probe's answer (adf_probe): nowhere here; a view with a cache overloads this.
ADF_FN void adf_rememberProbe(const AdfHashView&, uint, uint, uint, uint, uint, uint, bool) {}
#else
AdfCell adf_cellAt(ADF_VOLUME v, uint slot);
uint adf_offsetAt(ADF_VOLUME v, uint i);
uint adf_cellCount(ADF_VOLUME v);
uint adf_offsetCount(ADF_VOLUME v);
uint adf_seed0(ADF_VOLUME v);
uint adf_seed1(ADF_VOLUME v);
bool adf_rootLeaf(ADF_VOLUME v);
uint adf_reduceCells(ADF_VOLUME v, uint x);
uint adf_reduceOffsets(ADF_VOLUME v, uint x);
#endif

/// The slot of identifier (@p keyLo, @p keyHi) in the cell table: the perfect hash (adf_slot) of
/// its two hashes reduced to the tables' sizes. Whether the slot holds the identifier is for the
/// caller to check.
ADF_VOLUME_T ADF_FN uint adf_hashSlot(ADF_VOLUME v, uint keyLo, uint keyHi) {
    uint h0 = adf_reduceCells(v, adf_mix0(keyLo, keyHi, adf_seed0(v)));
    uint h1 = adf_reduceOffsets(v, adf_mix1(keyLo, keyHi, adf_seed1(v)));
    return adf_slot(h0, adf_offsetAt(v, h1), adf_cellCount(v));
}

#ifdef __cplusplus
} // namespace adf::gpu
#endif

#endif // ADF_GPU_HASH_H
// clang-format on
