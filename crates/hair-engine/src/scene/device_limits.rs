//! The scene against the device: every GPU buffer whose size a scene key (or the render size)
//! sets, checked against `maxStorageBufferRange` (one binding), `maxImageDimension2D` and the
//! largest device-local heap before any of them is allocated. A refusal names the key and the
//! largest value that fits, so a user can act on it; without this check the first sign was a
//! validation error (a 236 MB fragment pool bound through a 128 MiB range) or a device-memory
//! error naming nothing, seconds into the run (issue 32).

use super::{RasterKey, Scene};
use crate::error::{EngineError, EngineResult};
use crate::renderer::{resolved_path, resolved_raster, DrawPath, PathLimits};
use hair_render::kbuffer::{KBuffer, KRaster, MAX_K};

/// Bytes of one render vertex (`RenderVertex`), one shaded colour, one smooth sample, one
/// fragment node, and one texel of the opacity maps' RGBA32F targets.
const VERTEX_BYTES: u64 = std::mem::size_of::<hair_geom::gpu_layout::RenderVertex>() as u64;
const SHADED_BYTES: u64 = 16;
const SMOOTH_BYTES: u64 = std::mem::size_of::<hair_geom::gpu_layout::SmoothVertex>() as u64;
const NODE_BYTES: u64 = std::mem::size_of::<hair_render::fragment_list::FragmentNode>() as u64;
const MAP_TEXEL_BYTES: u64 = 16;

/// What a device holds: the limits the check reads (from [`vk_core::DeviceInfo`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DeviceLimits {
    /// The device's name, for messages.
    pub name: String,
    /// `maxStorageBufferRange` in bytes.
    pub max_storage_buffer_range: u64,
    /// `maxImageDimension2D` in texels.
    pub max_image_dimension_2d: u32,
    /// Bytes of the largest device-local heap.
    pub device_memory_bytes: u64,
    /// 64-bit storage-buffer atomics (the k-buffer).
    pub int64_atomics: bool,
}

impl DeviceLimits {
    /// The limits of `info`'s device.
    pub fn of(info: &vk_core::DeviceInfo) -> Self {
        Self {
            name: info.name.clone(),
            max_storage_buffer_range: u64::from(info.max_storage_buffer_range),
            max_image_dimension_2d: info.max_image_dimension_2d,
            device_memory_bytes: info.device_local_heap_bytes,
            int64_atomics: info.int64_atomics,
        }
    }
}

/// The groom's counts that size its buffers, known once its geometry is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GroomCounts {
    /// Render hairs.
    pub hairs: u64,
    /// Guides (simulated strands).
    pub guides: u64,
    /// Vertices per guide.
    pub vertices_per_guide: u64,
    /// Tessellation samples per Bezier segment.
    pub points_per_segment: u64,
}

impl GroomCounts {
    /// The counts of built geometry.
    pub fn of(geometry: &hair_geom::scene::SceneGeometry) -> Self {
        Self {
            hairs: geometry.layout.hairs.len() as u64,
            guides: geometry.guides.guide_count() as u64,
            vertices_per_guide: geometry.guides.vertices_per_guide as u64,
            points_per_segment: geometry.params.points_per_segment as u64,
        }
    }

    fn points_per_hair(&self) -> u64 {
        self.vertices_per_guide.saturating_sub(1) * self.points_per_segment
    }

    fn render_vertices(&self) -> u64 {
        self.hairs * self.points_per_hair()
    }
}

fn mib(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / f64::from(1 << 20))
}

impl Scene {
    /// Checks every GPU buffer and image this scene asks for at `width` x `height` against the
    /// device's `limits`, before any is allocated: the render-size-dependent ones always, the
    /// groom's once its geometry is built (`groom`). Each refusal names the key (or the render
    /// size) and the largest value that fits.
    pub fn check_device_limits(
        &self,
        (width, height): (u32, u32),
        groom: Option<&GroomCounts>,
        limits: &DeviceLimits,
    ) -> EngineResult<()> {
        self.device_limits_inner((width, height), groom, limits)
            .map_err(EngineError::scene)
    }

    fn device_limits_inner(
        &self,
        (width, height): (u32, u32),
        groom: Option<&GroomCounts>,
        limits: &DeviceLimits,
    ) -> anyhow::Result<()> {
        let range = limits.max_storage_buffer_range;
        let dev = &limits.name;
        let max_side = limits.max_image_dimension_2d;
        anyhow::ensure!(
            (1..=max_side).contains(&width) && (1..=max_side).contains(&height),
            "the render size {width}x{height} is outside {dev}'s 1..={max_side} pixels per side \
             (maxImageDimension2D)"
        );
        let s = &self.shadows;
        anyhow::ensure!(
            s.map_size <= max_side,
            "shadows.map_size = {} is over {dev}'s {max_side} texels per side (maxImageDimension2D): \
             use at most {max_side}",
            s.map_size
        );
        let volume = s.method.is_volume();
        if volume {
            let bytes = volume_bytes(s.map_size, s.slices);
            if bytes > range {
                let fits = (range / (u64::from(s.map_size).pow(2) * 4)).min(u64::from(s.slices));
                anyhow::bail!(
                    "shadows.method = \"{}\" at shadows.map_size = {} with shadows.slices = {} needs {} of \
                     voxels in one storage buffer, over {dev}'s maxStorageBufferRange of {}: use shadows.slices = \
                     {fits} or less at this map size, or a smaller shadows.map_size",
                    s.method,
                    s.map_size,
                    s.slices,
                    mib(bytes),
                    mib(range)
                );
            }
        }
        let pixels = u64::from(width) * u64::from(height);
        let r = &self.render;
        let path_limits = PathLimits {
            int64_atomics: limits.int64_atomics,
            max_storage_buffer_range: u32::try_from(range).unwrap_or(u32::MAX),
            size: (width, height),
        };
        let path = resolved_path(r, &path_limits);
        // Each sized allocation: (what sets it, bytes).
        let mut memory: Vec<(String, u64)> = vec![
            // Colour and depth targets, the head's depth copy and the read-back buffer.
            (format!("the render size {width}x{height}"), pixels * 16),
            (
                format!(
                    "shadows.map_size = {} with shadows.slices = {}",
                    s.map_size, s.slices
                ),
                if volume {
                    // The voxels and their sampled copy, beside one layer of slice targets.
                    opacity_map_bytes(s.map_size, 16) + 2 * volume_bytes(s.map_size, s.slices)
                } else {
                    opacity_map_bytes(s.map_size, s.slices)
                },
            ),
        ];
        match path {
            DrawPath::Resolve => {
                let fpp = u64::from(r.fragments_per_pixel);
                let pool = pixels * fpp * NODE_BYTES;
                if pool > range {
                    let fits = range / (pixels * NODE_BYTES);
                    anyhow::bail!(
                        "render.fragments_per_pixel = {fpp} at {width}x{height} needs a {} fragment pool, \
                         over {dev}'s maxStorageBufferRange of {}: {}",
                        mib(pool),
                        mib(range),
                        if fits >= 1 {
                            format!("use render.fragments_per_pixel = {fits} or less at this size")
                        } else {
                            format!(
                                "even 1 fragment per pixel needs more; render at most {} pixels, or use \
                                 render.path = \"kbuffer\"",
                                range / NODE_BYTES
                            )
                        }
                    );
                }
                memory.push((format!("render.fragments_per_pixel = {fpp}"), pool + pixels * 4));
            }
            DrawPath::KBuffer => {
                let raster = match resolved_raster(r) {
                    RasterKey::Hardware => KRaster::Hardware,
                    _ => KRaster::Compute,
                };
                anyhow::ensure!(
                    limits.int64_atomics,
                    "render.path = \"kbuffer\" needs 64-bit storage-buffer atomics (shaderInt64 and \
                     shaderBufferInt64Atomics), which {dev} lacks: use render.path = \"auto\" or \"forward\""
                );
                let k = r.resolve_k;
                let slots = KBuffer::slots_bytes(width, height, k, raster);
                if slots > range {
                    let fits = (1..=MAX_K)
                        .rev()
                        .find(|&k| KBuffer::slots_bytes(width, height, k, raster) <= range);
                    anyhow::bail!(
                        "render.resolve_k = {k} at {width}x{height} needs {} of k-buffer slots in one storage \
                         buffer, over {dev}'s maxStorageBufferRange of {}: {}",
                        mib(slots),
                        mib(range),
                        match fits {
                            Some(k) => format!("use render.resolve_k = {k} or less at this size"),
                            None => "even 1 slot per pixel needs more; lower the render size, or use \
                                     render.path = \"auto\" (forward where the k-buffer does not fit)"
                                .to_string(),
                        }
                    );
                }
                let tail = if raster == KRaster::Hardware {
                    pixels * 16
                } else {
                    0
                };
                memory.push((format!("render.resolve_k = {k}"), slots + tail));
            }
            DrawPath::Forward | DrawPath::VertexUnsorted => {}
        }
        if let Some(g) = groom {
            let vertices = g.render_vertices();
            let per_hair = g.points_per_hair().max(1);
            let buffers = [
                ("render vertices", vertices * VERTEX_BYTES, g.hairs * VERTEX_BYTES),
                (
                    "smooth guides",
                    g.guides * per_hair * SMOOTH_BYTES,
                    g.guides * SMOOTH_BYTES,
                ),
            ];
            for (what, bytes, per_point) in buffers {
                if bytes > range {
                    let fits = range / (per_point * g.vertices_per_guide.saturating_sub(1).max(1));
                    anyhow::bail!(
                        "the groom's {what} ({} hairs, {} guides x {} vertices, groom.points_per_segment = {}) \
                         need a {} buffer, over {dev}'s maxStorageBufferRange of {}: {}",
                        g.hairs,
                        g.guides,
                        g.vertices_per_guide,
                        g.points_per_segment,
                        mib(bytes),
                        mib(range),
                        if fits >= 1 {
                            format!("use groom.points_per_segment = {fits} or less, or fewer hairs (groom.hair_count)")
                        } else {
                            "use fewer hairs (groom.hair_count) or a groom with fewer strands".to_string()
                        }
                    );
                }
            }
            // The other per-strand buffers are smaller than these two, so they fit when these
            // do: the simulation's state (16 bytes a guide vertex against the smooth guides' 32
            // for each of at least as many samples) and the line indices (8 bytes a segment
            // against 32 a render vertex).
            let indices = g.hairs * per_hair.saturating_sub(1) * 2 * 4;
            memory.push((
                format!(
                    "the groom ({} render hairs x {per_hair} points, groom.points_per_segment = {})",
                    g.hairs, g.points_per_segment
                ),
                vertices * (VERTEX_BYTES + SHADED_BYTES) + g.guides * per_hair * SMOOTH_BYTES + indices,
            ));
        }
        let total: u64 = memory.iter().map(|(_, b)| b).sum();
        if limits.device_memory_bytes > 0 && total > limits.device_memory_bytes {
            memory.sort_by_key(|(_, b)| std::cmp::Reverse(*b));
            let listed: Vec<String> = memory
                .iter()
                .map(|(what, b)| format!("{what}: {}", mib(*b)))
                .collect();
            let rest: u64 = memory[1..].iter().map(|(_, b)| b).sum();
            anyhow::bail!(
                "this scene at {width}x{height} needs about {} of device memory, over {dev}'s {} (its \
                 largest device-local heap); the largest: {}; reduce the first to at most {}",
                mib(total),
                mib(limits.device_memory_bytes),
                listed.join(", "),
                mib(limits.device_memory_bytes.saturating_sub(rest))
            );
        }
        Ok(())
    }
}

/// Bytes of a density volume's voxels (one u32 per texel and slab; its sampled copy is as large).
fn volume_bytes(map_size: u32, slabs: u32) -> u64 {
    u64::from(map_size).pow(2) * u64::from(slabs) * 4
}

/// Bytes of the opacity maps for `map_size` and `slices`: four RGBA32F targets of one layer per
/// 16 planes, and two single-channel maps (occluders, first depth).
fn opacity_map_bytes(map_size: u32, slices: u32) -> u64 {
    let texels = u64::from(map_size).pow(2);
    let layers = u64::from(slices.div_ceil(16).max(1));
    texels * MAP_TEXEL_BYTES * 4 * layers + texels * 8
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::RenderPath;

    /// lavapipe's limits (128 MiB range, 16384 texels, 24 GiB), and one with a small heap.
    fn lavapipe() -> DeviceLimits {
        DeviceLimits {
            name: "llvmpipe".into(),
            max_storage_buffer_range: 1 << 27,
            max_image_dimension_2d: 16384,
            device_memory_bytes: 24 << 30,
            int64_atomics: true,
        }
    }

    fn scene(path: RenderPath, k: u32, fpp: u32) -> Scene {
        let mut s = Scene::default();
        s.render.path = path;
        s.render.resolve_k = k;
        s.render.fragments_per_pixel = fpp;
        s
    }

    fn refused(s: &Scene, size: (u32, u32), groom: Option<&GroomCounts>, limits: &DeviceLimits) -> String {
        format!("{:#}", s.check_device_limits(size, groom, limits).unwrap_err())
    }

    #[test]
    fn the_fragment_pool_is_held_to_the_range_naming_the_largest_value_that_fits() {
        let l = lavapipe();
        // Issue 32: 1280 x 720 x 16 x 16 B = 236 MB over 128 MiB.
        let e = refused(&scene(RenderPath::Resolve, 4, 16), (1280, 720), None, &l);
        // 2^27 / (1280 * 720 * 16) = 9.1: nine fit.
        assert!(
            e.contains("render.fragments_per_pixel = 16") && e.contains("= 9 or less"),
            "{e}"
        );
        let s = scene(RenderPath::Resolve, 4, 9);
        s.check_device_limits((1280, 720), None, &l).unwrap();
        let e = refused(&scene(RenderPath::Resolve, 4, 1), (4096, 4096), None, &l);
        assert!(
            e.contains("even 1 fragment") && e.contains("8388608 pixels"),
            "{e}"
        );
        // The other paths hold no pool: the same key is no limit there.
        scene(RenderPath::Forward, 4, 64)
            .check_device_limits((4096, 4096), None, &l)
            .unwrap();
    }

    #[test]
    fn the_kbuffer_is_held_to_the_range_and_auto_falls_back_instead() {
        let l = lavapipe();
        let mut s = scene(RenderPath::KBuffer, 16, 16);
        s.render.raster = RasterKey::Compute;
        let e = refused(&s, (1920, 1080), None, &l);
        let fits = (1..=MAX_K)
            .rev()
            .find(|&k| KBuffer::slots_bytes(1920, 1080, k, KRaster::Compute) <= 1 << 27)
            .unwrap();
        assert!(fits < 16, "{fits}");
        assert!(
            e.contains("render.resolve_k = 16") && e.contains(&format!("= {fits} or less")),
            "{e}"
        );
        s.render.resolve_k = fits;
        s.check_device_limits((1920, 1080), None, &l).unwrap();
        // "auto" draws forward where the slots do not fit: nothing to refuse.
        scene(RenderPath::Auto, 16, 16)
            .check_device_limits((4096, 4096), None, &l)
            .unwrap();
        let no_atomics = DeviceLimits {
            int64_atomics: false,
            ..l
        };
        let e = refused(&s, (64, 64), None, &no_atomics);
        assert!(e.contains("64-bit") && e.contains("render.path"), "{e}");
    }

    #[test]
    fn the_groom_and_the_device_memory_are_checked_naming_what_to_change() {
        let l = lavapipe();
        let s = Scene::default();
        // 200,000 strands x 16 vertices at 2 points per segment: 6 M render vertices, 192 MB.
        let big = GroomCounts {
            hairs: 200_000,
            guides: 200_000,
            vertices_per_guide: 16,
            points_per_segment: 2,
        };
        let e = refused(&s, (640, 480), Some(&big), &l);
        assert!(
            e.contains("render vertices") && e.contains("groom.points_per_segment = 1 or less"),
            "{e}"
        );
        let fits = GroomCounts {
            points_per_segment: 1,
            ..big
        };
        s.check_device_limits((640, 480), Some(&fits), &l).unwrap();
        // A 1 GiB heap cannot hold 4096^2 maps of 64 slices (4.3 GB): the message names them.
        let small = DeviceLimits {
            device_memory_bytes: 1 << 30,
            ..l.clone()
        };
        let mut maps = Scene::default();
        maps.shadows.method = crate::scene::PlaneMethod::Uniform;
        maps.shadows.map_size = 4096;
        maps.shadows.slices = 64;
        let e = refused(&maps, (640, 480), None, &small);
        assert!(
            e.contains("device memory") && e.contains("shadows.map_size = 4096"),
            "{e}"
        );
        let e = refused(&s, (20_000, 100), None, &l);
        assert!(e.contains("maxImageDimension2D"), "{e}");
    }

    #[test]
    fn a_volume_past_the_storage_range_names_the_slab_count_that_fits() {
        let l = lavapipe();
        let mut s = Scene::default();
        s.shadows.method = crate::scene::PlaneMethod::Volume;
        s.shadows.map_size = 512;
        s.shadows.slices = 256;
        // 512^2 x 256 x 4 bytes = 256 MiB of voxels over lavapipe's 128 MiB range.
        let e = refused(&s, (64, 64), None, &l);
        assert!(
            e.contains("maxStorageBufferRange") && e.contains("shadows.slices = 128 or less"),
            "{e}"
        );
        s.shadows.slices = 128;
        assert!(s.check_device_limits((64, 64), None, &l).is_ok());
    }
}
