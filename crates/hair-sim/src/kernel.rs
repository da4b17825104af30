//! One internal step of one strand, in f64. `shaders/sim/step.comp` is a line-by-line f32 mirror
//! of this function: one GPU invocation per strand, sequential along the strand.
//!
//! Order within a step: pin the root to the head-transformed rest root; move the free vertices and
//! their previous positions by the head-motion transfer; Verlet with damping, gravity and wind
//! drag; distance constraints root to tip; collision with friction; linear velocity clamp.

use glam::DVec3;

use crate::strands::DEGENERATE_LENGTH_M;
use crate::wind::air_velocity;
use crate::{SimParams, SolverKind, StepCoefficients, StrandSet};

/// Passes over the collider list per vertex and step.
pub const COLLISION_PASSES: usize = 2;

/// A collider sphere placed in world space for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldSphere {
    /// Centre in world space, m.
    pub centre_m: DVec3,
    /// Radius plus collision margin, m.
    pub contact_radius_m: f64,
}

/// The mutable state of one strand: its V positions, V previous positions and V XPBD multipliers.
pub struct StrandState<'a> {
    /// Positions, m (index 0 is the root).
    pub positions: &'a mut [DVec3],
    /// Positions one step earlier (after any transfer), m.
    pub previous: &'a mut [DVec3],
    /// XPBD multiplier of the constraint ending at each vertex (scratch, reset every step).
    pub lambda: &'a mut [f64],
}

/// Advances strand `strand` by one internal step.
pub fn step_strand(
    strand: usize,
    rest: &StrandSet,
    params: &SimParams,
    step: &StepCoefficients,
    spheres: &[WorldSphere],
    state: StrandState<'_>,
) {
    let StrandState {
        positions: pos,
        previous: prev,
        lambda,
    } = state;
    let vcount = pos.len();
    let base = strand * vcount;
    let root_world = step.head_end.transform_point(rest.rest_positions_head_m()[base]);
    let fallback_dir = step
        .head_end
        .transform_vector(rest.root_directions_head()[strand]);

    if step.teleport {
        for i in 0..vcount {
            pos[i] = step.transfer.transform_point3(pos[i]);
            prev[i] = step.transfer.transform_point3(prev[i]);
        }
        pos[0] = root_world;
        return;
    }

    // Root: kinematic, so its previous position is simply where it was.
    prev[0] = pos[0];
    pos[0] = root_world;

    let air = air_velocity(&params.wind, strand as u32, step.gust);
    for i in 1..vcount {
        let x = step.transfer.transform_point3(pos[i]);
        let p = step.transfer.transform_point3(prev[i]);
        let disp = x - p;
        let mut accel = params.gravity_mps2;
        if params.wind.drag_per_s > 0.0 {
            accel += (air - disp * step.inv_prev_step_per_s) * params.wind.drag_per_s;
        }
        pos[i] = x + disp * step.velocity_scale + accel * step.accel_scale_s2;
        prev[i] = x;
    }

    let rest_len = &rest.rest_lengths_m()[base..base + vcount];
    match params.solver {
        SolverKind::GaussSeidel | SolverKind::Xpbd => {
            let alpha = if params.solver == SolverKind::Xpbd {
                step.xpbd_alpha_tilde
            } else {
                0.0
            };
            lambda.fill(0.0);
            for _ in 0..params.iterations {
                for i in 1..vcount {
                    let w0 = rest.inverse_mass(i - 1);
                    let w1 = rest.inverse_mass(i);
                    let d = pos[i] - pos[i - 1];
                    let len = d.length();
                    let n = if len > DEGENERATE_LENGTH_M {
                        d / len
                    } else {
                        fallback_dir
                    };
                    let c = len - rest_len[i];
                    // w1 = 1 for every free vertex, so the denominator is >= 1.
                    let dl = (-c - alpha * lambda[i]) / (w0 + w1 + alpha);
                    lambda[i] += dl;
                    pos[i - 1] -= n * (w0 * dl);
                    pos[i] += n * (w1 * dl);
                }
            }
        }
        SolverKind::FollowTheLeader => {
            for i in 1..vcount {
                let d = pos[i] - pos[i - 1];
                let len = d.length();
                let n = if len > DEGENERATE_LENGTH_M {
                    d / len
                } else {
                    fallback_dir
                };
                let target = pos[i - 1] + n * rest_len[i];
                let correction = target - pos[i];
                pos[i] = target;
                if i >= 2 {
                    // v_{i-1} -= s d_i / h, expressed on the previous position.
                    prev[i - 1] += correction * params.ftl_velocity_correction;
                }
            }
        }
    }

    for i in 1..vcount {
        // A push out of one sphere can land inside an overlapping one; a second pass settles
        // the common two-sphere case.
        for _ in 0..COLLISION_PASSES {
            for sphere in spheres {
                collide(i, pos, prev, sphere, root_world, fallback_dir, params, step);
            }
        }
    }

    for i in 1..vcount {
        let v = pos[i] - prev[i];
        let len = v.length();
        if len > step.max_step_displacement_m {
            // Linear clamp: the velocity keeps its direction and gets the maximum length.
            prev[i] = pos[i] - v * (step.max_step_displacement_m / len);
        }
    }
}

/// Pushes vertex `i` out of one sphere along the normal, removes its approaching normal velocity
/// relative to the moving surface and applies friction to its tangential displacement.
#[allow(clippy::too_many_arguments)]
fn collide(
    i: usize,
    pos: &mut [DVec3],
    prev: &mut [DVec3],
    sphere: &WorldSphere,
    root_world: DVec3,
    fallback_dir: DVec3,
    params: &SimParams,
    step: &StepCoefficients,
) {
    let r = sphere.contact_radius_m;
    let d = pos[i] - sphere.centre_m;
    let dist = d.length();
    if dist >= r {
        return;
    }
    let n = if dist > DEGENERATE_LENGTH_M {
        d / dist
    } else {
        let to_root = root_world - sphere.centre_m;
        let l = to_root.length();
        if l > DEGENERATE_LENGTH_M {
            to_root / l
        } else {
            fallback_dir
        }
    };
    let depth = r - dist;
    let pushed = sphere.centre_m + n * r;
    // Displacement of the collider surface at this point over the step, in the previous
    // positions' frame (zero for a still head or full head-motion transfer).
    let surface_disp = pushed - step.collider_prev_from_end.transform_point3(pushed);
    let approach_n = (pos[i] - prev[i] - surface_disp).dot(n);
    let rel = pushed - prev[i] - surface_disp;
    let tangential = rel - n * rel.dot(n);
    let t_len = tangential.length();
    let mut out = pushed;
    if t_len > DEGENERATE_LENGTH_M {
        let removed = (params.friction * depth).min(t_len);
        out -= tangential * (removed / t_len);
    }
    // Inelastic contact: after the push the normal relative velocity is what it was if it was
    // leaving the surface, and zero if it was approaching; the push itself adds no velocity.
    let rel_out_n = (out - prev[i] - surface_disp).dot(n);
    prev[i] += n * (rel_out_n - approach_n.max(0.0));
    pos[i] = out;
}

#[cfg(test)]
mod tests {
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
            },
        );
        let drop = 9.81 * h * h;
        let expect = DVec3::new(1.0, -drop, 0.0).normalize();
        println!("one step: {:?} expected {:?}", pos[1], expect);
        assert!((pos[1] - expect).length() < 1e-15);
        assert_eq!(prev[1], DVec3::X);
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
            ..SimParams::default()
        };
        let step = one_step(params);
        let sphere = WorldSphere {
            centre_m: DVec3::ZERO,
            contact_radius_m: 1.0,
        };
        let mut pos = [DVec3::new(-1.0, 0.0, 0.0), DVec3::new(0.9995, 0.001, 0.0)];
        let mut prev = [pos[0], DVec3::new(1.0, 0.0, 0.0)];
        let root = pos[0];
        collide(1, &mut pos, &mut prev, &sphere, root, DVec3::X, &params, &step);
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
            },
        );
        let worst = (1..pos.len())
            .map(|i| (pos[i] - prev[i]).length())
            .fold(0.0, f64::max);
        println!("clamped step displacement {worst:e} m (limit {limit:e})");
        assert!((worst - limit).abs() < 1e-12);
    }
}
