#version 450
// Surface shadow map, vertex stage: the character's surfaces (hair_render::surface::SurfaceVertex,
// position at offset 0, 36-byte stride) into the light's orthographic frame around the
// character (hair_render::surface::shadow_map::SurfaceShadowFrame), depth only. Both faces are
// drawn (an open bust must not let light through its back). Push: mat4 model_to_light_clip.
layout(push_constant) uniform SurfaceShadowPush {
    mat4 model_to_light_clip;
} pc;

layout(location = 0) in vec3 in_position;

void main() {
    gl_Position = pc.model_to_light_clip * vec4(in_position, 1.0);
}
