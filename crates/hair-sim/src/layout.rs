//! GPU data layout of `shaders/sim/step.comp`: std430 storage buffers and a 4-byte push
//! constant. Every struct shared with GLSL is checked against the SPIR-V by reflection tests
//! (`vk_core::reflect::check_struct`), and the bindings by `check_bindings` against
//! [`SIM_BINDINGS`].
//!
//! | binding | kind | GLSL | Rust element |
//! |---|---|---|---|
//! | 0 | SSBO rw | `positions.data[]`: vec4 (xyz m, w inverse mass, 0 at roots) | `[f32; 4]` |
//! | 1 | SSBO rw | `prev_positions.data[]`: vec4 (xyz m, w 0) | `[f32; 4]` |
//! | 2 | SSBO r | `rest_lengths.data[]`: float (m, to the previous vertex; 0 at roots) | `f32` |
//! | 3 | SSBO r | `roots.data[]`: `RootRest` (one per strand) | [`GpuRootRest`] |
//! | 4 | SSBO r | `colliders.data[]`: `Collider` (head-space centre and scaled axes) | [`GpuCollider`] |
//! | 5 | SSBO rw | `xpbd_lambda.data[]`: float (scratch per vertex; Gauss-Seidel/XPBD) | `f32` |
//! | 6 | SSBO r | `steps.data[]`: `SimStep` (one per internal step of the frame) | [`SimStepUniforms`] |
//! | 7 | SSBO r | `rest_positions.data[]`: vec4 (xyz rest position in head space m, w 0) | `[f32; 4]` |
//! | 8 | SSBO r | `grid`: the collision broadphase (header, per-cell ranges, collider indices) | `u32` words of [`crate::broadphase::ColliderGrid::gpu_words`] |
//! | push | 4 bytes | `SimPush { uint step_index; }` | [`SimPush`] |
//!
//! Vertex `v` of strand `s` is element `s * vertices_per_strand + v` (guide-major). Workgroup
//! size [`SIM_WORKGROUP_SIZE`], [`SimLayout::lanes`] invocations per strand (specialization
//! constant 0; 1 per strand); dispatch `vk_core::group_count(strand_count, 64 / lanes)` groups
//! (rounded up) and the shader bounds-checks.
//! A frame of K internal steps writes K `SimStep`s once and records K dispatches with
//! `step_index` 0..K.

use bytemuck::{Pod, Zeroable};
use glam::{DAffine3, DMat4};
use vk_core::pipeline::{BindingDesc, DescriptorKind};

use crate::{HeadPose, SimParams, SolverKind, StepCoefficients};

/// Local size X of `step.comp`.
pub const SIM_WORKGROUP_SIZE: u32 = 64;

/// Most vertices per strand the vertex-lane layout takes: its shared arrays (2 x 16 bytes a
/// vertex) stay within Vulkan's guaranteed 16 KiB of workgroup memory.
pub const MAX_LANE_LAYOUT_VERTICES: u32 = 512;

/// How `step.comp`'s invocations map onto the strands (the same operations on every vertex in
/// either; `nalu bench sim` times both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SimLayout {
    /// One invocation per strand walks its vertices.
    #[default]
    PerStrand,
    /// [`SimLayout::lanes`] invocations per strand share its per-vertex work (prediction,
    /// contacts, velocity correction); the constraint chain runs on the first.
    VertexLanes,
}

impl SimLayout {
    /// Invocations per strand for strands of `vertices_per_strand` vertices: 1, or the vertex
    /// count rounded up to a power of two, at most [`SIM_WORKGROUP_SIZE`].
    pub fn lanes(self, vertices_per_strand: u32) -> u32 {
        match self {
            Self::PerStrand => 1,
            Self::VertexLanes => vertices_per_strand
                .max(1)
                .next_power_of_two()
                .min(SIM_WORKGROUP_SIZE),
        }
    }

    /// `step.comp`'s specialization constants: (0, lanes), (1, vertices a workgroup's shared
    /// arrays hold: those of its strands in the vertex-lane layout, 1 (unused) per strand).
    pub fn spec_constants(self, vertices_per_strand: u32) -> [(u32, u32); 2] {
        let lanes = self.lanes(vertices_per_strand);
        let shared = match self {
            Self::PerStrand => 1,
            Self::VertexLanes => (SIM_WORKGROUP_SIZE / lanes * vertices_per_strand).max(1),
        };
        [(0, lanes), (1, shared)]
    }

    /// Workgroups per dispatch for `strand_count` strands.
    pub fn group_count(self, strand_count: u32, vertices_per_strand: u32) -> u32 {
        dispatch_group_count(strand_count, SIM_WORKGROUP_SIZE / self.lanes(vertices_per_strand))
    }
}

/// `SimStepUniforms::flags` bit: this step is a teleport (rigid move of every vertex only).
pub const FLAG_TELEPORT: u32 = 1;
/// `SimStepUniforms::flags` bit: test every collider, not the vertex's broadphase cell (the
/// baseline [`crate::SimGpu::set_broadphase`] selects; the same result).
pub const FLAG_ALL_COLLIDERS: u32 = 2;

/// The descriptor bindings of `step.comp` (set 0, push descriptors), in binding order; the
/// names are the GLSL instance names.
pub const SIM_BINDINGS: &[BindingDesc] = &[
    BindingDesc {
        binding: 0,
        kind: DescriptorKind::StorageBuffer,
        name: "positions",
    },
    BindingDesc {
        binding: 1,
        kind: DescriptorKind::StorageBuffer,
        name: "prev_positions",
    },
    BindingDesc {
        binding: 2,
        kind: DescriptorKind::StorageBuffer,
        name: "rest_lengths",
    },
    BindingDesc {
        binding: 3,
        kind: DescriptorKind::StorageBuffer,
        name: "roots",
    },
    BindingDesc {
        binding: 4,
        kind: DescriptorKind::StorageBuffer,
        name: "colliders",
    },
    BindingDesc {
        binding: 5,
        kind: DescriptorKind::StorageBuffer,
        name: "xpbd_lambda",
    },
    BindingDesc {
        binding: 6,
        kind: DescriptorKind::StorageBuffer,
        name: "steps",
    },
    BindingDesc {
        binding: 7,
        kind: DescriptorKind::StorageBuffer,
        name: "rest_positions",
    },
    BindingDesc {
        binding: 8,
        kind: DescriptorKind::StorageBuffer,
        name: "grid",
    },
];

/// Workgroups needed for `count` invocations in groups of `group_size`, rounded up (228 strands in
/// groups of 64 need 4 groups, not 3): `vk_core::group_count`, except that a zero group size
/// yields 0 rather than dividing by zero.
pub fn dispatch_group_count(count: u32, group_size: u32) -> u32 {
    if group_size == 0 {
        return 0;
    }
    vk_core::group_count(count, group_size)
}

/// Push constants of `step.comp`. GLSL: `layout(push_constant) uniform SimPush { uint
/// step_index; }` (4 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct SimPush {
    /// Element of binding 6 (`steps.data[]`) this dispatch runs.
    pub step_index: u32,
}

/// Per-strand root data, binding 3. GLSL: `struct RootRest { vec4 position_head; vec4
/// direction_head; };` (32 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuRootRest {
    /// Root rest position in head space, m (w = 1).
    pub position_head: [f32; 4],
    /// Unit rest direction of the first segment in head space (w = 0).
    pub direction_head: [f32; 4],
}

/// One ellipsoid collider, binding 4. GLSL: `struct Collider { vec4 centre_head; vec4
/// scaled_axes[3]; };` (64 bytes, array stride 16). `scaled_axes[k].xyz` is the ellipsoid's k-th
/// axis in head space divided by its k-th radius (1/m), `w` that radius (m, informative); see
/// [`crate::collider`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuCollider {
    /// xyz: centre in head space, m; w: largest radius, m (the shader's quick reject).
    pub centre_head: [f32; 4],
    /// Scaled axes (xyz, 1/m) and radii (w, m).
    pub scaled_axes: [[f32; 4]; 3],
}

/// One internal step's data: an element of binding 6 (`struct SimStep` in a std430
/// `readonly buffer Steps { SimStep data[]; } steps`), 416 bytes, which is also the std430 array
/// stride (a multiple of the struct's 16-byte alignment). The name predates the move from a
/// uniform block to a storage buffer; every member sits at an offset std140 would give too.
///
/// ```glsl
/// mat4  head_start;              //   0 world-from-head at step start
/// mat4  head_end;                //  64 world-from-head at step end (roots pin to it)
/// mat4  transfer;                // 128 rigid motion applied to free vertices (all on teleport)
/// mat4  collider_prev_from_end;  // 192 end-of-step surface point -> start, prev-position frame
/// vec4  gravity_mps2;            // 256 xyz world gravity, w 0
/// vec4  wind_mps;                // 272 xyz mean air velocity, w gust amplitude (m/s)
/// uint  strand_count;            // 288
/// uint  vertices_per_strand;     // 292
/// uint  collider_count;          // 296
/// uint  solver_kind;             // 300 0 Gauss-Seidel, 1 XPBD, 2 DFTL
/// uint  iterations;              // 304
/// uint  flags;                   // 308 bit 0 teleport
/// uint  gust_key;                // 312
/// float gust_fraction;           // 316
/// float step_s;                  // 320
/// float inv_prev_step_per_s;     // 324
/// float velocity_scale;          // 328
/// float accel_scale_s2;          // 332
/// float wind_drag_per_s;         // 336
/// float friction;                // 340
/// float collision_margin_m;      // 344
/// float xpbd_alpha_tilde;        // 348
/// float ftl_velocity_correction; // 352
/// float max_step_displacement_m; // 356
/// float shape_stiffness_root_per_s2; // 360
/// float shape_stiffness_tip_per_s2;  // 364
/// float shape_velocity_scale;        // 368 exp(-shape_damping h)
/// float prev_over_this_step;         // 372 h_prev / h
/// float contact_tangent_scale;       // 376 exp(-contact_damping h)
/// float contact_shell_m;             // 380
/// uint  bend_model;                  // 384 BendModel as u32 (0 off)
/// float bend_stiffness_root_per_s2;  // 388
/// float bend_stiffness_tip_per_s2;   // 392
/// float bend_step_s2;                // 396 BendModel::blend_step_s2
/// float bend_damping_ratio;          // 400 BendParams::damping_ratio
/// float pad0, pad1, pad2;            // 404..416 (size 416)
/// ```
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SimStepUniforms {
    /// World-from-head at step start, column-major.
    pub head_start: [[f32; 4]; 4],
    /// World-from-head at step end, column-major.
    pub head_end: [[f32; 4]; 4],
    /// Head-motion transfer (or teleport) rigid motion, column-major.
    pub transfer: [[f32; 4]; 4],
    /// See [`StepCoefficients::collider_prev_from_end`], column-major.
    pub collider_prev_from_end: [[f32; 4]; 4],
    /// Gravity, m/s^2 (w 0).
    pub gravity_mps2: [f32; 4],
    /// Mean wind m/s (xyz) and gust amplitude m/s (w).
    pub wind_mps: [f32; 4],
    /// Number of strands N (invocations past it return at once).
    pub strand_count: u32,
    /// Vertices per strand V.
    pub vertices_per_strand: u32,
    /// Entries used in the collider buffer.
    pub collider_count: u32,
    /// [`SolverKind`] as u32.
    pub solver_kind: u32,
    /// Constraint sweeps per step.
    pub iterations: u32,
    /// Bit set of `FLAG_*`.
    pub flags: u32,
    /// Gust noise key.
    pub gust_key: u32,
    /// Gust noise fraction in [0, 1).
    pub gust_fraction: f32,
    /// Step length h, s.
    pub step_s: f32,
    /// 1 / previous step length, 1/s.
    pub inv_prev_step_per_s: f32,
    /// Verlet velocity factor.
    pub velocity_scale: f32,
    /// Verlet acceleration factor, s^2.
    pub accel_scale_s2: f32,
    /// Wind drag rate, 1/s.
    pub wind_drag_per_s: f32,
    /// Friction coefficient.
    pub friction: f32,
    /// Collision margin, m.
    pub collision_margin_m: f32,
    /// XPBD compliance / h^2 (0 unless XPBD).
    pub xpbd_alpha_tilde: f32,
    /// DFTL velocity correction factor.
    pub ftl_velocity_correction: f32,
    /// Velocity clamp as a displacement per step, m.
    pub max_step_displacement_m: f32,
    /// Global shape stiffness at the root, 1/s^2.
    pub shape_stiffness_root_per_s2: f32,
    /// Global shape stiffness at the tip, 1/s^2.
    pub shape_stiffness_tip_per_s2: f32,
    /// Shape damping factor per step on the velocity relative to the head-carried rest pose.
    pub shape_velocity_scale: f32,
    /// h_prev / h.
    pub prev_over_this_step: f32,
    /// Share of a contact's tangential slide kept per step, exp(-contact_damping h).
    pub contact_tangent_scale: f32,
    /// Contact shell (smooth-union blend radius and friction fade width), m.
    pub contact_shell_m: f32,
    /// [`crate::BendModel`] as u32; 0 (off) also when both stiffnesses are 0.
    pub bend_model: u32,
    /// Local bending stiffness at the root, 1/s^2.
    pub bend_stiffness_root_per_s2: f32,
    /// Local bending stiffness at the tip, 1/s^2.
    pub bend_stiffness_tip_per_s2: f32,
    /// The squared step the bending blend is derived from, s^2
    /// ([`crate::BendModel::blend_step_s2`]).
    pub bend_step_s2: f32,
    /// The bending joints' damping ratio ([`crate::BendParams::damping_ratio`]).
    pub bend_damping_ratio: f32,
    /// Padding to the 16-byte multiple (416 bytes): the std430 array stride.
    pub pad0: f32,
    /// Padding.
    pub pad1: f32,
    /// Padding.
    pub pad2: f32,
}

fn mat4_f32(m: DMat4) -> [[f32; 4]; 4] {
    let c = m.to_cols_array_2d();
    c.map(|col| col.map(|v| v as f32))
}

fn affine_f32(a: &DAffine3) -> [[f32; 4]; 4] {
    mat4_f32(DMat4::from(*a))
}

fn pose_f32(p: &HeadPose) -> [[f32; 4]; 4] {
    mat4_f32(DMat4::from_rotation_translation(p.rotation, p.translation_m))
}

impl SimStepUniforms {
    /// The step data for one planned step (f64 coefficients rounded to f32).
    pub fn from_step(
        params: &SimParams,
        step: &StepCoefficients,
        strand_count: u32,
        vertices_per_strand: u32,
        collider_count: u32,
    ) -> Self {
        let g = params.gravity_mps2;
        let w = params.wind.velocity_mps;
        Self {
            head_start: pose_f32(&step.head_start),
            head_end: pose_f32(&step.head_end),
            transfer: affine_f32(&step.transfer),
            collider_prev_from_end: affine_f32(&step.collider_prev_from_end),
            gravity_mps2: [g.x as f32, g.y as f32, g.z as f32, 0.0],
            wind_mps: [
                w.x as f32,
                w.y as f32,
                w.z as f32,
                params.wind.turbulence_mps as f32,
            ],
            strand_count,
            vertices_per_strand,
            collider_count,
            solver_kind: params.solver as u32,
            iterations: params.iterations,
            flags: if step.teleport { FLAG_TELEPORT } else { 0 },
            gust_key: step.gust.key,
            gust_fraction: step.gust.fraction as f32,
            step_s: step.step_s as f32,
            inv_prev_step_per_s: step.inv_prev_step_per_s as f32,
            velocity_scale: step.velocity_scale as f32,
            accel_scale_s2: step.accel_scale_s2 as f32,
            wind_drag_per_s: params.wind.drag_per_s as f32,
            friction: params.friction as f32,
            collision_margin_m: params.collision_margin_m as f32,
            xpbd_alpha_tilde: if params.solver == SolverKind::Xpbd {
                step.xpbd_alpha_tilde as f32
            } else {
                0.0
            },
            ftl_velocity_correction: params.ftl_velocity_correction as f32,
            max_step_displacement_m: step.max_step_displacement_m as f32,
            shape_stiffness_root_per_s2: params.shape_stiffness_root_per_s2 as f32,
            shape_stiffness_tip_per_s2: params.shape_stiffness_tip_per_s2 as f32,
            shape_velocity_scale: step.shape_velocity_scale as f32,
            prev_over_this_step: step.prev_over_this_step as f32,
            contact_tangent_scale: step.contact_tangent_scale as f32,
            contact_shell_m: params.contact_shell_m as f32,
            bend_model: if params.bend.is_active() {
                params.bend.model as u32
            } else {
                0
            },
            bend_stiffness_root_per_s2: params.bend.stiffness_root_per_s2 as f32,
            bend_stiffness_tip_per_s2: params.bend.stiffness_tip_per_s2 as f32,
            bend_step_s2: params.bend.model.blend_step_s2(step.step_s) as f32,
            bend_damping_ratio: params.bend.damping_ratio as f32,
            pad0: 0.0,
            pad1: 0.0,
            pad2: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    #[test]
    fn dispatch_rounds_up() {
        assert_eq!(dispatch_group_count(762, 64), 12);
        assert_eq!(dispatch_group_count(228, 64), 4);
        assert_eq!(dispatch_group_count(768, 64), 12);
        assert_eq!(dispatch_group_count(769, 64), 13);
        assert_eq!(dispatch_group_count(0, 64), 0);
        assert_eq!(dispatch_group_count(1, 64), 1);
        assert_eq!(dispatch_group_count(5, 0), 0);
        // Vertex lanes: 7 vertices -> 8 lanes, 8 strands a group; 100 -> 64 lanes, 1 strand.
        assert_eq!(SimLayout::VertexLanes.lanes(7), 8);
        assert_eq!(SimLayout::VertexLanes.group_count(762, 7), 96);
        assert_eq!(SimLayout::VertexLanes.spec_constants(7), [(0, 8), (1, 56)]);
        assert_eq!(SimLayout::VertexLanes.spec_constants(100), [(0, 64), (1, 100)]);
        assert_eq!(SimLayout::VertexLanes.group_count(5, 100), 5);
        assert_eq!(SimLayout::PerStrand.group_count(762, 7), 12);
        assert_eq!(SimLayout::PerStrand.spec_constants(7), [(0, 1), (1, 1)]);
    }

    #[test]
    fn root_and_collider_layout() {
        assert_eq!(size_of::<GpuRootRest>(), 32);
        assert_eq!(offset_of!(GpuRootRest, direction_head), 16);
        assert_eq!(size_of::<GpuCollider>(), 64);
        assert_eq!(offset_of!(GpuCollider, scaled_axes), 16);
        assert_eq!(size_of::<SimPush>(), 4);
    }

    #[test]
    fn uniform_layout_matches_glsl_offsets() {
        assert_eq!(size_of::<SimStepUniforms>(), 416);
        assert_eq!(offset_of!(SimStepUniforms, head_end), 64);
        assert_eq!(offset_of!(SimStepUniforms, transfer), 128);
        assert_eq!(offset_of!(SimStepUniforms, collider_prev_from_end), 192);
        assert_eq!(offset_of!(SimStepUniforms, gravity_mps2), 256);
        assert_eq!(offset_of!(SimStepUniforms, wind_mps), 272);
        assert_eq!(offset_of!(SimStepUniforms, strand_count), 288);
        assert_eq!(offset_of!(SimStepUniforms, vertices_per_strand), 292);
        assert_eq!(offset_of!(SimStepUniforms, collider_count), 296);
        assert_eq!(offset_of!(SimStepUniforms, solver_kind), 300);
        assert_eq!(offset_of!(SimStepUniforms, iterations), 304);
        assert_eq!(offset_of!(SimStepUniforms, flags), 308);
        assert_eq!(offset_of!(SimStepUniforms, gust_key), 312);
        assert_eq!(offset_of!(SimStepUniforms, gust_fraction), 316);
        assert_eq!(offset_of!(SimStepUniforms, step_s), 320);
        assert_eq!(offset_of!(SimStepUniforms, inv_prev_step_per_s), 324);
        assert_eq!(offset_of!(SimStepUniforms, velocity_scale), 328);
        assert_eq!(offset_of!(SimStepUniforms, accel_scale_s2), 332);
        assert_eq!(offset_of!(SimStepUniforms, wind_drag_per_s), 336);
        assert_eq!(offset_of!(SimStepUniforms, friction), 340);
        assert_eq!(offset_of!(SimStepUniforms, collision_margin_m), 344);
        assert_eq!(offset_of!(SimStepUniforms, xpbd_alpha_tilde), 348);
        assert_eq!(offset_of!(SimStepUniforms, ftl_velocity_correction), 352);
        assert_eq!(offset_of!(SimStepUniforms, max_step_displacement_m), 356);
        assert_eq!(offset_of!(SimStepUniforms, shape_stiffness_root_per_s2), 360);
        assert_eq!(offset_of!(SimStepUniforms, shape_stiffness_tip_per_s2), 364);
        assert_eq!(offset_of!(SimStepUniforms, shape_velocity_scale), 368);
        assert_eq!(offset_of!(SimStepUniforms, prev_over_this_step), 372);
        assert_eq!(offset_of!(SimStepUniforms, contact_tangent_scale), 376);
        assert_eq!(offset_of!(SimStepUniforms, contact_shell_m), 380);
        assert_eq!(offset_of!(SimStepUniforms, bend_model), 384);
        assert_eq!(offset_of!(SimStepUniforms, bend_stiffness_root_per_s2), 388);
        assert_eq!(offset_of!(SimStepUniforms, bend_stiffness_tip_per_s2), 392);
        assert_eq!(offset_of!(SimStepUniforms, bend_step_s2), 396);
        assert_eq!(offset_of!(SimStepUniforms, bend_damping_ratio), 400);
    }

    /// Every member of a struct as (name, offset) for `check_struct`, from `offset_of!`.
    macro_rules! members {
        ($ty:ty: $($field:ident),* $(,)?) => {
            &[$((stringify!($field), offset_of!($ty, $field))),*]
        };
    }

    #[test]
    fn bindings_match_the_spirv() {
        let r = vk_core::reflect::check_bindings(crate::shaders::STEP_COMP, SIM_BINDINGS);
        println!("step.comp bindings vs SIM_BINDINGS: {r:?}");
        r.unwrap();
    }

    #[test]
    fn shared_structs_match_the_spirv() {
        let spirv = crate::shaders::STEP_COMP;
        let step: &[(&str, usize)] = members!(SimStepUniforms:
            head_start, head_end, transfer, collider_prev_from_end, gravity_mps2, wind_mps,
            strand_count, vertices_per_strand, collider_count, solver_kind, iterations, flags,
            gust_key, gust_fraction, step_s, inv_prev_step_per_s, velocity_scale, accel_scale_s2,
            wind_drag_per_s, friction, collision_margin_m, xpbd_alpha_tilde,
            ftl_velocity_correction, max_step_displacement_m, shape_stiffness_root_per_s2,
            shape_stiffness_tip_per_s2, shape_velocity_scale, prev_over_this_step,
            contact_tangent_scale, contact_shell_m, bend_model, bend_stiffness_root_per_s2,
            bend_stiffness_tip_per_s2, bend_step_s2, bend_damping_ratio, pad0, pad1, pad2,
        );
        let root: &[(&str, usize)] = members!(GpuRootRest: position_head, direction_head);
        let push: &[(&str, usize)] = members!(SimPush: step_index);
        let collider: &[(&str, usize)] = members!(GpuCollider: centre_head, scaled_axes);
        for (name, expected, size) in [
            ("SimStep", step, size_of::<SimStepUniforms>()),
            ("Collider", collider, size_of::<GpuCollider>()),
            ("RootRest", root, size_of::<GpuRootRest>()),
            ("SimPush", push, size_of::<SimPush>()),
        ] {
            let r = vk_core::reflect::check_struct(spirv, name, expected, size);
            println!("{name}: {} members, {size} bytes: {r:?}", expected.len());
            r.unwrap();
        }
    }

    #[test]
    fn a_wrong_offset_is_caught() {
        // The check itself must be able to fail: shift one member by 4 bytes.
        let wrong = [("position_head", 0), ("direction_head", 20)];
        let r = vk_core::reflect::check_struct(
            crate::shaders::STEP_COMP,
            "RootRest",
            &wrong,
            size_of::<GpuRootRest>(),
        );
        println!("deliberately wrong RootRest layout: {r:?}");
        assert!(r.is_err());
    }
}
