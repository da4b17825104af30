#version 450
#extension GL_GOOGLE_include_directive : require
// Opacity-shadow-map build pass, fragment stage: the seed's 4 SLT + 4 MUL per target.
// Colour attachments 0..3: VK_FORMAT_R32G32B32A32_SFLOAT (f16 stalls after ~2048 fragments of
// accumulation, SPEC section 3), layer `pc.layer` of each 4-layer-capable array target, cleared
// to 0, blend ONE + ONE, op ADD for colour and alpha. Attachment t channel c holds plane
// 16 layer + 4 t + c: the sum of opacity over fragments with depth01 <= plane (step(depth, plane)
// = 1 when plane >= depth). Uniform planes are the same in every texel; deep planes start at the
// texel's first hair depth from the depth pre-pass. Mirrors osm_cpu.rs.
// Descriptors: set 0, binding 0: OsmBlock { OsmUniforms u; } osm (as osm_build.vert); binding 1:
// sampler2D osm_first_depth, the R32F first-hair-depth map of the pre-pass (read with texelFetch
// at this fragment's texel, only for deep planes; SHADER_READ_ONLY_OPTIMAL).
// Push constants (4 bytes, both stages): uint layer.
#include "osm_common.glsl"

layout(std140, set = 0, binding = 0) uniform OsmBlock {
    OsmUniforms u;
} osm;
layout(set = 0, binding = 1) uniform sampler2D osm_first_depth;

layout(push_constant) uniform OsmBuildPush {
    uint layer;
} pc;

layout(location = 0) in float v_depth01;
layout(location = 1) in float v_opacity_m;

layout(location = 0) out vec4 out_planes0;
layout(location = 1) out vec4 out_planes1;
layout(location = 2) out vec4 out_planes2;
layout(location = 3) out vec4 out_planes3;

void main() {
    float z0 = osm.u.deep_spacing01 > 0.0
        ? texelFetch(osm_first_depth, ivec2(gl_FragCoord.xy), 0).r
        : 0.0;
    vec4 z = vec4(v_depth01);
    out_planes0 = step(z, osm_layer_planes(osm.u, pc.layer, 0u, z0, true)) * v_opacity_m;
    out_planes1 = step(z, osm_layer_planes(osm.u, pc.layer, 1u, z0, true)) * v_opacity_m;
    out_planes2 = step(z, osm_layer_planes(osm.u, pc.layer, 2u, z0, true)) * v_opacity_m;
    out_planes3 = step(z, osm_layer_planes(osm.u, pc.layer, 3u, z0, true)) * v_opacity_m;
}
