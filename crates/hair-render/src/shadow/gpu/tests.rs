//! GPU-free checks: the Rust bindings, vertex layouts and struct layouts against the SPIR-V.

use std::mem::{offset_of, size_of};

use vk_core::reflect::{check_bindings, check_struct};

use super::*;
use crate::shaders::{
    OSM_BUILD_FRAG, OSM_BUILD_VERT, OSM_FIRST_DEPTH_FRAG, OSM_OCCLUDER_FRAG, OSM_OCCLUDER_VERT,
    OSM_PROBE_COMP, OSM_VOLUME_PREFIX_COMP, OSM_VOLUME_SPLAT_COMP,
};
use crate::shadow::OsmUniforms;

#[test]
fn build_and_occluder_bindings_match_the_shaders() {
    // The occluder and first-depth passes bind the uniform block alone; the slice build also
    // the first-depth map (fragment stage).
    for (name, spirv) in [
        ("osm_build.vert", OSM_BUILD_VERT),
        ("osm_occluder.vert", OSM_OCCLUDER_VERT),
    ] {
        check_bindings(spirv, OSM_UNIFORM_BINDINGS).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    check_bindings(OSM_BUILD_FRAG, OSM_BUILD_BINDINGS).unwrap();
    assert_eq!(&OSM_BUILD_BINDINGS[..1], OSM_UNIFORM_BINDINGS);
    // The occluder and first-depth fragment stages read no descriptor.
    check_bindings(OSM_OCCLUDER_FRAG, &[]).unwrap();
    check_bindings(OSM_FIRST_DEPTH_FRAG, &[]).unwrap();
}

#[test]
fn probe_bindings_match_the_shader_and_the_lookup_base() {
    check_bindings(OSM_PROBE_COMP, &PROBE_BINDINGS).unwrap();
    // The look-up moved to base 2 keeps its order and names.
    let at_two = lookup_bindings(2);
    assert_eq!(&PROBE_BINDINGS[2..], &at_two);
    let numbers: Vec<u32> = lookup_bindings(8).iter().map(|b| b.binding).collect();
    assert_eq!(numbers, vec![8, 9, 10, 11, 12, 13, 14]);
    // A wrong base is caught against the shader.
    let mut shifted = PROBE_BINDINGS;
    shifted[2..].copy_from_slice(&lookup_bindings(3)[..]);
    assert!(check_bindings(OSM_PROBE_COMP, &shifted).is_err());
}

fn uniform_members() -> Vec<(&'static str, usize)> {
    type U = OsmUniforms;
    vec![
        ("light_view_proj", offset_of!(U, light_view_proj)),
        ("light_view", offset_of!(U, light_view)),
        ("planes01", offset_of!(U, planes01)),
        ("near_m", offset_of!(U, near_m)),
        ("inv_depth_range_per_m", offset_of!(U, inv_depth_range_per_m)),
        ("z_bias01", offset_of!(U, z_bias01)),
        ("kappa_per_m", offset_of!(U, kappa_per_m)),
        ("inv_plane_spacing01", offset_of!(U, inv_plane_spacing01)),
        ("last_plane01", offset_of!(U, last_plane01)),
        ("fragment_mass_m2", offset_of!(U, fragment_mass_m2)),
        ("min_tangent_texels", offset_of!(U, min_tangent_texels)),
        ("texel_m_at_zero_depth", offset_of!(U, texel_m_at_zero_depth)),
        ("texel_m_per_m_depth", offset_of!(U, texel_m_per_m_depth)),
        ("slice_count", offset_of!(U, slice_count)),
        ("map_size", offset_of!(U, map_size)),
        ("is_perspective", offset_of!(U, is_perspective)),
        ("line_rule", offset_of!(U, line_rule)),
        ("plane_spacing01", offset_of!(U, plane_spacing01)),
        ("deep_spacing01", offset_of!(U, deep_spacing01)),
        ("volume", offset_of!(U, volume)),
        ("pad0", offset_of!(U, pad)),
        ("pad1", offset_of!(U, pad) + 4),
        ("pad2", offset_of!(U, pad) + 8),
    ]
}

#[test]
fn uniform_block_layout_matches_every_shader() {
    assert_eq!(size_of::<OsmUniforms>(), 272);
    for (name, spirv) in [
        ("osm_build.vert", OSM_BUILD_VERT),
        ("osm_build.frag", OSM_BUILD_FRAG),
        ("osm_occluder.vert", OSM_OCCLUDER_VERT),
        ("osm_probe.comp (osm_lookup.glsl)", OSM_PROBE_COMP),
        ("osm_volume_splat.comp", OSM_VOLUME_SPLAT_COMP),
        ("osm_volume_prefix.comp", OSM_VOLUME_PREFIX_COMP),
    ] {
        check_struct(spirv, "OsmUniforms", &uniform_members(), size_of::<OsmUniforms>())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn push_constant_layouts_match_the_shaders() {
    check_struct(
        OSM_OCCLUDER_VERT,
        "OccluderPush",
        &[("model_to_world", offset_of!(OccluderPush, model_to_world))],
        size_of::<OccluderPush>(),
    )
    .unwrap();
    assert_eq!(size_of::<OccluderPush>(), 64);
    check_struct(
        OSM_BUILD_FRAG,
        "OsmBuildPush",
        &[("planes01", offset_of!(OsmBuildPush, planes01))],
        size_of::<OsmBuildPush>(),
    )
    .unwrap();
    check_struct(
        OSM_PROBE_COMP,
        "OsmProbePush",
        &[("point_count", offset_of!(OsmProbePush, point_count))],
        size_of::<OsmProbePush>(),
    )
    .unwrap();
}

#[test]
fn hair_vertex_input_reads_render_vertex_fields() {
    let (bindings, attributes) = hair_vertex_input();
    assert_eq!(bindings[0].stride as usize, size_of::<HairVertex>());
    assert_eq!(attributes[0].offset as usize, offset_of!(HairVertex, position));
    assert_eq!(attributes[1].offset as usize, offset_of!(HairVertex, tangent));
    assert_eq!(
        (
            offset_of!(HairVertex, s),
            offset_of!(HairVertex, hair_id),
            size_of::<HairVertex>()
        ),
        (12, 28, 32)
    );
    // The occluder reads the surface pass's 36-byte SurfaceVertex, position first.
    let (occ, occ_attr) = occluder_vertex_input();
    assert_eq!((occ[0].stride, occ_attr[0].offset), (36, 0));
}

#[test]
fn volume_bindings_and_push_constants_match_the_shaders() {
    check_bindings(OSM_VOLUME_SPLAT_COMP, &VOLUME_SPLAT_BINDINGS).unwrap();
    check_bindings(OSM_VOLUME_PREFIX_COMP, &VOLUME_PREFIX_BINDINGS).unwrap();
    check_struct(
        OSM_VOLUME_SPLAT_COMP,
        "VolumeSplatPush",
        &[("segment_count", offset_of!(VolumeSplatPush, segment_count))],
        size_of::<VolumeSplatPush>(),
    )
    .unwrap();
    // The splat's RenderVertex is checked with the other readers in hair_vertex.rs.
}
