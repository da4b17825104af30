//! Tests of `kernel`.

use super::*;
use crate::{FrameClock, HeadPose, SyntheticGuides};

fn one_step(params: SimParams) -> StepCoefficients {
    let mut clock = FrameClock::new(HeadPose::IDENTITY, &params);
    clock
        .plan_frame(params.internal_step_s(), HeadPose::IDENTITY, &params)
        .steps[0]
}

fn two_vertex_strand() -> StrandSet {
    StrandSet::from_positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], 2).unwrap()
}

#[test]
fn free_fall_and_single_constraint_by_hand() {
    // Root at the origin, one free vertex 1 m along +X at rest, gravity -Y: Verlet moves it
    // by g h^2, then one Gauss-Seidel projection (root mass infinite) puts it back at 1 m.
    let params = SimParams {
        solver: SolverKind::GaussSeidel,
        iterations: 1,
        damping_per_s: 0.0,
        // Free fall only: the shape spring (tested on its own below) would pull toward rest.
        shape_stiffness_root_per_s2: 0.0,
        shape_stiffness_tip_per_s2: 0.0,
        ..SimParams::default()
    };
    let step = one_step(params);
    let h = params.internal_step_s();
    let rest = two_vertex_strand();
    let mut pos = [DVec3::ZERO, DVec3::X];
    let mut prev = pos;
    let mut lambda = [0.0; 2];
    step_strand(
        0,
        &rest,
        &params,
        &step,
        &[],
        StrandState {
            positions: &mut pos,
            previous: &mut prev,
            lambda: &mut lambda,
            ftl_correction: &mut [DVec3::ZERO; 2],
        },
    );
    let drop = 9.81 * h * h;
    let expect = DVec3::new(1.0, -drop, 0.0).normalize();
    println!("one step: {:?} expected {:?}", pos[1], expect);
    assert!((pos[1] - expect).length() < 1e-15);
    assert_eq!(prev[1], DVec3::X);
}

#[test]
fn a_pinned_vertex_stays_at_rest_and_its_child_hangs_from_it() {
    // Root at the origin, vertex 1 pinned 1 m along +X, vertex 2 free 1 m beyond: under
    // gravity vertex 1 never moves and vertex 2 swings down on its 1 m segment from it,
    // whichever solver runs.
    for solver in [
        SolverKind::FollowTheLeader,
        SolverKind::GaussSeidel,
        SolverKind::Xpbd,
    ] {
        let params = SimParams {
            solver,
            iterations: 4,
            shape_stiffness_root_per_s2: 0.0,
            shape_stiffness_tip_per_s2: 0.0,
            ..SimParams::default()
        };
        let step = one_step(params);
        let rest = StrandSet::from_positions(&[[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], 3)
            .unwrap()
            .with_inverse_masses(&[0.0, 0.0, 1.0])
            .unwrap();
        let mut pos = [DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        let mut prev = pos;
        for _ in 0..200 {
            step_strand(
                0,
                &rest,
                &params,
                &step,
                &[],
                StrandState {
                    positions: &mut pos,
                    previous: &mut prev,
                    lambda: &mut [0.0; 3],
                    ftl_correction: &mut [DVec3::ZERO; 3],
                },
            );
        }
        println!("{solver:?}: vertex 1 at {:?}, vertex 2 at {:?}", pos[1], pos[2]);
        assert_eq!(pos[1], DVec3::X, "{solver:?}");
        assert_eq!(prev[1], DVec3::X, "{solver:?}");
        assert!(pos[2].y < -0.1, "{solver:?}: vertex 2 fell");
        assert!(((pos[2] - pos[1]).length() - 1.0).abs() < 1e-3, "{solver:?}");
    }
}

#[test]
fn smooth_union_is_exact_for_one_collider_and_fills_a_crease_by_s_ln_2() {
    let params = SimParams::default();
    let (m, s) = (params.collision_margin_m, params.contact_shell_m);
    let place = |c: DVec3| WorldCollider::place(&EllipsoidCollider::sphere(c, 0.1), &HeadPose::IDENTITY);
    let (a, b) = (
        place(DVec3::new(-0.05, 0.0, 0.0)),
        place(DVec3::new(0.05, 0.0, 0.0)),
    );
    // One sphere: its exact distance (the first-order distance is exact on a sphere).
    let x = DVec3::new(-0.05, 0.101, 0.0);
    let (d, n) = union_distance(x, &[a], &params, DVec3::ZERO, DVec3::Y).unwrap();
    println!("one sphere: d {d:e} m, n {n:?}");
    assert!((d - 0.001).abs() < 1e-15 && (n - DVec3::Y).length() < 1e-15);
    // The crease of two spheres, on their mirror plane: both at distance d0, so the union
    // is d0 - s ln 2 along the bisector (+Y here).
    let x = DVec3::new(0.0, 0.0866 + 0.003, 0.0);
    let d0 = (x - a.centre_m).length() - 0.1;
    let (d, n) = union_distance(x, &[a, b], &params, DVec3::ZERO, DVec3::Y).unwrap();
    println!(
        "crease: d {d:e} m (each sphere {d0:e}, s ln 2 = {:e}), n {n:?}",
        s * 2f64.ln()
    );
    assert!((d - (d0 - s * 2f64.ln())).abs() < 1e-15);
    assert!((n - DVec3::Y).length() < 1e-14);
    // Far from one sphere its weight vanishes: the union is the near sphere's distance.
    let x = DVec3::new(-0.16, 0.0, 0.0);
    let (d, _) = union_distance(x, &[a, b], &params, DVec3::ZERO, DVec3::Y).unwrap();
    assert!((d - 0.01).abs() < 1e-12, "{d}");
    // Out of reach of both: none (cutoff = margin + 10 shells).
    let far = DVec3::new(0.0, 0.1 + m + 10.0 * s + 0.01, 0.0);
    assert!(union_distance(far, &[a, b], &params, DVec3::ZERO, DVec3::Y).is_none());
}

#[test]
fn viscous_contact_friction_keeps_exp_of_minus_c_h_of_the_slide() {
    // As below, with Coulomb friction off and contact damping 20 /s: the slide relative to
    // the (still) surface keeps exp(-20 h) of its length; the push out is unchanged.
    let c = 20.0;
    let params = SimParams {
        gravity_mps2: DVec3::ZERO,
        damping_per_s: 0.0,
        collision_margin_m: 0.0,
        friction: 0.0,
        contact_damping_per_s: c,
        ..SimParams::default()
    };
    let step = one_step(params);
    let h = params.internal_step_s();
    let sphere = WorldCollider::place(&EllipsoidCollider::sphere(DVec3::ZERO, 1.0), &HeadPose::IDENTITY);
    let mut pos = [DVec3::new(-1.0, 0.0, 0.0), DVec3::new(0.9995, 0.001, 0.0)];
    let mut prev = [pos[0], DVec3::new(1.0, 0.0, 0.0)];
    let root = pos[0];
    assert!(collide(
        1,
        &mut pos,
        &mut prev,
        std::slice::from_ref(&sphere),
        root,
        DVec3::X,
        &params,
        &step
    ));
    let n = DVec3::new(0.9995, 0.001, 0.0).normalize();
    let rel = n - DVec3::X;
    let tangential = rel - n * rel.dot(n);
    let expect = n - tangential * (1.0 - (-c * h).exp());
    println!(
        "viscous contact: {:?} expected {:?} (kept {:.4})",
        pos[1],
        expect,
        (-c * h).exp()
    );
    assert!((pos[1] - expect).length() < 1e-15);
    // Out of contact nothing happens.
    let mut far = [pos[0], DVec3::new(1.5, 0.0, 0.0)];
    let mut far_prev = far;
    assert!(!collide(
        1,
        &mut far,
        &mut far_prev,
        std::slice::from_ref(&sphere),
        root,
        DVec3::X,
        &params,
        &step
    ));
    assert_eq!(far[1], DVec3::new(1.5, 0.0, 0.0));
}

#[test]
fn contact_removes_approach_and_applies_coulomb_friction() {
    // A free vertex 0.5 mm inside a unit sphere (surface at x = 1), moving with a tangential
    // step of 1 mm along +Y and an approach of 0.5 mm along -X. No gravity, no margin.
    let params = SimParams {
        gravity_mps2: DVec3::ZERO,
        damping_per_s: 0.0,
        collision_margin_m: 0.0,
        friction: 0.5,
        contact_damping_per_s: 0.0,
        ..SimParams::default()
    };
    let step = one_step(params);
    let sphere = WorldCollider::place(&EllipsoidCollider::sphere(DVec3::ZERO, 1.0), &HeadPose::IDENTITY);
    let mut pos = [DVec3::new(-1.0, 0.0, 0.0), DVec3::new(0.9995, 0.001, 0.0)];
    let mut prev = [pos[0], DVec3::new(1.0, 0.0, 0.0)];
    let root = pos[0];
    collide(
        1,
        &mut pos,
        &mut prev,
        std::slice::from_ref(&sphere),
        root,
        DVec3::X,
        &params,
        &step,
    );
    // Depth ~0.5 mm, friction 0.5: at most 0.25 mm of the ~1 mm tangential slide is removed.
    let n = DVec3::new(0.9995, 0.001, 0.0).normalize();
    let depth = 1.0 - DVec3::new(0.9995, 0.001, 0.0).length();
    let pushed = n;
    let rel = pushed - DVec3::X;
    let tangential = rel - n * rel.dot(n);
    let expect = pushed - tangential * (0.5 * depth / tangential.length());
    println!("contact: {:?} expected {:?}", pos[1], expect);
    assert!((pos[1] - expect).length() < 1e-15);
    assert!((pos[1].length() - 1.0).abs() < 1e-6);
    // The approaching normal velocity is gone; the tangential one is reduced, not zeroed.
    let v = pos[1] - prev[1];
    println!(
        "velocity after contact: normal {:e}, tangential {:e}",
        v.dot(n),
        (v - n * v.dot(n)).length()
    );
    assert!(v.dot(n).abs() < 1e-15);
    assert!((v - n * v.dot(n)).length() > 0.5e-3);
}

#[test]
fn ellipsoid_contact_pushes_along_the_normal_to_the_margin() {
    // A rotated ellipsoid (radii 0.07, 0.10, 0.09 m) carried by a rotated, translated head.
    // A vertex 3 mm inside the end of its second axis, at rest: it must leave along that
    // axis to radius + margin (the gradient there is the axis itself), with no velocity.
    let params = SimParams {
        gravity_mps2: DVec3::ZERO,
        damping_per_s: 0.0,
        friction: 0.0,
        ..SimParams::default()
    };
    let step = one_step(params);
    let e = EllipsoidCollider {
        centre_head_m: DVec3::new(0.01, 0.02, -0.03),
        rotation_head: glam::DQuat::from_rotation_x(0.4) * glam::DQuat::from_rotation_z(-0.3),
        radii_m: DVec3::new(0.07, 0.1, 0.09),
    };
    let pose = HeadPose::new(glam::DQuat::from_rotation_y(0.7), DVec3::new(0.2, -0.1, 0.05));
    let c = WorldCollider::place(&e, &pose);
    let axis = pose.transform_vector(glam::DMat3::from_quat(e.rotation_head).y_axis);
    let centre = pose.transform_point(e.centre_head_m);
    let inside = centre + axis * 0.097;
    let mut pos = [centre + axis * 0.5, inside];
    let mut prev = pos;
    let root = pos[0];
    collide(
        1,
        &mut pos,
        &mut prev,
        std::slice::from_ref(&c),
        root,
        axis,
        &params,
        &step,
    );
    let expect = centre + axis * (0.1 + params.collision_margin_m);
    println!(
        "ellipsoid push: {:?} expected {:?} (error {:e} m), exact distance after {:e} m",
        pos[1],
        expect,
        (pos[1] - expect).length(),
        e.signed_distance_m(pose.inverse().transform_point(pos[1]))
    );
    assert!((pos[1] - expect).length() < 1e-12);
    assert!((pos[1] - prev[1]).length() < 1e-12);
    // Off-axis, the first-order push lands within second order of the offset surface: a
    // vertex 2 mm inside near the ellipsoid's shoulder ends within 0.1 mm of the margin.
    let dir = pose
        .transform_vector(glam::DMat3::from_quat(e.rotation_head) * DVec3::new(0.5, 0.6, -0.4).normalize());
    let surface_t = 1.0
        / DVec3::new(
            c.scaled_axes_per_m[0].dot(dir),
            c.scaled_axes_per_m[1].dot(dir),
            c.scaled_axes_per_m[2].dot(dir),
        )
        .length();
    let start = centre + dir * (surface_t - 0.002);
    let before = e.signed_distance_m(pose.inverse().transform_point(start));
    let mut pos = [centre + dir * 0.5, start];
    let mut prev = pos;
    let root = pos[0];
    for _ in 0..COLLISION_PASSES {
        collide(
            1,
            &mut pos,
            &mut prev,
            std::slice::from_ref(&c),
            root,
            dir,
            &params,
            &step,
        );
    }
    let after = e.signed_distance_m(pose.inverse().transform_point(pos[1]));
    println!(
        "off-axis: exact distance {:.4} mm before, {:.4} mm after two passes (margin {} mm)",
        before * 1e3,
        after * 1e3,
        params.collision_margin_m * 1e3
    );
    assert!(before < -0.0015);
    assert!((after - params.collision_margin_m).abs() < 1e-4);
}

#[test]
fn shape_force_sag_is_the_closed_form_at_any_step() {
    // A rigid two-vertex pendulum of length L, rest pose horizontal, with shape stiffness k
    // at the free vertex and gravity g: in equilibrium the tangential force vanishes,
    // g cos(theta) = k L sin(theta), so it hangs at theta = atan(g / (k L)) below the rest
    // pose, whatever the internal step.
    let (l, k, g): (f64, f64, f64) = (0.1, 300.0, 9.81);
    let expect = (g / (k * l)).atan();
    let rest = StrandSet::from_positions(&[[0.0, 0.0, 0.0], [l, 0.0, 0.0]], 2).unwrap();
    for substeps in [1, 4, 16] {
        let params = SimParams {
            substeps,
            damping_per_s: 8.0,
            shape_stiffness_root_per_s2: k,
            shape_stiffness_tip_per_s2: k,
            ..SimParams::default()
        };
        let mut clock = FrameClock::new(HeadPose::IDENTITY, &params);
        let (mut pos, mut prev, mut lambda) =
            ([DVec3::ZERO, DVec3::X * l], [DVec3::ZERO, DVec3::X * l], [0.0; 2]);
        for _ in 0..600 {
            for step in clock.plan_frame(1.0 / 60.0, HeadPose::IDENTITY, &params).steps {
                step_strand(
                    0,
                    &rest,
                    &params,
                    &step,
                    &[],
                    StrandState {
                        positions: &mut pos,
                        previous: &mut prev,
                        lambda: &mut lambda,
                        ftl_correction: &mut [DVec3::ZERO; 2],
                    },
                );
            }
        }
        let theta = (-pos[1].y).atan2(pos[1].x);
        println!(
            "{substeps} substeps: sag angle {theta:.9} rad, closed form {expect:.9} rad (error {:.2e})",
            theta - expect
        );
        assert!((theta - expect).abs() < 1e-6);
    }
}

#[test]
fn shape_force_is_a_backward_euler_spring() {
    // One step of a free vertex displaced 1 cm from its rest target (no gravity, no
    // damping): backward Euler on x'' = k (t - x) from rest gives x1 = x0 + k h^2 (t - x1),
    // i.e. x1 = x0 + (t - x0) k h^2 / (1 + k h^2); then DFTL restores the length.
    let (k, l) = (500.0, 1.0);
    let params = SimParams {
        gravity_mps2: DVec3::ZERO,
        damping_per_s: 0.0,
        shape_stiffness_root_per_s2: k,
        shape_stiffness_tip_per_s2: k,
        ..SimParams::default()
    };
    let step = one_step(params);
    let h = params.internal_step_s();
    let rest = StrandSet::from_positions(&[[0.0, 0.0, 0.0], [l, 0.0, 0.0]], 2).unwrap();
    let x = DVec3::new(l, 0.01, 0.0);
    let (mut pos, mut prev, mut lambda) = ([DVec3::ZERO, x], [DVec3::ZERO, x], [0.0; 2]);
    step_strand(
        0,
        &rest,
        &params,
        &step,
        &[],
        StrandState {
            positions: &mut pos,
            previous: &mut prev,
            lambda: &mut lambda,
            ftl_correction: &mut [DVec3::ZERO; 2],
        },
    );
    let predicted = (x + DVec3::X * l * (k * h * h)) / (1.0 + k * h * h);
    let expect = predicted.normalize() * l;
    println!("shape step: {:?} expected {:?}", pos[1], expect);
    assert!((pos[1] - expect).length() < 1e-15);
    // The stiffness runs linearly from root to tip.
    let p = SimParams {
        shape_stiffness_root_per_s2: 100.0,
        shape_stiffness_tip_per_s2: 10.0,
        ..SimParams::default()
    };
    assert_eq!(shape_stiffness_per_s2(&p, 6, 7), 10.0);
    assert_eq!(shape_stiffness_per_s2(&p, 2, 7), 70.0);
}

#[test]
fn shape_damping_scales_the_velocity_relative_to_the_rest_point() {
    // Still head: a free vertex moving 1 mm per step along +Y keeps exp(-(d + d_s) h) of it
    // through the prediction (no gravity, no shape force), then DFTL restores the length.
    let (d, ds) = (2.0, 5.0);
    let params = SimParams {
        gravity_mps2: DVec3::ZERO,
        damping_per_s: d,
        shape_damping_per_s: ds,
        shape_stiffness_root_per_s2: 0.0,
        shape_stiffness_tip_per_s2: 0.0,
        ..SimParams::default()
    };
    let step = one_step(params);
    let h = params.internal_step_s();
    let rest = two_vertex_strand();
    let (mut pos, mut prev, mut lambda) = (
        [DVec3::ZERO, DVec3::X],
        [DVec3::ZERO, DVec3::new(1.0, -0.001, 0.0)],
        [0.0; 2],
    );
    step_strand(
        0,
        &rest,
        &params,
        &step,
        &[],
        StrandState {
            positions: &mut pos,
            previous: &mut prev,
            lambda: &mut lambda,
            ftl_correction: &mut [DVec3::ZERO; 2],
        },
    );
    let kept = (-(d + ds) * h).exp();
    let expect = DVec3::new(1.0, 0.001 * kept, 0.0).normalize();
    println!("shape damping: {:?} expected {:?} (kept {kept})", pos[1], expect);
    assert!((pos[1] - expect).length() < 1e-15);
}

#[test]
fn velocity_clamp_is_linear() {
    // A vertex moving 10x the limit per step leaves at exactly the limit, same direction.
    let params = SimParams {
        gravity_mps2: DVec3::ZERO,
        damping_per_s: 0.0,
        max_speed_mps: 1.0,
        ..SimParams::default()
    };
    let step = one_step(params);
    let limit = step.max_step_displacement_m;
    let g = SyntheticGuides::with_strands(1);
    let rest = g.strand_set();
    let mut pos: Vec<DVec3> = rest.rest_positions_head_m().to_vec();
    let mut prev = pos.clone();
    let kick = DVec3::new(0.0, 0.0, 10.0 * limit);
    for p in prev.iter_mut().skip(1) {
        *p -= kick;
    }
    let mut lambda = vec![0.0; pos.len()];
    let mut scratch = vec![DVec3::ZERO; pos.len()];
    step_strand(
        0,
        &rest,
        &params,
        &step,
        &[],
        StrandState {
            positions: &mut pos,
            previous: &mut prev,
            lambda: &mut lambda,
            ftl_correction: &mut scratch,
        },
    );
    let worst = (1..pos.len())
        .map(|i| (pos[i] - prev[i]).length())
        .fold(0.0, f64::max);
    println!("clamped step displacement {worst:e} m (limit {limit:e})");
    assert!((worst - limit).abs() < 1e-12);
}
