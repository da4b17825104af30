#version 450
#extension GL_GOOGLE_include_directive : require
// Occluder pass (opaque head/skin into the opacity-map frame), vertex stage. Mirrors
// osm_cpu.rs OccluderMap. The head is NOT written into the opacity slices: interpolating an
// "infinite" opacity across a slice would blacken hair lying on the lit scalp up to a slice in
// front of it; a separate depth test keeps the head's shadow edge hard and exact.
// Rust: hair_render::shadow::gpu::OsmBuildPass (OCCLUDER_BINDINGS, occluder_vertex_input()).
// Vertex input: binding 0, stride OCCLUDER_VERTEX_STRIDE (36 bytes: the surface pass's SurfaceVertex,
// position then normal), location 0: vec3 position at offset 0, model space, R32G32B32_SFLOAT.
// Push constant (64 bytes, vertex + fragment stages): mat4 model_to_world (column-major).
// Descriptors: set 0, binding 0: OsmBlock { OsmUniforms u; } osm (as osm_build.vert).
// Clip z is forced to 0.5 w: nothing is depth-clipped, only w > 0 clips. Triangle list, no
// culling (both faces; the depth test keeps the front one).
#include "osm_common.glsl"

layout(std140, set = 0, binding = 0) uniform OsmBlock {
    OsmUniforms u;
} osm;

layout(push_constant) uniform OccluderPush {
    mat4 model_to_world;
} pc;

layout(location = 0) in vec3 in_position;

layout(location = 0) out float v_depth01;

void main() {
    vec3 world = (pc.model_to_world * vec4(in_position, 1.0)).xyz;
    vec4 clip = osm.u.light_view_proj * vec4(world, 1.0);
    v_depth01 = osm_depth01(osm.u, world);
    gl_Position = vec4(clip.xy, 0.5 * clip.w, clip.w);
}
