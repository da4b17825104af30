// frame_common.glsl: the per-frame uniform block shared by the hair and surface passes.
// Rust mirror: hair_render::frame_uniforms::FrameUniforms (std140, layout checked by a test).
// Conventions: world space right-handed, metres, Y up; Vulkan clip space (y down, depth 0..1).
#ifndef FRAME_COMMON_GLSL
#define FRAME_COMMON_GLSL

struct FrameUniforms {
    mat4 view_proj;       // world -> clip
    mat4 head_model;      // head mesh -> world (the head's rigid pose)
    vec4 camera_pos;      // xyz: eye (m)
    vec4 light_dir;       // xyz: unit vector toward the light
    vec4 light_radiance;  // rgb: irradiance of the key light (normal incidence)
    vec4 ambient;         // rgb: ambient radiance; w: exposure
    vec4 hair_style;      // x: strand width (m); y: pixel size at 1 m (m); z: min coverage; w: root darkening
    vec4 hair_ambient;    // rgb: hair colour for the ambient term
    vec4 dual;            // x: strands per unit -ln(tau); y: d_f; z: d_b (dual scattering)
    vec4 lod;             // strand LOD: x hairs kept F; y 1 / fade band; z coverage scale
};

layout(std140, binding = 0) uniform Frame { FrameUniforms u; } frame;

// Film response applied per fragment before blending into the sRGB target.
vec3 frame_tonemap(vec3 radiance) {
    return vec3(1.0) - exp(-radiance * frame.u.ambient.w);
}

#endif
