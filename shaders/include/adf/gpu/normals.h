// shaders/include/adf/gpu/normals.h
//
// Decoding of the packed smooth normals (layout.h's `normals`: octahedral coordinates, Cigolle et
// al. 2014, as two signed normalized bytes), written once for the CPU (adf::decodeNormal) and the
// shaders (common_query.glsl's adf_storedNormal); and the smooth normal of a distance-only ADF,
// which stores none, from the voxels of a cell's block (adf::Query::normal and
// common_query.glsl's adf_fieldNormal).
// clang-format off
#ifndef ADF_GPU_NORMALS_H
#define ADF_GPU_NORMALS_H

// Needs layout.h before it in GLSL.
#ifdef __cplusplus
#include <adf/gpu/layout.h>
namespace adf::gpu {
#endif

/// Octahedral normal (layout.h describes the `normals` array) from its two coordinates @p u, @p v in [-1, 1]: the
/// direction, not normalised (its length is between 1/sqrt(3) and 1).
ADF_FN void adf_octNormal(float u, float v, ADF_OUT(float) x, ADF_OUT(float) y, ADF_OUT(float) z) {
    float au = u >= 0.0f ? u : -u, av = v >= 0.0f ? v : -v;
    z = 1.0f - au - av;
    x = u;
    y = v;
    if (z < 0.0f) { // the lower half is folded over the upper half's diagonals
        x = (1.0f - av) * (u >= 0.0f ? 1.0f : -1.0f);
        y = (1.0f - au) * (v >= 0.0f ? 1.0f : -1.0f);
    }
}

/// One signed normalized byte (bits 0-7 of @p bits) as GL_RG8_SNORM reads it: max(b / 127, -1).
ADF_FN float adf_snorm8(uint bits) {
    int b = int(bits & 255u);
    b = b >= 128 ? b - 256 : b;
    float f = float(b) / 127.0f;
    return f < -1.0f ? -1.0f : f;
}

/// The slope, in values per texel, at texel @p i (0, 1 or 2) of a line of a voxel block whose
/// three texels hold @p a, @p b, @p c: the derivative there of the parabola through the three,
/// central in the block's middle and one-sided of second order at its faces, so exact for a
/// quadratic (a first-order one-sided difference would miss the slope at a face by half a texel's
/// curvature: degrees on a curved surface whose cells are large).
ADF_FN float adf_texelSlope(uint i, float a, float b, float c) {
    return i == 0u ? 2.0f * b - 1.5f * a - 0.5f * c
                   : (i == 2u ? 1.5f * c - 2.0f * b + 0.5f * a : 0.5f * (c - a));
}

/// Where texel @p i (0, 1 or 2) of a cell's local order lies in its block along one axis: 0 and 1
/// are the cell's two corners (its corner offset @p o and @p stride texels further: layout.h's
/// adf_cornerOffset, adf_cornerStride), 2 the block's third texel on that axis (beyond the cell
/// towards its sibling, or the root's middle texel).
ADF_FN uint adf_localTexel(uint i, uint o, uint stride) {
    return i < 2u ? o + stride * i : (stride != 1u ? 1u : 2u - 2u * o);
}

/// The slope at corner @p d (0 or 1) of a cell along one axis, from the 3 texels of the block's
/// line through it in the cell's local order (@p l0, @p l1 the corners, @p f the third:
/// adf_localTexel), put back in block order for adf_texelSlope.
ADF_FN float adf_lineSlope(uint o, uint stride, uint d, float l0, float l1, float f) {
    uint i = o + stride * d;
    if (stride != 1u) return adf_texelSlope(i, l0, f, l1);
    return o == 0u ? adf_texelSlope(i, l0, l1, f) : adf_texelSlope(i, f, l0, l1);
}

/// The smooth normal of a distance-only ADF (layout.h's ADF_NORMALS_NONE), not normalised: at
/// point (@p fx, @p fy, @p fz) of a cell (each in [0, 1]), the trilinear interpolation of the
/// voxel slopes (adf_texelSlope along each axis) at the cell's 8 corners, all within the cell's
/// own block. @p l holds the block's texels in the cell's local order, texel (i, j, k) at
/// i + 3 j + 9 k with each of i, j, k as adf_localTexel of the cell's corner offsets @p ox, @p oy,
/// @p oz and @p stride (20 are read: those with at most one coordinate 2). The block holds the
/// corners of 8 sibling cells, so the slopes are a gradient estimate that needs no search beyond
/// the hit cell's, and the normal is continuous inside a block (its 8 cells share their corners'
/// slopes); across a block's faces the slope along the face's normal is one-sided on each side and
/// may differ. Every index is a constant once the loop is unrolled (the shaders' arrays stay in
/// registers).
ADF_FN void adf_blockNormal(const float l[27], uint ox, uint oy, uint oz, uint stride, float fx,
                            float fy, float fz, ADF_OUT(float) nx, ADF_OUT(float) ny,
                            ADF_OUT(float) nz) {
    nx = 0.0f;
    ny = 0.0f;
    nz = 0.0f;
    for (int k8 = 0; k8 < 8; ++k8) {
        int dx = k8 & 1, dy = (k8 >> 1) & 1, dz = k8 >> 2;
        float w = (dx != 0 ? fx : 1.0f - fx) * (dy != 0 ? fy : 1.0f - fy) *
                  (dz != 0 ? fz : 1.0f - fz);
        int row = 3 * dy + 9 * dz, column = dx + 9 * dz, pillar = dx + 3 * dy;
        nx += w * adf_lineSlope(ox, stride, uint(dx), l[row], l[row + 1], l[row + 2]);
        ny += w * adf_lineSlope(oy, stride, uint(dy), l[column], l[column + 3], l[column + 6]);
        nz += w * adf_lineSlope(oz, stride, uint(dz), l[pillar], l[pillar + 9], l[pillar + 18]);
    }
}

#ifdef __cplusplus
} // namespace adf::gpu
#endif

#endif // ADF_GPU_NORMALS_H
// clang-format on
