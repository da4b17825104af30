#version 450
// Resolve path, resolve: each pixel's fragment list composited front to back, the K nearest
// fragments exactly in depth order and the rest (the tail, behind them) with an
// order-independent approximation: coverage 1 - prod(1 - a_j) with the tail's average colour
// (sum c_j / sum a_j). Blended premultiplied "over" the colour target (the head and background).
// CPU reference: hair_render::fragment_list::resolve_k_nearest (and resolve_exact, every fragment
// sorted). Bindings: 1-3 the fragment lists (fragment_list.glsl); nothing else.
// Specialization constant 0 K: fragments kept sorted (1..=32, hair_render::resolve::MAX_RESOLVE_K:
// the insertion is K compare-and-selects per fragment, unrolled).
#extension GL_GOOGLE_include_directive : require
#define FL_BINDING_BASE 1
#include "fragment_list.glsl"
#include "common/composite.glsl"

layout(constant_id = 0) const uint K = 8u;

layout(push_constant) uniform HairResolvePush {
    uint capacity;
} pc;

layout(location = 0) out vec4 out_color;

void main() {
    uint i = imageLoad(fragment_heads, ivec2(gl_FragCoord.xy)).r;
    if (i == LIST_END) {
        discard;
    }
    // The K nearest so far, nearest first; empty slots are transparent sentinels behind any
    // fragment (depth 2). Every index below is a loop counter over the constant K, so the loops
    // unroll and the arrays live in registers (a dynamically indexed array is spilled, and on
    // lavapipe gathered lane by lane).
    vec4 near_c[K];
    float near_d[K];
    for (uint j = 0u; j < K; j++) {
        near_c[j] = vec4(0.0);
        near_d[j] = 2.0;
    }
    vec4 tail_sum = vec4(0.0);
    float tail_keep = 1.0;
    // A list is at most the pool long; the bound guards against a corrupt link.
    for (uint steps = 0u; i != LIST_END && i < pc.capacity && steps < pc.capacity; steps++) {
        FragmentNode node = fragment_nodes.nodes[i];
        i = node.next;
        // Insertion by carrying: the new fragment swaps into place after every nearer-or-equal
        // one, and what falls off the end (the farthest of K + 1, or a sentinel) joins the tail.
        vec4 cc = fragment_colour(node);
        float cd = node.depth;
        // Behind the K nearest so far (most fragments of a deep list): straight to the tail.
        if (cd >= near_d[K - 1u]) {
            tail_sum += cc;
            tail_keep *= 1.0 - cc.a;
            continue;
        }
        for (uint j = 0u; j < K; j++) {
            bool nearer = cd < near_d[j];
            vec4 kc = near_c[j];
            float kd = near_d[j];
            near_c[j] = nearer ? cc : kc;
            near_d[j] = nearer ? cd : kd;
            cc = nearer ? kc : cc;
            cd = nearer ? kd : cd;
        }
        tail_sum += cc;
        tail_keep *= 1.0 - cc.a;
    }
    FrontToBack acc = ftb_begin();
    for (uint j = 0u; j < K; j++) {
        ftb_add(acc, near_c[j]);
    }
    float tail_a = 1.0 - tail_keep;
    vec3 tail_rgb = tail_sum.a > 0.0 ? tail_sum.rgb * (tail_a / tail_sum.a) : vec3(0.0);
    ftb_add_keep(acc, tail_rgb, tail_keep);
    out_color = ftb_result(acc);
}
