// dual_scattering.glsl: dual scattering (Zinke et al. 2008) at a hair point, the GPU side of
// hair_render::marschner::dual_scattering (the f64 reference and the model's documentation:
// the table rows, the normalisation, the density factors). Include file; the caller declares
//   layout(std430, binding = 7) readonly buffer DualTable { vec4 t[]; } dual_table;
// with DUAL_TABLE_SIZE texels per row (DualScatteringTable::gpu_texels), rows
//   0 a_f, 1 a_b, 2 A_b, 3 Delta_b, 4 sigma_b^2, 5 beta_f^2 (over theta_i), 6-8 N^G_R, TT, TRT
//   (over theta_D), linear between texel centres (DualScatteringTable::sample).
#ifndef DUAL_SCATTERING_GLSL
#define DUAL_SCATTERING_GLSL

const uint DUAL_TABLE_SIZE = 64u;

vec3 dual_row(uint row, float theta) {
    float n = float(DUAL_TABLE_SIZE);
    float x = clamp((theta + 0.5 * MARSCHNER_PI) / MARSCHNER_PI * n - 0.5, 0.0, n - 1.0);
    uint i = min(uint(floor(x)), DUAL_TABLE_SIZE - 2u);
    float f = x - float(i);
    uint base = row * DUAL_TABLE_SIZE + i;
    return mix(dual_table.t[base].rgb, dual_table.t[base + 1u].rgb, f);
}

vec3 dual_gaussian(vec3 w, vec3 x) {
    return exp(-(x * x) / (2.0 * w * w)) / (w * sqrt(2.0 * MARSCHNER_PI));
}

// F (RGB, radiance = F cos(theta_i) E): `single` is S at the point, `tau` the opacity maps'
// transmittance, `n` the strands toward the light, d_f / d_b the density factors.
vec3 dual_scattering(MarschnerGpuParams prm, float theta_i, float theta_r, vec3 single, float tau, float n,
                     float d_f, float d_b) {
    float theta_h = 0.5 * (theta_i + theta_r);
    float theta_d = 0.5 * (theta_r - theta_i);
    float c = max(abs(cos(theta_d)), MARSCHNER_COS_THETA_D_MIN);
    float inv_cos2 = 1.0 / (c * c);
    tau = clamp(tau, 0.0, 1.0);
    n = max(n, 0.0);
    vec3 a_f = dual_row(0u, theta_i);
    vec3 big_a = dual_row(2u, theta_i);
    vec3 delta = dual_row(3u, theta_i);
    vec3 sigma_b2 = dual_row(4u, theta_i);
    vec3 beta_f2 = dual_row(5u, theta_i);
    vec3 sigma_f2 = (1.0 - tau) * n * beta_f2;
    vec3 t_f = tau + (1.0 - tau) * d_f * pow(max(a_f, vec3(1e-6)), vec3(n));
    float scale = prm.strength.w;  // ENERGY_SCALE
    vec3 back_direct = big_a * scale * dual_gaussian(sqrt(sigma_b2), vec3(theta_h) - delta) * inv_cos2 / MARSCHNER_PI;
    vec3 back_spread =
        big_a * scale * dual_gaussian(sqrt(sigma_b2 + sigma_f2), vec3(theta_h) - delta) * inv_cos2 / MARSCHNER_PI;
    vec3 global = vec3(0.0);
    for (uint p = 0u; p < 3u; ++p) {
        vec3 m = scale * dual_gaussian(sqrt(vec3(prm.beta[p] * prm.beta[p]) + sigma_f2), vec3(theta_h - prm.alpha[p]));
        global += prm.strength[p] * m * dual_row(6u + p, theta_d);
    }
    global *= inv_cos2;
    return tau * (single + d_b * back_direct) + (t_f - tau) * d_f * (global + MARSCHNER_PI * d_b * back_spread);
}

#endif // DUAL_SCATTERING_GLSL
