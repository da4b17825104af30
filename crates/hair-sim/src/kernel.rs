//! One internal step of one strand, in f64. `shaders/sim/step.comp` is a line-by-line f32 mirror
//! of this function: one GPU invocation per strand, sequential along the strand.
//!
//! Order within a step: pin the root to the head-transformed rest root; move the free vertices and
//! their previous positions by the head-motion transfer; Verlet with damping, shape damping,
//! gravity, wind drag and the global shape force; the local bending sweep (when on); distance
//! constraints root to tip; collision
//! with Coulomb and viscous friction; the DFTL velocity correction (after the contacts, see
//! below); linear velocity clamp.
//!
//! Pins: a vertex past the root with inverse mass 0 ([`StrandSet::is_pinned`], e.g. the second
//! vertex of every TressFX strand) is kinematic like the root: carried by the head to its rest
//! position, its previous position where it was; no force, constraint, contact, correction or
//! clamp moves it. Follow-the-leader continues from it as from a root.
//!
//! Global shape force (TressFX-style global shape constraint, written as a force): every free
//! vertex `i` of `V` is pulled toward its rest position carried by the head at the step end,
//! `t_i = head_end * rest_i`, with acceleration `k_i (t_i - x_i)`, where the stiffness per unit
//! mass `k_i` (1/s^2) runs linearly from `shape_stiffness_root_per_s2` at the root to
//! `shape_stiffness_tip_per_s2` at the tip (`u = i / (V - 1)`). It is integrated implicitly in the
//! Verlet prediction (backward Euler on the spring): with `a` the step's acceleration factor
//! (`h^2` at a constant step) and `x*` the prediction from gravity, wind and damping,
//! `x = x* + k a (t - x)`, i.e. `x = x* + (t - x*) k a / (1 + k a)`: the TressFX blend toward the
//! target, with its factor derived from a stiffness per second squared. So its effect does not
//! depend on the step: a lone vertex sags exactly `g / k` and swings at `sqrt(k)` rad/s for any
//! `h` (a fixed per-step blend `s` as in TressFX acts as a stiffness `s / h^2` and sags
//! `g h^2 / s`), it is stable for any stiffness, and the implicit step's only trace of `h` is
//! the usual numerical damping of about `k h / 2` (3 /s at the root for the defaults at
//! h = 1/240 s, vanishing as `h` shrinks). An explicit force was tried first: its first swing
//! after release reads as an energy rise in T11's backward-difference energy (an O(h) effect)
//! for root stiffnesses above ~500 /s^2 at h = 1/240 s, too soft to hold the groom's front.
//!
//! Shape damping: the velocity of each free vertex *relative to its head-carried rest point*
//! decays by `exp(-shape_damping h)` per step (step-size independent like the plain damping),
//! which settles swinging about the style without slowing motion with the head. (A linear
//! bending force on the second differences was tried as well: with DFTL it made a stiff mode
//! marginal, pumping energy with all damping off and raising the wind scene's sensitivity to
//! f32 rounding a hundredfold, so it was left out.)

//!
//! Bending (local shape, [`crate::BendModel`]): one sweep root to tip after the prediction. A
//! frame `R` starts as the head's rotation at the step end and is parallel-transported along the
//! strand: segment `j` (vertex `j` to `j + 1`) has the target `t = x_j + R_j e_j`, with `e_j` its
//! rest offset in head space, so each joint keeps its rest turn (a curl its curvature, a spike
//! its lean on the scalp) whatever the strand does above it. After the segment is pulled,
//! `R_{j+1} = arc(R_j e_j, x_{j+1} - x_j) R_j`, the minimal rotation that carries the rest
//! segment onto the current one. The stiffness per unit mass `k` runs linearly from
//! `bend.stiffness_root_per_s2` to `bend.stiffness_tip_per_s2` by the child vertex's place
//! (`u = (j + 1) / (V - 1)`), like the global term, and `s2` is the model's squared step
//! ([`crate::BendModel::blend_step_s2`]).
//! - XPBD: one XPBD step of the vector constraint `C = x_{j+1} - x_j - R_j e_j` with compliance
//!   `1 / k` per unit mass, the parent held as follow-the-leader holds it for the lengths
//!   (`w_j = 0`; the gradient through `R_j` neglected, as in TressFX):
//!   `x_{j+1} += w f (t - x_{j+1})`, `f = k s2 / (w k s2 + 1)`. Swept root to tip, every parent
//!   is final before its child is pulled, so one sweep solves the chain exactly: each joint is
//!   the implicit spring of the global term toward a target that moves with the strand, and a
//!   cantilever sags `atan(g / (k l))` at any step (kernel tests). Moving the parent as well
//!   (the mass-weighted XPBD step) left a 24-vertex curl 34 % of its tip height after 2 s at
//!   the same stiffness: one Gauss-Seidel sweep does not converge that chain. A dashpot
//!   `c = 2 zeta sqrt(k)` (`bend.damping_ratio`) on the child's velocity relative to its
//!   parent's goes into the same implicit step: with `q = x'_{j+1} + (x_j - x'_j)` (primes:
//!   previous positions in the transferred frame) the child moves by
//!   `w (k s2 (t - x_{j+1}) + h c (q - x_{j+1})) / (1 + w (k s2 + h c))`. At rest `q` is the
//!   child itself, so the sag above holds; in motion it damps each joint, which the chain
//!   needs: each joint's spring drives the next with no reaction, a cascade of oscillators of
//!   about one frequency, and undamped (zeta = 0) the shake resonated down 24-vertex curls to
//!   9 m/s at 8 substeps and 17 m/s at 16 (0.56 m/s, the head's own speed, at 4, where the
//!   implicit step's numerical damping hid it; zeta = 0.3 still reached 8 m/s at 16; zeta = 1
//!   holds 0.56 m/s at 4, 8 and 16).
//! - TressFX: its local shape constraint, a fixed blend `s = k h0^2 / (1 + k h0^2)` at the
//!   reference step, the pair moved by inverse-mass shares (half each when both are free):
//!   `x_{j+1} += s w_{j+1} / (w_j + w_{j+1}) (t - x_{j+1})`, `x_j -= s w_j / (w_j + w_{j+1}) (...)`.
//!
//! The distance constraints come after it, so the lengths stay the solver's and bending only
//! turns segments.

use glam::{DMat3, DVec3};

use crate::strands::DEGENERATE_LENGTH_M;
use crate::wind::air_velocity;
use crate::{BendModel, EllipsoidCollider, HeadPose, SimParams, SolverKind, StepCoefficients, StrandSet};

/// Passes over the collider list per vertex and step.
pub const COLLISION_PASSES: usize = 2;

/// A collider placed in world space for one step: its centre, its three scaled axes
/// `w_k = R e_k / r_k` (see [`crate::collider`]) and its largest radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldCollider {
    /// Centre in world space, m.
    pub centre_m: DVec3,
    /// Scaled axes in world space, 1/m.
    pub scaled_axes_per_m: [DVec3; 3],
    /// Largest radius, m: a vertex farther than this plus the margin from the centre is out of
    /// contact (a quick reject before the ellipsoid test).
    pub bounding_radius_m: f64,
}

impl WorldCollider {
    /// `collider` carried by the head at `pose`.
    pub fn place(collider: &EllipsoidCollider, pose: &HeadPose) -> Self {
        let w = collider.scaled_axes_head();
        Self {
            centre_m: pose.transform_point(collider.centre_head_m),
            scaled_axes_per_m: w.map(|a| pose.transform_vector(a)),
            bounding_radius_m: collider.radii_m.max_element(),
        }
    }
}

/// Global shape stiffness of vertex `i` of `vcount` (1/s^2): linear from the root value to the
/// tip value (the GLSL computes the same expression).
pub fn shape_stiffness_per_s2(params: &SimParams, i: usize, vcount: usize) -> f64 {
    root_to_tip(
        params.shape_stiffness_root_per_s2,
        params.shape_stiffness_tip_per_s2,
        i,
        vcount,
    )
}

/// A value running linearly from `root` at vertex 0 to `tip` at vertex `vcount - 1` (the
/// stiffness profile of both shape terms; `root_to_tip` in the GLSL).
fn root_to_tip(root: f64, tip: f64, i: usize, vcount: usize) -> f64 {
    let u = i as f64 / (vcount.max(2) - 1) as f64;
    root + (tip - root) * u
}

/// Local bending stiffness of the segment ending at vertex `i` of `vcount` (1/s^2): linear from
/// the root value to the tip value (the GLSL computes the same expression).
pub fn bend_stiffness_per_s2(params: &SimParams, i: usize, vcount: usize) -> f64 {
    let b = &params.bend;
    root_to_tip(b.stiffness_root_per_s2, b.stiffness_tip_per_s2, i, vcount)
}

/// The minimal rotation taking unit vector `a` onto unit vector `b` (Rodrigues with `v = a x b`,
/// `c = a . b`: `I + [v]x + [v]x^2 / (1 + c)`); for opposite vectors, the half turn about an axis
/// perpendicular to `a`. `shaders/sim/step.comp`'s `rotation_arc` is the same formula in f32.
pub fn rotation_arc(a: DVec3, b: DVec3) -> DMat3 {
    let c = a.dot(b);
    if c < -1.0 + 1e-6 {
        let helper = if a.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let n = a.cross(helper).normalize();
        // 2 n n^T - I.
        return DMat3::from_cols(n * (2.0 * n.x), n * (2.0 * n.y), n * (2.0 * n.z)) - DMat3::IDENTITY;
    }
    let v = a.cross(b);
    let k = 1.0 / (1.0 + c);
    // Columns of I + [v]x + k [v]x^2, [v]x^2 = v v^T - |v|^2 I.
    let vv = v.length_squared();
    let col = |e: DVec3, cross_col: DVec3| e * (1.0 - k * vv) + cross_col + v * (k * v.dot(e));
    DMat3::from_cols(
        col(DVec3::X, DVec3::new(0.0, v.z, -v.y)),
        col(DVec3::Y, DVec3::new(-v.z, 0.0, v.x)),
        col(DVec3::Z, DVec3::new(v.y, -v.x, 0.0)),
    )
}

/// The local bending sweep over one strand's predicted positions (see the module docs).
fn bend_strand(
    base: usize,
    rest: &StrandSet,
    params: &SimParams,
    step: &StepCoefficients,
    pos: &mut [DVec3],
    prev: &[DVec3],
) {
    let vcount = pos.len();
    let s2 = params.bend.model.blend_step_s2(step.step_s);
    let rest_pos = &rest.rest_positions_head_m()[base..base + vcount];
    let mut frame = DMat3::from_quat(step.head_end.rotation);
    for j in 0..vcount - 1 {
        let e = rest_pos[j + 1] - rest_pos[j];
        let rest_dir = frame * e;
        let w0 = rest.inverse_mass(base + j);
        let w1 = rest.inverse_mass(base + j + 1);
        let k = bend_stiffness_per_s2(params, j + 1, vcount);
        if w0 + w1 > 0.0 && k > 0.0 {
            let ks = k * s2;
            let gap = pos[j] + rest_dir - pos[j + 1];
            if params.bend.model == BendModel::TressFx {
                let pull = gap * (ks / (1.0 + ks) / (w0 + w1));
                pos[j + 1] += pull * w1;
                pos[j] -= pull * w0;
            } else {
                // The implicit spring toward the target and dashpot toward the parent's motion
                // (`q`: where the child would be moving with its parent; the root's and a pin's
                // previous positions are not yet carried by the transfer, the free vertices' are).
                let hc = step.step_s * 2.0 * params.bend.damping_ratio * k.sqrt();
                let parent_prev = if w0 == 0.0 {
                    step.transfer.transform_point3(prev[j])
                } else {
                    prev[j]
                };
                let q = prev[j + 1] + (pos[j] - parent_prev);
                let pull = (gap * ks + (q - pos[j + 1]) * hc) * (w1 / (1.0 + w1 * (ks + hc)));
                pos[j + 1] += pull;
            }
        }
        let d = pos[j + 1] - pos[j];
        let (d_len, e_len) = (d.length(), rest_dir.length());
        if d_len > DEGENERATE_LENGTH_M && e_len > DEGENERATE_LENGTH_M {
            frame = rotation_arc(rest_dir / e_len, d / d_len) * frame;
        }
    }
}

/// The mutable state of one strand: its V positions, V previous positions and V XPBD multipliers.
pub struct StrandState<'a> {
    /// Positions, m (index 0 is the root).
    pub positions: &'a mut [DVec3],
    /// Positions one step earlier (after any transfer), m.
    pub previous: &'a mut [DVec3],
    /// XPBD multiplier of the constraint ending at each vertex (scratch, reset every step).
    pub lambda: &'a mut [f64],
    /// DFTL correction of each vertex (scratch of V entries, rewritten every step), applied to
    /// its parent's velocity after the contacts.
    pub ftl_correction: &'a mut [DVec3],
}

/// Advances strand `strand` by one internal step.
pub fn step_strand(
    strand: usize,
    rest: &StrandSet,
    params: &SimParams,
    step: &StepCoefficients,
    colliders: &[WorldCollider],
    state: StrandState<'_>,
) {
    let StrandState {
        positions: pos,
        previous: prev,
        lambda,
        ftl_correction,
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
    let rest_pos = &rest.rest_positions_head_m()[base..base + vcount];
    let pinned = |i: usize| rest.is_pinned(base + i);
    for i in 1..vcount {
        if pinned(i) {
            prev[i] = pos[i];
            pos[i] = step.head_end.transform_point(rest_pos[i]);
            continue;
        }
        let x = step.transfer.transform_point3(pos[i]);
        let p = step.transfer.transform_point3(prev[i]);
        let mut disp = x - p;
        if step.shape_velocity_scale < 1.0 {
            // Shape damping: the velocity relative to the head-carried rest point decays by
            // exp(-shape_damping h). The rest point's displacement over this step (in the
            // transferred frame), rescaled to the previous step's length like `disp`.
            let rest_disp = (step.head_end.transform_point(rest_pos[i])
                - step
                    .transfer
                    .transform_point3(step.head_start.transform_point(rest_pos[i])))
                * step.prev_over_this_step;
            disp = rest_disp + (disp - rest_disp) * step.shape_velocity_scale;
        }
        let mut accel = params.gravity_mps2;
        if params.wind.drag_per_s > 0.0 {
            accel += (air - disp * step.inv_prev_step_per_s) * params.wind.drag_per_s;
        }
        let mut predicted = x + disp * step.velocity_scale + accel * step.accel_scale_s2;
        let k = shape_stiffness_per_s2(params, i, vcount);
        if k > 0.0 {
            // The shape force, integrated implicitly: x = x* + k a (t - x) with a the Verlet
            // acceleration factor, i.e. a blend toward the target by k a / (1 + k a).
            let ka = k * step.accel_scale_s2;
            predicted += (step.head_end.transform_point(rest_pos[i]) - predicted) * (ka / (1.0 + ka));
        }
        pos[i] = predicted;
        prev[i] = x;
    }

    if params.bend.is_active() {
        bend_strand(base, rest, params, step, pos, prev);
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
                    let w0 = rest.inverse_mass(base + i - 1);
                    let w1 = rest.inverse_mass(base + i);
                    if w0 + w1 == 0.0 {
                        continue;
                    }
                    let d = pos[i] - pos[i - 1];
                    let len = d.length();
                    let n = if len > DEGENERATE_LENGTH_M {
                        d / len
                    } else {
                        fallback_dir
                    };
                    let c = len - rest_len[i];
                    // Two pins hold their segment; otherwise the denominator is > 0.
                    let dl = (-c - alpha * lambda[i]) / (w0 + w1 + alpha);
                    lambda[i] += dl;
                    pos[i - 1] -= n * (w0 * dl);
                    pos[i] += n * (w1 * dl);
                }
            }
        }
        SolverKind::FollowTheLeader => {
            for i in 1..vcount {
                if pinned(i) {
                    ftl_correction[i] = DVec3::ZERO;
                    continue;
                }
                let d = pos[i] - pos[i - 1];
                let len = d.length();
                let n = if len > DEGENERATE_LENGTH_M {
                    d / len
                } else {
                    fallback_dir
                };
                let target = pos[i - 1] + n * rest_len[i];
                ftl_correction[i] = target - pos[i];
                pos[i] = target;
            }
        }
    }

    for i in (1..vcount).filter(|&i| !pinned(i)) {
        // The first-order push out of an ellipsoid is not exact far inside it; a second pass
        // settles it.
        for _ in 0..COLLISION_PASSES {
            collide(i, pos, prev, colliders, root_world, fallback_dir, params, step);
        }
    }

    // DFTL velocity correction, v_{i-1} -= s d_i / h, expressed on the previous position. After
    // the contacts, so a contact judges approach and slide on the vertex's own motion: applied
    // before them, the correction's pseudo-velocity (which the next step's projection takes
    // back) flipped contacts between approaching and leaving, and resting hair never settled
    // (2.4e-4 m second difference after 10 s on the head, 494 vertices above 1e-4 m/s).
    if params.solver == SolverKind::FollowTheLeader {
        for i in (2..vcount).filter(|&i| !pinned(i - 1)) {
            prev[i - 1] += ftl_correction[i] * params.ftl_velocity_correction;
        }
    }

    for i in (1..vcount).filter(|&i| !pinned(i)) {
        let v = pos[i] - prev[i];
        let len = v.length();
        if len > step.max_step_displacement_m {
            // Linear clamp: the velocity keeps its direction and gets the maximum length.
            prev[i] = pos[i] - v * (step.max_step_displacement_m / len);
        }
    }
}

/// How far beyond the shell a collider still enters the smooth union, in shells: its weight
/// there is exp(-10) = 4.5e-5, so its entry moves the union surface by 0.1 um at a 2 mm shell.
pub const UNION_CUTOFF_SHELLS: f64 = 10.0;

/// How far beyond a collider's surface a vertex still feels it (m): the margin plus the smooth
/// union's cutoff, the reach of the contact test's quick reject (and of the broadphase grid).
pub fn contact_reach_m(params: &SimParams) -> f64 {
    params.collision_margin_m + UNION_CUTOFF_SHELLS * params.contact_shell_m
}

/// First-order signed distance of `x` to one placed ellipsoid (m, negative inside) and the
/// outward unit normal, or `None` when the collider is out of reach (`reach_m` beyond its
/// bounding sphere). At the centre the normal points toward the root (or along the rest
/// direction) and the distance is that of the surface point on that ray.
fn ellipsoid_distance(
    x: DVec3,
    collider: &WorldCollider,
    reach_m: f64,
    root_world: DVec3,
    fallback_dir: DVec3,
) -> Option<(f64, DVec3)> {
    let d = x - collider.centre_m;
    let reach = collider.bounding_radius_m + reach_m;
    if d.length_squared() >= reach * reach {
        return None;
    }
    let [w0, w1, w2] = collider.scaled_axes_per_m;
    let u = DVec3::new(w0.dot(d), w1.dot(d), w2.dot(d));
    let g = u.length();
    // g times the gradient of g.
    let grad = w0 * u.x + w1 * u.y + w2 * u.z;
    let grad_len = grad.length();
    if d.length() > DEGENERATE_LENGTH_M && grad_len > 0.0 {
        // (g - 1) / |grad g|.
        Some(((g - 1.0) * g / grad_len, grad / grad_len))
    } else {
        let to_root = root_world - collider.centre_m;
        let l = to_root.length();
        let n = if l > DEGENERATE_LENGTH_M {
            to_root / l
        } else {
            fallback_dir
        };
        let un = DVec3::new(w0.dot(n), w1.dot(n), w2.dot(n)).length();
        Some((-1.0 / un, n))
    }
}

/// The colliders' smooth union at `x`: `D = -s ln sum_k exp(-d_k / s)` with `s` the contact
/// shell (a log-sum-exp, accumulated with a running maximum so it stays finite in f32 deep
/// inside) and the normal as the same weights' blend of the ellipsoid normals. With one collider
/// in reach it is that collider's distance and normal exactly; where two ellipsoids meet, the
/// crease is filled by at most `s ln 2`, so a vertex there gets one push along one smooth normal
/// instead of alternate pushes along two (which chattered: vertices in the creases of the head's
/// ellipsoids never came to rest). `None` when nothing is within reach.
pub fn union_distance(
    x: DVec3,
    colliders: &[WorldCollider],
    params: &SimParams,
    root_world: DVec3,
    fallback_dir: DVec3,
) -> Option<(f64, DVec3)> {
    let m = params.collision_margin_m;
    let shell = params.contact_shell_m;
    let cutoff = contact_reach_m(params);
    // Running log-sum-exp of -(d_k - m) / shell: max exponent, scaled weight sum and normal sum.
    let mut acc: Option<(f64, f64, DVec3)> = None;
    for collider in colliders {
        let Some((d, n)) = ellipsoid_distance(x, collider, cutoff, root_world, fallback_dir) else {
            continue;
        };
        if d >= cutoff {
            continue;
        }
        if shell <= 0.0 {
            // Hard union: the deepest collider.
            if acc.is_none_or(|(best, _, _)| d < best) {
                acc = Some((d, 1.0, n));
            }
            continue;
        }
        let e = -(d - m) / shell;
        acc = Some(match acc {
            None => (e, 1.0, n),
            Some((top, sum, sum_n)) if e > top => {
                let k = (top - e).exp();
                (e, sum * k + 1.0, sum_n * k + n)
            }
            Some((top, sum, sum_n)) => {
                let k = (e - top).exp();
                (top, sum + k, sum_n + n * k)
            }
        });
    }
    let (top, sum, sum_n) = acc?;
    let d = if shell <= 0.0 {
        top
    } else {
        m - shell * (top + sum.ln())
    };
    let len = sum_n.length();
    let n = if len > DEGENERATE_LENGTH_M {
        sum_n / len
    } else {
        fallback_dir
    };
    Some((d, n))
}

/// Pushes vertex `i` out of the colliders' smooth union (to the margin along the union normal),
/// removes its approaching normal velocity relative to the moving surface, and applies friction
/// to its tangential displacement: Coulomb (bounded by the push depth) while touching, and viscous
/// (`contact_damping`) fading from full at the margin to none at the margin plus the contact
/// shell, so the step stays continuous as a vertex comes and goes. Returns whether the vertex
/// was touching (inside the margin).
#[allow(clippy::too_many_arguments)]
fn collide(
    i: usize,
    pos: &mut [DVec3],
    prev: &mut [DVec3],
    colliders: &[WorldCollider],
    root_world: DVec3,
    fallback_dir: DVec3,
    params: &SimParams,
    step: &StepCoefficients,
) -> bool {
    let m = params.collision_margin_m;
    let shell = params.contact_shell_m;
    let Some((dist, n)) = union_distance(pos[i], colliders, params, root_world, fallback_dir) else {
        return false;
    };
    if dist >= m + shell {
        return false;
    }
    let touching = dist < m;
    let depth = (m - dist).max(0.0);
    let pushed = pos[i] + n * depth;
    let surface_disp = pushed - step.collider_prev_from_end.transform_point3(pushed);
    let approach_n = (pos[i] - prev[i] - surface_disp).dot(n);
    let rel = pushed - prev[i] - surface_disp;
    let tangential = rel - n * rel.dot(n);
    let t_len = tangential.length();
    let mut out = pushed;
    if t_len > DEGENERATE_LENGTH_M {
        let coulomb = params.friction * depth;
        let fade = if shell > 0.0 {
            ((m + shell - dist) / shell).min(1.0)
        } else {
            1.0
        };
        let viscous = t_len * (1.0 - step.contact_tangent_scale) * fade;
        let removed = (coulomb + viscous).min(t_len);
        out -= tangential * (removed / t_len);
    }
    if touching {
        // Inelastic contact: after the push the normal relative velocity is what it was if it
        // was leaving the surface, and zero if it was approaching; the push adds no velocity.
        let rel_out_n = (out - prev[i] - surface_disp).dot(n);
        prev[i] += n * (rel_out_n - approach_n.max(0.0));
    }
    pos[i] = out;
    touching
}

#[cfg(test)]
mod bend_tests;
#[cfg(test)]
mod tests;
