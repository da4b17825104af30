// dual_scattering.glsl: dual scattering (Zinke et al. 2008) at a hair point, the GPU side of
// hair_render::marschner::dual_scattering (the f64 reference and the model's documentation:
// the table rows, the normalisation, the density factors). Include file; the caller declares
//   layout(binding = 7) uniform sampler2DArray dual_table;
// an RGBA32F image DUAL_TABLE_SIZE x 1 texels, one layer per row (DualScatteringTable::gpu_texels
// order): 0 a_f, 1 a_b, 2 A_b, 3 Delta_b, 4 sigma_b^2, 5 beta_f^2 (over theta_i), 6-8 N^G_R, TT,
// TRT (over theta_D), read through a linear clamp-to-edge sampler: linear between texel centres
// and constant past the first and last, as DualScatteringTable::sample. A texture fetch, not two
// buffer loads and a mix: nine fetches a point instead of eighteen gathers (on lavapipe the
// vertex shading's cost halves; a GPU filters in its texture units).
#ifndef DUAL_SCATTERING_GLSL
#define DUAL_SCATTERING_GLSL

const uint DUAL_TABLE_SIZE = 64u;

vec3 dual_row(uint row, float theta) {
    // Texel i's centre (i + 0.5) / n sits at theta = -pi/2 + (i + 0.5) pi / n.
    float u = (theta + 0.5 * MARSCHNER_PI) / MARSCHNER_PI;
    return textureLod(dual_table, vec3(u, 0.5, float(row)), 0.0).rgb;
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
