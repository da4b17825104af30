//! Hair geometry for nalu-rs: the head and skull-cap meshes, guide-hair growth, Bezier
//! tessellation of guides and the seed's 3-guide interpolation into render hairs.
//!
//! Pipeline: [`head_model`] (procedural head, committed as `assets/*.obj`) -> [`obj::load_obj`] ->
//! [`collider`] (inscribed spheres) -> [`guides`] (762 x 7 guides) -> [`scalp_triangulation`]
//! (root triangles, 4,095 render hairs) -> [`tessellate`] (6 Bezier segments per guide) ->
//! [`interpolate`] (3 smooth guides per render hair). [`gpu_layout`] holds the structs shared with
//! `shaders/geom/`; [`gpu`] runs tessellation and interpolation on the device; [`scene`] builds
//! the default scene in one call; [`mod@bench`] times the stage for `nalu bench geom`.
//! [`head_parts`] builds what is drawn for the generated head: skin, shoulders, eyeballs and lids
//! ([`surface`] meshes) and the eyeballs' texture.
//!
//! Real grooms: [`formats`] reads TressFX `.tfx` guides and reads/writes Cem Yuksel's `.hair`;
//! [`groom_transform`] brings assets of any scale and up axis into the head frame;
//! [`root_triangulation`] gives scalp-less guides root normals and root triangles;
//! [`groom_scene`] builds the scene geometry from any groom source; [`scale_bench`] sweeps the
//! render-hair count for `nalu bench scale`.

#[cfg(any(test, feature = "bench"))]
pub mod bench;
pub mod collider;
pub mod curve_lod;
pub mod error;
pub mod formats;
pub mod gpu;
pub mod gpu_layout;
pub mod groom_scene;
pub mod groom_transform;
pub mod guide_selection;
pub mod guides;
pub mod head_colliders;
pub mod head_model;
pub mod head_parts;
pub mod interpolate;
pub mod lod_order;
pub mod mesh;
pub mod obj;
mod point_search;
pub mod root_triangulation;
#[cfg(any(test, feature = "bench"))]
pub mod scale_bench;
pub mod scalp_triangulation;
pub mod scene;
pub mod skin_index;
pub mod surface;
pub mod tessellate;

pub use error::GeomError;
pub use guides::{GroomParams, GuideHairs};
pub use mesh::TriMesh;
pub use obj::{load_obj, write_obj};
pub use scalp_triangulation::{RenderHairLayout, ScalpTriangulation};

/// SPIR-V of this crate's shaders, compiled at build time from `shaders/` by shader-build.
pub mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}
