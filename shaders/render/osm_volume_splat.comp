#version 450
#extension GL_GOOGLE_include_directive : require
// Density-volume shadows, the walk over the segments (OsmMethod::Volume and DeepVolume): in
// SPLAT_MODE 0 every render-hair segment splatted into uniform slabs, in mode 1 into deep slabs
// behind each texel's first hair depth, in mode 2 that first depth found (atomicMin). Mirrors
// crates/hair-render/src/shadow/volume_cpu.rs walk_segment(), splat_segment() and
// first_depths() in the same f32 operations; the module docs there say why and how.
// Rust: hair_render::shadow::gpu::VolumeBuildPass (VOLUME_SPLAT_BINDINGS, VolumeSplatPush).
//
// One invocation per segment (the line-list index pairs the seed's build draws), local_size_x
// = 64, dispatched as a linear grid (common/dispatch.glsl). A segment is cut into steps of at
// most one texel and one slab; each step adds its chord mass, in fixed-point units
// (VOLUME_UNITS_PER_M), to its texel and the two slabs around it with linear weights: atomicAdd
// on uint, so the sums are exact and independent of order.
// Descriptors (set 0, push descriptors):
//   binding 0: uniform OsmBlock { OsmUniforms u; } osm (osm_common.glsl, 272 bytes)
//   binding 1: buffer RenderVertices { RenderVertex v[]; } (readonly, std430, 32 bytes each)
//   binding 2: buffer LineIndices { uint i[]; } (readonly; 2 per segment)
//   binding 3: buffer VolumeUnits { uint units[]; } (R * R * N, slab-major [k][j][i]; zero on
//     entry)
//   binding 4: buffer FirstDepth { uint bits[]; } (R * R, row-major: the f32 bits of the first
//     hair depth01, +inf's bits where none; read in mode 1, atomicMin in mode 2)
// Push constants (4 bytes): uint segment_count.
#include "osm_common.glsl"
#include "common/dispatch.glsl"
#include "common/render_vertex.glsl"

layout(local_size_x = 64) in;

// volume_cpu.rs VOLUME_UNITS_PER_M and MAX_SPLAT_STEPS (checked by the pass tests).
layout(constant_id = 0) const float VOLUME_UNITS_PER_M = 1.0e9;
layout(constant_id = 1) const uint MAX_SPLAT_STEPS = 64u;
// 0: uniform slabs, 1: deep slabs, 2: first depth (hair_render::shadow::gpu::SplatMode).
layout(constant_id = 2) const uint SPLAT_MODE = 0u;

layout(std140, set = 0, binding = 0) uniform OsmBlock {
    OsmUniforms u;
} osm;
layout(std430, set = 0, binding = 1) readonly buffer RenderVertices {
    RenderVertex v[];
} vertices;
layout(std430, set = 0, binding = 2) readonly buffer LineIndices {
    uint i[];
} indices;
layout(std430, set = 0, binding = 3) buffer VolumeUnits {
    uint units[];
} volume;
layout(std430, set = 0, binding = 4) buffer FirstDepth {
    uint bits[];
} first;

layout(push_constant) uniform VolumeSplatPush {
    uint segment_count;
} pc;

// u R, v R and depth01 of a world point, its texel side and ray cosine; false at or behind a
// point light. volume_cpu.rs voxel_coords().
bool voxel_coords(vec3 world, out vec3 c, out float texel_m, out float cos_ray) {
    vec4 clip = osm.u.light_view_proj * vec4(world, 1.0);
    if (!(clip.w > 0.0)) {
        return false;
    }
    vec3 view = (osm.u.light_view * vec4(world, 1.0)).xyz;
    float depth_m = -view.z;
    float r = float(osm.u.map_size);
    float u = clip.x / clip.w * 0.5 + 0.5;
    float v = clip.y / clip.w * 0.5 + 0.5;
    float depth01 = (depth_m - osm.u.near_m) * osm.u.inv_depth_range_per_m;
    texel_m = osm.u.texel_m_at_zero_depth + osm.u.texel_m_per_m_depth * depth_m;
    cos_ray = osm.u.is_perspective != 0u ? depth_m / length(view) : 1.0;
    c = vec3(u * r, v * r, depth01);
    return true;
}

void main() {
    uint seg = linear_invocation_index();
    if (seg >= pc.segment_count) {
        return;
    }
    vec3 a = vertices.v[indices.i[2u * seg]].position;
    vec3 b = vertices.v[indices.i[2u * seg + 1u]].position;
    vec3 ca, cb;
    float texel_m, cos_ray;
    if (!voxel_coords(a, ca, texel_m, cos_ray) || !voxel_coords(b, cb, texel_m, cos_ray)) {
        return;
    }
    int r = int(osm.u.map_size);
    int n = int(osm.u.slice_count);
    // Slabs per unit of depth01 (volume_cpu.rs slab_scale()).
    float per01 = SPLAT_MODE == 0u ? float(n) : 1.0 / osm.u.deep_spacing01;
    vec3 delta = abs(cb - ca);
    float reach = max(max(delta.x, delta.y), delta.z * per01);
    uint steps = clamp(uint(ceil(reach)), 1u, MAX_SPLAT_STEPS);
    float piece_m = length(b - a) / float(steps);
    // Consecutive steps often land in the same voxels: their integer units are added up here
    // and sent in one atomic when the voxel changes (the sums are the same integers); the
    // first-depth walk keeps its running minimum per texel the same way.
    int pending_voxel[2] = int[2](-1, -1);
    uint pending_units[2] = uint[2](0u, 0u);
    // Every piece is projected: a branch on the uniform block (a directional light's linear
    // projection, say) makes lavapipe recompile the shader at each bind and leak the copy
    // (issue 18; tools/nalu/tests/robustness.rs measured 0.4 MB a frame).
    for (uint s = 0u; s < steps; s++) {
        float t = (float(s) + 0.5) / float(steps);
        vec3 c;
        if (!voxel_coords(a + (b - a) * t, c, texel_m, cos_ray)) {
            continue;
        }
        vec2 xy = floor(c.xy);
        if (any(lessThan(xy, vec2(0.0))) || any(greaterThanEqual(xy, vec2(float(r))))) {
            continue;
        }
        ivec2 texel = ivec2(xy);
        int column = texel.y * r + texel.x;
        if (SPLAT_MODE == 2u) {
            // Non-negative floats order as their bits.
            uint bits = floatBitsToUint(max(c.z, 0.0));
            if (column != pending_voxel[0]) {
                if (pending_voxel[0] >= 0) {
                    atomicMin(first.bits[pending_voxel[0]], pending_units[0]);
                }
                pending_voxel[0] = column;
                pending_units[0] = bits;
            }
            pending_units[0] = min(pending_units[0], bits);
            continue;
        }
        float mass_m = osm.u.fragment_mass_m2 * piece_m / (texel_m * texel_m * cos_ray);
        float z = SPLAT_MODE == 1u ? (c.z - uintBitsToFloat(first.bits[column])) * per01 - 0.5
                                   : c.z * per01 - 0.5;
        float base = floor(z);
        float fz = z - base;
        for (int dk = 0; dk < 2; dk++) {
            int k = clamp(int(base) + dk, 0, n - 1);
            float wz = dk == 1 ? fz : 1.0 - fz;
            precise float scaled = mass_m * wz * VOLUME_UNITS_PER_M + 0.5;
            uint units = uint(scaled);
            int voxel = k * r * r + column;
            if (voxel != pending_voxel[dk]) {
                if (pending_units[dk] > 0u) {
                    atomicAdd(volume.units[pending_voxel[dk]], pending_units[dk]);
                }
                pending_voxel[dk] = voxel;
                pending_units[dk] = 0u;
            }
            pending_units[dk] += units;
        }
    }
    if (SPLAT_MODE == 2u) {
        if (pending_voxel[0] >= 0) {
            atomicMin(first.bits[pending_voxel[0]], pending_units[0]);
        }
        return;
    }
    for (int dk = 0; dk < 2; dk++) {
        if (pending_units[dk] > 0u) {
            atomicAdd(volume.units[pending_voxel[dk]], pending_units[dk]);
        }
    }
}
