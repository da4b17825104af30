#version 450
// Resolve path, resolve: each pixel's fragment list composited front to back, the K nearest
// fragments exactly in depth order and the rest (the tail, behind them) with an
// order-independent approximation: coverage 1 - prod(1 - a_j) with the tail's average colour
// (sum c_j / sum a_j). Blended premultiplied "over" the colour target (the head and background).
// CPU reference: hair_render::fragment_list::resolve_k_nearest (and resolve_exact, every fragment
// sorted). Bindings: 1-3 the fragment lists (fragment_list.glsl); nothing else.
// Specialization constant 0 K: fragments kept sorted (1..=MAX_K).
#extension GL_GOOGLE_include_directive : require
#define FL_BINDING_BASE 1
#include "fragment_list.glsl"

layout(constant_id = 0) const uint K = 8u;
const uint MAX_K = 32u;

layout(push_constant) uniform HairResolvePush {
    uint capacity;
} pc;

layout(location = 0) out vec4 out_color;

void main() {
    uint i = imageLoad(fragment_heads, ivec2(gl_FragCoord.xy)).r;
    if (i == LIST_END) {
        discard;
    }
    vec4 near_c[MAX_K];
    float near_d[MAX_K];
    uint n = 0u;
    vec4 tail_sum = vec4(0.0);
    float tail_keep = 1.0;
    // A list is at most the pool long; the bound guards against a corrupt link.
    for (uint steps = 0u; i != LIST_END && i < pc.capacity && steps < pc.capacity; steps++) {
        FragmentNode node = fragment_nodes.nodes[i];
        i = node.next;
        vec4 c = fragment_colour(node);
        float d = node.depth;
        if (n == K && d >= near_d[K - 1u]) {
            tail_sum += c;
            tail_keep *= 1.0 - c.a;
            continue;
        }
        if (n == K) {
            // The farthest kept one goes to the tail.
            tail_sum += near_c[K - 1u];
            tail_keep *= 1.0 - near_c[K - 1u].a;
            n -= 1u;
        }
        // Insertion: shift the farther ones back.
        uint j = n;
        while (j > 0u && near_d[j - 1u] > d) {
            near_c[j] = near_c[j - 1u];
            near_d[j] = near_d[j - 1u];
            j -= 1u;
        }
        near_c[j] = c;
        near_d[j] = d;
        n += 1u;
    }
    vec3 rgb = vec3(0.0);
    float t = 1.0;
    for (uint k = 0u; k < n; k++) {
        rgb += t * near_c[k].rgb;
        t *= 1.0 - near_c[k].a;
    }
    float tail_a = 1.0 - tail_keep;
    vec3 tail_rgb = tail_sum.a > 0.0 ? tail_sum.rgb * (tail_a / tail_sum.a) : vec3(0.0);
    rgb += t * tail_rgb;
    t *= tail_keep;
    out_color = vec4(rgb, 1.0 - t);
}
