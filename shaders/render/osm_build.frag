#version 450
#extension GL_GOOGLE_include_directive : require
// Opacity-shadow-map build pass, fragment stage: the seed's 4 SLT + 4 MUL per target.
// Colour attachments 0..3: VK_FORMAT_R32G32B32A32_SFLOAT (f16 stalls after ~2048 fragments of
// accumulation, SPEC section 3), one array layer of each target per draw, cleared to 0, blend
// ONE + ONE, op ADD for colour and alpha. Attachment t channel c holds plane pc.planes01[t][c]
// of that layer: the sum of opacity over fragments with depth01 <= plane (step(depth, plane) = 1
// when plane >= depth). Uniform planes are the same in every texel; deep planes lie behind the
// texel's first hair depth from the depth pre-pass. Mirrors osm_cpu.rs.
// Descriptors: set 0, binding 0: OsmBlock { OsmUniforms u; } osm (as osm_build.vert); binding 1:
// sampler2D osm_first_depth, the R32F first-hair-depth map of the pre-pass (read with texelFetch
// at this fragment's texel, only for deep planes; SHADER_READ_ONLY_OPTIMAL).
// Push constants (64 bytes, both stages): the layer's 16 planes, computed once per draw on the
// CPU (hair_render::shadow::uniforms::build_plane_offset01; unused slots 1e30).
// Specialization constant 0, DEEP_PLANES: the maps hold deep planes (OsmBuildPass keeps one
// pipeline per value; a branch on osm.u.deep_spacing01 made lavapipe recompile and leak the
// shader on every bind, issue 18).
#include "osm_common.glsl"

layout(constant_id = 0) const bool DEEP_PLANES = false;

layout(std140, set = 0, binding = 0) uniform OsmBlock {
    OsmUniforms u;
} osm;
layout(set = 0, binding = 1) uniform sampler2D osm_first_depth;

layout(push_constant) uniform OsmBuildPush {
    vec4 planes01[4];
} pc;

layout(location = 0) in float v_depth01;
layout(location = 1) in float v_opacity_m;

layout(location = 0) out vec4 out_planes0;
layout(location = 1) out vec4 out_planes1;
layout(location = 2) out vec4 out_planes2;
layout(location = 3) out vec4 out_planes3;

void main() {
    vec4 z = vec4(v_depth01);
    vec4 p0 = pc.planes01[0], p1 = pc.planes01[1], p2 = pc.planes01[2], p3 = pc.planes01[3];
    if (DEEP_PLANES) {
        // One rounded sum per plane, as the CPU model adds z0 and the offset.
        vec4 z0 = vec4(texelFetch(osm_first_depth, ivec2(gl_FragCoord.xy), 0).r);
        p0 = z0 + p0;
        p1 = z0 + p1;
        p2 = z0 + p2;
        p3 = z0 + p3;
    }
    out_planes0 = step(z, p0) * v_opacity_m;
    out_planes1 = step(z, p1) * v_opacity_m;
    out_planes2 = step(z, p2) * v_opacity_m;
    out_planes3 = step(z, p3) * v_opacity_m;
}
