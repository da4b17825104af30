//! Ground truth for the hair frame: a CPU path tracer of the same scene the real-time engine
//! draws.
//!
//! Every render hair is a chain of cylinders of the strand radius that scatter with the
//! engine's pinned f64 Marschner function ([`fibre_bsdf`]); the head is Lambert triangles of the
//! engine's skin albedo; the key light is the engine's directional light and the ambient a
//! uniform environment. Light scatters between fibres without a bounce cap (Russian roulette)
//! and shadows are exact ray tests, so the image has none of the frame's approximations
//! (opacity maps, lookup tables, single scattering, blending). `nalu trace` renders it and
//! `nalu compare` measures the frame against it.
//!
//! Checks: the white furnace (`tests/furnace.rs`), the single-scattering mode against the
//! engine's f64 shading and exact transmittance (`tests/single_scattering.rs`), the hierarchy
//! against the loop over every primitive, and the sampler's density against its draws.

pub mod accel;
pub mod error;
pub mod fibre_bsdf;
pub mod image;
pub mod integrator;
pub mod scene;

pub use accel::SceneAccel;
pub use error::TraceError;
pub use fibre_bsdf::FibreBsdf;
pub use image::TraceImage;
pub use integrator::{TraceSettings, Tracer, Transport};
pub use scene::{AlbedoMap, SkinMaterial, SkinShading, TraceCamera, TraceLight, TraceScene};
