// marschner_lut_sample.glsl: what the hair fragment shader calls to shade with the Marschner
// tables written by marschner_lut.comp; mirrors hair_render::marschner::lut::eval_lut.
// Include file; the caller declares the three samplers and passes them in:
//   m_table  sampler2D over the M  image (rgba32f), n0_table over N0, n1_table over N1.
// Sampler state the CPU model assumes (hair_render::marschner::sampler): VK_FILTER_LINEAR for
// min and mag, mipmap mode NEAREST with a single level, ADDRESS_MODE_CLAMP_TO_EDGE on u and v,
// normalised coordinates, no anisotropy, no compare. Float (rgba32f or rgba16f) storage: unorm
// formats cannot hold the 1/cos^2(theta_D) folded into M.
// The angle variant's asin/acos go through marschner_math.glsl (atan-based, see there).
// variant: 0 = sine (Nalu) axes, 1 = angle axes (MarschnerGpuParams.lut.z).
#ifndef MARSCHNER_LUT_SAMPLE_GLSL
#define MARSCHNER_LUT_SAMPLE_GLSL

#include "marschner_math.glsl"

const float MARSCHNER_LUT_INV_PI = 0.318309886183791;

// The M table's coordinates and the N tables' u for sin(theta_i), sin(theta_r) and cos(phi)
// (the N tables' v is the M texel's alpha).
void marschner_lut_coords(uint variant, float sin_ti, float sin_tr, float cos_phi, out vec2 m_uv,
                          out float n_u) {
    float si = clamp(sin_ti, -1.0, 1.0);
    float sr = clamp(sin_tr, -1.0, 1.0);
    float c = clamp(cos_phi, -1.0, 1.0);
    if (variant == 1u) {
        m_uv = vec2(marschner_asin(si), marschner_asin(sr)) * MARSCHNER_LUT_INV_PI + 0.5;
        n_u = marschner_acos(c) * MARSCHNER_LUT_INV_PI;
    } else {
        m_uv = vec2(si, sr) * 0.5 + 0.5;
        n_u = c * 0.5 + 0.5;
    }
}

// S (RGB) from sin(theta_i) = dot(T, L), sin(theta_r) = dot(T, E) and cos(phi).
vec3 marschner_lut_sample(sampler2D m_table, sampler2D n0_table, sampler2D n1_table, uint variant,
                          float sin_ti, float sin_tr, float cos_phi) {
    vec2 m_uv;
    float n_u;
    marschner_lut_coords(variant, sin_ti, sin_tr, cos_phi, m_uv, n_u);
    vec4 m = texture(m_table, m_uv);
    vec2 n_uv = vec2(n_u, m.a);
    vec4 n0 = texture(n0_table, n_uv);
    vec4 n1 = texture(n1_table, n_uv);
    return m.r * vec3(n0.a) + m.g * n0.rgb + m.b * n1.rgb;
}

#endif // MARSCHNER_LUT_SAMPLE_GLSL
