// kbuffer_tail.glsl: the compute rasterizer's tail buffer (render.raster = "compute"), written by
// hair_raster.comp and read by the k-buffer resolve (its rectangle and its pixels).
// Rust mirror: hair_render::kbuffer (TAIL_BUFFER_HEADER_BYTES, TAIL_BUFFER_PIXEL_BYTES,
// KBuffer::record_clear), checked by the path's device test.
//
//   binding KB_TAIL_BINDING: buffer KTail {
//     uvec4 bounds;  the pixels the rasterizer wrote, inclusive: min x, min y, max x, max y
//                    (cleared to max = 0 and min = 0xffffffff: empty)
//     uint64_t t[];  2 per pixel, row-major: the sums of kb_tail_term (kbuffer.glsl) in 16.16
//                    fixed point, r | g << 32 and b | od << 32 (od <= 16.6 a fragment, so a
//                    field overflows only past ~3,900 opaque tail fragments in one pixel)
//   }
// Define KB_TAIL_READONLY before the include for a reader.
#ifndef KBUFFER_TAIL_GLSL
#define KBUFFER_TAIL_GLSL

#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require

#ifndef KB_TAIL_BINDING
#define KB_TAIL_BINDING 2
#endif

#ifdef KB_TAIL_READONLY
#define KB_TAIL_QUALIFIER readonly
#else
#define KB_TAIL_QUALIFIER
#endif

layout(std430, binding = KB_TAIL_BINDING) KB_TAIL_QUALIFIER buffer KTail {
    uvec4 bounds;
    uint64_t t[];
} tail;

// One in the 16.16 fixed-point sums.
const float KB_TAIL_FIXED_ONE = 65536.0;

#endif // KBUFFER_TAIL_GLSL
