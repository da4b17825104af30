// marschner.glsl: Marschner et al. 2003 fibre scattering in f32, mirroring
// crates/hair-render/src/marschner/reference.rs line for line (same pinned choices, same exact
// root finding, same caustic treatment). Include file; no bindings of its own.
//
// Parameter block (std140 == std430, 96 bytes; Rust: hair_render::marschner::gpu::MarschnerGpuParams):
//   offset  0  vec4  sigma_a_eta  xyz = sigma_a per unit radius (RGB), w = eta
//   offset 16  vec4  alpha        alpha_R, alpha_TT, alpha_TRT (rad)
//   offset 32  vec4  beta         beta_R, beta_TT, beta_TRT (rad)
//   offset 48  vec4  strength     s_R, s_TT, s_TRT, w = ENERGY_SCALE (0.5)
//   offset 64  vec4  caustic      glint width w_c (rad), fade d_eta', glint scale k_G, max dh
//   offset 80  uvec4 lut          M size, N size, variant (0 sine, 1 angle), unused
//
// Pinned choices (see reference.rs): (1) absorption along the chord 2 cos(gamma_t)/cos(theta_t);
// (2) exact TRT caustic h_c = sqrt((4 - eta'^2)/3), glint weight t = 1 - smoothstep(2, 2 + d_eta', eta');
// (3) Bravais indices and theta_t from theta_D (reciprocal); (4) M = ENERGY_SCALE * g(beta; theta_H - alpha);
// (5) ENERGY_SCALE = 1/2 (M is a unit-area density over theta_i).
//
// Inverse trigonometry goes through marschner_math.glsl (atan-based; GLSL asin/acos are too
// loose on some drivers, see there).
//
// Angles: sin_ti = dot(T, L), sin_tr = dot(T, E); phi is the azimuth between the projections of
// L and E onto the normal plane (phi = 0: backscatter, phi = pi: forward).

#ifndef MARSCHNER_GLSL
#define MARSCHNER_GLSL

#include "marschner_math.glsl"

struct MarschnerGpuParams {
    vec4 sigma_a_eta;
    vec4 alpha;
    vec4 beta;
    vec4 strength;
    vec4 caustic;
    uvec4 lut;
};

const float MARSCHNER_PI = 3.14159265358979;
const float MARSCHNER_COS_THETA_D_MIN = 1e-3;
const uint MARSCHNER_LUT_SINE = 0u;
const uint MARSCHNER_LUT_ANGLE = 1u;

// Azimuthal lobes at one (theta_D, phi): N_R achromatic, N_TT and N_TRT RGB.
struct MarschnerN {
    float r;
    vec3 tt;
    vec3 trt;
};

float marschner_gaussian(float w, float x) {
    return exp(-(x * x) / (2.0 * w * w)) / (w * sqrt(2.0 * MARSCHNER_PI));
}

// Wraps into [-pi, pi).
float marschner_wrap(float x) {
    return x - 2.0 * MARSCHNER_PI * floor((x + MARSCHNER_PI) / (2.0 * MARSCHNER_PI));
}

float marschner_smoothstep(float e0, float e1, float x) {
    float t = clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// (eta', eta'') at longitudinal angle theta given its sine and cosine (cos clamped).
vec2 marschner_bravais(float eta, float sin_t, float cos_t) {
    float c = max(abs(cos_t), MARSCHNER_COS_THETA_D_MIN);
    float root = sqrt(max(eta * eta - sin_t * sin_t, 0.0));
    return vec2(root / c, eta * eta * c / root);
}

// (R_s, R_p) for relative index n (may be < 1) at incidence gamma; TIR gives 1.
vec2 marschner_fresnel_sp(float n, float gamma) {
    float cos_i = abs(cos(gamma));
    float sin_i = sin(gamma);
    float sin_t2 = sin_i * sin_i / (n * n);
    if (sin_t2 >= 1.0) {
        return vec2(1.0);
    }
    float cos_t = sqrt(1.0 - sin_t2);
    float rs = (cos_i - n * cos_t) / (cos_i + n * cos_t);
    float rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
    return vec2(rs * rs, rp * rp);
}

// Perpendicular polarisation with eta_perp, parallel with eta_par, averaged.
float marschner_fresnel_mix(float eta_perp, float eta_par, float gamma) {
    return 0.5 * (marschner_fresnel_sp(eta_perp, gamma).x + marschner_fresnel_sp(eta_par, gamma).y);
}

// psi_p(h) = 2p asin(h/eta') - 2 asin(h).
float marschner_exit_azimuth(float p, float eta_perp, float h) {
    return 2.0 * p * marschner_asin(h / eta_perp) - 2.0 * marschner_asin(h);
}

float marschner_exit_azimuth_dh(float p, float eta_perp, float h) {
    return 2.0 * p / sqrt(eta_perp * eta_perp - h * h) - 2.0 / sqrt(max(1.0 - h * h, 1e-12));
}

float marschner_exit_azimuth_dh2(float p, float eta_perp, float h) {
    return 2.0 * p * h / pow(eta_perp * eta_perp - h * h, 1.5)
        - 2.0 * h / pow(max(1.0 - h * h, 1e-12), 1.5);
}

// Solves psi_p(h) = target on [lo, hi] where psi_p is monotone (safeguarded Newton, as the
// reference). Returns false when target is outside the interval's image.
bool marschner_solve(float p, float eta_perp, float target, float lo, float hi, out float h) {
    float a = lo;
    float b = hi;
    float fa = marschner_exit_azimuth(p, eta_perp, a) - target;
    float fb = marschner_exit_azimuth(p, eta_perp, b) - target;
    h = 0.0;
    if (fa == 0.0) { h = a; return true; }
    if (fb == 0.0) { h = b; return true; }
    if ((fa > 0.0) == (fb > 0.0)) {
        return false;
    }
    bool increasing = fb > 0.0;
    h = 0.5 * (a + b);
    for (int k = 0; k < 48; ++k) {
        float fh = marschner_exit_azimuth(p, eta_perp, h) - target;
        if (fh == 0.0) {
            return true;
        }
        if ((fh > 0.0) == increasing) { b = h; } else { a = h; }
        float newton = h - fh / marschner_exit_azimuth_dh(p, eta_perp, h);
        float next = (newton > a && newton < b) ? newton : 0.5 * (a + b);
        if (abs(next - h) < 1e-7 || b - a < 1e-7) {
            h = next;
            return true;
        }
        h = next;
    }
    return true;
}

// A(p, h) per channel for p = 1, 2; sigma_path = sigma_a / cos(theta_t).
vec3 marschner_attenuation(float p, float h, float eta_perp, float eta_par, vec3 sigma_path) {
    float gamma_i = marschner_asin(h);
    float gamma_t = marschner_asin(h / eta_perp);
    float f_ext = marschner_fresnel_mix(eta_perp, eta_par, gamma_i);
    float f_int = marschner_fresnel_mix(1.0 / eta_perp, 1.0 / eta_par, gamma_t);
    float surface = (1.0 - f_ext) * (1.0 - f_ext) * (p > 1.5 ? f_int : 1.0);
    vec3 pass_t = exp(-2.0 * sigma_path * cos(gamma_t));
    return surface * (p > 1.5 ? pass_t * pass_t : pass_t);
}

// A(p, h) / |2 dpsi/dh| at one root.
vec3 marschner_root_term(float p, float h, float eta_perp, float eta_par, vec3 sigma_path) {
    float d = abs(marschner_exit_azimuth_dh(p, eta_perp, h));
    if (!(d > 0.0) || isinf(d)) {
        return vec3(0.0);
    }
    return marschner_attenuation(p, h, eta_perp, eta_par, sigma_path) / (2.0 * d);
}

// N_p(theta_D, phi) from sin/cos of theta_D and phi in radians.
MarschnerN marschner_azimuthal(MarschnerGpuParams prm, float sin_d, float cos_d, float phi_in) {
    float eta = prm.sigma_a_eta.w;
    vec2 bravais = marschner_bravais(eta, sin_d, cos_d);
    float ep = bravais.x;
    float epp = bravais.y;
    float cos_theta_t = sqrt(1.0 - sin_d * sin_d / (eta * eta));
    vec3 sigma_path = prm.sigma_a_eta.xyz / cos_theta_t;
    float phi = marschner_wrap(phi_in);

    MarschnerN n;
    n.r = marschner_fresnel_mix(ep, epp, -0.5 * phi) * cos(0.5 * phi) / 4.0;

    float h;
    n.tt = vec3(0.0);
    if (marschner_solve(1.0, ep, marschner_wrap(phi - MARSCHNER_PI), -1.0, 1.0, h)) {
        n.tt = marschner_root_term(1.0, h, ep, epp, sigma_path);
    }

    // TRT caustic (choice 2).
    float w_c = prm.caustic.x;
    float h_c = 0.0;
    float phi_c = 0.0;
    float delta_h = prm.caustic.w;
    float t = 1.0;
    float trt_target = marschner_wrap(phi - 2.0 * MARSCHNER_PI);
    n.trt = vec3(0.0);
    if (ep < 2.0) {
        h_c = sqrt((4.0 - ep * ep) / 3.0);
        phi_c = marschner_exit_azimuth(2.0, ep, h_c);
        float curvature = abs(marschner_exit_azimuth_dh2(2.0, ep, h_c));
        if (curvature > 0.0) {
            delta_h = min(delta_h, 2.0 * sqrt(2.0 * w_c / curvature));
        }
        if (marschner_solve(2.0, ep, trt_target, -1.0, -h_c, h)) {
            n.trt += marschner_root_term(2.0, h, ep, epp, sigma_path);
        }
        if (marschner_solve(2.0, ep, trt_target, -h_c, h_c, h)) {
            n.trt += marschner_root_term(2.0, h, ep, epp, sigma_path);
        }
        if (marschner_solve(2.0, ep, trt_target, h_c, 1.0, h)) {
            n.trt += marschner_root_term(2.0, h, ep, epp, sigma_path);
        }
    } else {
        t = 1.0 - marschner_smoothstep(2.0, 2.0 + prm.caustic.y, ep);
        if (marschner_solve(2.0, ep, trt_target, -1.0, 1.0, h)) {
            n.trt += marschner_root_term(2.0, h, ep, epp, sigma_path);
        }
    }
    float g0 = marschner_gaussian(w_c, 0.0);
    float g_minus = marschner_gaussian(w_c, marschner_wrap(phi - phi_c));
    float g_plus = marschner_gaussian(w_c, marschner_wrap(phi + phi_c));
    float damp = (1.0 - t * g_minus / g0) * (1.0 - t * g_plus / g0);
    float glint = t * prm.caustic.z * delta_h * (g_minus + g_plus);
    n.trt = n.trt * damp + glint * marschner_attenuation(2.0, h_c, ep, epp, sigma_path);
    return n;
}

// (s_R M_R, s_TT M_TT, s_TRT M_TRT) at theta_H.
vec3 marschner_longitudinal(MarschnerGpuParams prm, float theta_h) {
    vec3 x = vec3(theta_h) - prm.alpha.xyz;
    vec3 b = prm.beta.xyz;
    vec3 g = exp(-(x * x) / (2.0 * b * b)) / (b * sqrt(2.0 * MARSCHNER_PI));
    return prm.strength.w * prm.strength.xyz * g;
}

// S = sum_p M_p N_p / cos^2(theta_D), RGB, from the shader's dot products.
vec3 marschner_analytic(MarschnerGpuParams prm, float sin_ti, float sin_tr, float cos_phi) {
    float theta_i = marschner_asin(sin_ti);
    float theta_r = marschner_asin(sin_tr);
    float phi = marschner_acos(cos_phi);
    float theta_h = 0.5 * (theta_i + theta_r);
    float theta_d = 0.5 * (theta_r - theta_i);
    float cos_d = cos(theta_d);
    vec3 m = marschner_longitudinal(prm, theta_h);
    MarschnerN n = marschner_azimuthal(prm, sin(theta_d), cos_d, phi);
    float c = max(abs(cos_d), MARSCHNER_COS_THETA_D_MIN);
    return (m.x * vec3(n.r) + m.y * n.tt + m.z * n.trt) / (c * c);
}

// sin(theta_i), sin(theta_r) and cos(phi) from unit tangent T, unit light L and unit eye E
// directions (all pointing away from the fibre). cos(phi) is that of the projections onto the
// normal plane; when either projection vanishes phi is undefined and 1 is returned.
void marschner_angles(vec3 T, vec3 L, vec3 E, out float sin_ti, out float sin_tr, out float cos_phi) {
    sin_ti = clamp(dot(T, L), -1.0, 1.0);
    sin_tr = clamp(dot(T, E), -1.0, 1.0);
    float denom = sqrt(max((1.0 - sin_ti * sin_ti) * (1.0 - sin_tr * sin_tr), 0.0));
    cos_phi = denom > 1e-6 ? clamp((dot(L, E) - sin_ti * sin_tr) / denom, -1.0, 1.0) : 1.0;
}

#endif // MARSCHNER_GLSL
