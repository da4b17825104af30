#version 450
#extension GL_GOOGLE_include_directive : require
// Opacity-shadow-map build pass, vertex stage. Mirrors osm_cpu.rs build_vertex().
// Rust: hair_render::shadow::gpu::OsmBuildPass (BUILD_BINDINGS, hair_vertex_input()).
//
// Draw: the render-hair vertex buffer as an INDEXED LINE LIST (VK_PRIMITIVE_TOPOLOGY_LINE_LIST,
// VK_INDEX_TYPE_UINT32, indices from hair_render::shadow::line_list_indices: (i, i+1) per
// segment, no primitive restart), one draw for the whole groom. lineWidth 1.0, default line
// rasterisation (vk-core enables no line-rasterization extension): rectangular lines where the
// device has strictLines (lavapipe), parallelograms (one fragment per major-axis pixel)
// otherwise. osm.u.line_rule says which, so the per-fragment opacity deposits the right mass;
// OpacityMaps::write_uniforms fills it from the device.
// Vertex input: binding 0, stride 32 bytes (hair_geom RenderVertex), per-vertex:
//   offset  0: vec3 position (m)   -> location 0, R32G32B32_SFLOAT
//   offset 12: float s             (not read here)
//   offset 16: vec3 tangent (unit) -> location 1, R32G32B32_SFLOAT
//   offset 28: uint hair_id        (not read here)
// Descriptors: set 0, binding 0: uniform buffer OsmBlock { OsmUniforms u; } osm (272 bytes,
// osm_common.glsl). Push constants: osm_build.frag's layer (not read here). Also the vertex
// stage of the deep maps' first-depth pre-pass (with osm_first_depth.frag), so both passes
// rasterise the same fragments.
// No depth attachment, no culling; clip z is forced to 0.5 w so only w > 0 clips (hair never
// falls outside the depth range); the viewport is R x R, depth 0..1.
#include "osm_common.glsl"

layout(std140, set = 0, binding = 0) uniform OsmBlock {
    OsmUniforms u;
} osm;

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_tangent;

layout(location = 0) out float v_depth01;
layout(location = 1) out float v_opacity_m;

void main() {
    vec4 clip = osm.u.light_view_proj * vec4(in_position, 1.0);
    v_depth01 = osm_depth01(osm.u, in_position);
    v_opacity_m = osm_fragment_opacity(osm.u, in_position, in_tangent, clip);
    gl_Position = vec4(clip.xy, 0.5 * clip.w, clip.w);
}
