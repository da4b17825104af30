#version 450
#extension GL_GOOGLE_include_directive : require
// Deep opacity maps' first-depth pre-pass, fragment stage: the nearest hair depth01 per texel,
// as osm_occluder.frag keeps the nearest head depth. Vertex stage: osm_build.vert (the slice
// build's, so both passes rasterise the same fragments); its per-fragment opacity arrives at
// location 1 and goes unused here (declared so the interfaces match).
// Colour attachment 0: VK_FORMAT_R32_SFLOAT, R x R, cleared to +infinity (no hair), written
// opaquely. Depth attachment: VK_FORMAT_D32_SFLOAT cleared to 1, test LESS_OR_EQUAL with
// writes, on gl_FragDepth = osm_nearest_depth(depth01). No descriptors, no push constants.
// CPU model: osm_cpu.rs OpacityFragments::first_depth01 / dense_first_depth.
#include "osm_common.glsl"

layout(location = 0) in float v_depth01;
layout(location = 1) in float v_opacity_m;

layout(location = 0) out float out_depth01;

void main() {
    out_depth01 = v_depth01;
    gl_FragDepth = osm_nearest_depth(v_depth01);
}
