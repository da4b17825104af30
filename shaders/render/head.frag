#version 450
// Head pass fragment shader: diffuse + Blinn-Phong skin lit by the key light, shadowed by the
// hair through the opacity maps (the head's own shadowing comes from N.L and the occluder map).
#extension GL_GOOGLE_include_directive : require
#include "frame_common.glsl"
#define OSM_BINDING_BASE 8
#include "osm_lookup.glsl"

layout(constant_id = 0) const bool SHADOWS = true;

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal);
    vec3 L = frame.u.light_dir.xyz;
    vec3 E = normalize(frame.u.camera_pos.xyz - v_world);
    float ndl = max(dot(N, L), 0.0);
    // Offset the look-up point off the surface toward the light so the skin does not shadow itself.
    float tau = SHADOWS ? osm_transmittance(v_world + N * 0.004) : 1.0;
    vec3 H = normalize(L + E);
    float spec = pow(max(dot(N, H), 0.0), 40.0) * frame.u.skin.w;
    vec3 albedo = frame.u.skin.rgb;
    // Lambert: albedo / pi per unit irradiance, the same radiometry as the hair's S * cos.
    vec3 radiance = (albedo * (ndl / 3.14159265) + vec3(spec) * step(0.0, ndl)) * frame.u.light_radiance.rgb * tau
        + albedo * frame.u.ambient.rgb * (0.6 + 0.4 * N.y);
    out_color = vec4(frame_tonemap(radiance), 1.0);
}
