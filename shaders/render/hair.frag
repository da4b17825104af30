#version 450
// Hair pass fragment shader (the forward path): every fragment shaded by hair_shading.glsl
// (bindings and specialization constants documented there), blended premultiplied "over".
#extension GL_GOOGLE_include_directive : require
#include "hair_shading.glsl"

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_tangent;
layout(location = 2) in float v_s;
layout(location = 3) flat in uint v_hair_id;

layout(location = 0) out vec4 out_color;

void main() {
    out_color = hair_shade(v_world, v_tangent, v_s, v_hair_id);
}
