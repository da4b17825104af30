// Shared declarations of the geometry stage (mirrors crates/hair-geom/src/gpu_layout.rs, std430).
//
// SmoothVertex     (32 B): vec4 position_u (xyz metres, w = global curve parameter u) @0,
//                          vec4 tangent (xyz unit, w = 0) @16.
// RenderVertex     (32 B): common/render_vertex.glsl.
// HairInterpParams (48 B): uvec4 guides (xyz guide indices) @0, vec4 weights (xyz barycentric) @16,
//                          vec4 offset (xy tip offset in metres along (e1, e2)) @32.
#ifndef GEOM_TYPES_GLSL
#define GEOM_TYPES_GLSL

#define GEOM_WORKGROUP_SIZE 64

// Thresholds of the tangent / frame fallbacks (same as the f64 reference:
// tessellate::TANGENT_EPS_M2, interpolate::FRAME_EPS_M2 and interpolate::TRANSPORT_EPS).
#define GEOM_TANGENT_EPS_M2 1e-12
#define GEOM_FRAME_EPS_M2 1e-12
#define GEOM_TRANSPORT_EPS 1e-12

struct SmoothVertex {
    vec4 position_u;
    vec4 tangent;
};

#include "common/render_vertex.glsl"

struct HairInterpParams {
    uvec4 guides;
    vec4 weights;
    vec4 offset;
};

#endif
