#version 450
// Surface pass fragment shader: one draw per surface (the bust or head, the eyeballs, the lids)
// with its colour map and specular mask (1 x 1 white where it has none), shaded by
// surface_shading.glsl's model SURFACE_MODEL; the hair's shadow from the opacity maps and its
// occlusion of the environment from the same structure (surface_hair_visibility, per vertex in
// surface.vert).
// The light reaches a surface through its own shadow map (the character's depth from the light:
// surface_shadow.vert, read by surface_self_shadow) and the hair's transmittance from the opacity
// maps (without their occluder map, which covers the hair's sphere alone).
// Bindings: 0 frame UBO, 1 colour map (sRGB), 2 specular mask, 3 skin table, 4 the surface shadow
// map (depth, texelFetch), 8.. the opacity maps (osm_lookup.glsl). Push: SurfacePush
// (hair_render::surface::SurfacePush, 96 bytes).
#extension GL_GOOGLE_include_directive : require
#include "frame_common.glsl"
#define OSM_BINDING_BASE 8
#include "osm_lookup.glsl"
#include "surface_shading.glsl"

layout(constant_id = 0) const bool SHADOWS = true;
layout(constant_id = 1) const int SURFACE_MODEL = SURFACE_SKIN;

layout(push_constant) uniform SurfacePush {
    vec4 tint_specular;         // rgb: multiplies the colour map; w: multiplies the specular mask
    mat4 shadow_world_to_clip;  // the surface shadow map's light frame
    vec4 shadow_params;         // x: map side (texels); y: depth bias (0..1); z: normal offset (m)
} push;

layout(binding = 1) uniform sampler2D surface_colour;
layout(binding = 2) uniform sampler2D surface_specular;
layout(binding = 3) uniform sampler2D skin_lut;
layout(binding = 4) uniform sampler2D surface_shadow_map;

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 3) in float v_curvature_per_m;
layout(location = 4) in float v_environment_visibility;
layout(location = 0) out vec4 out_color;

// The share of the key light the character's own surfaces let reach p (normal n): a 4 x 4
// percentage-closer filter (bilinear weights over 3 x 3 texels) of the surface shadow map, 1
// outside it.
float surface_self_shadow(vec3 p, vec3 n) {
    vec4 clip = push.shadow_world_to_clip * vec4(p + n * push.shadow_params.z, 1.0);
    vec3 c = clip.xyz / clip.w;
    vec2 uv = 0.5 * c.xy + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || c.z > 1.0) {
        return 1.0;
    }
    float side = push.shadow_params.x;
    vec2 t = uv * side - 0.5;
    ivec2 base = ivec2(floor(t)) - 1;
    vec2 f = fract(t);
    float depth = c.z - push.shadow_params.y;
    float lit = 0.0;
    for (int y = 0; y < 4; y++) {
        float wy = y == 0 ? 1.0 - f.y : (y == 3 ? f.y : 1.0);
        for (int x = 0; x < 4; x++) {
            float wx = x == 0 ? 1.0 - f.x : (x == 3 ? f.x : 1.0);
            ivec2 texel = clamp(base + ivec2(x, y), ivec2(0), ivec2(int(side) - 1));
            lit += wx * wy * step(depth, texelFetch(surface_shadow_map, texel, 0).r);
        }
    }
    return lit / 9.0;
}

void main() {
    SurfaceInputs s;
    // Both faces are drawn: where a mesh is open (a bust's cut) its inside shows, lit from the
    // viewer's side as the path tracer's two-sided skin is.
    s.n = normalize(gl_FrontFacing ? v_normal : -v_normal);
    s.l = frame.u.light_dir.xyz;
    s.v = normalize(frame.u.camera_pos.xyz - v_world);
    s.albedo = texture(surface_colour, v_uv).rgb * push.tint_specular.rgb;
    s.specular = texture(surface_specular, v_uv).r * push.tint_specular.w;
    s.curvature_per_m = v_curvature_per_m;
    // The hair's look-up point is offset off the surface so the skin does not shadow itself.
    float hair_tau = exp(-osm_lookup.u.kappa_per_m * osm_hair_opacity(v_world + s.n * 0.004));
    s.light_transmittance = SHADOWS ? surface_self_shadow(v_world, s.n) * hair_tau : 1.0;
    s.environment_visibility = v_environment_visibility;
    vec3 radiance = surface_radiance(SURFACE_MODEL, s, frame.u.light_radiance.rgb, frame.u.ambient.rgb, skin_lut);
    out_color = vec4(frame_tonemap(radiance), 1.0);
}
