#version 450
// Resolve path, fragment-list build: the render hairs as the forward pass draws them (an indexed
// line list of hair_render::hair_vertex positions, binding 0) with the colour shaded per vertex
// by hair_shade.comp (binding 1, vec4 per vertex), interpolated along the segment.
#extension GL_GOOGLE_include_directive : require
#include "frame_common.glsl"

layout(location = 0) in vec3 in_position;  // m, world
layout(location = 4) in vec4 in_colour;    // premultiplied, film curve applied; alpha = coverage

layout(location = 0) out vec4 v_colour;

void main() {
    v_colour = in_colour;
    gl_Position = frame.u.view_proj * vec4(in_position, 1.0);
}
