#version 450
#extension GL_GOOGLE_include_directive : require
// Density-volume shadows, step 2 of 2: per texel, the splatted slabs summed front to back into
// the cumulative layers the look-up reads (layer k = opacity in front of the plane at depth01
// (k + 1) / N, what the seed's uniform plane k holds). Mirrors crates/hair-render/src/shadow/
// volume_cpu.rs prefix_layers(). In place: each voxel's fixed-point units are replaced by the
// f32 bits of its layer value, so the buffer can be copied into the sampled image as it is
// (a copy and a fill cost a fraction of per-layer image stores on lavapipe); the pass then
// fills the buffer with zeros for the next splat. Rust: hair_render::shadow::gpu::
// VolumeBuildPass (VOLUME_PREFIX_BINDINGS).
//
// One invocation per texel, local_size 8 x 8, dispatched ceil(R / 8) x ceil(R / 8).
// Descriptors (set 0, push descriptors):
//   binding 0: uniform OsmBlock { OsmUniforms u; } osm (osm_common.glsl, 272 bytes)
//   binding 1: buffer VolumeUnits { uint units[]; } (R * R * N, slab-major [k][j][i]: units in,
//     f32 bits of the layers out)
// No push constants.
#include "osm_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// volume_cpu.rs VOLUME_UNITS_PER_M (checked by the pass tests).
layout(constant_id = 0) const float VOLUME_UNITS_PER_M = 1.0e9;

layout(std140, set = 0, binding = 0) uniform OsmBlock {
    OsmUniforms u;
} osm;
layout(std430, set = 0, binding = 1) buffer VolumeUnits {
    uint units[];
} volume;

void main() {
    uint r = osm.u.map_size;
    uvec2 texel = gl_GlobalInvocationID.xy;
    if (texel.x >= r || texel.y >= r) {
        return;
    }
    uint texels = r * r;
    uint at = texel.y * r + texel.x;
    float scale = 1.0 / VOLUME_UNITS_PER_M;
    precise float sum = 0.0;
    for (uint k = 0u; k < osm.u.slice_count; k++) {
        uint i = k * texels + at;
        uint units = volume.units[i];
        // Runs of empty voxels in front of the hair stay 0 (0.0's bits): no store.
        if (units != 0u || sum != 0.0) {
            precise float mass = float(units) * scale;
            sum = sum + mass;
            volume.units[i] = floatBitsToUint(sum);
        }
    }
}
