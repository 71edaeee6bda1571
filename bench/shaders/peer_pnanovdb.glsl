// bench/shaders/peer_pnanovdb.glsl: the field of the pnanovdb-gl peers, a NanoVDB float grid read
// through PNanoVDB.h (included before this file, with peer_pnanovdb_buffer.glsl before it) and
// interpolated trilinearly by hand from the 8 voxels around the point, as
// nanovdb::SampleFromVoxels<..., 1> does on the CPU. Each ray keeps one read accessor, so runs of
// lookups in one leaf skip the tree walk. Outside a narrow band's active voxels the accessor
// returns the background (the band's half width, clamped), so the steps there are that long.

uniform vec3 uIndexOffset; // index coordinates of the root cube's origin corner
uniform float uIndexScale; // index units per unit-cube unit (root side / voxel size)

pnanovdb_buf_t peerBuf;
pnanovdb_readaccessor_t peerAccessor;
// the uniforms as values of the invocation, read in the tracing loop (adfFrame, common_ray.glsl)
struct PeerIndex {
    vec3 offset;
    float scale;
};
PeerIndex peerIndex;

void peer_begin() {
    peerIndex.offset = uIndexOffset;
    peerIndex.scale = uIndexScale;
    peerBuf = pnanovdb_buf_t(0u);
    pnanovdb_grid_handle_t grid;
    grid.address.byte_offset = 0u;
    pnanovdb_tree_handle_t tree = pnanovdb_grid_get_tree(peerBuf, grid);
    pnanovdb_readaccessor_init(peerAccessor, pnanovdb_tree_get_root(peerBuf, tree));
}

float peer_voxel(ivec3 ijk) {
    pnanovdb_address_t a = pnanovdb_readaccessor_get_value_address(PNANOVDB_GRID_TYPE_FLOAT,
                                                                   peerBuf, peerAccessor, ijk);
    return pnanovdb_read_float(peerBuf, a);
}

float peer_distance(vec3 u) {
    vec3 x = u * peerIndex.scale + peerIndex.offset; // voxel centres at integer index coordinates
    vec3 lo = floor(x);
    vec3 f = x - lo;
    ivec3 c = ivec3(lo);
    float v000 = peer_voxel(c), v100 = peer_voxel(c + ivec3(1, 0, 0));
    float v010 = peer_voxel(c + ivec3(0, 1, 0)), v110 = peer_voxel(c + ivec3(1, 1, 0));
    float v001 = peer_voxel(c + ivec3(0, 0, 1)), v101 = peer_voxel(c + ivec3(1, 0, 1));
    float v011 = peer_voxel(c + ivec3(0, 1, 1)), v111 = peer_voxel(c + ivec3(1, 1, 1));
    return mix(mix(mix(v000, v100, f.x), mix(v010, v110, f.x), f.y),
               mix(mix(v001, v101, f.x), mix(v011, v111, f.x), f.y), f.z);
}
