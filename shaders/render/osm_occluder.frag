#version 450
#extension GL_GOOGLE_include_directive : require
// Occluder pass, fragment stage: nearest opaque depth per texel.
// Colour attachment 0: VK_FORMAT_R32_SFLOAT, R x R, cleared to +infinity (no occluder), written
// opaquely. Depth attachment: VK_FORMAT_D32_SFLOAT cleared to 1, test LESS_OR_EQUAL with writes,
// on gl_FragDepth = osm_nearest_depth(depth01) (osm_common.glsl): a strictly increasing map of the linear depth01
// into (0, 1), so the test keeps the nearest surface for any depth01 (including the parts of the
// head outside the hair's bounding sphere, < 0 or > 1) and the colour target ends up holding the
// smallest depth01 per texel, what a MIN blend would give. (The linear depth01 is not what the
// rasteriser's depth holds for a point light, hence the varying; vk-core's blend modes have no
// MIN.) Push constants: as osm_occluder.vert (not read here).

#include "osm_common.glsl"

layout(location = 0) in float v_depth01;

layout(location = 0) out float out_depth01;


void main() {
    out_depth01 = v_depth01;
    gl_FragDepth = osm_nearest_depth(v_depth01);
}
