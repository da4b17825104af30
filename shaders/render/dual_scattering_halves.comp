#version 450
// dual_scattering_halves.comp: the azimuthal halves of the dual-scattering tables, first of the
// two dispatches that build them on the GPU (dual_scattering_table.comp is the second). Mirrors
// hair_render::marschner::dual_scattering's azimuthal_halves (the f64 reference, which documents
// why TT is integrated over the offset h and R, TRT over phi) in f32 with marschner.glsl.
//
// One workgroup per theta_D sample (DUAL_HALVES_SAMPLES = 191): samples 0..126 are the theta_D
// = 0.5 (theta_o - theta_i) that the table's theta_o quadrature meets, (s - 63) pi / 128 (every
// (texel, cell) pair lands on one of them, so each is integrated once rather than 64 times);
// samples 127..190 are the texel angles, for N^G. Invocation j of 128 takes the h cells j and
// j + 128 of 256 (TT) and the |phi| cell j of 128 (R, TRT); a shared-memory tree sums them.
//
// Bindings (descriptor set 0):
//   binding 0  buffer DualHalvesOut { vec4 h[]; } (writeonly, std430): per sample 6 vec4 (rgb):
//              forward R, TT, TRT (integral of N_p over |phi| > pi/2), backward R, TT, TRT
// Push constants: MarschnerGpuParams (96 bytes).
// Rust side: hair_render::marschner::dual_scattering_gpu (DUAL_HALVES_BINDINGS).
#extension GL_GOOGLE_include_directive : require

#include "marschner.glsl"

layout(local_size_x = 128, local_size_y = 1, local_size_z = 1) in;

layout(push_constant) uniform DualHalvesPush {
    MarschnerGpuParams params;
} pc;

layout(std430, set = 0, binding = 0) writeonly buffer DualHalvesOut {
    vec4 h[];
} halves;

const uint GROUP = 128u;
const uint QUAD_H = 256u;
const uint QUAD_PHI = 128u;
const uint OFFSET_SAMPLES = 127u;
const uint TABLE_SIZE = 64u;

// Per invocation: forward R, TT, TRT then backward R, TT, TRT.
shared vec3 partial[6][GROUP];

float sample_theta_d(uint s) {
    if (s < OFFSET_SAMPLES) {
        return (float(s) - 63.0) * MARSCHNER_PI / 128.0;
    }
    return -0.5 * MARSCHNER_PI + (float(s - OFFSET_SAMPLES) + 0.5) * MARSCHNER_PI / float(TABLE_SIZE);
}

void main() {
    uint s = gl_WorkGroupID.x;
    uint j = gl_LocalInvocationID.x;
    MarschnerGpuParams prm = pc.params;
    float theta_d = sample_theta_d(s);
    float sin_d = sin(theta_d);
    float cos_d = cos(theta_d);
    float eta = prm.sigma_a_eta.w;
    vec2 bravais = marschner_bravais(eta, sin_d, cos_d);
    float cos_theta_t = sqrt(1.0 - sin_d * sin_d / (eta * eta));
    vec3 sigma_path = prm.sigma_a_eta.xyz / cos_theta_t;

    vec3 acc[6] = vec3[6](vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0));
    float dh = 2.0 / float(QUAD_H);
    for (uint k = 0u; k < 2u; ++k) {
        float h = -1.0 + (float(j + k * GROUP) + 0.5) * dh;
        float phi = marschner_wrap(marschner_exit_azimuth(1.0, bravais.x, h) + MARSCHNER_PI);
        vec3 a = 0.5 * dh * marschner_attenuation(1.0, h, bravais.x, bravais.y, sigma_path);
        if (abs(phi) > 0.5 * MARSCHNER_PI) {
            acc[1] += a;
        } else {
            acc[4] += a;
        }
    }
    float dp = MARSCHNER_PI / float(QUAD_PHI);
    float phi = (float(j) + 0.5) * dp;
    MarschnerN n = marschner_azimuthal(prm, sin_d, cos_d, phi);
    uint half_base = phi > 0.5 * MARSCHNER_PI ? 0u : 3u;
    acc[half_base] += vec3(2.0 * n.r * dp);
    acc[half_base + 2u] += 2.0 * n.trt * dp;

    for (uint q = 0u; q < 6u; ++q) {
        partial[q][j] = acc[q];
    }
    barrier();
    for (uint stride = GROUP / 2u; stride > 0u; stride /= 2u) {
        if (j < stride) {
            for (uint q = 0u; q < 6u; ++q) {
                partial[q][j] += partial[q][j + stride];
            }
        }
        barrier();
    }
    if (j < 6u) {
        halves.h[s * 6u + j] = vec4(partial[j][0], 0.0);
    }
}
