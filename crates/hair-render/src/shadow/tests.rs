//! Stage-level tests of the shadowing: reference against hand-computed cases, the CPU maps
//! against the reference.

use glam::Vec3;

use super::bench::{format_rows, OsmErrorScene};
use super::osm_cpu::{transmittance, Lookup, OccluderMap, OpacityFragments};
use super::test_groom::draped_sphere_groom;
use super::*;

const RADIUS: f32 = 5e-5;

fn from_above() -> Light {
    Light::Directional {
        toward_light: Vec3::Y,
    }
}

fn settings(slices: usize, map_size: usize, kappa: f32) -> OsmSettings {
    OsmSettings {
        slices,
        map_size,
        kappa_per_m: kappa,
        z_bias_m: 0.0,
        z_bias_planes: 0.0,
        strand_radius_m: RADIUS,
        method: Default::default(),
    }
}

/// A straight hair from `a` to `b` with `n` vertices.
fn straight(a: Vec3, b: Vec3, n: usize) -> Vec<Vec3> {
    (0..n).map(|i| a.lerp(b, i as f32 / (n - 1) as f32)).collect()
}

fn osm_tau_at_vertices(
    strands: &Strands<'_>,
    light: &Light,
    s: &OsmSettings,
    occluder: Option<&BoundingSphere>,
    lookup: Lookup,
) -> Vec<f32> {
    let mut sphere = BoundingSphere::of_strands(strands);
    if let Some(o) = occluder {
        // The frame must see the occluder too.
        let pts = [
            o.center + Vec3::splat(o.radius_m),
            o.center - Vec3::splat(o.radius_m),
        ];
        let mut all = strands.positions().to_vec();
        all.extend(pts);
        sphere = BoundingSphere::from_points(&all, strands.radius_m());
    }
    let params = OsmParams::new(light, &sphere, s).unwrap();
    let maps = OpacityFragments::rasterize(strands, &strands.polyline_tangents(), &params).unwrap();
    let occ = occluder.map(|o| OccluderMap::from_sphere(o, &params));
    strands
        .positions()
        .iter()
        .map(|&p| transmittance(&maps, occ.as_ref(), &params, p, lookup))
        .collect()
}

#[test]
fn kappa_zero_gives_full_transmittance_exactly() {
    let groom = draped_sphere_groom(60, 12, 7);
    let strands = Strands::new(&groom.positions, 12, groom.radius_m).unwrap();
    let point = Light::Point {
        position: Vec3::new(0.3, 0.5, 0.2),
    };
    for light in [from_above(), point] {
        let reference = reference_grid(&strands, &light, None).unwrap();
        assert!(reference.iter().any(|s| s.optical_depth_m > 0.0));
        assert!(reference.iter().all(|s| s.transmittance(0.0) == 1.0));
        let tau = osm_tau_at_vertices(
            &strands,
            &light,
            &settings(16, 256, 0.0),
            None,
            Lookup::Interpolated,
        );
        assert!(tau.iter().all(|&t| t == 1.0));
    }
}

#[test]
fn single_hair_is_unshadowed_in_the_reference_and_deposits_its_mass() {
    let hair = straight(Vec3::new(-0.1, 0.0, 0.0), Vec3::new(0.1, 0.0, 0.02), 20);
    let strands = Strands::new(&hair, 20, RADIUS).unwrap();
    let reference = reference_brute_force(&strands, &from_above(), None).unwrap();
    assert!(reference.iter().all(|s| s.optical_depth_m == 0.0));
    let sphere = BoundingSphere::of_strands(&strands);
    let params = OsmParams::new(&from_above(), &sphere, &settings(16, 512, 1.0)).unwrap();
    let maps = OpacityFragments::rasterize(&strands, &strands.polyline_tangents(), &params).unwrap();
    // Mass: summed over the map, opacity x texel area = pi r^2 L (the hair is perpendicular to
    // the light, so no slope floor applies).
    let r = maps.map_size() as i64;
    let total: f64 = (0..r)
        .flat_map(|j| (0..r).map(move |i| (i, j)))
        .map(|(i, j)| f64::from(maps.total_opacity(i, j)))
        .sum();
    let texel = f64::from(params.texel_m_at_zero_depth);
    let length = f64::from(hair[0].distance(hair[19]));
    let expected = std::f64::consts::PI * f64::from(RADIUS).powi(2) * length;
    let ratio = total * texel * texel / expected;
    println!(
        "single hair: deposited/expected mass = {ratio:.5} over {} fragments",
        maps.fragment_count()
    );
    assert!((ratio - 1.0).abs() < 0.01, "{ratio}");
    // The map cannot leave a strand's own mass out: kappa chosen so the hair's 2r chord is
    // optical depth 1; self-shadowing at the hair's own vertices stays below that.
    let kappa = 1.0 / (2.0 * RADIUS);
    let tau = osm_tau_at_vertices(
        &strands,
        &from_above(),
        &settings(16, 512, kappa),
        None,
        Lookup::Interpolated,
    );
    let min = tau.iter().copied().fold(1.0, f32::min);
    println!(
        "single hair: OSM self-shadow min tau {min:.4} (reference 1; exp(-1) = 0.368 for one full chord)"
    );
    assert!(tau.iter().all(|t| t.is_finite() && *t <= 1.0 && *t > 0.368));
}

#[test]
fn both_line_rules_deposit_the_mass_in_every_direction() {
    // Straight hairs perpendicular to the light at 0..90 degrees in the map: each rule makes a
    // different number of fragments (1 per major-axis pixel vs 1-2 per column of a 1-pixel
    // rectangle, sqrt(2) more at 45 degrees) and must scale the per-fragment opacity to match,
    // so the hairs deposit pi r^2 L. One straight hair's count depends on where it sits on the
    // pixel grid (at 45 degrees a rectangle holds one or two diagonals of pixel centres), so each
    // angle draws 64 parallel hairs shifted by a low-discrepancy (R2) sequence over one texel.
    let sphere = BoundingSphere {
        center: Vec3::ZERO,
        radius_m: 0.11,
    };
    let texel_m = 0.22 / 512.0;
    let (g1, g2) = (0.754_877_7_f32, 0.569_840_3_f32);
    for angle_deg in [0.0_f32, 10.0, 27.0, 45.0, 63.0, 90.0] {
        let dir = Vec3::new(angle_deg.to_radians().cos(), 0.0, angle_deg.to_radians().sin());
        let mut hairs = Vec::new();
        for k in 0..64 {
            let shift =
                Vec3::new((0.5 + g1 * k as f32).fract(), 0.0, (0.5 + g2 * k as f32).fract()) * texel_m;
            hairs.extend(straight(dir * -0.1 + shift, dir * 0.1 + shift, 20));
        }
        let strands = Strands::new(&hairs, 20, RADIUS).unwrap();
        let expected = 64.0 * std::f64::consts::PI * f64::from(RADIUS).powi(2) * 0.2;
        let mut counts = Vec::new();
        for rule in [LineRule::MajorAxis, LineRule::Rectangular] {
            let params = OsmParams::new(&from_above(), &sphere, &settings(16, 512, 1.0))
                .unwrap()
                .with_line_rule(rule);
            let maps = OpacityFragments::rasterize(&strands, &strands.polyline_tangents(), &params).unwrap();
            let r = maps.map_size() as i64;
            let total: f64 = (0..r)
                .flat_map(|j| (0..r).map(move |i| (i, j)))
                .map(|(i, j)| f64::from(maps.total_opacity(i, j)))
                .sum();
            let ratio = total * f64::from(params.texel_m_at_zero_depth).powi(2) / expected;
            let per_hair = maps.fragment_count() as f64 / 64.0;
            println!("{angle_deg:>4} deg, {rule:?}: {per_hair:.1} fragments per hair, deposited/expected mass {ratio:.5}");
            assert!((ratio - 1.0).abs() < 0.01, "{angle_deg} deg {rule:?}: {ratio}");
            counts.push(per_hair);
        }
        // 0.2 m over 0.22 m / 512 texels: 465.5 pixels of length; major-axis travel L max(cos, sin).
        let (c, s) = (angle_deg.to_radians().cos(), angle_deg.to_radians().sin());
        let major = 465.5 * f64::from(c.abs().max(s.abs()));
        assert!(
            (counts[0] / major - 1.0).abs() < 0.01,
            "{angle_deg}: {counts:?} vs {major}"
        );
        assert!((counts[1] / 465.5 - 1.0).abs() < 0.01, "{angle_deg}: {counts:?}");
    }
}

#[test]
fn crossing_hairs_match_the_hand_computed_chord() {
    // Hair A along x, 1 cm above hair B along z; light straight down: B's middle vertex sees A's
    // full diameter, tau = exp(-kappa 2 r).
    let mut p = straight(Vec3::new(-0.05, 0.01, 0.0), Vec3::new(0.05, 0.01, 0.0), 11);
    // B is 3 mm off A's middle joint, so the ray meets one of A's segments, not a cap plane.
    p.extend(straight(
        Vec3::new(0.003, 0.0, -0.05),
        Vec3::new(0.003, 0.0, 0.05),
        11,
    ));
    let strands = Strands::new(&p, 11, RADIUS).unwrap();
    let kappa = 0.5 / (2.0 * RADIUS);
    let expected = (-0.5_f64).exp();
    for reference in [
        reference_brute_force(&strands, &from_above(), None).unwrap(),
        reference_grid(&strands, &from_above(), None).unwrap(),
    ] {
        let b_mid = reference[16];
        assert!((b_mid.optical_depth_m - 2.0 * f64::from(RADIUS)).abs() < 1e-9);
        assert!((b_mid.transmittance(f64::from(kappa)) - expected).abs() < 1e-6);
        // A is above everything; B's other vertices are beside A's cylinder.
        assert!(reference[..11].iter().all(|s| s.optical_depth_m == 0.0));
        assert_eq!(reference[12].optical_depth_m, 0.0);
    }
    // The map spreads A's mass over a texel: averaged over the texels around B's middle vertex
    // the optical depth is pi r^2 / texel, not 2 r; compare with that (bilinear: within 2x).
    let s = settings(4, 256, kappa);
    let tau = osm_tau_at_vertices(&strands, &from_above(), &s, None, Lookup::Interpolated);
    let sphere = BoundingSphere::of_strands(&strands);
    let texel = OsmParams::new(&from_above(), &sphere, &s)
        .unwrap()
        .texel_m_at_zero_depth;
    let spread = (-kappa * std::f32::consts::PI * RADIUS * RADIUS / texel).exp();
    println!(
        "crossing hairs: reference tau {expected:.4}, spread-mass tau {spread:.4}, OSM tau {:.4}",
        tau[16]
    );
    assert!(tau[16] < 1.0 && (-tau[16].ln()) < 2.0 * (-spread.ln()));
    assert!((-tau[16].ln()) > 0.5 * (-spread.ln()));
}

#[test]
fn empty_groom_has_a_defined_result() {
    let strands = Strands::new(&[], 16, RADIUS).unwrap();
    let sphere = BoundingSphere::of_strands(&strands);
    assert_eq!(sphere.radius_m, light_space::MIN_SPHERE_RADIUS_M);
    assert!(reference_grid(&strands, &from_above(), None).unwrap().is_empty());
    for light in [from_above(), Light::Point { position: Vec3::ZERO }] {
        let params = OsmParams::new(&light, &sphere, &settings(16, 64, 1000.0)).unwrap();
        assert!(params.frame.view_proj.is_finite());
        let maps = OpacityFragments::rasterize(&strands, &[], &params).unwrap();
        assert_eq!(maps.fragment_count(), 0);
        let t = transmittance(
            &maps,
            None,
            &params,
            Vec3::new(0.0, -0.0005, 0.0),
            Lookup::Interpolated,
        );
        assert_eq!(t, 1.0);
        assert!(osm_uniforms(&light, &sphere, &settings(16, 64, 1000.0)).is_ok());
    }
    assert_eq!(error_stats(&[], &[]).unwrap(), ErrorStats::default());
}

#[test]
fn grid_reference_agrees_with_brute_force() {
    let groom = draped_sphere_groom(80, 12, 3);
    let strands = Strands::new(&groom.positions, 12, groom.radius_m).unwrap();
    let lights = [
        Light::Directional {
            toward_light: Vec3::new(0.3, 1.0, 0.5),
        },
        Light::Point {
            position: Vec3::new(0.2, 0.4, -0.3),
        },
        // Inside the hair layer on the crown.
        Light::Point {
            position: Vec3::new(0.0, 0.104, 0.01),
        },
    ];
    for light in lights {
        let fast = reference_grid(&strands, &light, Some(&groom.head)).unwrap();
        let slow = reference_brute_force(&strands, &light, Some(&groom.head)).unwrap();
        let worst = fast
            .iter()
            .zip(&slow)
            .map(|(a, b)| (a.optical_depth_m - b.optical_depth_m).abs())
            .fold(0.0, f64::max);
        let shadowed = slow.iter().filter(|s| s.optical_depth_m > 0.0).count();
        println!(
            "grid vs brute force ({light:?}): max |diff| {worst:.3e} m, {shadowed}/{} shadowed",
            slow.len()
        );
        assert!(shadowed > 20, "too few shadowed samples to test anything");
        assert!(worst < 1e-12);
        assert!(fast.iter().zip(&slow).all(|(a, b)| a.occluded == b.occluded));
    }
}

#[test]
fn point_light_inside_the_hair_stays_finite() {
    let scene = OsmErrorScene::draped(
        150,
        16,
        Light::Point {
            position: Vec3::new(0.0, 0.104, 0.01),
        },
    )
    .unwrap();
    let params = scene.params(16, 256, 0.0).unwrap();
    assert!(params.frame.sphere_clipped);
    let maps = scene.rasterize(&params).unwrap();
    let tau = scene.map_tau(&maps, None, &params, Lookup::Interpolated);
    let reference = scene.reference_tau();
    assert!(reference.iter().all(|t| t.is_finite() && (0.0..=1.0).contains(t)));
    assert!(tau.iter().all(|t| t.is_finite() && (0.0..=1.0).contains(t)));
    let stats = error_stats(&reference, &tau).unwrap();
    let uncovered = scene
        .groom
        .positions
        .iter()
        .filter(|p| {
            osm_cpu::map_coords(&params, **p).is_none_or(|c| c.uv.iter().any(|u| !(0.0..=1.0).contains(u)))
        })
        .count();
    println!(
        "point light inside the hair: kappa {:.0}/m, {uncovered}/{} vertices outside the frustum (tau = 1 there), {stats:?}",
        scene.kappa_per_m,
        tau.len()
    );
}

#[test]
fn hair_behind_an_opaque_head_is_black() {
    let head = BoundingSphere {
        center: Vec3::ZERO,
        radius_m: 0.1,
    };
    // One hair under the head (fully behind it for a light from above), one on top.
    let mut p = straight(Vec3::new(-0.03, -0.12, 0.0), Vec3::new(0.03, -0.12, 0.01), 8);
    p.extend(straight(
        Vec3::new(-0.03, 0.102, 0.0),
        Vec3::new(0.03, 0.102, 0.0),
        8,
    ));
    let strands = Strands::new(&p, 8, RADIUS).unwrap();
    let reference = reference_grid(&strands, &from_above(), Some(&head)).unwrap();
    assert!(reference[..8]
        .iter()
        .all(|s| s.occluded && s.transmittance(100.0) == 0.0));
    assert!(reference[8..].iter().all(|s| !s.occluded));
    let mut s = settings(16, 256, 100.0);
    s.z_bias_m = 0.001;
    let tau = osm_tau_at_vertices(&strands, &from_above(), &s, Some(&head), Lookup::Interpolated);
    println!(
        "occluder: OSM tau under the head {:?}, on top {:?}",
        &tau[..3],
        &tau[8..11]
    );
    assert!(tau[..8].iter().all(|&t| t == 0.0));
    assert!(tau[8..].iter().all(|&t| t > 0.99));
}

fn scene() -> OsmErrorScene {
    OsmErrorScene::draped(
        200,
        16,
        Light::Directional {
            toward_light: Vec3::new(0.3, 1.0, 0.5),
        },
    )
    .unwrap()
}

#[test]
fn error_falls_with_slice_count() {
    let scene = scene();
    let slices = [4, 16, 64];
    let ideal = scene.ideal_rows(&slices, 0.0).unwrap();
    let mapped = scene.rows(&slices, &[512], 0.0).unwrap();
    println!(
        "kappa {:.0}/m\n{}{}",
        scene.kappa_per_m,
        format_rows(&ideal),
        format_rows(&mapped)
    );
    let rms = |rows: &[bench::OsmErrorRow], n: usize| {
        rows.iter()
            .find(|r| r.variant == "osm" && r.slices == n)
            .map(|r| r.stats.rms)
            .unwrap()
    };
    assert!(rms(&ideal, 64) < rms(&ideal, 16) && rms(&ideal, 16) < rms(&ideal, 4));
    assert!(rms(&mapped, 16) < rms(&mapped, 4));
}

#[test]
fn interpolation_beats_single_plane_lookups() {
    let scene = scene();
    // The rasterised maps need a z-bias of about a slice to keep a strand's own mass out of its
    // look-up (without it `front` wins, see the bench); 0.02 m is 0.7 slice here.
    for rows in [
        scene.ideal_rows(&[16], 0.0).unwrap(),
        scene.rows(&[16], &[512], 0.02).unwrap(),
    ] {
        println!("{}", format_rows(&rows));
        let get = |v: &str| rows.iter().find(|r| r.variant == v).unwrap().stats;
        let (osm, front, back) = (get("osm"), get("front"), get("back"));
        assert!(osm.rms < front.rms && osm.rms < back.rms);
        assert!(front.bias > osm.bias && back.bias < osm.bias);
        assert!(front.bias > 0.0 && back.bias < 0.0);
    }
}
