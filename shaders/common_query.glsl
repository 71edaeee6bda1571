// shaders/common_query.glsl: the cell search and reconstruction over a packed ADF (Bastos & Celes
// 2008, section 3.4 and the appendix), the GLSL side of adf::Query (src/adf/query/query.cpp): the
// search itself is cell_search.h's adf_search, over the accessors (hash.h) defined here. Needs
// layout.h, hash.h, cell_search.h, normals.h, ray_cell.h and ray_walk.h (adf_toFixed) before it.
// Up to ADF_VOLUMES ADFs can be bound at once (2 when morphing); `v` selects one and is always a
// literal, so every array index is constant.
//
// Bindings: cell table of volume v in SSBO 2v, its offset table in SSBO 2v + 1, its blocks'
// decodes (layout.h's AdfBlockDecode) in SSBO 4 + v, its voxel texture on unit 2v, its normal
// texture (smooth normals of an ADF that stores them) on unit 2v + 1. ADF_EFFECT_FIELD_NORMALS
// (volume 0) and ADF_EFFECT_FIELD_NORMALS_B (volume 1) mark a distance-only ADF, whose smooth
// normal comes from the voxels of the cell's block (adf_fieldNormal) and which binds no normal
// texture. Voxel codes (R8 or R16, unsigned normalized, read
// as code / maxCode) are filtered and gathered as they are and decoded after: the decode is
// affine and constant over a block, and trilinear weights sum to 1. The two textures are 2D
// arrays, a layer a texel plane z of layout.h's block tiling (GpuAdf): the corners of a cell of
// level >= 1 are 2 x 2 x 2 adjacent texels, which 2 calls of textureGather read (4 for the two
// channels of the normals), where texelFetch would take 8 (16); textureGather takes no 3D
// texture. The root's corners are 2 texels apart; only programs with ADF_EFFECT_ROOT_CELLS read
// them, by texelFetch (a lane's `if` costs every lane its code on a SIMD machine, so the others
// carry none).

#ifndef ADF_VOLUMES
#define ADF_VOLUMES 1
#endif
// Which volumes read a normal texture: smooth normals of an ADF that stores them.
#if !defined(ADF_EFFECT_CELL_NORMALS) && !defined(ADF_EFFECT_FIELD_NORMALS)
#define ADF_NORMAL_TEXTURE0 1
#endif
#if !defined(ADF_EFFECT_CELL_NORMALS) && !defined(ADF_EFFECT_FIELD_NORMALS_B) && ADF_VOLUMES > 1
#define ADF_NORMAL_TEXTURE1 1
#endif

// The cell table's slots are layout.h's AdfCell. With GL_ARB_gpu_shader_int64 (Mesa's llvmpipe
// and the current desktop drivers; the preamble of shader_sources.cpp enables it where it exists)
// the identifier's two words are read as one 64-bit value: llvmpipe loads a buffer lane by lane
// and value by value, so that a probe's identifier costs one pass over the lanes, not two.
// ADF_NO_INT64 forces the two words (the build checks that variant too).
#if defined(GL_ARB_gpu_shader_int64) && !defined(ADF_NO_INT64)
struct AdfCellSlot {
    uint64_t key; // keyLo | keyHi << 32
    uint block, flags;
};
AdfCell adf_unpackSlot(AdfCellSlot s) {
    uvec2 key = unpackUint2x32(s.key);
    return AdfCell(key.x, key.y, s.block, s.flags);
}
#else
#define AdfCellSlot AdfCell
AdfCell adf_unpackSlot(AdfCell s) { return s; }
#endif

layout(std430, binding = 0) restrict readonly buffer AdfCellTable0 { AdfCellSlot adfCells0[]; };
layout(std430, binding = 1) restrict readonly buffer AdfOffsetTable0 { uint adfOffsets0[]; };
layout(std430, binding = 4) restrict readonly buffer AdfDecodeTable0 { AdfBlockDecode adfDecode0[]; };
layout(binding = 0) uniform sampler2DArray adfVoxels0;
#if defined(ADF_NORMAL_TEXTURE0)
layout(binding = 1) uniform sampler2DArray adfNormals0;
#endif
#if ADF_VOLUMES > 1
layout(std430, binding = 2) restrict readonly buffer AdfCellTable1 { AdfCellSlot adfCells1[]; };
layout(std430, binding = 3) restrict readonly buffer AdfOffsetTable1 { uint adfOffsets1[]; };
layout(std430, binding = 5) restrict readonly buffer AdfDecodeTable1 { AdfBlockDecode adfDecode1[]; };
layout(binding = 2) uniform sampler2DArray adfVoxels1;
#if defined(ADF_NORMAL_TEXTURE1)
layout(binding = 3) uniform sampler2DArray adfNormals1;
#endif
#endif

/// What the shader knows of each bound ADF (set from adf::Adf by GpuAdf).
struct AdfVolume {
    uint seed0, seed1;    // hash seeds
    uint cellCount;       // m, cell-table slots
    uint offsetCount;     // r, offset-table entries
    uvec3 blockDim;       // voxel blocks along x, y, z
    vec3 invTexDim;       // 1 / (3 * blockDim), texel to texture coordinate
    AdfDivisor cellDiv, offsetDiv;   // division by cellCount and offsetCount (layout.h)
    AdfDivisor blockDivX, blockDivY; // by blockDim.x and blockDim.y
    uint rootLeaf;        // 1: the root has no children
    float maxCode;        // adf_voxelMaxCode of the voxel texture: a texel read times this is its code
};
uniform AdfVolume uAdf[ADF_VOLUMES];
#if defined(ADF_EFFECT_LOD)
uniform int uAdfMaxLevel; // LOD cap (paper Fig. 8): cells below this level are ignored
#endif

/// uAdf (and the LOD cap) as values of one invocation, copied by adf_beginVolumes() before any
/// search: the search's loops read them, and on llvmpipe a uniform is gathered lane by lane at
/// every read (adfFrame, common_ray.glsl, says why).
AdfVolume adfVol[ADF_VOLUMES];
#if defined(ADF_EFFECT_LOD)
struct AdfLod {
    int maxLevel;
};
AdfLod adfLod;
#define ADF_LEVEL_CAP adfLod.maxLevel
#else
#define ADF_LEVEL_CAP int(ADF_MAX_LEVEL)
#endif

void adf_beginVolumes() {
    for (int v = 0; v < ADF_VOLUMES; ++v) adfVol[v] = uAdf[v];
#if defined(ADF_EFFECT_LOD)
    adfLod.maxLevel = uAdfMaxLevel;
#endif
}

/// A located cell: its slot, level, position inside it and its texel coordinate.
struct AdfLocated {
    uint slot;
    int level;
    vec3 local;   // position in the cell, each component in [0, 1]
    vec3 texel;   // unnormalised texel coordinate of the point (GL_LINEAR: centres at +0.5)
    uvec3 block;  // texel (0, 0, 0) of the cell's block in the voxel texture (z: the layer)
    uvec3 corner; // texel of the cell's corner (0, 0, 0) in the voxel texture (z: the layer)
    uint stride;  // texels between the cell's two corners along an axis (2 for the root, else 1)
    float offset, step; // the decode of the cell's block (layout.h's AdfBlockDecode)
};

#if defined(ADF_BOUNDS_CHECK)
bool adfBoundsError = false; // set by any out-of-range read; the pixel then draws magenta
#endif

// The accessors of the shared search (hash.h): volume v's buffers and uniforms.
AdfCell adf_cellAt(int v, uint slot) {
#if defined(ADF_BOUNDS_CHECK)
    if (slot >= adfVol[v].cellCount) {
        adfBoundsError = true;
        return AdfCell(0u, 0u, 0u, 0xFFu); // every child a leaf: the search stops
    }
#endif
#if ADF_VOLUMES > 1
    if (v == 1) return adf_unpackSlot(adfCells1[slot]);
#endif
    return adf_unpackSlot(adfCells0[slot]);
}

uint adf_offsetAt(int v, uint i) {
#if defined(ADF_BOUNDS_CHECK)
    if (i >= adfVol[v].offsetCount) {
        adfBoundsError = true;
        return 0u;
    }
#endif
#if ADF_VOLUMES > 1
    if (v == 1) return adfOffsets1[i];
#endif
    return adfOffsets0[i];
}

uint adf_reduceCells(int v, uint x) { return adf_mod(adfVol[v].cellDiv, x); }
uint adf_reduceOffsets(int v, uint x) { return adf_mod(adfVol[v].offsetDiv, x); }
uint adf_cellCount(int v) { return adfVol[v].cellCount; }
uint adf_offsetCount(int v) { return adfVol[v].offsetCount; }
uint adf_seed0(int v) { return adfVol[v].seed0; }
uint adf_seed1(int v) { return adfVol[v].seed1; }
bool adf_rootLeaf(int v) { return adfVol[v].rootLeaf != 0u; }

/// The cell a search found (@p slot, @p level) for unit point @p u (fixed point @p f), addressed.
AdfLocated adf_located(int v, uint slot, int level, uvec3 f, vec3 u) {
    AdfLocated r;
    r.slot = slot;
    r.level = level;
    uvec3 coord = f >> uint(int(ADF_MAX_LEVEL) - level);
    r.local = clamp(u * float(1u << uint(level)) - vec3(coord), vec3(0.0), vec3(1.0));
    uint block = adf_locatedBlock(v, slot);
#if defined(ADF_BOUNDS_CHECK)
    if (block >= adfVol[v].blockDim.x * adfVol[v].blockDim.y * adfVol[v].blockDim.z) {
        adfBoundsError = true;
        block = 0u;
    }
#endif
    AdfBlockDecode d;
#if ADF_VOLUMES > 1
    if (v == 1)
        d = adfDecode1[block];
    else
#endif
        d = adfDecode0[block];
    r.offset = d.offset;
    r.step = d.step;
    uvec3 origin;
    adf_blockOrigin(block, adfVol[v].blockDivX, adfVol[v].blockDivY, origin.x, origin.y, origin.z);
    uint l = uint(level);
    r.block = origin;
    r.corner = origin + uvec3(adf_cornerOffset(l, coord.x), adf_cornerOffset(l, coord.y),
                              adf_cornerOffset(l, coord.z));
    r.stride = adf_cornerStride(l);
#if defined(ADF_BOUNDS_CHECK) && !defined(ADF_EFFECT_ROOT_CELLS)
    if (level == 0) adfBoundsError = true; // its corners would be read as adjacent texels
#endif
    r.texel = vec3(r.corner) + float(r.stride) * r.local + 0.5;
    return r;
}

/// The smallest cell containing unit point @p u, or the cell at the LOD cap (adf_search in
/// cell_search.h). @p level is where the search starts and, on return, the level of the cell found
/// (the next query of the ray resumes from it).
AdfLocated adf_locate(int v, inout int level, vec3 u) {
    uvec3 f = adf_toFixed(u);
    uint slot, flags;
    adf_search(v, f.x, f.y, f.z, ADF_LEVEL_CAP, level, slot, flags);
    return adf_located(v, slot, level, f, u);
}

/// A texel value @p t read from volume v's voxel texture (filtered or not) of the located cell
/// @p c, decoded to world units (layout.h's adf_decodeVoxel).
float adf_decoded(int v, AdfLocated c, float t) {
    return adf_decodeVoxel(c.offset, c.step, t * adfVol[v].maxCode);
}

/// adf_decoded of 4 gathered texels.
vec4 adf_decoded4(int v, AdfLocated c, vec4 t) {
    return vec4(adf_decoded(v, c, t.x), adf_decoded(v, c, t.y), adf_decoded(v, c, t.z),
                adf_decoded(v, c, t.w));
}

/// Trilinear reconstruction of the distance by the texture unit (world units): its bilinear
/// filter in the two layers on either side of the point, mixed along z (a 2D array texture filters
/// within a layer), as a 3D texture's GL_LINEAR filter, then decoded.
float adf_distance(int v, AdfLocated c) {
    vec2 xy = c.texel.xy * adfVol[v].invTexDim.xy;
    float z = c.texel.z - 0.5, z0 = floor(z);
    float d0, d1;
#if ADF_VOLUMES > 1
    if (v == 1) {
        d0 = texture(adfVoxels1, vec3(xy, z0)).r;
        d1 = texture(adfVoxels1, vec3(xy, z0 + 1.0)).r;
    } else
#endif
    {
        d0 = texture(adfVoxels0, vec3(xy, z0)).r;
        d1 = texture(adfVoxels0, vec3(xy, z0 + 1.0)).r;
    }
    return adf_decoded(v, c, mix(d0, d1, z - z0));
}

/// Where textureGather reads texels x..x+1, y..y+1 of layer z + @p dz, for the texel @p t =
/// (x, y, z): the point the four share, half a texel from each centre. Gathered texels come in the
/// order (x, y + 1), (x + 1, y + 1), (x + 1, y), (x, y): corners 2, 3, 1, 0 of a cell.
vec3 adf_gatherPoint(int v, uvec3 t, uint dz) {
    return vec3((vec2(t.xy) + 1.0) * adfVol[v].invTexDim.xy, float(t.z + dz));
}

#if defined(ADF_EFFECT_ROOT_CELLS)
/// The texel of corner @p k (dx | dy << 1 | dz << 2) of a located cell, its stride apart: what
/// the programs that may stop at the root read by texelFetch where the others gather.
ivec3 adf_cornerTexel(AdfLocated c, uint k) {
    return ivec3(c.corner + c.stride * uvec3(k & 1u, (k >> 1u) & 1u, k >> 2u));
}

/// The voxel at corner @p k of the located cell, world units (Query::corners).
float adf_corner(int v, AdfLocated c, uint k) {
    ivec3 t = adf_cornerTexel(c, k);
#if ADF_VOLUMES > 1
    if (v == 1) return adf_decoded(v, c, texelFetch(adfVoxels1, t, 0).r);
#endif
    return adf_decoded(v, c, texelFetch(adfVoxels0, t, 0).r);
}
#endif

/// The 8 corner values of the located cell (world units, Query::corners): two gathers, one a
/// layer; the root's by texelFetch (ADF_EFFECT_ROOT_CELLS).
AdfCorners adf_cellCorners(int v, AdfLocated c) {
    vec3 q0 = adf_gatherPoint(v, c.corner, 0u), q1 = adf_gatherPoint(v, c.corner, 1u);
    vec4 a, b;
#if ADF_VOLUMES > 1
    if (v == 1) {
        a = textureGather(adfVoxels1, q0);
        b = textureGather(adfVoxels1, q1);
    } else
#endif
    {
        a = textureGather(adfVoxels0, q0);
        b = textureGather(adfVoxels0, q1);
    }
    a = adf_decoded4(v, c, a);
    b = adf_decoded4(v, c, b);
    AdfCorners r = AdfCorners(a.w, a.z, a.x, a.y, b.w, b.z, b.x, b.y);
#if defined(ADF_EFFECT_ROOT_CELLS)
    if (c.stride != 1u)
        r = AdfCorners(adf_corner(v, c, 0u), adf_corner(v, c, 1u), adf_corner(v, c, 2u),
                       adf_corner(v, c, 3u), adf_corner(v, c, 4u), adf_corner(v, c, 5u),
                       adf_corner(v, c, 6u), adf_corner(v, c, 7u));
#endif
    return r;
}

#if !defined(ADF_EFFECT_CELL_NORMALS)
#if defined(ADF_NORMAL_TEXTURE0) || defined(ADF_NORMAL_TEXTURE1)
/// The unit normal of octahedral coordinates (@p u, @p w) (normals.h's adf_octNormal).
vec3 adf_octUnit(float u, float w) {
    vec3 n;
    adf_octNormal(u, w, n.x, n.y, n.z);
    return normalize(n);
}

/// Smooth normal (paper section 4.3) of a volume that stores them: the cell's 8 corner normals
/// interpolated trilinearly, not normalised (as adf::Query::normal before its normalisation).
/// Four gathers, one a channel and layer; the root's corners by texelFetch
/// (ADF_EFFECT_ROOT_CELLS).
vec3 adf_storedNormal(int v, AdfLocated c) {
    vec3 q0 = adf_gatherPoint(v, c.corner, 0u), q1 = adf_gatherPoint(v, c.corner, 1u);
    vec4 u0, w0, u1, w1; // the two octahedral coordinates of the corners of each layer
#if defined(ADF_NORMAL_TEXTURE1)
    if (v == 1) {
        u0 = textureGather(adfNormals1, q0, 0);
        w0 = textureGather(adfNormals1, q0, 1);
        u1 = textureGather(adfNormals1, q1, 0);
        w1 = textureGather(adfNormals1, q1, 1);
    } else
#endif
    {
#if defined(ADF_NORMAL_TEXTURE0)
        u0 = textureGather(adfNormals0, q0, 0);
        w0 = textureGather(adfNormals0, q0, 1);
        u1 = textureGather(adfNormals0, q1, 0);
        w1 = textureGather(adfNormals0, q1, 1);
#else
        u0 = w0 = u1 = w1 = vec4(0.0); // volume 0 stores none: adf_smoothNormal never asks
#endif
    }
    vec3 n[8] = vec3[8](adf_octUnit(u0.w, w0.w), adf_octUnit(u0.z, w0.z), adf_octUnit(u0.x, w0.x),
                        adf_octUnit(u0.y, w0.y), adf_octUnit(u1.w, w1.w), adf_octUnit(u1.z, w1.z),
                        adf_octUnit(u1.x, w1.x), adf_octUnit(u1.y, w1.y));
#if defined(ADF_EFFECT_ROOT_CELLS)
    if (c.stride != 1u) {
        for (uint k = 0u; k < 8u; ++k) {
            ivec3 t = adf_cornerTexel(c, k);
            vec2 uv = vec2(0.0);
#if defined(ADF_NORMAL_TEXTURE1)
            if (v == 1)
                uv = texelFetch(adfNormals1, t, 0).rg;
            else
#endif
            {
#if defined(ADF_NORMAL_TEXTURE0)
                uv = texelFetch(adfNormals0, t, 0).rg;
#endif
            }
            n[k] = adf_octUnit(uv.x, uv.y);
        }
    }
#endif
    vec3 f = c.local;
    vec3 y0 = mix(mix(n[0], n[1], f.x), mix(n[2], n[3], f.x), f.y);
    vec3 y1 = mix(mix(n[4], n[5], f.x), mix(n[6], n[7], f.x), f.y);
    return mix(y0, y1, f.z);
}
#endif

#if defined(ADF_EFFECT_FIELD_NORMALS) || defined(ADF_EFFECT_FIELD_NORMALS_B)
/// Four texels of volume @p v's block of the located cell @p c by one gather: texels x..x+1,
/// y..y+1 of the block's layer @p k, decoded, in textureGather's order (x, y + 1), (x + 1, y + 1),
/// (x + 1, y), (x, y).
vec4 adf_blockGather(int v, AdfLocated c, uint x, uint y, uint k) {
    vec3 q = adf_gatherPoint(v, c.block + uvec3(x, y, k), 0u);
    vec4 t;
#if ADF_VOLUMES > 1
    if (v == 1)
        t = textureGather(adfVoxels1, q);
    else
#endif
        t = textureGather(adfVoxels0, q);
    return adf_decoded4(v, c, t);
}

/// Smooth normal of a distance-only volume, not normalised: normals.h's adf_blockNormal over the
/// 20 voxels of the cell's block it reads (adf::Query::normal reads the same), in 7 gathers: the
/// cell's 2 x 2 texels in each of its two layers, those shifted towards the block's third column
/// and third row, and the cell's 2 x 2 in the third layer (adf_localTexel); the root's by
/// texelFetch (ADF_EFFECT_ROOT_CELLS).
vec3 adf_fieldNormal(int v, AdfLocated c) {
    float l[27];
    for (int i = 0; i < 27; ++i) l[i] = 0.0;
    uvec3 o = c.corner - c.block;
    for (uint dz = 0u; dz < 2u; ++dz) {
        uint k = o.z + dz;
        int b = 9 * int(dz);
        vec4 q = adf_blockGather(v, c, o.x, o.y, k);
        l[b] = q.w;
        l[b + 1] = q.z;
        l[b + 3] = q.x;
        l[b + 4] = q.y;
        vec4 qx = adf_blockGather(v, c, 1u - o.x, o.y, k); // the third column is its x + 1 for
        l[b + 2] = o.x == 0u ? qx.z : qx.w;               // o.x = 0, its x for o.x = 1
        l[b + 5] = o.x == 0u ? qx.y : qx.x;
        vec4 qy = adf_blockGather(v, c, o.x, 1u - o.y, k); // likewise the third row
        l[b + 6] = o.y == 0u ? qy.x : qy.w;
        l[b + 7] = o.y == 0u ? qy.y : qy.z;
    }
    vec4 qz = adf_blockGather(v, c, o.x, o.y, 2u - 2u * o.z);
    l[18] = qz.w;
    l[19] = qz.z;
    l[21] = qz.x;
    l[22] = qz.y;
#if defined(ADF_EFFECT_ROOT_CELLS)
    if (c.stride != 1u) {
        for (uint k = 0u; k < 3u; ++k)
            for (uint j = 0u; j < 3u; ++j)
                for (uint i = 0u; i < 3u; ++i) {
                    ivec3 t = ivec3(c.block + uvec3(adf_localTexel(i, o.x, c.stride),
                                                    adf_localTexel(j, o.y, c.stride),
                                                    adf_localTexel(k, o.z, c.stride)));
                    float x;
#if ADF_VOLUMES > 1
                    if (v == 1)
                        x = texelFetch(adfVoxels1, t, 0).r;
                    else
#endif
                        x = texelFetch(adfVoxels0, t, 0).r;
                    l[i + 3u * j + 9u * k] = adf_decoded(v, c, x);
                }
    }
#endif
    vec3 n;
    adf_blockNormal(l, o.x, o.y, o.z, c.stride, c.local.x, c.local.y, c.local.z, n.x, n.y, n.z);
    return n;
}
#endif

/// The smooth normal of volume @p v, not normalised: from its normal texture, or from its voxels
/// when it stores none.
vec3 adf_smoothNormal(int v, AdfLocated c) {
#if defined(ADF_EFFECT_FIELD_NORMALS)
    if (v == 0) return adf_fieldNormal(v, c);
#endif
#if defined(ADF_EFFECT_FIELD_NORMALS_B)
    if (v == 1) return adf_fieldNormal(v, c);
#endif
#if defined(ADF_NORMAL_TEXTURE0) || defined(ADF_NORMAL_TEXTURE1)
    return adf_storedNormal(v, c);
#else
    return vec3(0.0);
#endif
}
#else
/// Gradient of the cell's own trilinear reconstruction (C1 seams included), in the cell's
/// fraction coordinates: proportional to the world gradient since cells are cubes.
vec3 adf_cellGradient(int v, AdfLocated c) {
    vec3 g;
    adf_trilinearGradient(adf_cellCorners(v, c), c.local.x, c.local.y, c.local.z, g.x, g.y, g.z);
    return g;
}
#endif

/// The shading normal at a located point, not normalised: smooth or cell-local by effect.
vec3 adf_normal(int v, AdfLocated c) {
#if defined(ADF_EFFECT_CELL_NORMALS)
    return adf_cellGradient(v, c);
#else
    return adf_smoothNormal(v, c);
#endif
}
