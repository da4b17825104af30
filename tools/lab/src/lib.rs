//! Measuring tools over the engine's public API, kept out of the engine itself: what `nalu
//! compare`, `nalu trace`, `nalu export` and `nalu bench light` build on.
//!
//! - [`image_compare`]: the image metric (relative luminance error, RGB error, FLIP) over a mask;
//! - [`trace_scene`]: the path tracer's copy of a scene, the film curve and its inverse;
//! - [`settled_hair`]: the guides after settling and the render hairs, read back from the GPU;
//! - [`light_bench`]: the frame's lighting against the path-traced reference;
//! - [`lod_bench`]: the strand level of detail's cost and picture against full detail;
//! - [`shadow_image_bench`]: the key light's frame under each shadow structure against the
//!   tracer's exact single scattering;
//! - [`skin_check`]: the frame's Lambert skin against the tracer's, where the two agree.

pub mod image_compare;
pub mod light_bench;
pub mod lod_bench;
pub mod settled_hair;
pub mod shadow_image_bench;
pub mod skin_check;
pub mod trace_scene;
