// bench/shaders/peer_dense.glsl: the field of the dense-gl peer, the plugin's extended grid
// resampled at the nodes of an N^3 lattice spanning the ADF's root cube into a one-channel float
// 3D texture, reconstructed by the texture unit's trilinear filter (GL_LINEAR), as the ADF's own
// voxel texture is.

layout(binding = 0) uniform sampler3D peerDenseTexture;
// unit-cube point -> texture coordinate, so that lattice node i lands on the centre of texel i
uniform float uDenseScale, uDenseOffset;

// the uniforms as values of the invocation, read in the tracing loop (adfFrame, common_ray.glsl)
struct PeerDense {
    float scale, offset;
};
PeerDense peerDense;

void peer_begin() {
    peerDense.scale = uDenseScale;
    peerDense.offset = uDenseOffset;
}

float peer_distance(vec3 u) {
    return texture(peerDenseTexture, u * peerDense.scale + peerDense.offset).r;
}
