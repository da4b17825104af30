//! The crate's error type: every failure names what was being read or built.

use std::path::PathBuf;

/// Errors from loading, generating or processing hair geometry.
#[derive(Debug, thiserror::Error)]
pub enum GeomError {
    /// A file could not be read or written. The message is the path alone: the I/O error is the
    /// `source`, which `{:#}` (anyhow) prints after it, so it is not said twice.
    #[error("{path}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// A line of an OBJ file is malformed (bad number, index out of range, ...).
    #[error("{path}:{line}: {what}")]
    ObjSyntax {
        /// The OBJ file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with the line.
        what: String,
    },
    /// A binary hair file (`.tfx`, `.hair`) is malformed: truncated, inconsistent counts, bad
    /// values. `what` says what is wrong and where (byte offset or strand).
    #[error("{path}: {what}")]
    BadFile {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// tobj rejected a file that passed the line pre-scan.
    #[error("{path}: OBJ load failed: {what}")]
    ObjLoad {
        /// The OBJ file.
        path: PathBuf,
        /// tobj's message.
        what: String,
    },
    /// A mesh has no triangles (or no vertices) where some are required.
    #[error("{what}: mesh has no triangles")]
    EmptyMesh {
        /// The mesh concerned (usually a file name).
        what: String,
    },
    /// A parameter is out of its documented range.
    #[error("invalid parameter: {what}")]
    InvalidParams {
        /// Which parameter and why.
        what: String,
    },
    /// Input data is structurally inconsistent (wrong lengths, bad indices).
    #[error("invalid input: {what}")]
    InvalidInput {
        /// What is inconsistent.
        what: String,
    },
    /// A Vulkan operation of the GPU geometry stage failed.
    #[error("GPU geometry: {0}")]
    Gpu(#[from] vk_core::VkError),
}
