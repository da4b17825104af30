#version 450
// dual_scattering_table.comp: the dual-scattering table (dual_scattering.glsl's layout) from the
// azimuthal halves of dual_scattering_halves.comp, second of the two dispatches of the GPU build.
// Mirrors hair_render::marschner::dual_scattering's lobe_attenuations and texel (the f64
// reference, which documents every row and formula; same 64-cell theta_o midpoint rule).
//
// One workgroup per texel i of 64; invocation a takes theta_o cell a, whose theta_D =
// 0.5 (theta_o - theta_i) is halves sample a - i + 63; a shared-memory tree sums the cells and
// invocation 0 writes texel i of all 9 rows (N^G from the texel-angle samples 127 + i).
//
// Bindings (descriptor set 0):
//   binding 0  buffer DualHalvesIn { vec4 h[]; } (readonly, std430): dual_scattering_halves.comp's
//   binding 1  image2DArray table (rgba32f, writeonly): 64 x 1 texels, one layer per row (rgb)
// Push constants: MarschnerGpuParams (96 bytes).
// Rust side: hair_render::marschner::dual_scattering_gpu (DUAL_TABLE_BUILD_BINDINGS).
#extension GL_GOOGLE_include_directive : require

#include "marschner.glsl"

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(push_constant) uniform DualTablePush {
    MarschnerGpuParams params;
} pc;

layout(std430, set = 0, binding = 0) readonly buffer DualHalvesIn {
    vec4 h[];
} halves;

layout(set = 0, binding = 1, rgba32f) writeonly uniform image2DArray table;

const uint SIZE = 64u;
const uint OFFSET_SAMPLES = 127u;
const float D_B = 0.7;

// Per invocation: forward R, TT, TRT then backward R, TT, TRT, times the cell's M weight.
shared vec3 partial[6][SIZE];

float texel_angle(uint i) {
    return -0.5 * MARSCHNER_PI + (float(i) + 0.5) * MARSCHNER_PI / float(SIZE);
}

void main() {
    uint i = gl_WorkGroupID.x;
    uint a = gl_LocalInvocationID.x;
    MarschnerGpuParams prm = pc.params;
    float theta = texel_angle(i);
    float dt = MARSCHNER_PI / float(SIZE);
    float theta_o = -0.5 * MARSCHNER_PI + (float(a) + 0.5) * dt;
    float theta_h = 0.5 * (theta + theta_o);
    float theta_d = 0.5 * (theta_o - theta);
    float c = max(abs(cos(theta_d)), MARSCHNER_COS_THETA_D_MIN);
    float w = cos(theta_o) * cos(theta_o) * dt / (c * c);
    vec3 m = marschner_longitudinal(prm, theta_h) * w;
    uint s = (a + OFFSET_SAMPLES / 2u - i) * 6u;
    for (uint p = 0u; p < 3u; ++p) {
        partial[p][a] = m[p] * halves.h[s + p].rgb;
        partial[3u + p][a] = m[p] * halves.h[s + 3u + p].rgb;
    }
    barrier();
    for (uint stride = SIZE / 2u; stride > 0u; stride /= 2u) {
        if (a < stride) {
            for (uint q = 0u; q < 6u; ++q) {
                partial[q][a] += partial[q][a + stride];
            }
        }
        barrier();
    }
    if (a != 0u) {
        return;
    }
    vec3 f0 = partial[0][0];
    vec3 f1 = partial[1][0];
    vec3 f2 = partial[2][0];
    vec3 b0 = partial[3][0];
    vec3 b1 = partial[4][0];
    vec3 b2 = partial[5][0];
    vec3 af = f0 + f1 + f2;
    vec3 ab = b0 + b1 + b2;
    vec3 alpha_f = (f0 * prm.alpha.x + f1 * prm.alpha.y + f2 * prm.alpha.z) / max(af, vec3(1e-30));
    vec3 alpha_b = (b0 * prm.alpha.x + b1 * prm.alpha.y + b2 * prm.alpha.z) / max(ab, vec3(1e-30));
    vec3 beta2 = prm.beta.xyz * prm.beta.xyz;
    vec3 beta_f2 = (f0 * beta2.x + f1 * beta2.y + f2 * beta2.z) / max(af, vec3(1e-30));
    vec3 beta_b2 = (b0 * beta2.x + b1 * beta2.y + b2 * beta2.z) / max(ab, vec3(1e-30));
    vec3 bf = sqrt(beta_f2);
    vec3 bb = sqrt(beta_b2);
    af = min(af, vec3(0.999));
    vec3 af2 = af * af;
    vec3 one = 1.0 - af2;
    vec3 ab3 = ab * ab * ab;
    vec3 big_a = ab * af2 / one + ab3 * af2 / (one * one * one);
    vec3 delta = alpha_b * (1.0 - 2.0 * ab * ab / (one * one))
        + alpha_f * (2.0 * one * one + 4.0 * af2 * ab * ab) / (one * one * one);
    vec3 sigma = (1.0 + D_B * af2) * (ab * sqrt(2.0 * beta_f2 + beta_b2) + ab3 * sqrt(2.0 * beta_f2 + 3.0 * beta_b2))
        / max(ab + ab3 * (2.0 * bf + 3.0 * bb), vec3(1e-30));
    imageStore(table, ivec3(int(i), 0, 0), vec4(af, 0.0));
    imageStore(table, ivec3(int(i), 0, 1), vec4(ab, 0.0));
    imageStore(table, ivec3(int(i), 0, 2), vec4(big_a, 0.0));
    imageStore(table, ivec3(int(i), 0, 3), vec4(delta, 0.0));
    imageStore(table, ivec3(int(i), 0, 4), vec4(sigma * sigma, 0.0));
    imageStore(table, ivec3(int(i), 0, 5), vec4(beta_f2, 0.0));
    uint g = (OFFSET_SAMPLES + i) * 6u;
    for (uint p = 0u; p < 3u; ++p) {
        imageStore(table, ivec3(int(i), 0, int(6u + p)), vec4(halves.h[g + p].rgb / MARSCHNER_PI, 0.0));
    }
}
