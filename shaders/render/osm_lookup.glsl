// Opacity-shadow-map look-up, for the hair and skin shaders. Mirrors osm_cpu.rs transmittance()
// with Lookup::Interpolated (uniform planes) or Lookup::Deep (deep_spacing01 > 0). Rust: hair_render::shadow::gpu::lookup_bindings(base) declares these
// bindings, OpacityMaps::lookup_bound() gives the resources in the same order.
//
// Descriptors: one push-descriptor set (vk-core), OSM_SET (default 0), descriptorCount 1 each, at
// OSM_BINDING_BASE (default 0) + offset; define OSM_BINDING_BASE before including to move them,
// e.g. `#define OSM_BINDING_BASE 8` puts them at 8..14:
//   base + 0: uniform OsmLookupBlock { OsmUniforms u; } osm_lookup (std140, 272 bytes).
//   base + 1..4: sampler2DArray osm_map0..osm_map3: the 4 RGBA32F build targets, one array
//     layer per 16 planes (map t layer l channel c = plane 16 l + 4 t + c); 2D-array views
//     even for one layer; sampler: LINEAR min/mag, mipmap NEAREST, CLAMP_TO_BORDER with
//     FLOAT_TRANSPARENT_BLACK (zero opacity outside the map), no anisotropy, normalised coords
//     (vk_core::pipeline::Sampler::linear_border). R32G32B32A32_SFLOAT needs
//     FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR; NVIDIA and lavapipe have it.
//   base + 5: sampler2D osm_occluder: the R32F occluder depth target (depth01 of the nearest
//     opaque surface, +inf where none), read with texelFetch (nearest texel, any sampler).
//   base + 6: sampler2D osm_first_depth: the R32F first hair depth per texel (deep planes only;
//     +inf where no hair), read with texelFetch.
// All in SHADER_READ_ONLY_OPTIMAL (OsmBuildPass::record leaves them so).
// Usage, seed style: call osm_coords() in the vertex shader, pass uv, depth01 and the 4 weight
// vec4 as varyings, call osm_transmittance_at() in the fragment shader. At the vertices this is
// exact; between them interpolated weights differ from the per-fragment hat where a plane is
// crossed, so calling osm_transmittance(world_pos) in the fragment shader is the exact mirror.
// Specialization constant OSM_LOOKUP (constant_id 8, hair_render::shadow::uniforms::
// OSM_LOOKUP_CONSTANT_ID): which planes the maps hold, OsmLookupKind::spec_value() of the block
// the maps were last written with (0 = uniform <= 16 slices, the seed's look-up; 1 = uniform in
// several layers; 2 = deep; 3 = a density volume, whose N cumulative R32F layers are bound as
// osm_map0, one layer per plane: volume_cpu.rs DensityVolume::lookup_opacity; 4 = a deep
// density volume, its layers as osm_map0 and its first hair depths as osm_first_depth). It is a constant, not a branch on the block: lavapipe (Mesa 22.3)
// recompiles a shader on every bind whose big branches hang on uniform values, and leaks each
// copy (issue 18: ~4 MB a frame). No push constants.
#ifndef OSM_LOOKUP_GLSL
#define OSM_LOOKUP_GLSL

#include "osm_common.glsl"

layout(constant_id = 8) const uint OSM_LOOKUP = 0u;
const uint OSM_LOOKUP_SEED = 0u;
const uint OSM_LOOKUP_LAYERED = 1u;
const uint OSM_LOOKUP_DEEP = 2u;
const uint OSM_LOOKUP_VOLUME = 3u;
const uint OSM_LOOKUP_DEEP_VOLUME = 4u;

#ifndef OSM_SET
#define OSM_SET 0
#endif
#ifndef OSM_BINDING_BASE
#define OSM_BINDING_BASE 0
#endif

layout(std140, set = OSM_SET, binding = OSM_BINDING_BASE) uniform OsmLookupBlock {
    OsmUniforms u;
} osm_lookup;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 1) uniform sampler2DArray osm_map0;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 2) uniform sampler2DArray osm_map1;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 3) uniform sampler2DArray osm_map2;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 4) uniform sampler2DArray osm_map3;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 5) uniform sampler2D osm_occluder;
layout(set = OSM_SET, binding = OSM_BINDING_BASE + 6) uniform sampler2D osm_first_depth;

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

// Hat weights of the 4 planes of target t in `layer` at depth d (planes behind base z0).
vec4 osm_layer_hats(uint layer, uint t, float z0, float d, float inv_spacing) {
    vec4 planes = osm_layer_planes(osm_lookup.u, layer, t, z0);
    return clamp(1.0 - abs(d - planes) * inv_spacing, 0.0, 1.0);
}

// The build layers whose planes can weigh at depth d (planes behind z0): the one or two
// holding the planes just before and after d, widened by a plane each way against rounding.
uvec2 osm_layers_around(float z0, float d, float inv_spacing) {
    int n = int(osm_lookup.u.slice_count);
    int k = int(floor((d - z0) * inv_spacing)) - 1;
    return uvec2(uint(clamp(k - 1, 0, n - 1)) / 16u, uint(clamp(k + 2, 0, n - 1)) / 16u);
}

// Uniform planes, bilinearly filtered at uv: sum over the layers around d of 4 fetches and
// 4 dot4s each.
float osm_uniform_opacity(vec2 uv, float d) {
    float inv = osm_lookup.u.inv_plane_spacing01;
    uvec2 layers = osm_layers_around(0.0, d, inv);
    float sum = 0.0;
    for (uint l = layers.x; l <= layers.y; l++) {
        vec3 at = vec3(uv, float(l));
        sum += dot(osm_layer_hats(l, 0u, 0.0, d, inv), textureLod(osm_map0, at, 0.0))
             + dot(osm_layer_hats(l, 1u, 0.0, d, inv), textureLod(osm_map1, at, 0.0))
             + dot(osm_layer_hats(l, 2u, 0.0, d, inv), textureLod(osm_map2, at, 0.0))
             + dot(osm_layer_hats(l, 3u, 0.0, d, inv), textureLod(osm_map3, at, 0.0));
    }
    return sum;
}

// Bilinear tap `tap` (0..3) at uv, fetched by hand where each texel has its own first hair
// depth: its texel, weight and first depth z0; false outside the map (clamp-to-border: zero
// opacity) or where the texel holds no hair. The deep planes and the deep volume read through it.
bool osm_first_depth_tap(vec2 uv, int tap, out ivec2 texel, out float w, out float z0) {
    int r = int(osm_lookup.u.map_size);
    vec2 x = uv * float(r) - 0.5;
    vec2 i0 = floor(x);
    vec2 f = x - i0;
    ivec2 o = ivec2(tap & 1, tap >> 1);
    texel = ivec2(i0) + o;
    w = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
    z0 = 0.0;
    if (any(lessThan(texel, ivec2(0))) || any(greaterThanEqual(texel, ivec2(r)))) {
        return false;
    }
    z0 = texelFetch(osm_first_depth, texel, 0).r;
    return !isinf(z0);
}

// Deep planes: each of the 4 bilinear taps has its own first depth z0, so the taps are fetched
// texel by texel and weighted by hand (clamp-to-border: zero outside the map and where a texel
// holds no hair).
float osm_deep_opacity(vec2 uv, float d) {
    float s = osm_lookup.u.deep_spacing01;
    float inv = 1.0 / s;
    float n = float(osm_lookup.u.slice_count);
    float sum = 0.0;
    for (int tap = 0; tap < 4; tap++) {
        ivec2 texel;
        float w, z0;
        if (!osm_first_depth_tap(uv, tap, texel, w, z0)) {
            continue;
        }
        float dc = min(d, z0 + n * s);
        uvec2 layers = osm_layers_around(z0, dc, inv);
        float per_texel = 0.0;
        for (uint l = layers.x; l <= layers.y; l++) {
            ivec3 at = ivec3(texel, int(l));
            per_texel += dot(osm_layer_hats(l, 0u, z0, dc, inv), texelFetch(osm_map0, at, 0))
                       + dot(osm_layer_hats(l, 1u, z0, dc, inv), texelFetch(osm_map1, at, 0))
                       + dot(osm_layer_hats(l, 2u, z0, dc, inv), texelFetch(osm_map2, at, 0))
                       + dot(osm_layer_hats(l, 3u, z0, dc, inv), texelFetch(osm_map3, at, 0));
        }
        sum += w * per_texel;
    }
    return sum;
}

// Density volume: plane b (b >= 1) at depth01 b / N is layer b - 1 of osm_map0 (plane 0 holds
// nothing); the two planes around d are bilinearly filtered and mixed.
float osm_volume_opacity(vec2 uv, float d) {
    float n = float(osm_lookup.u.slice_count);
    float v = clamp(d * n, 0.0, n);
    float b0 = floor(v);
    float f = v - b0;
    float c0 = b0 >= 1.0 ? textureLod(osm_map0, vec3(uv, b0 - 1.0), 0.0).r : 0.0;
    float c1 = b0 < n ? textureLod(osm_map0, vec3(uv, b0), 0.0).r : c0;
    return c0 + (c1 - c0) * f;
}

// Deep density volume: per bilinear tap, the depth behind that texel's first hair in slab
// units, its two layers mixed (texel by texel, as osm_deep_opacity); a tap without hair adds
// nothing. volume_cpu.rs DensityVolume::lookup_opacity.
float osm_deep_volume_opacity(vec2 uv, float d) {
    float inv = 1.0 / osm_lookup.u.deep_spacing01;
    float n = float(osm_lookup.u.slice_count);
    float sum = 0.0;
    for (int tap = 0; tap < 4; tap++) {
        ivec2 texel;
        float w, z0;
        if (!osm_first_depth_tap(uv, tap, texel, w, z0)) {
            continue;
        }
        float v = clamp((d - z0) * inv, 0.0, n);
        float b0 = floor(v);
        float fv = v - b0;
        float c0 = b0 >= 1.0 ? texelFetch(osm_map0, ivec3(texel, int(b0) - 1), 0).r : 0.0;
        float c1 = b0 < n ? texelFetch(osm_map0, ivec3(texel, int(b0)), 0).r : c0;
        sum += w * (c0 + (c1 - c0) * fv);
    }
    return sum;
}

// The hair's opacity (m of strand cross-section per unit area, before kappa) between the light
// and c, whatever opaque surface lies there (0 outside the maps).
float osm_hair_opacity_at(OsmCoords c) {
    if (c.valid < 0.5) {
        return 0.0;
    }
    float opacity_m;
    if (OSM_LOOKUP == OSM_LOOKUP_DEEP_VOLUME) {
        opacity_m = osm_deep_volume_opacity(c.uv, c.depth01);
    } else if (OSM_LOOKUP == OSM_LOOKUP_VOLUME) {
        opacity_m = osm_volume_opacity(c.uv, c.depth01);
    } else if (OSM_LOOKUP == OSM_LOOKUP_DEEP) {
        opacity_m = osm_deep_opacity(c.uv, c.depth01);
    } else if (OSM_LOOKUP == OSM_LOOKUP_SEED) {
        // The seed: 16 look-ups combined with 5 dot4s.
        vec4 partial = vec4(dot(c.w0, textureLod(osm_map0, vec3(c.uv, 0.0), 0.0)),
                            dot(c.w1, textureLod(osm_map1, vec3(c.uv, 0.0), 0.0)),
                            dot(c.w2, textureLod(osm_map2, vec3(c.uv, 0.0), 0.0)),
                            dot(c.w3, textureLod(osm_map3, vec3(c.uv, 0.0), 0.0)));
        opacity_m = dot(partial, vec4(1.0));
    } else {
        opacity_m = osm_uniform_opacity(c.uv, min(c.depth01, osm_lookup.u.last_plane01));
    }
    return opacity_m;
}

float osm_hair_opacity(vec3 world) {
    return osm_hair_opacity_at(osm_coords(world));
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
    return exp(-osm_lookup.u.kappa_per_m * osm_hair_opacity_at(c));
}

float osm_transmittance(vec3 world) {
    return osm_transmittance_at(osm_coords(world));
}

#endif
