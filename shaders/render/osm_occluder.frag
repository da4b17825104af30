#version 450
// Occluder pass, fragment stage: nearest opaque depth per texel.
// Colour attachment 0: VK_FORMAT_R32_SFLOAT, R x R, cleared to 3.0e38 (no occluder), blend
// ONE, ONE, op MIN (no depth attachment needed; the linear depth01 is not what a depth buffer
// holds for a point light). No culling (both faces; MIN keeps the front one).

layout(location = 0) in float v_depth01;

layout(location = 0) out float out_depth01;

void main() {
    out_depth01 = v_depth01;
}
