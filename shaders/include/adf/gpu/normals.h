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

/// The smooth normal of a distance-only ADF (layout.h's ADF_NORMALS_NONE), not normalised: at
/// point (@p fx, @p fy, @p fz) of a cell (each in [0, 1]), the trilinear interpolation of the
/// voxel slopes (adf_texelSlope along each axis) at the cell's 8 corners, all within the cell's
/// own block @p b (27 values, texel (i, j, k) at i + 3 j + 9 k), whose corner 0 is texel
/// (@p ox, @p oy, @p oz) and corner 1 @p stride texels further (layout.h's adf_cornerOffset and
/// adf_cornerStride). The block holds the corners of 8 sibling cells, so the slopes are a
/// gradient estimate one cell wide that needs no search beyond the hit cell's, and the normal is
/// continuous inside a block (its 8 cells share their corners' slopes); across a block's faces
/// the slope along the face's normal is one-sided on each side and may differ.
ADF_FN void adf_blockNormal(const float b[27], uint ox, uint oy, uint oz, uint stride, float fx,
                            float fy, float fz, ADF_OUT(float) nx, ADF_OUT(float) ny,
                            ADF_OUT(float) nz) {
    nx = 0.0f;
    ny = 0.0f;
    nz = 0.0f;
    for (uint k8 = 0u; k8 < 8u; ++k8) {
        uint dx = k8 & 1u, dy = (k8 >> 1u) & 1u, dz = k8 >> 2u;
        uint i = ox + stride * dx, j = oy + stride * dy, k = oz + stride * dz;
        float w = (dx != 0u ? fx : 1.0f - fx) * (dy != 0u ? fy : 1.0f - fy) *
                  (dz != 0u ? fz : 1.0f - fz);
        uint row = 3u * j + 9u * k, column = i + 9u * k, pillar = i + 3u * j;
        nx += w * adf_texelSlope(i, b[row], b[row + 1u], b[row + 2u]);
        ny += w * adf_texelSlope(j, b[column], b[column + 3u], b[column + 6u]);
        nz += w * adf_texelSlope(k, b[pillar], b[pillar + 9u], b[pillar + 18u]);
    }
}

#ifdef __cplusplus
} // namespace adf::gpu
#endif

#endif // ADF_GPU_NORMALS_H
// clang-format on
