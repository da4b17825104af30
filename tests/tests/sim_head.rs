//! The simulation on the project's own head (f64 reference): SPEC T15 measured against the head
//! MESH (signed distance to assets/head.obj, not to the colliders), the default parameters'
//! style (the face stays clear after settling) and their dynamics (the hair still swings under
//! head motion). The GPU comparison on this head is in `sim_gpu.rs`.

mod sim_head_common;

use glam::Vec3;
use hair_geom::mesh::{distance_to_mesh, ray_far_hit};
use hair_sim::metrics::{max_second_difference, rms_distance};
use hair_sim::scenes::{SceneId, SceneRunner, MOTION_START_S};
use hair_sim::{Collider, HeadPose, SimParams, Simulator64};
use sim_head_common::{head, in_front_of_face};

const FRAME_S: f64 = 1.0 / 60.0;

#[test]
fn head_sdf_matches_brute_force() {
    let h = head();
    let mesh = &h.geometry.head;
    // Points scattered within 1 cm of the surface: mesh vertices pushed along their normals.
    let mut checked = 0;
    let (mut worst_d, mut sign_errors) = (0.0f32, 0);
    for (i, (p, n)) in mesh.positions.iter().zip(&mesh.normals).enumerate().step_by(37) {
        let offset = 0.01 * (((i * 7919) % 200) as f32 / 100.0 - 1.0);
        let q = *p + *n * offset + Vec3::new(0.001, -0.0007, 0.0004) * ((i % 5) as f32);
        let sd = h.sdf.signed_distance_m(q);
        let brute = distance_to_mesh(mesh, q);
        // The head is star-shaped about the origin: q is inside iff nearer the origin than the
        // surface along q's direction.
        let r = ray_far_hit(mesh, Vec3::ZERO, q.normalize()).unwrap();
        let inside = q.length() < r;
        if brute < 0.006 {
            worst_d = worst_d.max((sd.abs() - brute).abs());
            if (sd < 0.0) != inside && brute > 1e-5 {
                sign_errors += 1;
            }
        } else {
            assert_eq!(sd.abs(), 0.006, "beyond reach is reported as the reach");
            assert_eq!(sd < 0.0, inside);
        }
        checked += 1;
    }
    println!(
        "{checked} points: grid |distance| vs brute force worst {worst_d:.2e} m, {sign_errors} sign errors"
    );
    assert!(checked > 200);
    assert!(worst_d < 1e-6);
    assert_eq!(sign_errors, 0);
    // Far outside and deep inside.
    assert_eq!(h.sdf.signed_distance_m(Vec3::new(0.0, 0.4, 0.0)), 0.006);
    assert_eq!(h.sdf.signed_distance_m(Vec3::ZERO), -0.006);
}

/// Fraction of free vertex-frames inside the head mesh and the deepest one, from `from_s`.
#[derive(Debug, Clone, Copy)]
struct MeshPenetration {
    inside_fraction: f64,
    max_depth_m: f64,
    frames: usize,
}

fn mesh_penetration(r: &mut SceneRunner, until_s: f64, from_s: f64) -> MeshPenetration {
    let h = head();
    let vps = r.sim.strands().vertices_per_strand();
    let (mut inside, mut total, mut depth, mut frames) = (0usize, 0usize, 0.0f64, 0);
    while r.time_s < until_s - 1e-9 {
        r.frame(FRAME_S).unwrap();
        if r.time_s < from_s - 1e-9 {
            continue;
        }
        frames += 1;
        let to_head = r.sim.clock().pose().inverse();
        for (i, p) in r.sim.positions().iter().enumerate() {
            if i % vps == 0 {
                continue;
            }
            total += 1;
            let sd = h.sdf.signed_distance_m(to_head.transform_point(*p).as_vec3());
            if sd < 0.0 {
                inside += 1;
                depth = depth.max(-f64::from(sd));
            }
        }
    }
    MeshPenetration {
        inside_fraction: inside as f64 / total.max(1) as f64,
        max_depth_m: depth,
        frames,
    }
}

#[test]
fn t15_collision_quality_against_the_head_mesh() {
    let h = head();
    let mut nod = None;
    for scene in [SceneId::Drape, SceneId::Nod] {
        let mut r = SceneRunner::with_strands(
            scene,
            SimParams::default(),
            h.strands.clone(),
            h.colliders.clone(),
        )
        .unwrap();
        let m = mesh_penetration(&mut r, 4.5, 0.5);
        println!(
            "{} on the head, {} fitted ellipsoids: {:.3} % of vertex-frames inside the mesh, max depth {:.2} mm ({} frames; limits 0.5 %, 2 mm)",
            scene.name(),
            h.colliders.len(),
            m.inside_fraction * 100.0,
            m.max_depth_m * 1e3,
            m.frames
        );
        assert!(m.inside_fraction <= 0.005);
        assert!(m.max_depth_m <= 0.002);
        nod = Some(m);
    }
    // The inscribed spheres the app used before: the fitted ellipsoids exist because the hair
    // sinks into the mesh between spheres, so they must do strictly better on both counts.
    let spheres: Vec<Collider> = h.geometry.colliders.clone();
    let mut r =
        SceneRunner::with_strands(SceneId::Nod, SimParams::default(), h.strands.clone(), spheres).unwrap();
    let m = mesh_penetration(&mut r, 4.5, 0.5);
    println!(
        "B3-nod with the {} inscribed spheres instead: {:.3} % inside the mesh, max depth {:.2} mm",
        h.geometry.colliders.len(),
        m.inside_fraction * 100.0,
        m.max_depth_m * 1e3
    );
    let nod = nod.expect("the nod scene ran");
    assert!(
        nod.inside_fraction < m.inside_fraction && nod.max_depth_m < m.max_depth_m,
        "fitted ellipsoids ({:.3} %, {:.2} mm) must beat the inscribed spheres ({:.3} %, {:.2} mm)",
        nod.inside_fraction * 100.0,
        nod.max_depth_m * 1e3,
        m.inside_fraction * 100.0,
        m.max_depth_m * 1e3
    );
}

/// Settles the default groom with the default parameters for `seconds` (head still).
fn settled(params: SimParams, seconds: f64) -> Simulator64 {
    let h = head();
    let mut sim =
        Simulator64::new(h.strands.clone(), params, h.colliders.clone(), HeadPose::IDENTITY).unwrap();
    let mut t = 0.0;
    while t < seconds - 1e-9 {
        sim.advance(FRAME_S, HeadPose::IDENTITY).unwrap();
        t += FRAME_S;
    }
    sim
}

#[test]
fn default_params_keep_the_face_clear() {
    let with_shape = settled(SimParams::default(), 2.0);
    let without = settled(
        SimParams {
            shape_stiffness_root_per_s2: 0.0,
            shape_stiffness_tip_per_s2: 0.0,
            shape_damping_per_s: 0.0,
            ..SimParams::default()
        },
        2.0,
    );
    let count = |sim: &Simulator64| {
        sim.positions()
            .iter()
            .filter(|p| in_front_of_face(p.as_vec3()))
            .count()
    };
    let rest = head().strands.rest_positions_head_m();
    let drift = |sim: &Simulator64| {
        let d: Vec<f64> = sim
            .positions()
            .iter()
            .zip(rest)
            .map(|(p, r)| (*p - *r).length())
            .collect();
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        (rms, d.iter().cloned().fold(0.0, f64::max))
    };
    let (a, b) = (drift(&with_shape), drift(&without));
    println!(
        "after 2 s: {} guide vertices in front of the face with the shape forces (rest: {}), {} without; \
         distance from the rest pose RMS {:.1} mm, max {:.1} mm (without: {:.1} / {:.1} mm)",
        count(&with_shape),
        rest.iter().filter(|p| in_front_of_face(p.as_vec3())).count(),
        count(&without),
        a.0 * 1e3,
        a.1 * 1e3,
        b.0 * 1e3,
        b.1 * 1e3
    );
    for p in with_shape
        .positions()
        .iter()
        .filter(|p| in_front_of_face(p.as_vec3()))
    {
        println!("  in front of the face: {p:?}");
    }
    assert_eq!(count(&with_shape), 0);
    // Without them the front hair hangs over the face (the problem being fixed): the check can
    // tell the two apart.
    assert!(count(&without) > 50);
}

/// Tip distances from their head-carried rest positions over the frames from `from_s` to
/// `until_s`, worst frame: (mean over the tips, 90th percentile), m.
fn tip_swing(scene: SceneId, until_s: f64, from_s: f64) -> (f64, f64) {
    let h = head();
    // Every other guide keeps the run short; the shape of the groom is the same.
    let vps = h.strands.vertices_per_strand();
    let half: Vec<[f64; 3]> = h
        .strands
        .rest_positions_head_m()
        .chunks(vps)
        .step_by(2)
        .flatten()
        .map(|p| p.to_array())
        .collect();
    let strands = hair_sim::StrandSet::from_positions(&half, vps).unwrap();
    let mut r = SceneRunner::with_strands(scene, SimParams::default(), strands, h.colliders.clone()).unwrap();
    let (mut mean, mut p90) = (0.0f64, 0.0f64);
    while r.time_s < until_s - 1e-9 {
        r.frame(FRAME_S).unwrap();
        if r.time_s < from_s {
            continue;
        }
        let pose = r.sim.clock().pose();
        let rest = r.sim.strands().rest_positions_head_m();
        let mut tips: Vec<f64> = (0..r.sim.strands().strand_count())
            .map(|s| {
                let i = s * vps + vps - 1;
                (r.sim.positions()[i] - pose.transform_point(rest[i])).length()
            })
            .collect();
        mean = mean.max(tips.iter().sum::<f64>() / tips.len() as f64);
        tips.sort_by(f64::total_cmp);
        p90 = p90.max(tips[tips.len() * 9 / 10]);
    }
    (mean, p90)
}

#[test]
fn hair_still_swings_under_shake_and_dash() {
    let still = tip_swing(SceneId::Settle, MOTION_START_S + 1.0, MOTION_START_S);
    let shake = tip_swing(SceneId::Shake, MOTION_START_S + 1.5, MOTION_START_S);
    let dash = tip_swing(SceneId::Dash, MOTION_START_S + 0.6, MOTION_START_S);
    println!(
        "tip distance from the head-carried rest, worst frame (mean / 90th percentile): still {:.1} / {:.1} mm, \
         B2 shake {:.1} / {:.1} mm, B4 dash {:.1} / {:.1} mm",
        still.0 * 1e3,
        still.1 * 1e3,
        shake.0 * 1e3,
        shake.1 * 1e3,
        dash.0 * 1e3,
        dash.1 * 1e3
    );
    // The still head's value is the rest sag; the motion must add visible swing on top of it
    // (a default-view pixel is about 2 mm at the head): a centimetre on the strands that swing
    // most under the shake, five on average under the dash.
    assert!(shake.1 > still.1 + 0.01);
    assert!(dash.0 > still.0 + 0.05);
}

/// SPEC T10 on the project's own head: the default groom settling on the fitted ellipsoids (not
/// the synthetic sphere head of hair-sim's stress tests) must come to rest with no jitter and no
/// period-2 oscillation, or the frame could never skip the simulation (issue 7).
#[test]
fn t10_default_groom_comes_to_rest_on_the_head() {
    let mut sim = settled(SimParams::default(), 10.0 - 3.0 * FRAME_S);
    let mut frames = vec![sim.positions().to_vec()];
    for _ in 0..3 {
        sim.advance(FRAME_S, HeadPose::IDENTITY).unwrap();
        frames.push(sim.positions().to_vec());
    }
    let d2a = max_second_difference(&frames[0], &frames[1], &frames[2]);
    let d2b = max_second_difference(&frames[1], &frames[2], &frames[3]);
    let one = rms_distance(&frames[3], &frames[2]);
    let two = rms_distance(&frames[3], &frames[1]);
    let max_speed_mps = frames[3]
        .iter()
        .zip(&frames[2])
        .map(|(a, b)| (*a - *b).length() / FRAME_S)
        .fold(0.0, f64::max);
    let moving = frames[3]
        .iter()
        .zip(&frames[2])
        .filter(|(a, b)| (**a - **b).length() / FRAME_S > 1e-4)
        .count();
    println!(
        "head, after 10 s: max second difference {d2a:.3e} / {d2b:.3e} m; rms one-frame move {one:.3e}, two-frame move {two:.3e} m; max speed {max_speed_mps:.3e} m/s, {moving} of {} vertices above 1e-4 m/s",
        frames[3].len()
    );
    assert!(d2a <= 1e-5 && d2b <= 1e-5, "rest jitter");
    assert!(!(one > 1e-7 && two < 0.5 * one), "period-2 oscillation");
}
