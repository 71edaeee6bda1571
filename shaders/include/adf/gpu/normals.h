// shaders/include/adf/gpu/normals.h
//
// Decoding of the packed smooth normals (layout.h's `normals`: octahedral coordinates, Cigolle et
// al. 2014, as two signed normalized bytes), written once for the CPU (adf::decodeNormal) and the
// shaders (common_query.glsl's adf_cornerNormal).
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

#ifdef __cplusplus
} // namespace adf::gpu
#endif

#endif // ADF_GPU_NORMALS_H
// clang-format on
