#version 450
// Surface pass vertex shader: the character's meshes (hair_render::surface::SurfaceVertex:
// position vec3 @0, normal vec3 @12, texture coordinate vec2 @24 (image rows top-down),
// curvature float @32 (1/m); 36-byte stride) placed in the world by the head's rigid pose.
#extension GL_GOOGLE_include_directive : require
#include "frame_common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in float in_curvature_per_m;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec2 v_uv;
layout(location = 3) out float v_curvature_per_m;

void main() {
    vec4 world = frame.u.head_model * vec4(in_position, 1.0);
    v_world = world.xyz;
    v_normal = mat3(frame.u.head_model) * in_normal;
    v_uv = in_uv;
    v_curvature_per_m = in_curvature_per_m;
    gl_Position = frame.u.view_proj * world;
}
