#version 450
// Surface pass vertex shader: the character's meshes (hair_render::surface::SurfaceVertex:
// position vec3 @0, normal vec3 @12, texture coordinate vec2 @24 (image rows top-down),
// curvature float @32 (1/m); 36-byte stride) placed in the world by the head's rigid pose.
// The hair's occlusion of the environment is walked here, per vertex (it varies over
// centimetres, and per pixel its 40 look-ups made the surfaces ten times the cost of the old head).
#extension GL_GOOGLE_include_directive : require
#include "frame_common.glsl"
#define OSM_BINDING_BASE 8
#include "osm_lookup.glsl"
#include "surface_occlusion.glsl"

layout(constant_id = 0) const bool SHADOWS = true;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in float in_curvature_per_m;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec2 v_uv;
layout(location = 3) out float v_curvature_per_m;
layout(location = 4) out float v_environment_visibility;

void main() {
    vec4 world = frame.u.head_model * vec4(in_position, 1.0);
    v_world = world.xyz;
    v_normal = mat3(frame.u.head_model) * in_normal;
    v_uv = in_uv;
    v_curvature_per_m = in_curvature_per_m;
    vec3 n = normalize(v_normal);
    v_environment_visibility = SHADOWS ? surface_hair_visibility(v_world + n * 0.002, n, frame.u.light_dir.xyz) : 1.0;
    gl_Position = frame.u.view_proj * world;
}
