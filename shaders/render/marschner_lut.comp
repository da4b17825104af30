#version 450
// marschner_lut.comp: writes the Marschner M, N0 and N1 tables at texel centres (i + 0.5)/n,
// mirroring hair_render::marschner::lut::{build_m_table, build_n_tables} (which evaluate the f64
// reference; this shader evaluates marschner.glsl in f32).
//
// Bindings (descriptor set 0):
//   binding 0  image2D rgba32f, writeonly  M  (M size x M size):
//              (s_R M_R, s_TT M_TT, s_TRT M_TRT) / cos^2(theta_D), alpha = d (N table v coordinate)
//   binding 1  image2D rgba32f, writeonly  N0 (N size x N size): (N_TT.rgb, N_R)
//   binding 2  image2D rgba32f, writeonly  N1 (N size x N size): (N_TRT.rgb, 0)
// Push constants: MarschnerGpuParams (96 bytes, offset 0; see marschner.glsl). lut.x = M size,
// lut.y = N size, lut.z = variant.
// Dispatch: workgroup 8 x 8; groups = ceil(max(M size, N size) / 8) in x and in y. Invocations
// outside a table skip it. Texel (x, y): x runs along u, y along v.
//
// Axes per variant (u, v of texel centres):
//   sine  (0): M: sin(theta_i) = 2u - 1, sin(theta_r) = 2v - 1, d = cos(theta_D);
//              N: cos(phi) = 2u - 1, cos(theta_D) = v
//   angle (1): M: theta_i = (u - 1/2) pi, theta_r = (v - 1/2) pi, d = |theta_D| / (pi/2);
//              N: phi = u pi, |theta_D| = v pi/2
// Images are written with imageStore in GENERAL layout. Rust side:
// hair_render::marschner::gpu_pass::{MarschnerLutPass, LUT_BINDINGS, MarschnerLuts}; its record()
// puts the barriers around the dispatch (previous access -> compute write, then compute write ->
// fragment sampled read in SHADER_READ_ONLY_OPTIMAL) so the hair pass can sample the tables.
#extension GL_GOOGLE_include_directive : require

#include "marschner.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(push_constant) uniform MarschnerLutPush {
    MarschnerGpuParams params;
} pc;

layout(set = 0, binding = 0, rgba32f) uniform writeonly image2D m_table;
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D n0_table;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D n1_table;

float texel_centre(uint i, uint n) {
    return (float(i) + 0.5) / float(n);
}

float m_axis_theta(uint variant, float t) {
    if (variant == MARSCHNER_LUT_ANGLE) {
        return (t - 0.5) * MARSCHNER_PI;
    }
    return marschner_asin(2.0 * t - 1.0);
}

void main() {
    uvec2 id = gl_GlobalInvocationID.xy;
    uint m_size = pc.params.lut.x;
    uint n_size = pc.params.lut.y;
    uint variant = pc.params.lut.z;

    if (id.x < m_size && id.y < m_size) {
        float theta_i = m_axis_theta(variant, texel_centre(id.x, m_size));
        float theta_r = m_axis_theta(variant, texel_centre(id.y, m_size));
        float theta_h = 0.5 * (theta_i + theta_r);
        float theta_d = 0.5 * (theta_r - theta_i);
        float c = max(cos(theta_d), MARSCHNER_COS_THETA_D_MIN);
        vec3 m = marschner_longitudinal(pc.params, theta_h) / (c * c);
        float d = variant == MARSCHNER_LUT_ANGLE ? abs(theta_d) / (0.5 * MARSCHNER_PI) : cos(theta_d);
        imageStore(m_table, ivec2(id), vec4(m, d));
    }

    if (id.x < n_size && id.y < n_size) {
        float u = texel_centre(id.x, n_size);
        float v = texel_centre(id.y, n_size);
        float phi;
        float theta_d;
        if (variant == MARSCHNER_LUT_ANGLE) {
            phi = u * MARSCHNER_PI;
            theta_d = v * 0.5 * MARSCHNER_PI;
        } else {
            phi = marschner_acos(2.0 * u - 1.0);
            theta_d = marschner_acos(clamp(v, 0.0, 1.0));
        }
        MarschnerN n = marschner_azimuthal(pc.params, sin(theta_d), cos(theta_d), phi);
        imageStore(n0_table, ivec2(id), vec4(n.tt, n.r));
        imageStore(n1_table, ivec2(id), vec4(n.trt, 0.0));
    }
}
