#version 450
// Foundation round-trip test: values[i] = values[i] * scale + offset for i < count.
// Bindings: 0 = values (std430 float array, read-write).
// Push constants: ScalePush (see vk_core::demo::ScalePush).
layout(local_size_x = 64) in;

struct Sample {
    float value;
    uint index;
};

layout(std430, binding = 0) buffer Values { Sample samples[]; } values;

layout(push_constant) uniform ScalePush {
    float scale;
    float offset;
    uint count;
} pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count) {
        return;
    }
    values.samples[i].value = values.samples[i].value * pc.scale + pc.offset;
    values.samples[i].index = i;
}
