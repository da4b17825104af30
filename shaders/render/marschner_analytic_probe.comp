#version 450
// marschner_analytic_probe.comp: evaluates marschner_analytic() (marschner.glsl, f32) at a list of
// points, so tests can compare the GLSL model against the f64 reference
// hair_render::marschner::reference::scattering_from_dots.
// Rust side: hair_render::marschner::probe::{MarschnerAnalyticProbe, ANALYTIC_PROBE_BINDINGS,
// AnalyticProbePush}.
//
// Bindings (descriptor set 0):
//   binding 0  buffer ProbePoints  { vec4 points[]; } probe_points   (readonly, std430)
//              x = sin(theta_i), y = sin(theta_r), z = cos(phi), w unused
//   binding 1  buffer ProbeResults { vec4 values[]; } probe_results  (writeonly, std430)
//              xyz = S (RGB), w = 0
// Push constants: AnalyticProbePush (112 bytes): MarschnerGpuParams params (offset 0, 96 bytes,
//   see marschner.glsl), uint count (offset 96), uint pad0, pad1, pad2.
// Dispatch: workgroup 64; groups = ceil(count / 64); invocations past count return.
#extension GL_GOOGLE_include_directive : require

#include "marschner.glsl"

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(push_constant) uniform AnalyticProbePush {
    MarschnerGpuParams params;
    uint count;
    uint pad0;
    uint pad1;
    uint pad2;
} pc;

layout(std430, set = 0, binding = 0) readonly buffer ProbePoints {
    vec4 points[];
} probe_points;

layout(std430, set = 0, binding = 1) writeonly buffer ProbeResults {
    vec4 values[];
} probe_results;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) {
        return;
    }
    vec4 p = probe_points.points[i];
    vec3 s = marschner_analytic(pc.params, p.x, p.y, p.z);
    probe_results.values[i] = vec4(s, 0.0);
}
