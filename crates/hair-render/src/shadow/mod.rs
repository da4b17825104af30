//! Opacity shadow maps (Kim & Neumann 2001) as the Nalu seed builds them: the light frame and
//! slicing planes, an exact f64 transmittance reference, a CPU model of the GPU maps (and of deep
//! opacity maps, Yuksel & Keyser 2008) and of the compute-built density volume, error metrics, the uniform block the shaders in
//! `shaders/render/osm_*.glsl|vert|frag|comp` read, and the GPU passes ([`gpu`]).

#[cfg(any(test, feature = "bench"))]
pub mod bench;
#[cfg(any(test, feature = "bench"))]
pub mod candidates;
pub mod error;
pub mod error_stats;
pub mod gpu;
pub mod light_space;
pub mod osm_cpu;
pub mod reference;
pub mod strands;
pub mod test_groom;
pub mod uniforms;
pub mod volume_cpu;

#[cfg(test)]
mod tests;

pub use error::ShadowError;
pub use error_stats::{error_stats, ErrorStats};
pub use light_space::{BoundingSphere, Light, LightFrame, LightProjection, SlicePlanes};
pub use reference::{reference_brute_force, reference_grid, reference_grid_at, ReferenceSample};
pub use strands::{line_list_indices, Strands};
pub use uniforms::{
    gpu_layers, opaque_fibre_kappa_per_m, osm_uniforms, LineRule, OsmLookupKind, OsmMethod, OsmParams,
    OsmSettings, OsmUniforms, GPU_SLICES_PER_PASS, MAX_GPU_SLICES, MAX_VOLUME_SLABS, MIN_TANGENT_TEXELS,
    UNUSED_PLANE01,
};
pub use volume_cpu::DensityVolume;
