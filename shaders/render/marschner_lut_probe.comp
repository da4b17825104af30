#version 450
// marschner_lut_probe.comp: samples the Marschner tables through real sampler2Ds with
// marschner_lut_sample.glsl (exactly what the hair fragment shader calls) at a list of points, so
// tests can compare GPU sampling against the CPU model hair_render::marschner::lut::eval_lut
// (catches half-texel offsets, a wrong sampler, swizzles and stale tables).
// Rust side: hair_render::marschner::probe::{MarschnerLutProbe, LUT_PROBE_BINDINGS, LutProbePush}.
//
// Bindings (descriptor set 0):
//   binding 0  sampler2D  m_table   M  (rgba32f, SHADER_READ_ONLY_OPTIMAL, linear clamp sampler)
//   binding 1  sampler2D  n0_table  N0
//   binding 2  sampler2D  n1_table  N1
//   binding 3  buffer ProbePoints  { vec4 points[]; } probe_points   (readonly, std430)
//              x = sin(theta_i) = dot(T, L), y = sin(theta_r) = dot(T, E), z = cos(phi), w unused
//   binding 4  buffer ProbeResults { vec4 values[]; } probe_results  (writeonly, std430)
//              xyz = S (RGB), w = 0
// Push constants: LutProbePush (16 bytes): uint count (points), uint variant (0 sine, 1 angle),
//   uint pad0, uint pad1.
// Dispatch: workgroup 64; groups = ceil(count / 64); invocations past count return.
#extension GL_GOOGLE_include_directive : require

#include "marschner_lut_sample.glsl"

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(push_constant) uniform LutProbePush {
    uint count;
    uint variant;
    uint pad0;
    uint pad1;
} pc;

layout(set = 0, binding = 0) uniform sampler2D m_table;
layout(set = 0, binding = 1) uniform sampler2D n0_table;
layout(set = 0, binding = 2) uniform sampler2D n1_table;

layout(std430, set = 0, binding = 3) readonly buffer ProbePoints {
    vec4 points[];
} probe_points;

layout(std430, set = 0, binding = 4) writeonly buffer ProbeResults {
    vec4 values[];
} probe_results;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) {
        return;
    }
    vec4 p = probe_points.points[i];
    vec3 s = marschner_lut_sample(m_table, n0_table, n1_table, pc.variant, p.x, p.y, p.z);
    probe_results.values[i] = vec4(s, 0.0);
}
