// surface_shading.glsl: the character's surfaces (skin, eyes), mirrored in f64 by
// hair_render::surface::shading (tested through surface_probe.comp). Radiance per unit of the
// engine's light: the key light's irradiance E and the uniform environment's radiance L_env.
//   Lambert (the path tracer's skin): albedo / pi * max(N.L, 0) * E * tau + albedo * L_env * vis.
//   Skin: Penner's pre-integrated scattering in place of max(N.L, 0) (skin_lut: surface/skin_lut.rs),
//     two GGX specular lobes scaled by the specular mask, and the environment's reflection.
//   Eye: the eyeball's colour lit as Lambert under a wet cornea: one sharp GGX lobe and the
//     environment's reflection.
// tau: the hair's (and the head's) shadow toward the light; vis: the share of the environment the
// hair lets through (surface.frag: surface_hair_visibility).
#ifndef SURFACE_SHADING_GLSL
#define SURFACE_SHADING_GLSL

#define SURFACE_LAMBERT 0
#define SURFACE_SKIN 1
#define SURFACE_EYE 2

const float SURFACE_PI = 3.14159265358979;
// The table's axes (skin_lut.rs: SKIN_LUT_NDL_TEXELS, SKIN_LUT_CURVATURE_TEXELS,
// SKIN_LUT_MAX_CURVATURE_PER_M); the probe test fails if they disagree with the Rust ones.
const vec2 SKIN_LUT_TEXELS = vec2(64.0, 32.0);
const float SKIN_LUT_MAX_CURVATURE_PER_M = 250.0;
// Skin: F0 of n = 1.4; two lobes after Unreal's dual specular (roughness 0.75x and 1.3x a base
// of 0.45, mixed 0.85 / 0.15). Cornea: F0 of n = 1.376, a sharp lobe.
const float SKIN_F0 = 0.028;
const float SKIN_ROUGHNESS_0 = 0.34;
const float SKIN_ROUGHNESS_1 = 0.59;
const float SKIN_LOBE_1_WEIGHT = 0.15;
const float CORNEA_F0 = 0.025;
const float CORNEA_ROUGHNESS = 0.12;

struct SurfaceInputs {
    vec3 n;                    // unit normal
    vec3 l;                    // unit vector toward the light
    vec3 v;                    // unit vector toward the eye
    vec3 albedo;               // diffuse colour, linear
    float specular;            // the specular mask times the surface's strength
    float curvature_per_m;     // 1 / r of the surface (skin)
    float light_transmittance; // tau
    float environment_visibility; // vis
};

float surface_schlick(float f0, float cos_theta) {
    float m = 1.0 - clamp(cos_theta, 0.0, 1.0);
    float m2 = m * m;
    return f0 + (1.0 - f0) * m2 * m2 * m;
}

// GGX (Trowbridge-Reitz) specular BRDF times N.L, alpha = roughness^2, height-correlated Smith.
float surface_ggx_cos(vec3 n, vec3 l, vec3 v, float roughness, float f0) {
    float ndl = dot(n, l);
    float ndv = dot(n, v);
    if (ndl <= 0.0 || ndv <= 0.0) {
        return 0.0;
    }
    vec3 h = normalize(l + v);
    float ndh = max(dot(n, h), 0.0);
    float alpha = roughness * roughness;
    float a2 = alpha * alpha;
    // 1 - ndh^2 as |n x h|^2: near the peak of a sharp lobe the difference loses f32 precision
    // (the cornea's a2 is 2e-4), the cross product does not (Filament's form).
    vec3 nxh = cross(n, h);
    float k = alpha / (dot(nxh, nxh) + ndh * ndh * a2);
    float distribution = k * k / SURFACE_PI;
    float gv = ndl * sqrt(ndv * ndv * (1.0 - a2) + a2);
    float gl = ndv * sqrt(ndl * ndl * (1.0 - a2) + a2);
    float visibility = 0.5 / max(gv + gl, 1e-9);
    return distribution * visibility * surface_schlick(f0, dot(v, h)) * ndl;
}

// Penner's D(N.L, 1/r) from the table, texel centres at the axes' ends.
vec3 surface_skin_diffuse(sampler2D lut, float ndl, float curvature_per_m) {
    vec2 t = vec2(clamp(0.5 * ndl + 0.5, 0.0, 1.0),
                  clamp(curvature_per_m / SKIN_LUT_MAX_CURVATURE_PER_M, 0.0, 1.0));
    vec2 uv = (0.5 + t * (SKIN_LUT_TEXELS - 1.0)) / SKIN_LUT_TEXELS;
    return textureLod(lut, uv, 0.0).rgb;
}

vec3 surface_radiance(int model, SurfaceInputs s, vec3 irradiance, vec3 environment, sampler2D lut) {
    float ndl = dot(s.n, s.l);
    vec3 lit = irradiance * s.light_transmittance;
    vec3 ambient = environment * s.environment_visibility;
    vec3 diffuse_factor;
    float specular = 0.0;
    float reflection = 0.0;
    if (model == SURFACE_SKIN) {
        diffuse_factor = surface_skin_diffuse(lut, ndl, s.curvature_per_m);
        specular = s.specular * ((1.0 - SKIN_LOBE_1_WEIGHT) * surface_ggx_cos(s.n, s.l, s.v, SKIN_ROUGHNESS_0, SKIN_F0)
            + SKIN_LOBE_1_WEIGHT * surface_ggx_cos(s.n, s.l, s.v, SKIN_ROUGHNESS_1, SKIN_F0));
        reflection = s.specular * surface_schlick(SKIN_F0, dot(s.n, s.v));
    } else {
        diffuse_factor = vec3(max(ndl, 0.0));
        if (model == SURFACE_EYE) {
            specular = s.specular * surface_ggx_cos(s.n, s.l, s.v, CORNEA_ROUGHNESS, CORNEA_F0);
            reflection = s.specular * surface_schlick(CORNEA_F0, dot(s.n, s.v));
        }
    }
    return s.albedo / SURFACE_PI * diffuse_factor * lit + specular * lit
        + s.albedo * ambient + reflection * ambient;
}

#endif
