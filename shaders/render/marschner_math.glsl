// marschner_math.glsl: inverse trigonometry for the Marschner shaders. Include file; no bindings.
//
// GLSL's asin and acos carry no precision guarantee of their own (Vulkan: "inherited from
// atan(x / sqrt(1 - x^2))"), and lavapipe's are off by up to 3.9e-4 rad (asin) and 1.6e-4 rad
// (acos), against 3.4e-6 rad for its two-argument atan (measured over [-1, 1]). The tables are
// read at sub-texel precision and the narrow longitudinal Gaussians turn an angle error d into a
// relative error |theta_H - alpha| d / beta^2, so every angle goes through atan. (1 - x)(1 + x)
// avoids the cancellation of 1 - x^2 near |x| = 1. Inputs are clamped to [-1, 1].
#ifndef MARSCHNER_MATH_GLSL
#define MARSCHNER_MATH_GLSL

float marschner_asin(float x) {
    float s = clamp(x, -1.0, 1.0);
    return atan(s, sqrt((1.0 - s) * (1.0 + s)));
}

float marschner_acos(float x) {
    float c = clamp(x, -1.0, 1.0);
    return atan(sqrt((1.0 - c) * (1.0 + c)), c);
}

#endif // MARSCHNER_MATH_GLSL
