// surface_occlusion.glsl: the share of a uniform environment the hair lets reach a surface point,
// read off the shadow structure (include osm_lookup.glsl first). Mirrored in f64 by
// hair_render::surface::occlusion::hair_visibility (held to it by surface_occlusion_probe.comp).
#ifndef SURFACE_OCCLUSION_GLSL
#define SURFACE_OCCLUSION_GLSL

// The hair's density (optical depth per metre) at p: the change of its opacity along the light
// ray (unit toward_light) across +-4 mm.
float surface_hair_density(vec3 p, vec3 toward_light) {
    const float half_step_m = 0.004;
    float deeper = osm_hair_opacity(p - toward_light * half_step_m);
    float nearer = osm_hair_opacity(p + toward_light * half_step_m);
    return osm_lookup.u.kappa_per_m * max(deeper - nearer, 0.0) / (2.0 * half_step_m);
}

// The hair's transmittance of a uniform environment at p (unit normal n): the mean over five
// directions of the cosine-weighted hemisphere (the normal and four at 55 degrees, equal weights)
// of exp(-optical depth), each a walk of 6 cm in two steps through surface_hair_density.
float surface_hair_visibility(vec3 p, vec3 n, vec3 toward_light) {
    vec3 t = normalize(abs(n.y) < 0.9 ? cross(n, vec3(0.0, 1.0, 0.0)) : cross(n, vec3(1.0, 0.0, 0.0)));
    vec3 b = cross(n, t);
    const float sin_a = 0.819;
    const float cos_a = 0.574;
    vec3 dirs[5] = vec3[5](n, n * cos_a + t * sin_a, n * cos_a - t * sin_a, n * cos_a + b * sin_a,
                           n * cos_a - b * sin_a);
    const float at_m[2] = float[2](0.012, 0.042);
    const float step_m[2] = float[2](0.024, 0.036);
    float visible = 0.0;
    for (int d = 0; d < 5; d++) {
        float depth = 0.0;
        for (int k = 0; k < 2; k++) {
            depth += surface_hair_density(p + dirs[d] * at_m[k], toward_light) * step_m[k];
        }
        visible += exp(-depth);
    }
    return visible / 5.0;
}

#endif
