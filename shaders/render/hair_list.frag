#version 450
// Resolve path, fragment-list build: every hair fragment in front of the head (early depth test
// against the head's depth, no depth write) appended to its pixel's list (fragment_list.glsl).
// Nothing is shaded here and nothing is blended: the colour attachment is not written (write
// mask 0). Bindings: 0 Frame UBO (vertex stage), 1-3 the fragment lists.
// Push constants (4 bytes): uint capacity, the pool's size in nodes.
#extension GL_GOOGLE_include_directive : require
#define FL_BINDING_BASE 1
#include "fragment_list.glsl"

layout(early_fragment_tests) in;

layout(push_constant) uniform HairListPush {
    uint capacity;
} pc;

layout(location = 0) in vec4 v_colour;

void main() {
    uint i = atomicAdd(fragment_count.count, 1u);
    if (i >= pc.capacity) {
        return;
    }
    uint next = imageAtomicExchange(fragment_heads, ivec2(gl_FragCoord.xy), i);
    FragmentNode n;
    n.colour = uvec2(packHalf2x16(v_colour.rg), packHalf2x16(v_colour.ba));
    n.depth = gl_FragCoord.z;
    n.next = next;
    fragment_nodes.nodes[i] = n;
}
