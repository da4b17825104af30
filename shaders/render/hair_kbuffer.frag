#version 450
// K-buffer path, build (kbuffer.glsl): every hair fragment in front of the head (early depth test
// against the head's depth, no depth write) offered to its pixel's K nearest by an atomicMin
// cascade; what falls out (the fragment itself when it is behind the K, or the one it displaced)
// goes to the tail target, blended additively: location 0, the sums of kb_tail_term.
// Bindings: 0 Frame UBO (vertex stage), 1 the slots. Push constants (4 bytes): the target's
// width in pixels. Specialization constant 0 K: slots per pixel (1..=hair_render::kbuffer::MAX_K).
#extension GL_GOOGLE_include_directive : require
#define KB_BINDING_BASE 1
#include "kbuffer.glsl"

layout(early_fragment_tests) in;

layout(push_constant) uniform HairKBufferPush {
    uint width;
} pc;

layout(location = 0) in vec4 v_colour;

layout(location = 0) out vec4 out_tail_sum;

void main() {
    uint64_t key = kb_pack(v_colour, gl_FragCoord.z);
    uint base = (uint(gl_FragCoord.y) * pc.width + uint(gl_FragCoord.x)) * KB_RECORD;
    key = kb_insert(base, key);
    out_tail_sum = key == KB_EMPTY ? vec4(0.0) : kb_tail_term(key);
}
