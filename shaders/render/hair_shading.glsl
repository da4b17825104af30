// hair_shading.glsl: the shading of a hair strand point, shared by the forward hair pass
// (hair.frag, per pixel) and the vertex-shading pass (hair_shade.comp, per render vertex), so the
// two evaluate exactly the same function. Marschner R + TT + TRT from the two lookup tables (or
// the analytic model), shadowed by the opacity maps, with the strand's pixel coverage as alpha
// (premultiplied "over"): a render hair is thinner than a pixel, and hair is all edges.
// Bindings (set 0, push descriptors): 0 Frame UBO, 1 Marschner UBO, 2-4 LUT samplers,
// 7 the dual-scattering table, 8-14 opacity maps (OSM_BINDING_BASE). Specialization constants pick the variant so that a
// switched-off feature costs nothing:
//   0 SHADOWS      bool  opacity-map look-up on
//   1 SHADING      uint  0 lookup tables, 1 analytic
//   2 LUT_VARIANT  uint  0 sine axes (Nalu), 1 angle axes
//   3 LOBES        uint  lobe mask: bit 0 R, bit 1 TT, bit 2 TRT (hair_render::hair_pass::LOBE_*).
//                        A lobe whose strength is 0 is left out of the mask: its table fetch
//                        (LUT: N0 serves R and TT, N1 serves TRT) or its azimuthal root finding
//                        (analytic) is compiled out. With all bits set the shader calls the
//                        unmasked marschner_lut_sample / marschner_analytic, so the full variant
//                        is exactly the shader it always was; a masked variant gives the same
//                        value as the full one with those strengths at 0 (their terms are 0).
//   4 DUAL         bool  multiple scattering by dual scattering (dual_scattering.glsl) in
//                        place of the stand-in diffuse lobe
#ifndef HAIR_SHADING_GLSL
#define HAIR_SHADING_GLSL

#include "frame_common.glsl"
#include "marschner.glsl"
#include "marschner_lut_sample.glsl"
#define OSM_BINDING_BASE 8
#include "osm_lookup.glsl"

layout(constant_id = 0) const bool SHADOWS = true;
layout(constant_id = 1) const uint SHADING = 0u;      // 0 = lookup tables, 1 = analytic
layout(constant_id = 2) const uint LUT_VARIANT = 0u;  // 0 = sine axes (Nalu), 1 = angle axes
layout(constant_id = 3) const uint LOBES = 7u;        // bit 0 R, bit 1 TT, bit 2 TRT
layout(constant_id = 4) const bool DUAL = false;      // dual scattering instead of the stand-in

const bool LOBE_R = (LOBES & 1u) != 0u;
const bool LOBE_TT = (LOBES & 2u) != 0u;
const bool LOBE_TRT = (LOBES & 4u) != 0u;

layout(std140, binding = 1) uniform Marschner { MarschnerGpuParams p; } marschner;
layout(binding = 2) uniform sampler2D m_table;
layout(binding = 3) uniform sampler2D n0_table;
layout(binding = 4) uniform sampler2D n1_table;
layout(binding = 7) uniform sampler2DArray dual_table;

#include "dual_scattering.glsl"


// marschner_lut_sample with the disabled lobes' table fetches left out (same coordinates).
vec3 hair_lut_masked(float sin_ti, float sin_tr, float cos_phi) {
    if (LOBES == 7u) {
        return marschner_lut_sample(m_table, n0_table, n1_table, LUT_VARIANT, sin_ti, sin_tr, cos_phi);
    }
    if (LOBES == 0u) {
        return vec3(0.0);
    }
    vec2 m_uv;
    float n_u;
    marschner_lut_coords(LUT_VARIANT, sin_ti, sin_tr, cos_phi, m_uv, n_u);
    vec4 m = texture(m_table, m_uv);
    vec2 n_uv = vec2(n_u, m.a);
    vec3 s = vec3(0.0);
    if ((LOBES & 3u) != 0u) {  // R or TT (uint test: spirq reflection cannot fold a spec-constant ||)
        vec4 n0 = texture(n0_table, n_uv);
        if (LOBE_R) {
            s += m.r * vec3(n0.a);
        }
        if (LOBE_TT) {
            s += m.g * n0.rgb;
        }
    }
    if (LOBE_TRT) {
        vec4 n1 = texture(n1_table, n_uv);
        s += m.b * n1.rgb;
    }
    return s;
}

// N_TRT of marschner_azimuthal (marschner.glsl, pinned choice 2), on its own so that the R and
// TT work is not done for it; ep, epp: Bravais indices, phi wrapped into [-pi, pi).
vec3 hair_n_trt(MarschnerGpuParams prm, float ep, float epp, vec3 sigma_path, float phi) {
    float w_c = prm.caustic.x;
    float h_c = 0.0;
    float phi_c = 0.0;
    float delta_h = prm.caustic.w;
    float t = 1.0;
    float h;
    float trt_target = marschner_wrap(phi - 2.0 * MARSCHNER_PI);
    vec3 trt = vec3(0.0);
    if (ep < 2.0) {
        h_c = sqrt((4.0 - ep * ep) / 3.0);
        phi_c = marschner_exit_azimuth(2.0, ep, h_c);
        float curvature = abs(marschner_exit_azimuth_dh2(2.0, ep, h_c));
        if (curvature > 0.0) {
            delta_h = min(delta_h, 2.0 * sqrt(2.0 * w_c / curvature));
        }
        if (marschner_solve(2.0, ep, trt_target, -1.0, -h_c, h)) {
            trt += marschner_root_term(2.0, h, ep, epp, sigma_path);
        }
        if (marschner_solve(2.0, ep, trt_target, -h_c, h_c, h)) {
            trt += marschner_root_term(2.0, h, ep, epp, sigma_path);
        }
        if (marschner_solve(2.0, ep, trt_target, h_c, 1.0, h)) {
            trt += marschner_root_term(2.0, h, ep, epp, sigma_path);
        }
    } else {
        t = 1.0 - marschner_smoothstep(2.0, 2.0 + prm.caustic.y, ep);
        if (marschner_solve(2.0, ep, trt_target, -1.0, 1.0, h)) {
            trt += marschner_root_term(2.0, h, ep, epp, sigma_path);
        }
    }
    float g0 = marschner_gaussian(w_c, 0.0);
    float g_minus = marschner_gaussian(w_c, marschner_wrap(phi - phi_c));
    float g_plus = marschner_gaussian(w_c, marschner_wrap(phi + phi_c));
    float damp = (1.0 - t * g_minus / g0) * (1.0 - t * g_plus / g0);
    float glint = t * prm.caustic.z * delta_h * (g_minus + g_plus);
    return trt * damp + glint * marschner_attenuation(2.0, h_c, ep, epp, sigma_path);
}

// marschner_analytic evaluating only the enabled lobes.
vec3 hair_analytic_masked(MarschnerGpuParams prm, float sin_ti, float sin_tr, float cos_phi) {
    if (LOBES == 7u) {
        return marschner_analytic(prm, sin_ti, sin_tr, cos_phi);
    }
    if (LOBES == 0u) {
        return vec3(0.0);
    }
    float theta_i = marschner_asin(sin_ti);
    float theta_r = marschner_asin(sin_tr);
    float theta_h = 0.5 * (theta_i + theta_r);
    float theta_d = 0.5 * (theta_r - theta_i);
    float cos_d = cos(theta_d);
    float sin_d = sin(theta_d);
    vec3 m = marschner_longitudinal(prm, theta_h);
    float eta = prm.sigma_a_eta.w;
    vec2 bravais = marschner_bravais(eta, sin_d, cos_d);
    float ep = bravais.x;
    float epp = bravais.y;
    float cos_theta_t = sqrt(1.0 - sin_d * sin_d / (eta * eta));
    vec3 sigma_path = prm.sigma_a_eta.xyz / cos_theta_t;
    float phi = marschner_wrap(marschner_acos(cos_phi));
    vec3 s = vec3(0.0);
    if (LOBE_R) {
        s += m.x * vec3(marschner_fresnel_mix(ep, epp, -0.5 * phi) * cos(0.5 * phi) / 4.0);
    }
    if (LOBE_TT) {
        float h;
        if (marschner_solve(1.0, ep, marschner_wrap(phi - MARSCHNER_PI), -1.0, 1.0, h)) {
            s += m.y * marschner_root_term(1.0, h, ep, epp, sigma_path);
        }
    }
    if (LOBE_TRT) {
        s += m.z * hair_n_trt(prm, ep, epp, sigma_path, phi);
    }
    float c = max(abs(cos_d), MARSCHNER_COS_THETA_D_MIN);
    return s / (c * c);
}

// Multiple scattering, radiance per unit key-light irradiance: a Kajiya-Kay diffuse lobe in the
// fibre's colour through sqrt(tau) (hair_render::frame_uniforms::multiple_scattering, which says
// why). `sin_tl` is sin(T, L) = cos(theta_i).
vec3 hair_multiple_scattering(float strength, vec3 colour, float sin_tl, float tau) {
    return colour * (strength * (1.0 / MARSCHNER_PI) * max(sin_tl, 0.0) * sqrt(max(tau, 0.0)));
}

// Render hair `hair_id`'s weight at this frame's strand level of detail: 1 below the kept count,
// down to 0 over the fade band (hair_render::strand_lod::StrandLod::weight).
float hair_lod_weight(uint hair_id) {
    return clamp((frame.u.lod.x - float(hair_id)) * frame.u.lod.y + 1.0, 0.0, 1.0);
}

// The shaded strand at `world` with tangent `tangent` (not necessarily unit) and parameter `s`
// of render hair `hair_id`: premultiplied colour through the film curve, and the strand's pixel
// coverage as alpha (scaled for the hairs the level of detail leaves out, at most a pixel).
vec4 hair_shade(vec3 world, vec3 tangent, float s, uint hair_id) {
    vec3 T = normalize(tangent);
    vec3 L = frame.u.light_dir.xyz;
    vec3 to_eye = frame.u.camera_pos.xyz - world;
    float dist = length(to_eye);
    vec3 E = to_eye / max(dist, 1e-6);

    float sin_ti, sin_tr, cos_phi;
    marschner_angles(T, L, E, sin_ti, sin_tr, cos_phi);
    vec3 S;
    if (SHADING == 1u) {
        S = hair_analytic_masked(marschner.p, sin_ti, sin_tr, cos_phi);
    } else {
        S = hair_lut_masked(sin_ti, sin_tr, cos_phi);
    }
    float tau = SHADOWS ? osm_transmittance(world) : 1.0;
    float cos_ti = sqrt(max(1.0 - sin_ti * sin_ti, 0.0));
    // Ambient: hair colour, darker toward the root where the groom is dense.
    float root = mix(1.0 - frame.u.hair_style.w, 1.0, s);
    float ambient_tau = SHADOWS ? mix(0.35, 1.0, tau) : 1.0;
    vec3 lit;
    if (DUAL) {
        // Strands toward the light from the maps' optical depth: -ln(tau) / (kappa * mean chord).
        float strands = -log(max(tau, 1e-30)) * frame.u.dual.x;
        vec3 F = dual_scattering(marschner.p, marschner_asin(sin_ti), marschner_asin(sin_tr), S, tau, strands,
                                 frame.u.dual.y, frame.u.dual.z);
        lit = F * cos_ti;
    } else {
        lit = S * cos_ti * tau
            + hair_multiple_scattering(frame.u.hair_ambient.w, frame.u.hair_ambient.rgb, cos_ti, tau);
    }
    vec3 radiance = lit * frame.u.light_radiance.rgb
        + frame.u.hair_ambient.rgb * frame.u.ambient.rgb * root * ambient_tau;

    float pixel_m = frame.u.hair_style.y * dist;
    float coverage = clamp(frame.u.hair_style.x / max(pixel_m, 1e-9), frame.u.hair_style.z, 1.0);
    coverage = min(coverage * frame.u.lod.z, 1.0) * hair_lod_weight(hair_id);
    return vec4(frame_tonemap(radiance) * coverage, coverage);
}

#endif // HAIR_SHADING_GLSL
