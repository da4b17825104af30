#version 450
// K-buffer path, compute rasterizer (render.raster = "compute"): one invocation per hair line
// segment (a pair of the hair pass's line-list indices) steps along its major axis, one pixel per
// pixel centre crossed (a Bresenham line, as the hardware's one-pixel lines), and offers each
// fragment to the pixel's K nearest exactly as hair_kbuffer.frag does; what falls out is added to
// the tail sums in the pixel's record with two 64-bit fixed-point atomics (a compute pass cannot
// blend; the record holds slots and tail together, so a fragment touches one place). Thin lines keep
// a rasterizer's 2x2 / 4x4 fragment groups nearly empty, and on a CPU device one thread sets up
// every primitive: stepping them here spreads that over every core.
// CPU reference: hair_render::kbuffer_raster::raster_segments (the same rule, in f64).
//
// Descriptors (set 0, push descriptors):
//   binding 0: Frame UBO (frame_common.glsl: view_proj)
//   binding 1: KSlots (kbuffer.glsl, with KB_TAIL_IN_RECORD): the records, and the bounds of
//              the pixels written (reduced per workgroup in shared memory, 4 atomics a group)
//   binding 2: sampler2D head_depth (the main pass's depth; a fragment behind it is hidden)
//   binding 3: buffer RenderVertices (hair_render::hair_vertex, 32 bytes: position first)
//   binding 4: buffer ShadedVertices { vec4 c[]; } (hair_shade.comp)
//   binding 5: buffer LineIndices { uint i[]; } (two per segment)
// Push constants (12 bytes): uint width, height, segment_count. Specialization constants: 0 K;
// 1 SPLIT (render.raster = "compute-aa"): each step's fragment is shared between the two pixels
// whose centres the line passes between, weighted by its distance to each (Wu's antialiased
// lines: coverage moves smoothly across pixels as the line does, instead of jumping).
#extension GL_GOOGLE_include_directive : require
#define KB_BINDING_BASE 1
#define KB_TAIL_IN_RECORD
#include "kbuffer.glsl"
#include "frame_common.glsl"
#include "common/dispatch.glsl"

layout(local_size_x = 64) in;

layout(constant_id = 1) const bool SPLIT = false;

layout(push_constant) uniform HairRasterPush {
    uint width;
    uint height;
    uint segment_count;
} pc;

layout(binding = 2) uniform sampler2D head_depth;

#include "common/render_vertex.glsl"

layout(std430, binding = 3) readonly buffer RenderVertices {
    RenderVertex v[];
} vertices;

layout(std430, binding = 4) readonly buffer ShadedVertices {
    vec4 c[];
} shaded;

layout(std430, binding = 5) readonly buffer LineIndices {
    uint i[];
} indices;

shared uvec4 group_bounds;

// Offers a fragment; true when it reached the k-buffer (in front of the head).
bool fragment(ivec2 p, float z, vec4 colour) {
    if (z < 0.0 || z > 1.0 || z > texelFetch(head_depth, p, 0).r) {
        return false;
    }
    uint pixel = uint(p.y) * pc.width + uint(p.x);
    uint64_t key = kb_pack(colour, z);
    uint base = pixel * KB_RECORD;
    key = kb_insert(base, key);
    if (key == KB_EMPTY) {
        return true;
    }
    uvec4 q = uvec4(kb_tail_term(key) * KB_TAIL_FIXED_ONE + 0.5);
    // The words hold the sums complemented (cleared to all ones): subtracting adds.
    atomicAdd(kb.slots[base + K], 0UL - (uint64_t(q.r) | (uint64_t(q.g) << 32)));
    atomicAdd(kb.slots[base + K + 1u], 0UL - (uint64_t(q.b) | (uint64_t(q.a) << 32)));
    return true;
}

// Steps segment `seg`, widening [written_lo, written_hi] to every pixel it wrote.
void segment(uint seg, inout uvec2 written_lo, inout uvec2 written_hi) {
    uint i0 = indices.i[2u * seg];
    uint i1 = indices.i[2u * seg + 1u];
    vec4 h0 = frame.u.view_proj * vec4(vertices.v[i0].position, 1.0);
    vec4 h1 = frame.u.view_proj * vec4(vertices.v[i1].position, 1.0);
    // Hair in front of the eye only (a segment crossing the eye plane is dropped whole).
    if (h0.w <= 1e-6 || h1.w <= 1e-6) {
        return;
    }
    vec2 size = vec2(pc.width, pc.height);
    vec3 a = vec3((h0.xy / h0.w * 0.5 + 0.5) * size, h0.z / h0.w);
    vec3 b = vec3((h1.xy / h1.w * 0.5 + 0.5) * size, h1.z / h1.w);
    vec4 ca = shaded.c[i0];
    vec4 cb = shaded.c[i1];
    vec2 d = b.xy - a.xy;
    bool x_major = abs(d.x) >= abs(d.y);
    float am = x_major ? a.x : a.y;
    float bm = x_major ? b.x : b.y;
    float an = x_major ? a.y : a.x;
    float bn = x_major ? b.y : b.x;
    float extent = x_major ? size.x : size.y;
    float minor_extent = x_major ? size.y : size.x;
    if (am == bm) {
        return;
    }
    // Pixel centres c = i + 0.5 with min <= c < max: a shared end is drawn by one segment only.
    float lo = min(am, bm);
    float hi = max(am, bm);
    int first = max(int(ceil(lo - 0.5)), 0);
    int last = min(int(ceil(hi - 0.5)), int(extent));
    float inv = 1.0 / (bm - am);
    for (int i = first; i < last; i++) {
        float t = (float(i) + 0.5 - am) * inv;
        float m = mix(an, bn, t);
        float z = mix(a.z, b.z, t);
        vec4 colour = mix(ca, cb, t);
        // The rows (columns) the step's fragment goes to: the one the line crosses, weight 1;
        // with SPLIT the two whose centres j + 0.5 lie on either side of m, weights 1 - f and f.
        uint rows = 1u;
        float below = floor(m);
        float f = 0.0;
        if (SPLIT) {
            rows = 2u;
            below = floor(m - 0.5);
            f = m - 0.5 - below;
        }
        for (uint s = 0u; s < rows; s++) {
            float j = below + float(s);
            float weight = s == 0u ? 1.0 - f : f;
            if (weight <= 0.0 || j < 0.0 || j >= minor_extent) {
                continue;
            }
            ivec2 p = x_major ? ivec2(i, int(j)) : ivec2(int(j), i);
            if (fragment(p, z, colour * weight)) {
                written_lo = min(written_lo, uvec2(p));
                written_hi = max(written_hi, uvec2(p));
            }
        }
    }
}

void main() {
    if (gl_LocalInvocationIndex == 0u) {
        group_bounds = uvec4(0xffffffffu, 0xffffffffu, 0u, 0u);
    }
    barrier();
    uvec2 lo = uvec2(0xffffffffu);
    uvec2 hi = uvec2(0u);
    uint seg = linear_invocation_index();
    if (seg < pc.segment_count) {
        segment(seg, lo, hi);
    }
    if (lo.x <= hi.x) {
        atomicMin(group_bounds.x, lo.x);
        atomicMin(group_bounds.y, lo.y);
        atomicMax(group_bounds.z, hi.x);
        atomicMax(group_bounds.w, hi.y);
    }
    barrier();
    if (gl_LocalInvocationIndex == 0u && group_bounds.x <= group_bounds.z) {
        atomicMin(kb.bounds.x, group_bounds.x);
        atomicMin(kb.bounds.y, group_bounds.y);
        atomicMin(kb.bounds.z, ~group_bounds.z);
        atomicMin(kb.bounds.w, ~group_bounds.w);
    }
}
