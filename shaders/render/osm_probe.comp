#version 450
#extension GL_GOOGLE_include_directive : require
// Opacity-shadow-map look-up probe: osm_transmittance() (osm_lookup.glsl, exactly what the hair
// and head fragment shaders call) at a list of world points, for tests and benchmarks against
// the CPU model (osm_cpu.rs transmittance, with OsmParams::lookup()). Rust:
// hair_render::shadow::gpu::OsmProbe.
//
// Descriptors (set 0, push descriptors, descriptorCount 1 each):
//   binding 0: buffer ProbePoints  { vec4 points[]; } probe_points   (readonly, std430; xyz m)
//   binding 1: buffer ProbeResults { float tau[]; } probe_results   (writeonly, std430)
//   bindings 2..8: the look-up (osm_lookup.glsl with OSM_BINDING_BASE 2): osm_lookup, osm_map0..3,
//     osm_occluder, osm_first_depth.
// Push constants (4 bytes): uint point_count. One invocation per point, local_size_x = 64;
// dispatch ceil(point_count / 64) groups.
#define OSM_BINDING_BASE 2
#include "osm_lookup.glsl"

layout(local_size_x = 64) in;

layout(push_constant) uniform OsmProbePush {
    uint point_count;
} pc;

layout(std430, set = 0, binding = 0) readonly buffer ProbePoints {
    vec4 points[];
} probe_points;

layout(std430, set = 0, binding = 1) writeonly buffer ProbeResults {
    float tau[];
} probe_results;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.point_count) {
        return;
    }
    probe_results.tau[i] = osm_transmittance(probe_points.points[i].xyz);
}
