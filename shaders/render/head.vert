#version 450
// Head pass vertex shader: the head mesh (position vec3 @0, normal vec3 @12, 24-byte stride)
// placed in the world by the head's rigid pose.
#extension GL_GOOGLE_include_directive : require
#include "frame_common.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;

void main() {
    vec4 world = frame.u.head_model * vec4(in_position, 1.0);
    v_world = world.xyz;
    v_normal = mat3(frame.u.head_model) * in_normal;
    gl_Position = frame.u.view_proj * world;
}
