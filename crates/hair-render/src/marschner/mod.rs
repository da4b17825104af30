//! Marschner et al. 2003 hair scattering: f64 reference, factored lookup tables, accuracy metric,
//! and the GPU build and sampling of the tables.

#[cfg(any(test, feature = "bench"))]
pub mod bench;
pub mod curves;
pub mod dual_scattering;
pub mod dual_scattering_gpu;
pub mod gpu;
pub mod gpu_pass;
pub mod lut;
pub mod metric;
pub mod params;
#[cfg(any(test, feature = "bench"))]
pub mod probe;
pub mod reference;
pub mod sampler;

pub use lut::LutVariant;
