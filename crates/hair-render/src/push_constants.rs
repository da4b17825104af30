//! The push constants of the main pass's shaders, one named `#[repr(C)]` struct per GLSL block
//! (same name, same members), so a pass pushes a struct and not a bare scalar whose meaning
//! only the shader knows; the tests hold each to its shader's SPIR-V by reflection.

use bytemuck::{Pod, Zeroable};

/// `hair_shade.comp`: the shading once per render vertex.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct HairShadePush {
    /// Render vertices to shade (the dispatch covers them rounded up to whole groups).
    pub vertex_count: u32,
}

/// `hair_list.frag`: the fragment-list build.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct HairListPush {
    /// Fragments the pool holds (appends past it are dropped and counted).
    pub capacity: u32,
}

/// `hair_resolve.frag`: the resolve of the fragment lists.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct HairResolvePush {
    /// Fragments the pool holds (a link past it ends the list).
    pub capacity: u32,
}

/// `hair_kbuffer.frag`: the k-buffer build by the device's lines.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct HairKBufferPush {
    /// Target width in pixels (records are row-major).
    pub width: u32,
}

/// `kbuffer_rect.vert` and `hair_kbuffer_resolve.frag` (one range for both stages: the
/// fragment shader's `KBufferResolvePush` reads the first member).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct KBufferRectPush {
    /// Target width in pixels.
    pub width: u32,
    /// Target height in pixels.
    pub height: u32,
}

/// `hair_raster.comp`: the k-buffer's compute rasterizer.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct HairRasterPush {
    /// Target width in pixels.
    pub width: u32,
    /// Target height in pixels.
    pub height: u32,
    /// Line segments to step (one invocation each).
    pub segment_count: u32,
}

/// Bytes of push constants a pipeline declares for `T`.
pub const fn push_size<T>() -> u32 {
    std::mem::size_of::<T>() as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};
    use vk_core::reflect::check_struct;

    #[test]
    fn every_push_struct_is_its_shaders_block() {
        // (shader, GLSL block, members, Rust size): the one-member blocks, then the rectangle's,
        // which the k-buffer resolve's fragment shaders read in part under their own block name.
        let rect = [
            ("width", offset_of!(KBufferRectPush, width)),
            ("height", offset_of!(KBufferRectPush, height)),
        ];
        type Block<'a> = (&'a [u32], &'a str, &'a [(&'a str, usize)], usize);
        let blocks: [Block; 7] = [
            (
                crate::shaders::HAIR_SHADE_COMP,
                "HairShadePush",
                &[("vertex_count", offset_of!(HairShadePush, vertex_count))],
                size_of::<HairShadePush>(),
            ),
            (
                crate::shaders::HAIR_LIST_FRAG,
                "HairListPush",
                &[("capacity", offset_of!(HairListPush, capacity))],
                size_of::<HairListPush>(),
            ),
            (
                crate::shaders::HAIR_RESOLVE_FRAG,
                "HairResolvePush",
                &[("capacity", offset_of!(HairResolvePush, capacity))],
                size_of::<HairResolvePush>(),
            ),
            (
                crate::shaders::HAIR_KBUFFER_FRAG,
                "HairKBufferPush",
                &[("width", offset_of!(HairKBufferPush, width))],
                size_of::<HairKBufferPush>(),
            ),
            (crate::shaders::KBUFFER_RECT_VERT, "KBufferRectPush", &rect, 8),
            (
                crate::shaders::HAIR_KBUFFER_RESOLVE_FRAG,
                "KBufferResolvePush",
                &rect[..1],
                8,
            ),
            (
                crate::shaders::HAIR_KBUFFER_RESOLVE_FRAG_BUFFER_TAIL,
                "KBufferResolvePush",
                &rect[..1],
                8,
            ),
        ];
        for (spirv, block, members, size) in blocks {
            check_struct(spirv, block, members, size).unwrap_or_else(|e| panic!("{block}: {e}"));
        }
        let raster = [
            ("width", offset_of!(HairRasterPush, width)),
            ("height", offset_of!(HairRasterPush, height)),
            ("segment_count", offset_of!(HairRasterPush, segment_count)),
        ];
        check_struct(crate::shaders::HAIR_RASTER_COMP, "HairRasterPush", &raster, 12).unwrap();
        assert_eq!(size_of::<HairRasterPush>(), 12);
        // The check can fail: a member at another offset is reported.
        let swapped = [("height", 0), ("width", 4), ("segment_count", 8)];
        assert!(check_struct(crate::shaders::HAIR_RASTER_COMP, "HairRasterPush", &swapped, 12).is_err());
    }
}
