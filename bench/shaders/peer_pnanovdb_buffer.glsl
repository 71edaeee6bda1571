// bench/shaders/peer_pnanovdb_buffer.glsl: the NanoVDB grid's buffer, declared before PNanoVDB.h.
// In GLSL mode (PNANOVDB_GLSL) the header's pnanovdb_buf_t is an empty stand-in and every read
// goes to a global uint array named pnanovdb_buf_data, which the user declares; the grid sits at
// byte 0 (one grid per buffer, as nanovdb::openToNanoVDB writes it).

layout(std430, binding = 0) readonly buffer PeerNanoVdb { uint pnanovdb_buf_data[]; };
