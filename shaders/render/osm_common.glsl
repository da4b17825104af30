// Opacity shadow maps (Kim & Neumann 2001), shared definitions. Included by osm_build.vert,
// osm_occluder.vert and osm_lookup.glsl. Mirrors crates/hair-render/src/shadow/uniforms.rs
// (struct layout) and osm_cpu.rs (the arithmetic, in the same f32 operations).
//
// Conventions: right-handed world, metres. Light view = look_at_rh (light looks down -Z); light
// depth D = -z_view. Light clip = Vulkan (NDC y down, depth 0..1). depth01 = (D - near_m) *
// inv_depth_range_per_m is LINEAR for both light kinds (0 = front of the groom's bounding sphere,
// 1 = back); the shaders carry it as a varying and never read gl_FragCoord.z. uv = ndc.xy * 0.5 +
// 0.5, no flip. Uniform planes: plane k (k < slice_count <= 64) sits at depth01
// float(k + 1) * plane_spacing01; the first 16 also in planes01[k / 4][k % 4] (the seed's one
// pass); unused plane slots hold 1e30 (weight 0); an implicit plane at depth 0 holds zero
// opacity. Deep planes (deep_spacing01 > 0): per texel at z0 + float(k + 1) * deep_spacing01,
// z0 the texel's first hair depth; the last plane also takes everything behind it. Planes
// 16 l .. 16 l + 15 live in array layer l of the 4 targets (target t channel c: plane
// 16 l + 4 t + c). Density volume (volume = 1): the planes are uniform, but plane k is layer k of
// one R32F array image (osm_map0), built by osm_volume_splat.comp and osm_volume_prefix.comp.
//
// Uniform block layout (std140 == std430 here), 272 bytes: see the offsets below. Rust:
// hair_render::shadow::OsmUniforms, built by hair_render::shadow::osm_uniforms().
#ifndef OSM_COMMON_GLSL
#define OSM_COMMON_GLSL

struct OsmUniforms {
    mat4 light_view_proj;        // offset   0: world -> light clip
    mat4 light_view;             // offset  64: world -> light view
    vec4 planes01[4];            // offset 128: plane depth01, 4 per vec4
    float near_m;                // offset 192: light depth of depth01 = 0
    float inv_depth_range_per_m; // offset 196: 1 / (far_m - near_m)
    float z_bias01;              // offset 200: look-up shift towards the light
    float kappa_per_m;           // offset 204: tau = exp(-kappa * opacity)
    float inv_plane_spacing01;   // offset 208: N
    float last_plane01;          // offset 212: depth01 of plane N-1
    float fragment_mass_m2;      // offset 216: pi r^2
    float min_tangent_texels;    // offset 220: floor on the screen slope (0.125)
    float texel_m_at_zero_depth; // offset 224: texel side = a + b * D
    float texel_m_per_m_depth;   // offset 228
    uint slice_count;            // offset 232
    uint map_size;               // offset 236: R
    uint is_perspective;         // offset 240: 1 for a point light
    uint line_rule;              // offset 244: OSM_LINE_MAJOR_AXIS or OSM_LINE_RECTANGULAR
    float plane_spacing01;       // offset 248: 1 / N, uniform planes
    float deep_spacing01;        // offset 252: 0 = uniform planes; > 0: deep planes this far apart
    uint volume;                 // offset 256: 1 = the planes are a density volume's layers
    uint pad0;                   // offset 260..271: zero
    uint pad1;
    uint pad2;
};

// Depth01 of plane slots that hold nothing read (k >= N) or, in the build, everything (deep's last).
const float OSM_UNUSED_PLANE01 = 1.0e30;

// Depth01 of the 4 planes of target t in build layer `layer` behind base z0 (0 for uniform
// planes), as the look-up weighs them: slots past the slice count hold OSM_UNUSED_PLANE01 (weight
// 0); deep's last plane sits at its nominal depth (its texels hold everything behind it). Mirrors
// osm_cpu.rs lookup_opacity(). `precise` keeps z0 + (k + 1) s a rounded product then a rounded
// sum, as the CPU model computes it.
vec4 osm_layer_planes(OsmUniforms u, uint layer, uint t, float z0) {
    bool deep = u.deep_spacing01 > 0.0;
    float spacing = deep ? u.deep_spacing01 : u.plane_spacing01;
    vec4 planes;
    for (uint c = 0u; c < 4u; c++) {
        uint k = 16u * layer + 4u * t + c;
        precise float offset = float(k + 1u) * spacing;
        precise float plane = (deep ? z0 : 0.0) + offset;
        planes[c] = k >= u.slice_count ? OSM_UNUSED_PLANE01 : plane;
    }
    return planes;
}

// How the device rasterises a 1-pixel line, which sets how many fragments a segment makes:
// one per major-axis pixel (Bresenham, or non-strictLines parallelograms), or the pixel centres
// inside a 1-pixel-wide rectangle (strictLines; lavapipe), about one per pixel of projected length.
const uint OSM_LINE_MAJOR_AXIS = 0u;
const uint OSM_LINE_RECTANGULAR = 1u;

// Depth-test value of the nearest-depth passes (occluder, first hair depth): a strictly
// increasing map of the linear depth01 into (0, 1), so a LESS_OR_EQUAL test keeps the nearest
// fragment for any depth01, inside the bounding sphere or not.
float osm_nearest_depth(float depth01) {
    return 0.5 + 0.5 * depth01 / (1.0 + abs(depth01));
}

float osm_light_depth_m(OsmUniforms u, vec3 world) {
    return -(u.light_view * vec4(world, 1.0)).z;
}

float osm_depth01(OsmUniforms u, vec3 world) {
    return (osm_light_depth_m(u, world) - u.near_m) * u.inv_depth_range_per_m;
}

// Opacity one fragment of a hair line adds at this vertex, metres of chord: the chord-area pi r^2
// per metre of strand, times the strand length one fragment stands for (texel / slope, where
// slope is the screen travel per texel of strand: along the major axis for
// OSM_LINE_MAJOR_AXIS, the projected length for OSM_LINE_RECTANGULAR), over the texel's
// cross-section perpendicular to the ray (texel^2 * cos). 0 at or behind a point light (the line
// is clipped there).
float osm_fragment_opacity(OsmUniforms u, vec3 world, vec3 tangent, vec4 clip) {
    if (!(clip.w > 0.0)) {
        return 0.0;
    }
    float len = length(tangent);
    vec3 t = len > 0.0 ? tangent / len : vec3(0.0);
    vec4 d_clip = u.light_view_proj * vec4(t, 0.0);
    vec2 d_ndc = (d_clip.xy * clip.w - clip.xy * d_clip.w) / (clip.w * clip.w);
    float ndc_per_m = u.line_rule == OSM_LINE_RECTANGULAR ? length(d_ndc)
                                                          : max(abs(d_ndc.x), abs(d_ndc.y));
    float texels_per_m = ndc_per_m * 0.5 * float(u.map_size);
    vec3 view = (u.light_view * vec4(world, 1.0)).xyz;
    float depth_m = -view.z;
    float texel_m = u.texel_m_at_zero_depth + u.texel_m_per_m_depth * depth_m;
    float cos_ray = u.is_perspective != 0u ? depth_m / length(view) : 1.0;
    float slope = max(texels_per_m * texel_m, u.min_tangent_texels);
    return u.fragment_mass_m2 / (slope * texel_m * cos_ray);
}

// Hat weights of the 16 plane slots at (already biased) depth01 d: the two planes around d share
// the weight linearly; beyond the last plane it gets weight 1; before plane 0 the weight fades
// to the implicit zero plane at depth 0.
void osm_hat_weights(OsmUniforms u, float d_biased, out vec4 w0, out vec4 w1, out vec4 w2,
                     out vec4 w3) {
    float d = min(d_biased, u.last_plane01);
    w0 = clamp(1.0 - abs(d - u.planes01[0]) * u.inv_plane_spacing01, 0.0, 1.0);
    w1 = clamp(1.0 - abs(d - u.planes01[1]) * u.inv_plane_spacing01, 0.0, 1.0);
    w2 = clamp(1.0 - abs(d - u.planes01[2]) * u.inv_plane_spacing01, 0.0, 1.0);
    w3 = clamp(1.0 - abs(d - u.planes01[3]) * u.inv_plane_spacing01, 0.0, 1.0);
}

#endif
