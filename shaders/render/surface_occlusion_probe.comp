#version 450
// surface_occlusion_probe.comp: surface_occlusion.glsl's surface_hair_visibility() (what
// surface.frag calls) at a list of points and normals through built opacity maps, for tests
// against the f64 mirror hair_render::surface::occlusion::hair_visibility
// (hair_render::surface::probe::HairVisibilityProbe).
// Bindings: 0 buffer ProbePoints { vec4 points[]; } (two a point: position m, unit normal);
//   1 buffer ProbeResults { float visibility[]; }; 2..8 the look-up (osm_lookup.glsl,
//   OSM_BINDING_BASE 2). Push: HairVisibilityProbePush { vec4 toward_light; uint count; }.
// Specialization constant 8: the look-up kind (osm_lookup.glsl).
#extension GL_GOOGLE_include_directive : require
#define OSM_BINDING_BASE 2
#include "osm_lookup.glsl"
#include "surface_occlusion.glsl"

layout(local_size_x = 64) in;

layout(push_constant) uniform HairVisibilityProbePush {
    vec4 toward_light;
    uint count;
} pc;

layout(std430, binding = 0) readonly buffer ProbePoints { vec4 points[]; } probe_points;
layout(std430, binding = 1) writeonly buffer ProbeResults { float visibility[]; } probe_results;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) {
        return;
    }
    vec3 p = probe_points.points[2 * i].xyz;
    vec3 n = probe_points.points[2 * i + 1].xyz;
    probe_results.visibility[i] = surface_hair_visibility(p, n, pc.toward_light.xyz);
}
