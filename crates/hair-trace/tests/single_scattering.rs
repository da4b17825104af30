//! The tracer's single-scattering mode against the engine's f64 chain at the groom's own
//! vertices: Marschner S (hair_render's f64 reference, with the angles worked out here from
//! θ and φ rather than the tracer's dot products) times cos θ_i times the key light, through
//! the exact transmittance of `hair_render::shadow::reference_brute_force` (chords through every
//! other segment, tested one by one). The tracer's fibres are opaque, so the chain's
//! transmittance is taken at κ → ∞: the light arrives iff the optical depth is 0. A vertex
//! inside another hair's cylinder (overlapping wisps) is left out: there the chain counts the
//! chord from the vertex out, the tracer lets a ray leave a fibre it starts in.

use glam::DVec3;
use hair_render::marschner::params::MarschnerParams;
use hair_render::marschner::reference::scattering;
use hair_render::shadow::reference::chord_interval;
use hair_render::shadow::test_groom::draped_sphere_groom;
use hair_render::shadow::{reference_brute_force, Light, Strands};
use hair_trace::accel::SkipSegments;
use hair_trace::{TraceLight, TraceScene, Tracer};

#[test]
fn direct_light_matches_the_f64_chain_at_every_vertex() {
    let groom = draped_sphere_groom(120, 16, 4);
    let strands = Strands::new(&groom.positions, groom.vertices_per_hair, groom.radius_m).unwrap();
    let toward = DVec3::new(0.3, 0.8, 0.52).normalize();
    let light = Light::Directional {
        toward_light: toward.as_vec3(),
    };
    let chain = reference_brute_force(&strands, &light, None).unwrap();
    let material = MarschnerParams::default();
    let irradiance = [3.0, 2.5, 2.0];
    let scene = TraceScene {
        hair_points: groom.positions.iter().map(|p| p.as_dvec3()).collect(),
        points_per_hair: groom.vertices_per_hair,
        fibre_radius_m: f64::from(groom.radius_m),
        material,
        skin_triangles: Vec::new(),
        skin_albedo: [0.5; 3],
        skin_shading: Default::default(),
        light: Some(TraceLight { toward, irradiance }),
        environment: [0.0; 3],
        background: [0.0; 3],
    };
    let tracer = Tracer::new(&scene).unwrap();
    let tangents = strands.polyline_tangents();
    let eye = DVec3::new(0.2, 0.1, 0.9);
    let n = groom.vertices_per_hair;
    let (mut lit, mut shadowed, mut inside, mut worst) = (0, 0, 0, 0.0_f64);
    for (v, sample) in chain.iter().enumerate() {
        let p = scene.hair_points[v];
        let in_other_fibre = (0..strands.segment_count()).any(|s| {
            let (a, b) = strands.segment_vertices(s);
            !strands.vertex_touches_segment(v, s)
                && chord_interval(
                    p,
                    toward,
                    f64::INFINITY,
                    scene.hair_points[a],
                    scene.hair_points[b],
                    scene.fibre_radius_m,
                )
                .is_some_and(|(t_in, _)| t_in <= 0.0)
        });
        if in_other_fibre {
            inside += 1;
            continue;
        }
        let t = tangents[v].as_dvec3().normalize();
        let wo = (eye - p).normalize();
        // The chain: θ from the tangent, φ between the projections, then S(θ_i, θ_r, φ).
        let theta_i = t.dot(toward).asin();
        let theta_r = t.dot(wo).asin();
        let (pl, pe) = (toward - t * t.dot(toward), wo - t * t.dot(wo));
        let phi = pl.cross(pe).length().atan2(pl.dot(pe));
        let s = scattering(&material, theta_i, theta_r, phi);
        let visible = sample.optical_depth_m == 0.0 && !sample.occluded;
        let expect: Vec<f64> = (0..3)
            .map(|c| {
                if visible {
                    s[c] * theta_i.cos() * irradiance[c]
                } else {
                    0.0
                }
            })
            .collect();
        let skip = SkipSegments::touching_point((v / n) as u32, (v % n) as u32);
        let got = tracer.direct_fibre(p, t, wo, Some(skip));
        for c in 0..3 {
            let err = (got[c] - expect[c]).abs() / expect[c].abs().max(1e-3);
            worst = worst.max(err);
            assert!(
                err < 1e-9,
                "vertex {v} channel {c}: tracer {} vs chain {} (depth {} m)",
                got[c],
                expect[c],
                sample.optical_depth_m
            );
        }
        if visible {
            lit += 1;
        } else {
            shadowed += 1;
        }
    }
    println!(
        "{lit} lit and {shadowed} shadowed vertices agree (worst relative difference {worst:.2e}); {inside} inside another hair left out"
    );
    assert!(
        lit > 200 && shadowed > 200,
        "the groom must have both lit and shadowed vertices"
    );
    assert!(
        inside * 20 < chain.len(),
        "too many overlapping vertices for the test to mean much: {inside}"
    );
}
