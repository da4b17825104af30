#version 450
// K-buffer path, compute rasterizer's resolve: two triangles (vertices 0..5, no buffers) over
// the rectangle of pixels the rasterizer wrote (kbuffer.glsl's bounds), so the resolve's
// fragment shader runs over the hair's screen rectangle instead of the whole target (a hair
// covers a tenth of a 1280x720 frame). An empty rectangle gives degenerate triangles.
// Bindings: 1 the slots (their bounds). Push constants (8 bytes): target width, height.
#extension GL_GOOGLE_include_directive : require
#define KB_BINDING_BASE 1
#define KB_READONLY
#include "kbuffer.glsl"

layout(push_constant) uniform KBufferRectPush {
    uint width;
    uint height;
} pc;

void main() {
    uvec4 b = uvec4(kb.bounds.xy, ~kb.bounds.zw);
    // Corners (0,0) (1,0) (0,1) and (0,1) (1,0) (1,1).
    const vec2 corners[6] = vec2[6](vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(0.0, 1.0), vec2(0.0, 1.0),
                                    vec2(1.0, 0.0), vec2(1.0, 1.0));
    if (b.x > b.z || b.y > b.w) {
        gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    vec2 pixel = mix(vec2(b.xy), vec2(b.zw + 1u), corners[gl_VertexIndex]);
    gl_Position = vec4(pixel / vec2(pc.width, pc.height) * 2.0 - 1.0, 0.0, 1.0);
}
