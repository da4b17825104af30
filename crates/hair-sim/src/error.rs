//! Errors raised when building or configuring a simulation from bad input, or by the GPU.

use thiserror::Error;

/// Why a guide set, a parameter block or a collider list was rejected, or what failed on the GPU.
/// (Not `Clone`/`PartialEq`: the wrapped [`vk_core::VkError`] is neither.)
#[derive(Debug, Error)]
pub enum SimError {
    /// Fewer than two vertices per strand leave nothing to simulate.
    #[error("vertices_per_strand must be at least 2, got {0}")]
    TooFewVertices(usize),
    /// The flat position array is not a whole number of strands.
    #[error("{positions} guide positions is not a multiple of {vertices_per_strand} vertices per strand")]
    RaggedStrands {
        /// Length of the flat position array.
        positions: usize,
        /// Requested vertices per strand.
        vertices_per_strand: usize,
    },
    /// No strands at all.
    #[error("the guide set holds no strands")]
    NoStrands,
    /// A guide coordinate is NaN or infinite.
    #[error("guide strand {strand}, vertex {vertex} has a non-finite coordinate {value:?}")]
    NonFinitePosition {
        /// Strand index.
        strand: usize,
        /// Vertex index within the strand.
        vertex: usize,
        /// The offending position.
        value: [f64; 3],
    },
    /// Per-vertex inverse masses that do not fit the guide set.
    #[error("inverse masses: {what}")]
    BadInverseMass {
        /// What is wrong (count, or which vertex holds what).
        what: String,
    },
    /// A simulation parameter is out of its documented range.
    #[error("parameter {name} = {value} is invalid: {reason}")]
    BadParameter {
        /// Field name in `SimParams`.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The documented range it violates.
        reason: &'static str,
    },
    /// A collider has a non-finite centre or rotation, or a non-positive radius.
    #[error("collider {index} is invalid: centre {centre_m:?}, radii {radii_m:?} m (smallest {radius_m} m)")]
    BadCollider {
        /// Index in the collider list.
        index: usize,
        /// Centre in head space, metres.
        centre_m: [f64; 3],
        /// Smallest radius in metres.
        radius_m: f64,
        /// All three radii in metres (equal for a sphere).
        radii_m: [f64; 3],
    },
    /// A head pose holds a non-finite or zero-length rotation or translation.
    #[error(
        "head pose is not a finite rigid transform: rotation {rotation:?}, translation {translation_m:?}"
    )]
    BadPose {
        /// Rotation quaternion (x, y, z, w).
        rotation: [f64; 4],
        /// Translation in metres.
        translation_m: [f64; 3],
    },
    /// A Vulkan call, allocation or transfer of the GPU simulation failed.
    #[error("GPU simulation: {0}")]
    Gpu(#[from] vk_core::VkError),
    /// The guide set is too large for the GPU's 32-bit indices.
    #[error("{what} = {count} does not fit the GPU's 32-bit indices")]
    TooLarge {
        /// What was counted.
        what: &'static str,
        /// The count.
        count: usize,
    },
    /// A frame planned more internal steps than the GPU step buffer holds (a clock bug: the
    /// capacity is derived from the same parameters).
    #[error("frame planned {steps} internal steps; the GPU step buffer holds {capacity}")]
    StepCapacity {
        /// Steps planned.
        steps: usize,
        /// Steps the buffer holds.
        capacity: usize,
    },
}
