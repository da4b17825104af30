#version 450
// Hair pass fragment shader: Marschner R + TT + TRT from the two lookup tables (or the analytic
// model), shadowed by the opacity maps, with the strand's pixel coverage as alpha
// (premultiplied "over"): a render hair is thinner than a pixel, and hair is all edges.
// Bindings (set 0, push descriptors): 0 Frame UBO, 1 Marschner UBO, 2-4 LUT samplers,
// 8-13 opacity maps (OSM_BINDING_BASE). Specialization constants pick the variant so that a
// switched-off feature costs nothing per pixel.
#extension GL_GOOGLE_include_directive : require
#include "frame_common.glsl"
#include "marschner.glsl"
#include "marschner_lut_sample.glsl"
#define OSM_BINDING_BASE 8
#include "osm_lookup.glsl"

layout(constant_id = 0) const bool SHADOWS = true;
layout(constant_id = 1) const uint SHADING = 0u;      // 0 = lookup tables, 1 = analytic
layout(constant_id = 2) const uint LUT_VARIANT = 0u;  // 0 = sine axes (Nalu), 1 = angle axes

layout(std140, binding = 1) uniform Marschner { MarschnerGpuParams p; } marschner;
layout(binding = 2) uniform sampler2D m_table;
layout(binding = 3) uniform sampler2D n0_table;
layout(binding = 4) uniform sampler2D n1_table;

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_tangent;
layout(location = 2) in float v_s;
layout(location = 3) flat in uint v_hair_id;

layout(location = 0) out vec4 out_color;

void main() {
    vec3 T = normalize(v_tangent);
    vec3 L = frame.u.light_dir.xyz;
    vec3 to_eye = frame.u.camera_pos.xyz - v_world;
    float dist = length(to_eye);
    vec3 E = to_eye / max(dist, 1e-6);

    float sin_ti, sin_tr, cos_phi;
    marschner_angles(T, L, E, sin_ti, sin_tr, cos_phi);
    vec3 S;
    if (SHADING == 1u) {
        S = marschner_analytic(marschner.p, sin_ti, sin_tr, cos_phi);
    } else {
        S = marschner_lut_sample(m_table, n0_table, n1_table, LUT_VARIANT, sin_ti, sin_tr, cos_phi);
    }
    float tau = SHADOWS ? osm_transmittance(v_world) : 1.0;
    float cos_ti = sqrt(max(1.0 - sin_ti * sin_ti, 0.0));
    // Ambient: hair colour, darker toward the root where the groom is dense.
    float root = mix(1.0 - frame.u.hair_style.w, 1.0, v_s);
    float ambient_tau = SHADOWS ? mix(0.35, 1.0, tau) : 1.0;
    vec3 radiance = S * cos_ti * frame.u.light_radiance.rgb * tau
        + frame.u.hair_ambient.rgb * frame.u.ambient.rgb * root * ambient_tau;

    float pixel_m = frame.u.hair_style.y * dist;
    float coverage = clamp(frame.u.hair_style.x / max(pixel_m, 1e-9), frame.u.hair_style.z, 1.0);
    out_color = vec4(frame_tonemap(radiance) * coverage, coverage);
}
