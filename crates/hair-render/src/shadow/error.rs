//! Errors of the shadowing stage.

/// What is wrong with the input to the shadowing stage, or what failed on the GPU. (Not `Clone`
/// or `PartialEq`: [`vk_core::VkError`] is neither; match on the variant.)
#[derive(Debug, thiserror::Error)]
pub enum ShadowError {
    /// The position buffer does not split into whole hairs.
    #[error("{vertex_count} hair vertices do not split into hairs of {vertices_per_hair} vertices")]
    RaggedHairs {
        /// Number of positions given.
        vertex_count: usize,
        /// Vertices per hair asked for.
        vertices_per_hair: usize,
    },
    /// A hair needs at least two vertices to have a segment.
    #[error("vertices_per_hair is {vertices_per_hair}; a hair needs at least 2 vertices")]
    TooFewVerticesPerHair {
        /// Vertices per hair asked for.
        vertices_per_hair: usize,
    },
    /// A position is NaN or infinite.
    #[error("hair vertex {index} is not finite: {value:?}")]
    NonFinitePosition {
        /// Index of the vertex in the position buffer.
        index: usize,
        /// The offending position.
        value: [f32; 3],
    },
    /// The strand radius must be finite and positive.
    #[error("strand radius {radius_m} m is not finite and positive")]
    BadStrandRadius {
        /// The radius given, in metres.
        radius_m: f32,
    },
    /// The number of slicing planes is outside what this code supports.
    #[error("slice count {count} is outside 1..={max}")]
    BadSliceCount {
        /// Slice count asked for.
        count: usize,
        /// Largest supported count in this context.
        max: usize,
    },
    /// The shadow map size must be a positive texel count.
    #[error("opacity map size {size} texels is outside 1..={max}")]
    BadMapSize {
        /// Map size asked for, texels per side.
        size: usize,
        /// Largest supported size.
        max: usize,
    },
    /// The light is not usable (zero direction, NaN position...).
    #[error("light is degenerate: {reason}")]
    BadLight {
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A scalar parameter (kappa, bias, ...) is not finite or has the wrong sign.
    #[error("parameter {name} = {value} is invalid: {reason}")]
    BadParameter {
        /// Name of the parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// Two buffers that must match per vertex do not.
    #[error("{what}: expected {expected} entries, got {got}")]
    LengthMismatch {
        /// Which buffer.
        what: &'static str,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A Vulkan call or allocation of the GPU opacity maps failed.
    #[error("opacity maps on the GPU: {0}")]
    Gpu(#[from] vk_core::VkError),
}
