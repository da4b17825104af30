//! The GPU hair simulation's stress and identity checks (SPEC section 4 T01/T02, T06, T14),
//! zero-length frames, frames sharing a command buffer, pinned vertices, the collider
//! broadphase and the vertex-lane layout, under validation; the reference comparisons are in
//! `sim_gpu.rs`.

mod sim_gpu_common;
mod sim_head_common;

use glam::{DQuat, DVec3};
use hair_sim::gpu::{xyz_m, SoloSim};
use hair_sim::metrics::segment_strains;
use hair_sim::scenes::{SceneId, SceneRunner, MOTION_START_S};
use hair_sim::{union_signed_distance_m, HeadPose, SimGpu, SimParams, SolverKind, SyntheticGuides};
use nalu_tests::gpu;
use sim_gpu_common::*;

#[test]
fn t01_t02_finite_and_roots_pinned_on_gpu() {
    let gpu = gpu();
    let scene = SceneId::Shake;
    let (mut r, mut g) = pair(&gpu, scene, 96, SimParams::default(), MOTION_START_S - 0.1);
    let rest = g.strands().rest_positions_head_m().to_vec();
    let vps = g.strands().vertices_per_strand();
    let mut worst_root = 0.0_f64;
    let mut finite = true;
    for _ in 0..60 {
        r.time_s += FRAME_S;
        let pose = scene.head_pose(r.time_s);
        gpu_frame(&gpu, &mut g, FRAME_S, pose);
        let p = g.download_positions().unwrap();
        let q = g.download_previous_positions().unwrap();
        finite &= p.iter().chain(&q).all(|v| v.iter().all(|c| c.is_finite()));
        let p = xyz_m(&p);
        for s in 0..g.strands().strand_count() {
            let target = pose.transform_point(rest[s * vps]);
            worst_root = worst_root.max((p[s * vps] - target).length());
        }
    }
    println!("GPU B2 shake 60 frames: finite {finite}, max root error {worst_root:.3e} m (limit 1e-6)");
    assert!(finite);
    assert!(worst_root <= 1e-6);
}

#[test]
fn t14_gpu_runs_are_bit_identical() {
    let gpu = gpu();
    let run = || {
        let (mut r, mut g) = pair(&gpu, SceneId::Wind, 96, SimParams::default(), 0.0);
        for _ in 0..60 {
            r.time_s += FRAME_S;
            gpu_frame(&gpu, &mut g, FRAME_S, SceneId::Wind.head_pose(r.time_s));
        }
        (
            g.download_positions().unwrap(),
            g.download_previous_positions().unwrap(),
        )
    };
    let a = run();
    let b = run();
    let bits = |v: &[[f32; 4]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<u32>>();
    let same = bits(&a.0)
        .iter()
        .zip(bits(&b.0))
        .filter(|(x, y)| **x == *y)
        .count();
    println!(
        "GPU determinism: {same}/{} position words bit-identical",
        a.0.len() * 4
    );
    assert_eq!(bits(&a.0), bits(&b.0));
    assert_eq!(bits(&a.1), bits(&b.1));
}

#[test]
fn t06_teleport_on_gpu() {
    let gpu = gpu();
    let (_, mut g) = pair(&gpu, SceneId::Settle, 128, SimParams::default(), 0.0);
    for _ in 0..30 {
        gpu_frame(&gpu, &mut g, FRAME_S, HeadPose::IDENTITY);
    }
    let speed_before = peak_speed_mps(&g);
    let far = HeadPose::new(DQuat::from_rotation_y(0.5), DVec3::new(100.0, 0.0, 0.0));
    let plan = gpu_frame(&gpu, &mut g, FRAME_S, far);
    let p = xyz_m(&g.download_positions().unwrap());
    let strain_max = segment_strains(g.strands(), &p).into_iter().fold(0.0, f64::max);
    let speed_after = peak_speed_mps(&g);
    let vps = g.strands().vertices_per_strand();
    let root_error = (0..g.strands().strand_count())
        .map(|s| (p[s * vps] - far.transform_point(g.strands().rest_positions_head_m()[s * vps])).length())
        .fold(0.0, f64::max);
    // At 100 m an f32 is good to half an ulp, 3.8e-6 m per axis; the root is one rounded matrix
    // product away from the rounded translation, so allow a few ulps.
    let root_limit = 4.0 * f64::from(f32::EPSILON) * 100.0;
    println!(
        "GPU teleport 100 m: detected {}, {} steps, next-frame strain max {:.5}, peak speed {:.3} m/s (before {:.3}), root error {:.2e} m (f32 limit {:.2e})",
        plan.teleported,
        plan.steps.len(),
        strain_max,
        speed_after,
        speed_before,
        root_error,
        root_limit
    );
    assert!(plan.teleported);
    assert!(p.iter().all(|v| v.is_finite()));
    assert!(strain_max <= 0.02);
    assert!(speed_after <= 1.25 * speed_before + 0.05);
    assert!(root_error <= root_limit);

    // The explicit reset: the rest shape at the pose (each coordinate the f32 rounding of the f64
    // transform) with zero velocity.
    g.reset(far).unwrap();
    let p = g.download_positions().unwrap();
    let q = g.download_previous_positions().unwrap();
    let mut worst = 0.0_f64;
    for (i, r) in g.strands().rest_positions_head_m().iter().enumerate() {
        let w = far.transform_point(*r);
        let expect = [w.x as f32, w.y as f32, w.z as f32];
        worst = worst.max((0..3).map(|k| (p[i][k] - expect[k]).abs()).fold(0.0, f32::max) as f64);
        assert_eq!(p[i][..3], q[i][..3], "reset leaves a velocity at vertex {i}");
    }
    println!("GPU reset at 100 m: largest coordinate difference from the rounded rest {worst:e} m");
    assert_eq!(worst, 0.0);
}

#[test]
fn zero_dt_records_nothing_and_keeps_state() {
    let gpu = gpu();
    let (_, mut g) = pair(&gpu, SceneId::Settle, 64, SimParams::default(), 0.0);
    gpu_frame(&gpu, &mut g, FRAME_S, HeadPose::IDENTITY);
    let before = g.download_positions().unwrap();
    let plan = gpu_frame(&gpu, &mut g, 0.0, HeadPose::new(DQuat::IDENTITY, DVec3::X));
    let after = g.download_positions().unwrap();
    println!("dt = 0: {} steps planned", plan.steps.len());
    assert!(plan.steps.is_empty());
    assert_eq!(before, after);
}

#[test]
fn two_frames_in_one_command_buffer_match_two_submissions() {
    // The step-buffer ring holds two frames: both recorded before either runs must each read
    // their own steps, and the leading barrier orders the second frame after the first.
    let gpu = gpu();
    // The dash moves the head 35 mm and then 180 mm more in these two frames: distinct steps.
    let scene = SceneId::Dash;
    let start = MOTION_START_S;
    let poses = [
        scene.head_pose(start + FRAME_S),
        scene.head_pose(start + 2.0 * FRAME_S),
    ];
    let (_, mut a) = pair(&gpu, scene, 64, SimParams::default(), start);
    for pose in poses {
        gpu_frame(&gpu, &mut a, FRAME_S, pose);
    }
    let (_, mut b) = pair(&gpu, scene, 64, SimParams::default(), start);
    let mut solo = SoloSim::default();
    gpu.submit_and_wait(|cmd| {
        for pose in poses {
            solo.record(&gpu, cmd, &mut b, FRAME_S, pose).unwrap();
        }
        Ok(())
    })
    .unwrap();
    let (pa, pb) = (a.download_positions().unwrap(), b.download_positions().unwrap());
    let differing = pa.iter().zip(&pb).filter(|(x, y)| x != y).count();
    println!(
        "two frames in one submission vs two submissions: {differing}/{} vertices differ",
        pa.len()
    );
    assert_eq!(pa, pb);
}

#[test]
fn pinned_vertices_follow_the_reference_on_gpu() {
    for solver in [SolverKind::FollowTheLeader, SolverKind::GaussSeidel] {
        let (strands, guides) = pinned_cap(256);
        let params = SimParams {
            solver,
            iterations: 4,
            ..SimParams::default()
        };
        let r = SceneRunner::with_strands(SceneId::Shake, params, strands, guides.colliders()).unwrap();
        assert_smooth(&compare_runner(r, "pinned cap", 60));
    }
}

/// A TressFX groom whose files pin vertex 1 of every strand (written here from the project's
/// groom, loaded back on the project's head): under gravity those vertices stay at their rest
/// positions while the free ones fall.
#[test]
fn a_tfx_files_vertex_1_pins_hold_under_gravity() {
    use hair_geom::formats::tfx::TfxGroom;
    use hair_geom::groom_scene::{build_scene_geometry, GroomSource, GuideSource};
    use hair_geom::scene::{default_assets_dir, default_scene_geometry, SceneParams};
    let assets = default_assets_dir();
    let own = default_scene_geometry(&assets, &SceneParams::default()).unwrap();
    let mut tfx = TfxGroom::from_guides(&own.guides);
    let n = tfx.vertices_per_strand;
    for (i, w) in tfx.inverse_mass.iter_mut().enumerate() {
        *w = if i % n <= 1 { 0.0 } else { 1.0 };
    }
    let path = std::env::temp_dir().join(format!("nalu-pins-{}.tfx", std::process::id()));
    tfx.write(&path).unwrap();
    let source = GroomSource {
        guides: GuideSource::Tfx(path.clone()),
        head_obj: Some(assets.join("head.obj")),
        ..Default::default()
    };
    let geometry = build_scene_geometry(&source, &SceneParams::default()).unwrap();
    std::fs::remove_file(&path).ok();
    let strands = geometry.sim_strands().unwrap();
    assert!(
        (0..strands.strand_count()).all(|s| strands.is_pinned(s * n + 1) && !strands.is_pinned(s * n + 2))
    );

    let ctx = gpu();
    let mut sim = SimGpu::new(
        &ctx,
        &strands,
        &SimParams::default(),
        &geometry.colliders,
        HeadPose::IDENTITY,
    )
    .unwrap();
    for _ in 0..30 {
        gpu_frame(&ctx, &mut sim, FRAME_S, HeadPose::IDENTITY);
    }
    let pos = xyz_m(&sim.download_positions().unwrap());
    let rest = strands.rest_positions_head_m();
    let (mut pinned_max, mut free_max) = (0.0f64, 0.0f64);
    for s in 0..strands.strand_count() {
        pinned_max = pinned_max.max(pos[s * n + 1].distance(rest[s * n + 1]));
        free_max = free_max.max(pos[s * n + n - 1].distance(rest[s * n + n - 1]));
    }
    println!(
        "after 0.5 s of gravity: pinned vertex 1 moved at most {pinned_max:e} m, the tips {free_max:e} m"
    );
    // Pinned: exactly the rest position (f32 rounding of the identity pose); the tips fall.
    assert!(pinned_max <= 1e-6, "{pinned_max}");
    assert!(free_max >= 1e-3, "{free_max}");
}

/// The broadphase only prunes: on the own head (16 ellipsoids) and on the synthetic cap with 62
/// bumps on its scalp (64 spheres), nodding for 40 frames with and without it, the GPU states are bit-identical.
#[test]
fn the_collider_broadphase_changes_nothing() {
    let ctx = gpu();
    let h = sim_head_common::head();
    let run = |strands: &hair_sim::StrandSet, colliders: &[hair_sim::EllipsoidCollider], broadphase: bool| {
        // No shape force: the hair falls onto the colliders and rests there.
        let params = SimParams {
            shape_stiffness_root_per_s2: 0.0,
            shape_stiffness_tip_per_s2: 0.0,
            ..SimParams::default()
        };
        let mut sim = SimGpu::new(&ctx, strands, &params, colliders, HeadPose::IDENTITY).unwrap();
        sim.set_broadphase(broadphase);
        let mut contacts = 0;
        for f in 0..40 {
            let pose = SceneId::Nod.head_pose(f as f64 * FRAME_S);
            gpu_frame(&ctx, &mut sim, FRAME_S, pose);
            if f == 39 {
                let pos = xyz_m(&sim.download_positions().unwrap());
                let n = strands.vertices_per_strand();
                contacts = pos
                    .iter()
                    .enumerate()
                    .filter(|(i, p)| {
                        i % n != 0
                            && union_signed_distance_m(colliders, pose.inverse().transform_point(**p)) < 0.006
                    })
                    .count();
            }
        }
        (sim.download_positions().unwrap(), contacts)
    };
    // The cap's two spheres and 62 bumps on its scalp.
    let cap = SyntheticGuides::with_strands(256);
    let crowd: Vec<hair_sim::EllipsoidCollider> =
        cap.colliders_with_bumps(62).into_iter().map(Into::into).collect();
    for (label, strands, colliders) in [
        ("own head", &h.strands, h.colliders.clone()),
        ("cap with 64 spheres", &cap.strand_set(), crowd),
    ] {
        let (with, contacts) = run(strands, &colliders, true);
        let (without, _) = run(strands, &colliders, false);
        println!(
            "{label}: {} colliders, {contacts} non-root vertices within 6 mm of them at the end",
            colliders.len()
        );
        assert!(contacts > 20, "{label}: the test needs contacts ({contacts})");
        assert!(with == without, "{label}: the broadphase changed the result");
    }
}

/// The vertex-lane layout (several invocations per strand) does on every vertex what the
/// per-strand layout does: on the own head nodding for 30 frames, with every third strand's
/// vertex 1 pinned, for each solver, and on 32-vertex strands of the cap (two strands a
/// workgroup), the two layouts' states agree to f32 rounding.
#[test]
fn the_vertex_lane_layout_matches_the_per_strand_layout() {
    use hair_sim::SimLayout;
    let ctx = gpu();
    let h = sim_head_common::head();
    let n = h.strands.vertices_per_strand();
    let masses: Vec<f64> = (0..h.strands.vertex_count())
        .map(|i| {
            if i % n == 1 && (i / n).is_multiple_of(3) {
                0.0
            } else {
                1.0
            }
        })
        .collect();
    let pinned = h.strands.clone().with_inverse_masses(&masses).unwrap();
    let cap = SyntheticGuides {
        vertices_per_strand: 32,
        segment_length_m: 0.01,
        ..SyntheticGuides::with_strands(100)
    };
    let cap_colliders: Vec<hair_sim::EllipsoidCollider> =
        cap.colliders().into_iter().map(Into::into).collect();
    let curls = SyntheticGuides::curly(64);
    let curl_colliders: Vec<hair_sim::EllipsoidCollider> =
        curls.colliders().into_iter().map(Into::into).collect();
    // Soft enough that the curls move under the nod.
    let bend = |model| hair_sim::BendParams {
        model,
        stiffness_root_per_s2: 2.0e4,
        stiffness_tip_per_s2: 2.0e3,
        damping_ratio: hair_sim::BEND_DAMPING_RATIO,
    };
    let run = |strands: &hair_sim::StrandSet,
               colliders: &[hair_sim::EllipsoidCollider],
               (solver, bend): (SolverKind, hair_sim::BendParams),
               layout: SimLayout| {
        let params = SimParams {
            solver,
            bend,
            ..SimParams::default()
        };
        let mut sim = SimGpu::new(&ctx, strands, &params, colliders, HeadPose::IDENTITY).unwrap();
        sim.set_layout(layout).unwrap();
        for f in 0..30 {
            gpu_frame(
                &ctx,
                &mut sim,
                FRAME_S,
                SceneId::Nod.head_pose(f as f64 * FRAME_S),
            );
        }
        (xyz_m(&sim.download_positions().unwrap()), sim.group_count())
    };
    let off = hair_sim::BendParams::OFF;
    let ftl = SolverKind::FollowTheLeader;
    let cases = [
        ("own head, pins, FTL", &pinned, &h.colliders, (ftl, off)),
        (
            "own head, pins, Gauss-Seidel",
            &pinned,
            &h.colliders,
            (SolverKind::GaussSeidel, off),
        ),
        (
            "own head, pins, XPBD",
            &pinned,
            &h.colliders,
            (SolverKind::Xpbd, off),
        ),
        (
            "own head, pins, FTL, TressFX bending",
            &pinned,
            &h.colliders,
            (ftl, bend(hair_sim::BendModel::TressFx)),
        ),
        (
            "cap x 32 vertices, FTL",
            &cap.strand_set(),
            &cap_colliders,
            (ftl, off),
        ),
        (
            "curls, FTL, XPBD bending",
            &curls.strand_set(),
            &curl_colliders,
            (ftl, bend(hair_sim::BendModel::Xpbd)),
        ),
    ];
    for (label, strands, colliders, solver) in cases {
        let (per_strand, g1) = run(strands, colliders, solver, SimLayout::PerStrand);
        let (lanes, g2) = run(strands, colliders, solver, SimLayout::VertexLanes);
        let moved = per_strand
            .iter()
            .zip(strands.rest_positions_head_m())
            .map(|(p, r)| p.distance(*r))
            .fold(0.0f64, f64::max);
        let worst = per_strand
            .iter()
            .zip(&lanes)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f64, f64::max);
        let same = per_strand.iter().zip(&lanes).filter(|(a, b)| a == b).count();
        println!(
            "{label}: {g1} vs {g2} workgroups; {same}/{} vertices bit-identical, worst {worst:.2e} m (hair moved up to {moved:.3} m)",
            per_strand.len()
        );
        assert!(moved > 1e-3, "{label}: the hair must move");
        assert!(worst <= 1e-6, "{label}: layouts differ by {worst} m");
    }
}
