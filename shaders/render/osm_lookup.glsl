// Opacity-shadow-map look-up, for the hair and skin shaders. Mirrors osm_cpu.rs transmittance()
// with Lookup::Interpolated. Rust: hair_render::shadow::gpu::lookup_bindings(base) declares these
// bindings, OpacityMaps::lookup_bound() gives the resources in the same order.
//
// Descriptors: one push-descriptor set (vk-core), OSM_SET (default 0), descriptorCount 1 each, at
// OSM_BINDING_BASE (default 0) + offset; define OSM_BINDING_BASE before including to move them,
// e.g. `#define OSM_BINDING_BASE 8` puts them at 8..13:
//   base + 0: uniform OsmLookupBlock { OsmUniforms u; } osm_lookup (std140, 256 bytes).
//   base + 1..4: sampler2D osm_map0..osm_map3: the 4 RGBA32F build targets (map t channel c =
//     plane 4 t + c); sampler: LINEAR min/mag, mipmap NEAREST, CLAMP_TO_BORDER with
//     FLOAT_TRANSPARENT_BLACK (zero opacity outside the map), no anisotropy, normalised coords
//     (vk_core::pipeline::Sampler::linear_border). R32G32B32A32_SFLOAT needs
//     FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR; NVIDIA and lavapipe have it.
//   base + 5: sampler2D osm_occluder: the R32F occluder depth target (depth01 of the nearest
//     opaque surface, +inf where none), read with texelFetch (nearest texel, any sampler).
// All in SHADER_READ_ONLY_OPTIMAL (OsmBuildPass::record leaves them so).
// Usage, seed style: call osm_coords() in the vertex shader, pass uv, depth01 and the 4 weight
// vec4 as varyings, call osm_transmittance_at() in the fragment shader. At the vertices this is
// exact; between them interpolated weights differ from the per-fragment hat where a plane is
// crossed, so calling osm_transmittance(world_pos) in the fragment shader is the exact mirror.
// Declares no specialization constants and no push constants.
#ifndef OSM_LOOKUP_GLSL
#define OSM_LOOKUP_GLSL

#include "osm_common.glsl"

#ifndef OSM_SET
#define OSM_SET 0
#endif
#ifndef OSM_BINDING_BASE
#define OSM_BINDING_BASE 0
#endif

layout(std140, set = OSM_SET, binding = OSM_BINDING_BASE) uniform OsmLookupBlock {
    OsmUniforms u;
} osm_lookup;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 1) uniform sampler2D osm_map0;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 2) uniform sampler2D osm_map1;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 3) uniform sampler2D osm_map2;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 4) uniform sampler2D osm_map3;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 5) uniform sampler2D osm_occluder;

struct OsmCoords {
    vec2 uv;       // map coordinates, 0..1, v down
    float depth01; // linear light depth minus the z-bias
    float valid;   // 0 at or behind a point light: not covered, tau = 1
    vec4 w0;       // hat weights of planes 0..3
    vec4 w1;       // planes 4..7
    vec4 w2;       // planes 8..11
    vec4 w3;       // planes 12..15
};

OsmCoords osm_coords(vec3 world) {
    OsmCoords c;
    vec4 clip = osm_lookup.u.light_view_proj * vec4(world, 1.0);
    c.valid = clip.w > 0.0 ? 1.0 : 0.0;
    float w = clip.w > 0.0 ? clip.w : 1.0;
    c.uv = clip.xy / w * 0.5 + 0.5;
    c.depth01 = osm_depth01(osm_lookup.u, world) - osm_lookup.u.z_bias01;
    osm_hat_weights(osm_lookup.u, c.depth01, c.w0, c.w1, c.w2, c.w3);
    return c;
}

float osm_transmittance_at(OsmCoords c) {
    if (c.valid < 0.5) {
        return 1.0;
    }
    // Occluder: nearest texel, outside the map nothing is occluded.
    int r = int(osm_lookup.u.map_size);
    ivec2 texel = ivec2(floor(c.uv * float(r)));
    if (all(greaterThanEqual(texel, ivec2(0))) && all(lessThan(texel, ivec2(r)))) {
        if (c.depth01 > texelFetch(osm_occluder, texel, 0).r) {
            return 0.0;
        }
    }
    // 16 look-ups combined with 5 dot4s.
    vec4 partial = vec4(dot(c.w0, textureLod(osm_map0, c.uv, 0.0)),
                        dot(c.w1, textureLod(osm_map1, c.uv, 0.0)),
                        dot(c.w2, textureLod(osm_map2, c.uv, 0.0)),
                        dot(c.w3, textureLod(osm_map3, c.uv, 0.0)));
    float opacity_m = dot(partial, vec4(1.0));
    return exp(-osm_lookup.u.kappa_per_m * opacity_m);
}

float osm_transmittance(vec3 world) {
    return osm_transmittance_at(osm_coords(world));
}

#endif
