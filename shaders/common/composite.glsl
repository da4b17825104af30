// Front-to-back compositing of premultiplied layers, nearest first: each layer adds its colour
// through the transmittance of the layers before it. The resolve path and the k-buffer path
// composite their sorted fragments and their tail with it; its CPU mirrors are the resolve
// models in hair_render::fragment_list and hair_render::kbuffer.
#ifndef NALU_COMPOSITE_GLSL
#define NALU_COMPOSITE_GLSL

// What is composited so far: the premultiplied colour and the transmittance left.
struct FrontToBack {
    vec3 rgb;
    float t;
};

// Nothing yet: no colour, everything behind shows through.
FrontToBack ftb_begin() {
    return FrontToBack(vec3(0.0), 1.0);
}

// Adds a layer of premultiplied colour `rgb` that lets `keep` of what is behind it through.
void ftb_add_keep(inout FrontToBack acc, vec3 rgb, float keep) {
    acc.rgb += acc.t * rgb;
    acc.t *= keep;
}

// Adds a premultiplied layer (colour, coverage).
void ftb_add(inout FrontToBack acc, vec4 premultiplied) {
    ftb_add_keep(acc, premultiplied.rgb, 1.0 - premultiplied.a);
}

// The composite as one premultiplied layer, to blend "over" what is behind the hair.
vec4 ftb_result(FrontToBack acc) {
    return vec4(acc.rgb, 1.0 - acc.t);
}

#endif
