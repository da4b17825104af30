#version 450
#extension GL_GOOGLE_include_directive : require
// Render-hair interpolation: mirrors hair_geom::interpolate::interpolate_ref in f32.
//
// Bindings (set 0):
//   0: readonly  SmoothGuides   { SmoothVertex data[]; } smooth_guides;     from tessellate.comp.
//   1: readonly  HairParams     { HairInterpParams data[]; } hair_params;   one per render hair.
//   2: writeonly RenderVertices { RenderVertex data[]; } render_vertices;   hair-major,
//      kept_points per hair (also the hair pass's vertex buffer).
//   3: readonly  SampleMap { uint index[]; } sample_map;  the curve level of detail: vertex q
//      of every hair at smooth sample index[q] (increasing, 0 first and P - 1 last; the
//      identity 0..P keeps every sample).
// Push constants (InterpolatePush, 16 B): uint hair_count @0, uint guide_count @4,
//   uint points_per_hair @8 (P >= 2, the smooth guides'), uint kept_points @12 (Q, 2..=P).
// One invocation per render hair, looping root to tip (the across-strand frame is carried along
// the hair); local_size_x = 64; dispatch ceil(hair_count / 64) groups; out-of-range ids return,
// and a hair naming a guide >= guide_count writes zero vertices instead of reading out of bounds.
//
// Vertex q is written at h * Q + q from smooth sample j = index[q] (the frame is carried through
// every sample in between: a kept vertex is the full-detail one; the map increases from 0 to
// P - 1, as GeomBuffers::write_sample_map checks; hair_geom::interpolate::interpolate_ref_sampled).
//
// Sample j: s = j / (P - 1); X_k = smooth[g_k * P + j]; position = sum w_k X_k.pos;
// T = normalize(sum w_k X_k.tangent) (fallback X_0.tangent);
// e1 at j = 0: normalize(a - (a.T) T), a = X_1.pos - X_0.pos (fallback X_2.pos - X_0.pos, then
// the Duff et al. basis of T); at j > 0: normalize(e1_prev - (e1_prev.T) T) (projection
// transport; fallback the Duff et al. basis); e2 = cross(T, e1);
// position += s (offset.x e1 + offset.y e2).
//
// Optional per-hair visibility (compiled with -DHAIR_VISIBILITY=1 as INTERPOLATE_CULLED_COMP, a
// variant in crates/hair-geom/build.rs; the plain shader is unchanged):
//   4: readonly  HairVisibility { uint flags[]; } hair_visibility;  one per render hair, written
//      by the host before the submission (the app's view-frustum culling):
//      HAIR_INTERPOLATE (0) interpolate as above; HAIR_COLLAPSE (1) write the same zero vertices
//      as a hair with a bad guide index (zero-length lines: nothing is drawn, nothing shadows);
//      HAIR_KEEP (2) touch nothing (the vertices already hold what this dispatch would write).
//      Other values are treated as HAIR_INTERPOLATE.
#include "geom_types.glsl"
#include "common/dispatch.glsl"

layout(local_size_x = GEOM_WORKGROUP_SIZE) in;

layout(std430, set = 0, binding = 0) readonly buffer SmoothGuides { SmoothVertex data[]; } smooth_guides;
layout(std430, set = 0, binding = 1) readonly buffer HairParams { HairInterpParams data[]; } hair_params;
layout(std430, set = 0, binding = 2) writeonly buffer RenderVertices { RenderVertex data[]; } render_vertices;
layout(std430, set = 0, binding = 3) readonly buffer SampleMap { uint index[]; } sample_map;

#ifdef HAIR_VISIBILITY
#define HAIR_INTERPOLATE 0u
#define HAIR_COLLAPSE 1u
#define HAIR_KEEP 2u
layout(std430, set = 0, binding = 4) readonly buffer HairVisibility { uint flags[]; } hair_visibility;
#endif

layout(push_constant) uniform InterpolatePush {
    uint hair_count;
    uint guide_count;
    uint points_per_hair;
    uint kept_points;
} pc;

// Duff et al. 2017 branchless orthonormal basis: a unit vector perpendicular to unit t.
vec3 orthonormal_to(vec3 t) {
    float sgn = t.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (sgn + t.z);
    float b = t.x * t.y * a;
    return vec3(1.0 + sgn * t.x * t.x * a, sgn * b, -sgn * t.x);
}

void main() {
    uint h = linear_invocation_index();
    uint P = pc.points_per_hair;
    uint Q = pc.kept_points;
    if (P < 2u || Q < 2u || h >= pc.hair_count) {
        return;
    }
#ifdef HAIR_VISIBILITY
    uint visibility = hair_visibility.flags[h];
    if (visibility == HAIR_KEEP) {
        return;
    }
    bool collapse = visibility == HAIR_COLLAPSE;
#else
    const bool collapse = false;
#endif
    HairInterpParams hp = hair_params.data[h];
    if (collapse || any(greaterThanEqual(hp.guides.xyz, uvec3(pc.guide_count)))) {
        for (uint q = 0u; q < Q; ++q) {
            render_vertices.data[h * Q + q] = RenderVertex(vec3(0.0), 0.0, vec3(0.0, -1.0, 0.0), h);
        }
        return;
    }
    vec3 w = hp.weights.xyz;
    vec3 e1 = vec3(0.0);
    // Every sample is visited (the across-strand frame is carried through all of them, so a
    // kept vertex is exactly the full-detail one); the kept ones are written.
    uint q = 0u;
    uint keep = sample_map.index[0];
    for (uint j = 0u; j < P && q < Q; ++j) {
        SmoothVertex x0 = smooth_guides.data[hp.guides.x * P + j];
        SmoothVertex x1 = smooth_guides.data[hp.guides.y * P + j];
        SmoothVertex x2 = smooth_guides.data[hp.guides.z * P + j];
        vec3 pos = x0.position_u.xyz * w.x + x1.position_u.xyz * w.y + x2.position_u.xyz * w.z;
        vec3 tsum = x0.tangent.xyz * w.x + x1.tangent.xyz * w.y + x2.tangent.xyz * w.z;
        vec3 T = dot(tsum, tsum) > GEOM_FRAME_EPS_M2 ? normalize(tsum) : x0.tangent.xyz;
        if (j > 0u) {
            vec3 r = e1 - T * dot(e1, T);
            e1 = dot(r, r) > GEOM_TRANSPORT_EPS ? normalize(r) : orthonormal_to(T);
        } else {
            vec3 a = x1.position_u.xyz - x0.position_u.xyz;
            vec3 b = x2.position_u.xyz - x0.position_u.xyz;
            vec3 ea = a - T * dot(a, T);
            vec3 eb = b - T * dot(b, T);
            if (dot(ea, ea) > GEOM_FRAME_EPS_M2) {
                e1 = normalize(ea);
            } else if (dot(eb, eb) > GEOM_FRAME_EPS_M2) {
                e1 = normalize(eb);
            } else {
                e1 = orthonormal_to(T);
            }
        }
        vec3 e2 = cross(T, e1);
        float s = float(j) / float(P - 1u);
        pos += (e1 * hp.offset.x + e2 * hp.offset.y) * s;
        if (j >= keep) {
            render_vertices.data[h * Q + q] = RenderVertex(pos, s, T, h);
            ++q;
            keep = q < Q ? sample_map.index[q] : P;
        }
    }
}
