#version 450
// K-buffer path, resolve: each pixel's K nearest fragments (kbuffer.glsl) composited front to
// back, then the tail as one layer (kbuffer.glsl's kb_tail_layer: coverage 1 - prod(1 - a_j),
// the od-weighted mean colour), blended premultiplied "over" the colour target.
// A fixed cost per pixel: no list to walk. CPU reference: hair_render::kbuffer::resolve_model.
// Bindings: 1 the slots, 2 the tail's sums (the build's target, sampled with texelFetch); built
// with KB_TAIL_IN_RECORD (HAIR_KBUFFER_RESOLVE_FRAG_BUFFER_TAIL, the compute rasterizer's
// resolve, drawn over the pixels it wrote by kbuffer_rect.vert): the tail from each pixel's
// record instead, no binding 2.
// Push constants (4 bytes): the target's width. Specialization constant 0 K.
#extension GL_GOOGLE_include_directive : require
#define KB_BINDING_BASE 1
#define KB_READONLY
#include "kbuffer.glsl"
#include "common/composite.glsl"

#ifndef KB_TAIL_IN_RECORD
layout(binding = 2) uniform sampler2D tail_sum;
#endif

layout(push_constant) uniform KBufferResolvePush {
    uint width;
} pc;

layout(location = 0) out vec4 out_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    uint base = (uint(p.y) * pc.width + uint(p.x)) * KB_RECORD;
    // The tail fills only once the K slots are full: an empty first slot is a pixel without hair.
    if (kb.slots[base] == KB_EMPTY) {
        discard;
    }
    FrontToBack acc = ftb_begin();
    for (uint j = 0u; j < K; j++) {
        uint64_t key = kb.slots[base + j];
        if (key != KB_EMPTY) {
            ftb_add(acc, kb_colour(key));
        }
    }
#ifdef KB_TAIL_IN_RECORD
    uint64_t rg = ~kb.slots[base + K];
    uint64_t ba = ~kb.slots[base + K + 1u];
    vec4 sums = vec4(float(uint(rg & 0xffffffffUL)), float(uint(rg >> 32)), float(uint(ba & 0xffffffffUL)),
                     float(uint(ba >> 32))) / KB_TAIL_FIXED_ONE;
#else
    vec4 sums = texelFetch(tail_sum, p, 0);
#endif
    ftb_add(acc, kb_tail_layer(sums));
    out_color = ftb_result(acc);
}
