// The render-hair vertex (std430, 32 bytes): what the interpolation writes and the hair shading,
// the compute rasterizer and the draws read. The one GLSL home of the layout; its Rust mirrors
// are hair_geom::gpu_layout::RenderVertex and hair_render::hair_vertex::HairVertex, each held
// to this struct by SPIR-V reflection (vk_core::reflect::check_struct).
//   vec3 position @0 (metres), float s @12 (0 root .. 1 tip), vec3 tangent @16 (unit; zero for a
//   collapsed hair), uint hair_id @28.
#ifndef NALU_RENDER_VERTEX_GLSL
#define NALU_RENDER_VERTEX_GLSL

struct RenderVertex {
    vec3 position;
    float s;
    vec3 tangent;
    uint hair_id;
};

#endif
