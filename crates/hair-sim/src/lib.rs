//! Guide-hair dynamics for nalu-rs: Verlet integration with a fixed internal step, iterated
//! distance constraints (Gauss-Seidel PBD, XPBD or dynamic follow-the-leader), a global shape
//! force toward the head-carried rest pose, ellipsoid (or sphere) collision with friction and
//! head-motion transfer, as a GPU compute pass (`shaders/sim/step.comp`, one
//! invocation per strand) with an f64 CPU reference of exactly the same algorithm
//! ([`Simulator64`], per-strand kernel in [`kernel`]). [`SimGpu`] owns the GPU buffers and
//! pipeline and records a frame's steps, planned by the same [`FrameClock`] as the reference.
//!
//! Guides arrive as plain guide-major position arrays ([`StrandSet::from_positions`]); this crate
//! depends on no other hair crate. Time policy, scenes B0..B6, metrics and the solver sweep live in
//! [`clock`], [`scenes`], [`metrics`] and [`bench`](mod@bench).

mod error;
mod gpu_buffers;
mod params;
mod pose;
mod simulator;
mod strands;
mod synthetic;

#[cfg(any(test, feature = "bench"))]
pub mod bench;
pub mod broadphase;
pub mod clock;
pub mod collider;
pub mod gpu;
pub mod kernel;
pub mod layout;
pub mod metrics;
pub mod scenes;
pub mod wind;

pub use clock::{FrameClock, FramePlan, StepCoefficients};
pub use collider::{penetration_depth_m, union_signed_distance_m, EllipsoidCollider};
pub use error::SimError;
pub use gpu::{SimGpu, STEP_BUFFER_SLOTS};
pub use gpu_buffers::gpu_colliders;
pub use layout::{
    dispatch_group_count, GpuCollider, GpuRootRest, SimLayout, SimPush, SimStepUniforms, FLAG_ALL_COLLIDERS,
    FLAG_TELEPORT, SIM_BINDINGS, SIM_WORKGROUP_SIZE,
};
pub use params::{
    BendModel, BendParams, SimParams, SolverKind, TimePolicy, WindParams, BEND_DAMPING_RATIO,
    BEND_TRESSFX_REFERENCE_STEP_S,
};
pub use pose::{Collider, HeadPose};
pub use simulator::{FrameReport, Simulator64};
pub use strands::{StrandSet, DEGENERATE_LENGTH_M};
pub use synthetic::{SyntheticGuides, SyntheticStyle};

/// SPIR-V of this crate's shaders, compiled at build time from `shaders/` by shader-build.
pub mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
