#version 450
// The vertex-shaded colours blended unsorted ("over" in draw order), as the forward pass blends:
// the resolve path's fragments without the sorting, to measure what the sorting changes.
layout(location = 0) in vec4 v_colour;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = v_colour;
}
