//! The character's surface shading on a real Vulkan device (lavapipe in CI) with validation:
//! `surface_shading.glsl` with the uploaded skin table against its f64 mirror (Penner's exact
//! pre-integral where the shader reads the table), for each model; and a texture's mip chain
//! uploaded whole.

use glam::DVec3;
use hair_render::surface::probe::SurfaceProbe;
use hair_render::surface::shading::{radiance, SurfaceInputs};
use hair_render::surface::texture::{SurfaceImage, SurfaceTexture, TextureEncoding};
use hair_render::surface::SurfaceModel;
use nalu_tests::gpu;

/// A deterministic spread of inputs: normals, light and eye directions over the sphere (so
/// back-lit, grazing and mirror configurations all occur), curvatures from flat to past the
/// table's last row, shadows and colours over their ranges.
fn inputs(count: usize) -> Vec<(SurfaceInputs, [f64; 3], [f64; 3])> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let unit = |next: &mut dyn FnMut() -> f64| {
        let z = 2.0 * next() - 1.0;
        let a = std::f64::consts::TAU * next();
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * a.cos(), r * a.sin(), z)
    };
    (0..count)
        .map(|i| {
            let n = unit(&mut next);
            // Every third point mirrors the eye about the normal: the specular peak.
            let l = unit(&mut next);
            let v = if i % 3 == 0 {
                (2.0 * n.dot(l) * n - l).normalize()
            } else {
                unit(&mut next)
            };
            let s = SurfaceInputs {
                n,
                l,
                v,
                albedo: [next(), next(), next()],
                specular: 2.0 * next(),
                curvature_per_m: 300.0 * next(),
                light_transmittance: next(),
                environment_visibility: next(),
            };
            (
                s,
                [3.0 * next(), 3.0 * next(), 3.0 * next()],
                [0.5 * next(), 0.5 * next(), 0.5 * next()],
            )
        })
        .collect()
}

#[test]
fn surface_shading_matches_its_f64_mirror() {
    let gpu = gpu();
    let probe = SurfaceProbe::new(&gpu).unwrap();
    let points = inputs(3000);
    for model in [SurfaceModel::Lambert, SurfaceModel::Skin, SurfaceModel::Eye] {
        let got = probe.evaluate(&gpu, model, &points).unwrap();
        let (mut worst, mut sum, mut n) = (0.0f64, 0.0f64, 0usize);
        for ((s, e, env), g) in points.iter().zip(&got) {
            let want = radiance(model, s, *e, *env);
            for c in 0..3 {
                // The table's bilinear error in the diffuse factor (at most 0.012 across the
                // kink of max(N.L, 0) of nearly flat skin, 64 columns) and f32 arithmetic.
                let diffuse_scale = s.albedo[c] / std::f64::consts::PI * e[c] * s.light_transmittance;
                let table = if model == SurfaceModel::Skin { 0.012 } else { 1e-5 };
                let tolerance = 2e-3 * want[c].abs() + table * diffuse_scale + 1e-5;
                let err = (f64::from(g[c]) - want[c]).abs();
                assert!(
                    err <= tolerance,
                    "{model:?}: GPU {g:?} vs f64 {want:?} at {s:?} (E {e:?}, env {env:?})"
                );
                worst = worst.max(err / (diffuse_scale + 1e-3));
                sum += err;
                n += 1;
            }
        }
        println!(
            "{model:?}: mean |GPU - f64| {:.2e}, worst / diffuse scale {worst:.2e}",
            sum / n as f64
        );
    }
    let messages = gpu.finish();
    assert!(messages.is_empty(), "{}", nalu_tests::describe(&messages));
}

#[test]
fn a_texture_uploads_with_its_whole_mip_chain() {
    let gpu = gpu();
    let rgba8: Vec<u8> = (0..37 * 20)
        .flat_map(|i| [(i % 256) as u8, 10, 200, 255])
        .collect();
    let image = SurfaceImage {
        name: "odd-sized test colour map".into(),
        width: 37,
        height: 20,
        rgba8,
        encoding: TextureEncoding::Srgb,
    };
    let texture = SurfaceTexture::upload(&gpu, &image).unwrap();
    assert_eq!(texture.image().mip_count(), 6);
    drop(texture);
    let messages = gpu.finish();
    assert!(messages.is_empty(), "{}", nalu_tests::describe(&messages));
}

/// The hair's occlusion of the environment (`surface_occlusion.glsl`) through a built density
/// volume against its f64 mirror reading the volume's CPU model: points through and around a
/// draped groom, normals all ways.
#[test]
fn the_hair_visibility_walk_matches_its_f64_mirror() {
    use glam::Vec3;
    use hair_render::shadow::bench::OsmErrorScene;
    use hair_render::shadow::gpu::{GpuGroom, OpacityMaps, OsmBuildPass};
    use hair_render::shadow::osm_cpu::map_coords;
    use hair_render::shadow::{DensityVolume, Light, OsmMethod, OsmUniforms};
    use hair_render::surface::occlusion::hair_visibility;
    use hair_render::surface::probe::HairVisibilityProbe;
    use vk_core::access::AccessType;
    use vk_core::graph::FrameGraph;

    let gpu = gpu();
    let toward = Vec3::new(0.3, 1.0, 0.5).normalize();
    let scene = OsmErrorScene::draped(150, 16, Light::Directional { toward_light: toward }).unwrap();
    let (map_size, slabs) = (96, 48);
    let mut maps = OpacityMaps::with_volume_capacity(&gpu, map_size, slabs).unwrap();
    let groom = GpuGroom::upload(&gpu, &scene.strands()).unwrap();
    let pass = OsmBuildPass::new(&gpu).unwrap();
    let params = scene
        .params_biased(slabs, map_size, 0.0, 0.5, OsmMethod::Volume)
        .unwrap();
    let cpu = DensityVolume::build(&scene.strands(), &params).unwrap();
    maps.write_uniforms(&OsmUniforms::from_params(&params).unwrap())
        .unwrap();
    let probed = AccessType::ComputeShaderReadSampledImage;
    let mut graph = FrameGraph::new();
    gpu.submit_and_wait(|cmd| {
        graph.begin_frame();
        pass.record_in_graph(&gpu, cmd, &mut graph, &maps, &groom.draw(), None, probed);
        Ok(())
    })
    .unwrap();
    // Every 7th hair vertex, and points 2 cm outside and inside the groom's sphere, with normals
    // away from its centre and across.
    let centre = scene.sphere.center;
    let mut points = Vec::new();
    for (i, &p) in scene.groom.positions.iter().enumerate().step_by(7) {
        let out = (p - centre).normalize_or(Vec3::Y);
        let across = out.cross(Vec3::Z).normalize_or(Vec3::X);
        let n = [out, -out, across][i % 3];
        points.push((p, n));
        points.push((p + out * 0.02, out));
    }
    let got = HairVisibilityProbe::new(&gpu)
        .run(&maps, &points, toward)
        .unwrap();
    let opacity = |q: DVec3| {
        map_coords(&params, q.as_vec3()).map_or(0.0, |c| f64::from(cpu.lookup_opacity(&params, &c)))
    };
    let kappa = f64::from(params.kappa_per_m);
    let (mut worst, mut sum, mut shaded) = (0.0f64, 0.0f64, 0usize);
    for ((p, n), g) in points.iter().zip(&got) {
        let want = hair_visibility(opacity, kappa, p.as_dvec3(), n.as_dvec3(), toward.as_dvec3());
        let err = (f64::from(*g) - want).abs();
        worst = worst.max(err);
        sum += err;
        shaded += usize::from(want < 0.9);
    }
    let mean = sum / points.len() as f64;
    println!(
        "hair visibility at {} points ({shaded} below 0.9): mean |GPU - f64| {mean:.2e}, worst {worst:.2e}",
        points.len()
    );
    // The walk sees the groom: most of the points among the hair are shaded.
    assert!(shaded * 4 > points.len(), "{shaded} of {}", points.len());
    // The device's bilinear weights carry 8 bits of fraction (shadow_volume_gpu.rs: tau within
    // 0.02), but the walk differences look-ups 8 mm apart, where those errors mostly cancel: on
    // lavapipe the walk agrees to 1e-5.
    assert!(worst < 1e-3 && mean < 1e-4, "mean {mean} worst {worst}");
    drop((maps, groom, pass));
    let messages = gpu.finish();
    assert!(messages.is_empty(), "{}", nalu_tests::describe(&messages));
}
