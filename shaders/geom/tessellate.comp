#version 450
#extension GL_GOOGLE_include_directive : require
// Guide tessellation: mirrors hair_geom::tessellate::tessellate_ref in f32.
//
// Bindings (set 0):
//   0: readonly  GuidePositions { vec4 data[]; } guide_positions;   guide-major, xyz metres,
//      w ignored (the simulation's position buffer has exactly this layout).
//   1: writeonly SmoothGuides { SmoothVertex data[]; } smooth_guides; guide-major,
//      points_per_hair per guide.
// Push constants (TessellatePush, 16 B): uint guide_count @0, uint vertices_per_guide @4 (>= 2),
//   uint points_per_segment @8 (>= 1), uint points_per_hair @12 (= (n - 1) * points_per_segment).
// One invocation per output sample (id = guide * points_per_hair + j); local_size_x = 64;
// dispatch ceil(guide_count * points_per_hair / 64) groups; out-of-range ids return.
//
// Segment i joins p_i, p_{i+1}: b0 = p_i, b1 = p_i + m_i / 3, b2 = p_{i+1} - m_{i+1} / 3,
// b3 = p_{i+1}; m_i = (p_{i+1} - p_{i-1}) / 2, m_0 = p_1 - p_0, m_{n-1} = p_{n-1} - p_{n-2}.
// u_j = (n - 1) j / (P - 1); i = min(floor(u), n - 2); t = u - i.
// Tangent: normalize(dB/du); if |dB/du|^2 <= eps: normalize(b3 - b0); else (0, -1, 0).
#include "geom_types.glsl"
#include "common/dispatch.glsl"

layout(local_size_x = GEOM_WORKGROUP_SIZE) in;

layout(std430, set = 0, binding = 0) readonly buffer GuidePositions { vec4 data[]; } guide_positions;
layout(std430, set = 0, binding = 1) writeonly buffer SmoothGuides { SmoothVertex data[]; } smooth_guides;

layout(push_constant) uniform TessellatePush {
    uint guide_count;
    uint vertices_per_guide;
    uint points_per_segment;
    uint points_per_hair;
} pc;

vec3 guide_vertex(uint g, uint k) {
    return guide_positions.data[g * pc.vertices_per_guide + k].xyz;
}

vec3 guide_tangent(uint g, uint k) {
    uint n = pc.vertices_per_guide;
    if (k == 0u) {
        return guide_vertex(g, 1u) - guide_vertex(g, 0u);
    } else if (k == n - 1u) {
        return guide_vertex(g, n - 1u) - guide_vertex(g, n - 2u);
    }
    return (guide_vertex(g, k + 1u) - guide_vertex(g, k - 1u)) * 0.5;
}

void main() {
    uint id = linear_invocation_index();
    uint P = pc.points_per_hair;
    uint n = pc.vertices_per_guide;
    if (n < 2u || P == 0u || id >= pc.guide_count * P) {
        return;
    }
    uint g = id / P;
    uint j = id % P;
    float u = P > 1u ? float((n - 1u) * j) / float(P - 1u) : 0.0;
    u = clamp(u, 0.0, float(n - 1u));
    uint i = min(uint(floor(u)), n - 2u);
    float t = u - float(i);

    vec3 p0 = guide_vertex(g, i);
    vec3 p1 = guide_vertex(g, i + 1u);
    vec3 b0 = p0;
    vec3 b1 = p0 + guide_tangent(g, i) / 3.0;
    vec3 b2 = p1 - guide_tangent(g, i + 1u) / 3.0;
    vec3 b3 = p1;

    float s = 1.0 - t;
    vec3 pos = b0 * (s * s * s) + b1 * (3.0 * s * s * t) + b2 * (3.0 * s * t * t) + b3 * (t * t * t);
    vec3 deriv = ((b1 - b0) * (s * s) + (b2 - b1) * (2.0 * s * t) + (b3 - b2) * (t * t)) * 3.0;
    vec3 chord = b3 - b0;
    vec3 tangent;
    if (dot(deriv, deriv) > GEOM_TANGENT_EPS_M2) {
        tangent = normalize(deriv);
    } else if (dot(chord, chord) > GEOM_TANGENT_EPS_M2) {
        tangent = normalize(chord);
    } else {
        tangent = vec3(0.0, -1.0, 0.0);
    }
    smooth_guides.data[id] = SmoothVertex(vec4(pos, u), vec4(tangent, 0.0));
}
