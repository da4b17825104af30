#version 450
// Vertex shading (the resolve path's first pass): hair_shading.glsl's hair_shade() once per
// render vertex instead of once per fragment. The strand's shading varies smoothly along it
// (tangent, view and shadow change over millimetres, a vertex sits every few), so the draw
// interpolates these colours and shades nothing per pixel. Rust: hair_render::vertex_shading.
//
// Descriptors (set 0, push descriptors, descriptorCount 1 each): those of hair_shading.glsl
// (0 Frame UBO, 1 Marschner UBO, 2-4 tables, 8-14 opacity maps), and
//   binding 5: buffer RenderVertices { RenderVertex v[]; }  (readonly, std430, 32 bytes each:
//              position vec3, s float, tangent vec3, hair_id uint: hair_render::hair_vertex)
//   binding 6: buffer ShadedVertices { vec4 c[]; }         (writeonly, std430: premultiplied
//              colour through the film curve, coverage as alpha)
// Push constants (4 bytes): uint vertex_count. One invocation per vertex, local_size_x = 64.
#extension GL_GOOGLE_include_directive : require
#include "hair_shading.glsl"
#include "common/dispatch.glsl"

layout(local_size_x = 64) in;

layout(push_constant) uniform HairShadePush {
    uint vertex_count;
} pc;

#include "common/render_vertex.glsl"

layout(std430, set = 0, binding = 5) readonly buffer RenderVertices {
    RenderVertex v[];
} render_vertices;

layout(std430, set = 0, binding = 6) writeonly buffer ShadedVertices {
    vec4 c[];
} shaded_vertices;

void main() {
    uint i = linear_invocation_index();
    if (i >= pc.vertex_count) {
        return;
    }
    RenderVertex rv = render_vertices.v[i];
    // A collapsed (culled or degenerate) hair has a zero tangent and draws no fragment.
    shaded_vertices.c[i] = dot(rv.tangent, rv.tangent) > 0.0 ? hair_shade(rv.position, rv.tangent, rv.s, rv.hair_id) : vec4(0.0);
}
