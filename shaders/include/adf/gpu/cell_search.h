// shaders/include/adf/gpu/cell_search.h
//
// The linear search with coherence (Bastos & Celes 2008, appendix) over the perfect hash
// (hash.h), written once for the CPU query (adf::Query) and the shaders (common_query.glsl), over
// the accessors of a volume that hash.h lists.
// clang-format off
#ifndef ADF_GPU_CELL_SEARCH_H
#define ADF_GPU_CELL_SEARCH_H

// Needs layout.h and hash.h before it in GLSL.
#ifdef __cplusplus
#include <adf/gpu/hash.h>
#include <adf/gpu/layout.h>
namespace adf::gpu {
#endif

/// Does the level-@p level cell containing fixed point (fx, fy, fz) exist and have children? Its
/// slot goes to @p slot. One probe of the perfect hash (paper section 3.3), then the identifier
/// check, which is exact: the slot holds the whole identifier. With @p known the answer is known
/// to be yes (its parent's flags say so, and every ADF the search reads is so: the packer makes
/// it, and the .adf reader refuses a file where a cell marked as having children has no slot,
/// validateCells in adf_file.cpp): the slot alone, with no identifier check and no cell read. The
/// fixed point has ADF_MAX_LEVEL bits a component (the unit cube scaled by 2^ADF_MAX_LEVEL).
ADF_VOLUME_T ADF_FN bool adf_probe(ADF_VOLUME v, uint level, uint fx, uint fy, uint fz, bool known,
                      ADF_OUT(uint) slot) {
    uint shift = ADF_MAX_LEVEL - level;
    uint base = 1u << level;
    uint x = base + (fx >> shift), y = base + (fy >> shift), z = base + (fz >> shift);
    uint lo = adf_keyLo(x, y), hi = adf_keyHi(y, z);
#ifdef __cplusplus
    bool recalled = false;
    if (adf_recallProbe(v, x, y, z, lo, hi, slot, recalled)) return recalled;
#endif
    slot = adf_hashSlot(v, lo, hi);
    bool found = known;
    if (!known) {
        AdfCell c = adf_cellAt(v, slot);
        found = c.keyLo == lo && c.keyHi == hi;
    }
#ifdef __cplusplus
    adf_rememberProbe(v, x, y, z, lo, hi, slot, found);
#endif
    return found;
}

/// The linear search with coherence (paper appendix): the smallest cell containing fixed point
/// (fx, fy, fz), or its ancestor at level @p cap, searched from the cell of level @p level
/// (clamped to [0, @p cap]) that contains it. One loop, one probe a step: each step probes the
/// parent of the cell at @p level; no parent there, up a level; else the cell is the one sought
/// when the search came up to it (the cell below it does not exist, so it is a leaf), when it is
/// at @p cap, or when its parent's flags say it is a leaf (the ADF's root flags for the root);
/// else down a level. Down, the parent is known to exist, so its probe reads no identifier
/// (adf_probe's `known`). With @p sibling, @p slot already holds the parent's slot and the first
/// step makes no probe (adf_searchNear). @p level becomes the cell's level, @p slot its parent's
/// slot, which holds the cell's block and flags (ADF_ROOT_SLOT for the root: adf_locatedBlock),
/// and @p flags that slot's flags (0 for the root), read once in the step that found the slot
/// (the GPU walk takes its empty-space entry from them: adf_gpuEmptyEntry). Returns the probes
/// made: one when the cell is where the search started (none for a sibling), one more for each
/// level moved.
///
/// One loop, not an ascent and then a descent: a SIMD compiler whose lanes run in lockstep runs
/// every branch of a group of lanes and every loop at least once (Mesa's llvmpipe; a GPU's lanes
/// wait for each other alike), so that two loops cost two hashes and two cell reads a search where
/// this costs one.
ADF_VOLUME_T ADF_FN_INLINE uint adf_searchFrom(ADF_VOLUME v, uint fx, uint fy, uint fz, int cap, bool sibling,
                                  ADF_INOUT(int) level, ADF_INOUT(uint) slot,
                                  ADF_OUT(uint) flags) {
    level = level < 0 ? 0 : (level > cap ? cap : level);
    uint probes = 0u;
    bool up = false, down = false; // the way the search has gone
    flags = 0u;
    for (;;) {
        if (level == 0) { // the root, which has no parent
            slot = ADF_ROOT_SLOT;
            flags = 0u;
            if (adf_rootLeaf(v) || cap == 0) break;
            level = 1;
            down = true;
            continue;
        }
        bool exists = true;
        if (!sibling) {
            ++probes;
            exists = adf_probe(v, uint(level - 1), fx, fy, fz, down, slot);
        }
        sibling = false;
        if (!exists) {
            --level;
            up = true;
            continue;
        }
        flags = adf_cellAt(v, slot).flags;
        if (up || level >= cap) break; // found
        uint shift = ADF_MAX_LEVEL - uint(level);
        uint octant = adf_octant(fx >> shift, fy >> shift, fz >> shift);
        if (((flags >> (ADF_CHILD_LEAF_SHIFT + octant)) & 1u) != 0u) break;
        ++level;
        down = true;
    }
    return probes;
}

/// adf_searchFrom with nothing known: the search of a point from the level-@p level cell
/// containing it (the next query of a ray resumes from the last one's level).
ADF_VOLUME_T ADF_FN uint adf_search(ADF_VOLUME v, uint fx, uint fy, uint fz, int cap, ADF_INOUT(int) level,
                       ADF_OUT(uint) slot, ADF_OUT(uint) flags) {
    slot = ADF_ROOT_SLOT;
    return adf_searchFrom(v, fx, fy, fz, cap, false, level, slot, flags);
}

/// adf_search for a point next to the last one located (a ray's next cell): @p level and @p slot
/// are the last cell's level and its parent's slot, (lx, ly, lz) the last point searched. When
/// the point lies in the same parent (a sibling, every other face a ray crosses; the two points
/// agree in the bits above the parent's level), the parent's slot already says whether its cell
/// there is a leaf: no probe at all, or probes down from it only. Nothing is read to know that it
/// is a sibling.
ADF_VOLUME_T ADF_FN_INLINE uint adf_searchNear(ADF_VOLUME v, uint fx, uint fy, uint fz, uint lx, uint ly,
                                  uint lz, int cap, ADF_INOUT(int) level, ADF_INOUT(uint) slot,
                                  ADF_OUT(uint) flags) {
    bool sibling = level >= 1 && level <= cap && slot != ADF_ROOT_SLOT &&
                   (((fx ^ lx) | (fy ^ ly) | (fz ^ lz)) >> (ADF_MAX_LEVEL - uint(level - 1))) == 0u;
    return adf_searchFrom(v, fx, fy, fz, cap, sibling, level, slot, flags);
}

/// The voxel block of the cell adf_search found with @p slot.
ADF_VOLUME_T ADF_FN uint adf_locatedBlock(ADF_VOLUME v, uint slot) {
    return slot == ADF_ROOT_SLOT ? 0u : adf_cellAt(v, slot).block;
}

#ifdef __cplusplus
} // namespace adf::gpu
#endif

#endif // ADF_GPU_CELL_SEARCH_H
// clang-format on
