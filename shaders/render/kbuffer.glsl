// kbuffer.glsl: the k-buffer path's per-pixel storage (hybrid transparency, Maule et al. 2013):
// the K nearest hair fragments of each pixel as 64-bit keys, kept sorted by 64-bit atomicMin
// (no list, no global counter, no interlock), and the tail (every fragment behind them)
// accumulated order-independently as the sums of kb_tail_term (blended into a colour target by
// the hardware lines, or summed by atomics into the pixel's record by the compute rasterizer)
// and composited as one layer by kb_tail_layer.
// Rust mirror: hair_render::kbuffer (pack_fragment / unpack_fragment, KB_EMPTY, the layout
// constants, tail_term / tail_layer, the bindings), checked by the path's device tests.
//
// A key sorts by depth first: bits 63..40 window depth as 24-bit unorm (clamped below the
// empty key's), then the colour, unpremultiplied, each of r g b as sqrt(c) in 10 bits (so dark
// colours keep their precision in sRGB) and alpha linear in 10 bits.
//   binding KB_BINDING_BASE + 0: buffer KSlots {
//     uvec4 bounds;     the pixels the compute rasterizer wrote: min x, min y, ~max x, ~max y
//                       (maxima stored complemented so every field is an atomicMin)
//     uint64_t slots[]; one record of KB_RECORD words per pixel, row-major: the K keys nearest
//                       first (KB_EMPTY where a pixel has fewer than K fragments), then with
//                       KB_TAIL_IN_RECORD the tail's sums in 16.16 fixed point, complemented,
//                       ~(r | g << 32) and ~(b | od << 32) (od <= 16.6 a fragment: a field
//                       overflows only past ~3,900 opaque tail fragments in one pixel)
//   }
// All ones is the cleared state of every field (one fill). A pixel's record is one or two
// cache lines, so a fragment touches one place for its slots and its tail.
// Specialization constant 0 is K, declared here for every user.
#ifndef KBUFFER_GLSL
#define KBUFFER_GLSL

#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

#ifndef KB_BINDING_BASE
#define KB_BINDING_BASE 1
#endif

const uint64_t KB_EMPTY = 0xffffffffffffffffUL;
const float KB_DEPTH_MAX = 16777214.0;  // 2^24 - 2: a key is never KB_EMPTY

layout(constant_id = 0) const uint K = 4u;

#ifdef KB_TAIL_IN_RECORD
const uint KB_TAIL_WORDS = 2u;
#else
const uint KB_TAIL_WORDS = 0u;
#endif
// Words per pixel record.
const uint KB_RECORD = K + KB_TAIL_WORDS;

// A reader defines KB_READONLY (a vertex shader may not declare a writable buffer without
// vertexPipelineStoresAndAtomics).
#ifdef KB_READONLY
#define KB_QUALIFIER readonly
#else
#define KB_QUALIFIER
#endif

layout(std430, binding = KB_BINDING_BASE + 0) KB_QUALIFIER buffer KSlots {
    uvec4 bounds;
    uint64_t slots[];
} kb;

// One in the record's 16.16 fixed-point tail sums.
const float KB_TAIL_FIXED_ONE = 65536.0;

uint kb_unorm10(float x) {
    return uint(clamp(x, 0.0, 1.0) * 1023.0 + 0.5);
}

// The key of a premultiplied colour at window depth `depth`.
uint64_t kb_pack(vec4 premultiplied, float depth) {
    float a = clamp(premultiplied.a, 0.0, 1.0);
    vec3 c = a > 0.0 ? sqrt(clamp(premultiplied.rgb / a, 0.0, 1.0)) : vec3(0.0);
    uint d = uint(clamp(depth, 0.0, 1.0) * KB_DEPTH_MAX + 0.5);
    return (uint64_t(d) << 40) | (uint64_t(kb_unorm10(c.r)) << 30) | (uint64_t(kb_unorm10(c.g)) << 20)
        | (uint64_t(kb_unorm10(c.b)) << 10) | uint64_t(kb_unorm10(a));
}

// The 10-bit field of `key` at `shift`, as 0..1.
float kb_field(uint64_t key, uint shift) {
    return float(uint((key >> shift) & 1023UL)) / 1023.0;
}

// The unpremultiplied colour of a key (its sqrt-coded fields squared).
vec3 kb_rgb(uint64_t key) {
    vec3 s = vec3(kb_field(key, 30u), kb_field(key, 20u), kb_field(key, 10u));
    return s * s;
}

// The premultiplied colour of a key.
vec4 kb_colour(uint64_t key) {
    float a = kb_field(key, 0u);
    return vec4(kb_rgb(key) * a, a);
}

// A tail fragment's share of its pixel's tail sums: its optical depth od = -log2(1 - a) (alpha
// capped so it stays finite) in w, and its unpremultiplied colour weighted by od in rgb. Summed
// in any order, they give the tail's transmittance exactly (2^-sum od = prod(1 - a)) and its
// colour as an od-weighted mean; four sums, so the compute rasterizer's atomics fit two 64-bit
// words.
const float KB_TAIL_MAX_ALPHA = 0.99999;
vec4 kb_tail_term(uint64_t key) {
    float od = -log2(1.0 - min(kb_field(key, 0u), KB_TAIL_MAX_ALPHA));
    return vec4(kb_rgb(key) * od, od);
}

#ifndef KB_READONLY
// Offers `key` to the K slots of the record at `base`, a 64-bit atomicMin per slot carrying the
// larger key on: KB_EMPTY when it (or a key it pushed on) took a free slot, else the key that
// fell off the end for the tail. Slots only ever decrease, so a key behind a (possibly stale)
// read of the K-th is behind the final K: most fragments of a deep pixel go straight to the
// tail without an atomic.
uint64_t kb_insert(uint base, uint64_t key) {
    if (key < kb.slots[base + K - 1u]) {
        for (uint j = 0u; j < K; j++) {
            uint64_t old = atomicMin(kb.slots[base + j], key);
            if (old == KB_EMPTY) {
                return KB_EMPTY;
            }
            key = max(old, key);
        }
    }
    return key;
}
#endif

// The tail as one premultiplied layer from its sums: coverage 1 - 2^-sum od, colour the od-weighted
// mean.
vec4 kb_tail_layer(vec4 sums) {
    float a = 1.0 - exp2(-sums.w);
    return sums.w > 0.0 ? vec4(sums.rgb * (a / sums.w), a) : vec4(0.0);
}

#endif // KBUFFER_GLSL
