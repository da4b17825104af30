//! Hair rendering for nalu-rs: Marschner et al. 2003 shading through factored lookup tables and
//! Kim & Neumann opacity shadow maps.

pub mod camera;
pub mod fragment_list;
pub mod frame_uniforms;
pub mod hair_pass;
pub mod hair_vertex;
pub mod kbuffer;
pub mod kbuffer_raster;
pub mod marschner;
pub mod push_constants;
pub mod resolve;
pub mod shadow;
pub mod strand_lod;
pub mod surface;

/// SPIR-V of this crate's shaders, compiled at build time from `shaders/` by shader-build.
pub mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
