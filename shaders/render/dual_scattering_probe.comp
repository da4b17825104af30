#version 450
// dual_scattering_probe.comp: evaluates dual_scattering() (dual_scattering.glsl, f32) at a list
// of points, so tests can compare it with hair_render::marschner::dual_scattering::shade (f64).
// Rust side: hair_render::marschner::probe::{DualScatteringProbe, DUAL_PROBE_BINDINGS,
// DualProbePush}.
//
// Bindings (descriptor set 0):
//   binding 0  buffer ProbePoints  { vec4 points[]; } (readonly, std430), two per point:
//              (theta_i rad, theta_r rad, tau, strands in front), (S.rgb, unused)
//   binding 1  buffer ProbeResults { vec4 values[]; } (writeonly, std430): xyz = F, w = 0
//   binding 7  sampler2DArray dual_table: the table (dual_scattering.glsl)
// Push constants: DualProbePush (112 bytes): MarschnerGpuParams params (offset 0), uint count
//   (96), float d_f (100), float d_b (104), uint pad (108).
// Dispatch: workgroup 64; groups = ceil(count / 64); invocations past count return.
#extension GL_GOOGLE_include_directive : require

#include "marschner.glsl"

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(push_constant) uniform DualProbePush {
    MarschnerGpuParams params;
    uint count;
    float d_f;
    float d_b;
    uint pad;
} pc;

layout(std430, set = 0, binding = 0) readonly buffer ProbePoints {
    vec4 points[];
} probe_points;

layout(std430, set = 0, binding = 1) writeonly buffer ProbeResults {
    vec4 values[];
} probe_results;

layout(set = 0, binding = 7) uniform sampler2DArray dual_table;

#include "dual_scattering.glsl"

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) {
        return;
    }
    vec4 a = probe_points.points[2u * i];
    vec4 b = probe_points.points[2u * i + 1u];
    vec3 f = dual_scattering(pc.params, a.x, a.y, b.rgb, a.z, a.w, pc.d_f, pc.d_b);
    probe_results.values[i] = vec4(f, 0.0);
}
