#version 450
#extension GL_GOOGLE_include_directive : require
// Opacity-shadow-map build pass, fragment stage: the seed's 4 SLT + 4 MUL per target.
// Colour attachments 0..3: VK_FORMAT_R32G32B32A32_SFLOAT (f16 stalls after ~2048 fragments of
// accumulation, SPEC section 3), cleared to 0, blend ONE + ONE, op ADD for colour and alpha.
// Attachment t channel c holds plane 4 t + c: the sum of opacity over fragments with
// depth01 <= plane (step(depth, plane) = 1 when plane >= depth). Mirrors osm_cpu.rs.
// Descriptors: set 0, binding 0: OsmBlock { OsmUniforms u; } osm (as osm_build.vert).
#include "osm_common.glsl"

layout(std140, set = 0, binding = 0) uniform OsmBlock {
    OsmUniforms u;
} osm;

layout(location = 0) in float v_depth01;
layout(location = 1) in float v_opacity_m;

layout(location = 0) out vec4 out_planes0;
layout(location = 1) out vec4 out_planes1;
layout(location = 2) out vec4 out_planes2;
layout(location = 3) out vec4 out_planes3;

void main() {
    vec4 z = vec4(v_depth01);
    out_planes0 = step(z, osm.u.planes01[0]) * v_opacity_m;
    out_planes1 = step(z, osm.u.planes01[1]) * v_opacity_m;
    out_planes2 = step(z, osm.u.planes01[2]) * v_opacity_m;
    out_planes3 = step(z, osm.u.planes01[3]) * v_opacity_m;
}
