#version 450
// surface_probe.comp: evaluates surface_shading.glsl's surface_radiance() (what surface.frag
// calls) at a list of inputs, with the real skin table, so tests hold it to the f64 mirror
// hair_render::surface::shading::radiance (surface/probe.rs).
// Bindings: 0 sampler2D skin_lut; 1 buffer ProbePoints { vec4 points[]; } (6 vec4 a point:
//   (n, curvature_per_m), (l, light_transmittance), (v, environment_visibility),
//   (albedo, specular), (irradiance, 0), (environment, 0)); 2 buffer ProbeResults { vec4 values[]; }.
// Push: SurfaceProbePush { uint count; }. Specialization constant 0: the model.
#extension GL_GOOGLE_include_directive : require
#include "surface_shading.glsl"

layout(local_size_x = 64) in;
layout(constant_id = 0) const int SURFACE_MODEL = SURFACE_SKIN;

layout(push_constant) uniform SurfaceProbePush {
    uint count;
} pc;

layout(binding = 0) uniform sampler2D skin_lut;
layout(std430, binding = 1) readonly buffer ProbePoints { vec4 points[]; } probe_points;
layout(std430, binding = 2) writeonly buffer ProbeResults { vec4 values[]; } probe_results;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) {
        return;
    }
    vec4 p[6];
    for (int k = 0; k < 6; k++) {
        p[k] = probe_points.points[6 * i + k];
    }
    SurfaceInputs s;
    s.n = p[0].xyz;
    s.curvature_per_m = p[0].w;
    s.l = p[1].xyz;
    s.light_transmittance = p[1].w;
    s.v = p[2].xyz;
    s.environment_visibility = p[2].w;
    s.albedo = p[3].rgb;
    s.specular = p[3].w;
    probe_results.values[i] = vec4(surface_radiance(SURFACE_MODEL, s, p[4].rgb, p[5].rgb, skin_lut), 0.0);
}
