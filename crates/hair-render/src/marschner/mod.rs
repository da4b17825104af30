//! Marschner et al. 2003 hair scattering: f64 reference, factored lookup tables, accuracy metric.

pub mod gpu;
pub mod lut;
pub mod metric;
pub mod params;
pub mod reference;
pub mod sampler;
