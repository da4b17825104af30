//! White furnace: in a uniform environment of radiance 1, a scene whose every surface scatters
//! all the light it receives looks exactly 1 everywhere, however many times light bounces. A
//! cloud of lossless fibres (the material's Marschner with σ_a = 0, divided by its directional
//! albedo so that it conserves energy) over white Lambert skin must trace to 1 within 1 %: this
//! checks the sampler's weights, the roulette, the self-intersection rules and the bookkeeping of
//! every bounce. The same cloud with the plain lossless Marschner (which loses up to a third of
//! the light at grazing angles, see hair_render::marschner::reference choice 5) must not.

use glam::{DMat4, DVec3};
use hair_render::marschner::params::MarschnerParams;
use hair_trace::{FibreBsdf, TraceCamera, TraceScene, TraceSettings, Tracer, Transport};
use rand::{Rng, SeedableRng};

fn fibre_cloud() -> TraceScene {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(21);
    let mut points = Vec::new();
    for _ in 0..400 {
        let mut p = DVec3::new(
            rng.gen_range(-0.04..0.04),
            rng.gen_range(-0.04..0.04),
            rng.gen_range(-0.04..0.04),
        );
        let mut d = DVec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        )
        .normalize();
        for _ in 0..10 {
            points.push(p);
            d = (d + DVec3::new(
                rng.gen_range(-0.3..0.3),
                rng.gen_range(-0.3..0.3),
                rng.gen_range(-0.3..0.3),
            ))
            .normalize();
            p += d * 0.008;
        }
    }
    let material = MarschnerParams {
        sigma_a_per_radius: [0.0; 3],
        ..MarschnerParams::default()
    };
    let floor = -0.05;
    TraceScene {
        hair_points: points,
        points_per_hair: 10,
        fibre_radius_m: 6e-4,
        material,
        skin_triangles: vec![
            [
                DVec3::new(-0.2, floor, -0.2),
                DVec3::new(0.2, floor, -0.2),
                DVec3::new(0.2, floor, 0.2),
            ],
            [
                DVec3::new(-0.2, floor, -0.2),
                DVec3::new(0.2, floor, 0.2),
                DVec3::new(-0.2, floor, 0.2),
            ],
        ],
        skin_albedo: [1.0; 3],
        skin_shading: Default::default(),
        light: None,
        environment: [1.0; 3],
        background: [1.0; 3],
    }
}

fn camera() -> TraceCamera {
    let eye = DVec3::new(0.0, 0.05, 0.2);
    let view = DMat4::look_at_rh(eye, DVec3::ZERO, DVec3::Y);
    let mut proj = DMat4::perspective_rh(0.5, 1.0, 0.01, 10.0);
    proj.y_axis.y = -proj.y_axis.y; // Vulkan clip space: y down.
    TraceCamera::new(eye, proj * view, 32, 32)
}

/// Mean radiance over the pixels mostly covered by fibres, and how many there are.
fn fibre_mean(bsdf: FibreBsdf, spp: u32) -> (f64, usize) {
    let scene = fibre_cloud();
    scene.validate().unwrap();
    let tracer = Tracer::with_bsdf(&scene, bsdf);
    let settings = TraceSettings {
        samples_per_pixel: spp,
        transport: Transport::Full,
        seed: 9,
    };
    let image = tracer.render(&camera(), &settings, &|_, _| {}).unwrap();
    let (mut sum, mut n) = (0.0, 0);
    for (rgb, cover) in image.radiance.iter().zip(&image.hair_coverage) {
        if *cover > 0.5 {
            sum += rgb.iter().map(|&c| f64::from(c)).sum::<f64>() / 3.0;
            n += 1;
        }
    }
    (sum / n.max(1) as f64, n)
}

#[test]
fn lossless_fibres_trace_to_the_environment() {
    let material = fibre_cloud().material;
    let (mean, pixels) = fibre_mean(FibreBsdf::normalised(&material), 24);
    println!("energy-conserving fibres: mean radiance {mean:.4} over {pixels} hair pixels (environment 1)");
    assert!(
        pixels > 150,
        "the camera must see the cloud: {pixels} hair pixels"
    );
    assert!((mean - 1.0).abs() < 0.01, "furnace: {mean}");
    let (plain, _) = fibre_mean(FibreBsdf::new(&material), 8);
    println!("plain lossless Marschner: mean radiance {plain:.4} (loses energy, as declared)");
    assert!(
        plain < 0.97,
        "the furnace must tell a fibre that loses energy: {plain}"
    );
}
