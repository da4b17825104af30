//! What can be wrong with a scene handed to the tracer.

use thiserror::Error;

/// Why a [`crate::TraceScene`] or a [`crate::TraceSettings`] cannot be traced.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TraceError {
    /// A coordinate or parameter is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NotFinite {
        /// What the value is, e.g. `fibre point 12`.
        what: String,
        /// The offending value, as printed.
        value: String,
    },
    /// The hair points do not split into hairs of the stated length.
    #[error("{points} hair points do not split into hairs of {per_hair} points (at least 2 each)")]
    BadHairLayout {
        /// Number of points.
        points: usize,
        /// Points per hair.
        per_hair: usize,
    },
    /// A parameter lies outside what the tracer supports.
    #[error("{what} = {value} is outside {range}")]
    OutOfRange {
        /// The parameter.
        what: &'static str,
        /// Its value, as printed.
        value: String,
        /// The accepted range, in words.
        range: &'static str,
    },
    /// The fibre model's parameters are invalid.
    #[error("fibre material: {0}")]
    Material(#[from] hair_render::marschner::params::MarschnerParamError),
    /// Writing the image failed.
    #[error("writing {path}: {reason}")]
    Write {
        /// The output file.
        path: String,
        /// What went wrong.
        reason: String,
    },
}
