#version 450
// Hair pass vertex shader: render-hair vertices (hair_geom::RenderVertex, 32-byte stride) drawn
// as an indexed line list. Passes world position, tangent and hair parameters to the fragment.
#extension GL_GOOGLE_include_directive : require
#include "frame_common.glsl"

layout(location = 0) in vec3 in_position;  // m, world
layout(location = 1) in float in_s;        // 0 at the root .. 1 at the tip
layout(location = 2) in vec3 in_tangent;   // unit, root -> tip
layout(location = 3) in uint in_hair_id;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_tangent;
layout(location = 2) out float v_s;
layout(location = 3) flat out uint v_hair_id;

void main() {
    v_world = in_position;
    v_tangent = in_tangent;
    v_s = in_s;
    v_hair_id = in_hair_id;
    gl_Position = frame.u.view_proj * vec4(in_position, 1.0);
}
