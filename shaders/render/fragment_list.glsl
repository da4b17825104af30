// fragment_list.glsl: the per-pixel fragment lists of the resolve path (a per-pixel linked list,
// as TressFX's PPLL): every hair fragment is one node of a shared pool, linked from its pixel's
// head pointer. Rust mirror: hair_render::fragment_list (FragmentNode, 16 bytes, checked by a
// reflection test; LIST_END; the binding numbers).
//   binding FL_BINDING_BASE + 0: buffer FragmentCount { uint count; } (atomic; may exceed the
//     pool's capacity: the fragments past it are dropped, and the count says how many)
//   binding FL_BINDING_BASE + 1: buffer FragmentNodes { FragmentNode nodes[]; }
//   binding FL_BINDING_BASE + 2: r32ui image2D heads (LIST_END where the pixel has none)
#ifndef FRAGMENT_LIST_GLSL
#define FRAGMENT_LIST_GLSL

#ifndef FL_BINDING_BASE
#define FL_BINDING_BASE 1
#endif

const uint LIST_END = 0xffffffffu;

struct FragmentNode {
    uvec2 colour;  // premultiplied rgba as 4 halves (packHalf2x16 of rg, of ba)
    float depth;   // window depth, 0 near .. 1 far
    uint next;     // the pixel's next node, LIST_END at the last
};

layout(std430, binding = FL_BINDING_BASE + 0) buffer FragmentCount {
    uint count;
} fragment_count;

layout(std430, binding = FL_BINDING_BASE + 1) buffer FragmentNodes {
    FragmentNode nodes[];
} fragment_nodes;

layout(binding = FL_BINDING_BASE + 2, r32ui) uniform coherent uimage2D fragment_heads;

vec4 fragment_colour(FragmentNode n) {
    return vec4(unpackHalf2x16(n.colour.x), unpackHalf2x16(n.colour.y));
}

#endif // FRAGMENT_LIST_GLSL
