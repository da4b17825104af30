// Shared declarations of the geometry stage (mirrors crates/hair-geom/src/gpu_layout.rs, std430).
//
// SmoothVertex     (32 B): vec4 position_u (xyz metres, w = global curve parameter u) @0,
//                          vec4 tangent (xyz unit, w = 0) @16.
// RenderVertex     (32 B): vec3 position @0, float s (0 root .. 1 tip) @12, vec3 tangent @16,
//                          uint hair_id @28.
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

struct RenderVertex {
    vec3 position;
    float s;
    vec3 tangent;
    uint hair_id;
};

struct HairInterpParams {
    uvec4 guides;
    vec4 weights;
    vec4 offset;
};

#endif
