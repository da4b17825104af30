//! The opacity shadow maps on the GPU: the render targets and uniform block ([`OpacityMaps`]),
//! the build pass that draws the hair and the occluder into them ([`OsmBuildPass`]), a compute
//! probe of the look-up ([`OsmProbe`], for tests and benchmarks) and the GPU benchmark.
//!
//! Frame order: `maps.write_uniforms(&u)` (host write, before the submission), then
//! `build.record(...)` (clears and draws, leaves the maps sampled-readable), then the hair and
//! head passes sample them through `shaders/render/osm_lookup.glsl` with the bindings of
//! [`lookup_bindings`] and the resources of [`OpacityMaps::lookup_bound`]. The CPU model of
//! every step is [`super::osm_cpu`].

#[cfg(any(test, feature = "bench"))]
pub mod bench;
pub mod build;
pub mod groom;
pub mod maps;
#[cfg(any(test, feature = "bench"))]
pub mod probe;
pub mod volume;

#[cfg(test)]
mod tests;

#[cfg(any(test, feature = "bench"))]
pub use bench::{bench_gpu_osm, bench_gpu_osm_scene, format_gpu_rows, GpuBenchConfig, GpuOsmRow};
pub use build::{
    hair_vertex_input, occluder_vertex_input, HairDraw, OccluderDraw, OccluderPush, OsmBuildPass,
    OsmBuildPush, HAIR_VERTEX_STRIDE, OCCLUDER_VERTEX_STRIDE, OSM_BUILD_BINDINGS, OSM_UNIFORM_BINDINGS,
};
pub use groom::{hair_vertices, GpuGroom, HairVertex};
pub use maps::{
    device_line_rule, BuildTarget, OpacityMaps, BUILD_TARGETS, FIRST_DEPTH_FORMAT, FIRST_DEPTH_TARGETS,
    OCCLUDER_CLEAR, OCCLUDER_DEPTH_FORMAT, OCCLUDER_FORMAT, SLICE_FORMAT, SLICE_TARGETS, VOLUME_FORMAT,
};
#[cfg(any(test, feature = "bench"))]
pub use probe::{OsmProbe, OsmProbePush, PROBE_BINDINGS, PROBE_GROUP_SIZE};
pub use volume::{VolumeBuildPass, VolumeSplatPush, VOLUME_PREFIX_BINDINGS, VOLUME_SPLAT_BINDINGS};

use vk_core::pipeline::{BindingDesc, DescriptorKind};

/// Number of bindings the look-up (`osm_lookup.glsl`) takes from `OSM_BINDING_BASE` on.
pub const LOOKUP_BINDING_COUNT: usize = 7;

/// The bindings of `osm_lookup.glsl` included with `#define OSM_BINDING_BASE base` (set 0):
/// `base` the uniform block `osm_lookup`, `base + 1..=base + 4` the slice maps `osm_map0..3`,
/// `base + 5` the occluder map `osm_occluder`, `base + 6` the first-depth map
/// `osm_first_depth`. [`OpacityMaps::lookup_bound`] gives the matching resources in this order.
pub const fn lookup_bindings(base: u32) -> [BindingDesc; LOOKUP_BINDING_COUNT] {
    const fn sampled(binding: u32, name: &'static str) -> BindingDesc {
        BindingDesc {
            binding,
            kind: DescriptorKind::CombinedImageSampler,
            name,
        }
    }
    [
        BindingDesc {
            binding: base,
            kind: DescriptorKind::UniformBuffer,
            name: "osm_lookup",
        },
        sampled(base + 1, "osm_map0"),
        sampled(base + 2, "osm_map1"),
        sampled(base + 3, "osm_map2"),
        sampled(base + 4, "osm_map3"),
        sampled(base + 5, "osm_occluder"),
        sampled(base + 6, "osm_first_depth"),
    ]
}
