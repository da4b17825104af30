//! A debug view: the opacity maps' occluder (the head's depth seen from the key light, 0 near to
//! 1 far, in red; white where no head is) copied into the top-left corner of the finished
//! frame, a third of the view's height: where the head sits in the light's frame, and so
//! whether the maps' bounding sphere and resolution hold it. Off unless switched on
//! (`Renderer::set_debug_view`, `nalu render --debug-view`).

use super::{FrameInputs, FramePass};
use crate::renderer::plan::{Need, Plan};
use crate::renderer::{Renderer, PASS_MAIN};
use vk_core::access::AccessType;
use vk_core::graph::{access, PassScope, Use};
use vk_core::vk;

/// See the module docs.
pub(super) struct ShadowView;

/// The build target shown: the occluder, after the slice targets (one channel, so the copy's
/// alpha is 1).
const VIEWED: usize = hair_render::shadow::gpu::SLICE_TARGETS;

/// The pass's name: the debug view's name too.
pub const PASS_SHADOW_VIEW: &str = "shadow map view";

impl ShadowView {
    /// The corner the map is copied into: a square a third of the view's height (at least a
    /// pixel), at the origin.
    pub(in crate::renderer) fn corner(width: u32, height: u32) -> u32 {
        (height / 3).min(width).max(1)
    }
}

impl FramePass for ShadowView {
    fn name(&self) -> &'static str {
        PASS_SHADOW_VIEW
    }

    fn debug_view(&self) -> bool {
        true
    }

    fn plan(&self, r: &mut Renderer, plan: &Plan) -> anyhow::Result<Need> {
        Ok(if !r.debug_view_on(PASS_SHADOW_VIEW) {
            Need::Skip("debug view off".into())
        } else if !r.scene.shadows.enabled {
            Need::Skip("shadows switched off: no maps".into())
        } else if r.frame.into_caller_targets {
            Need::Skip("the caller's targets need not allow transfers".into())
        } else if plan.runs(PASS_MAIN) {
            Need::Run("debug view on".into())
        } else {
            Need::Skip("the frame keeps its image (and the view drawn over it)".into())
        })
    }

    fn uses(&self, r: &Renderer, f: &FrameInputs) -> Vec<Use> {
        vec![
            access(
                r.shadows.maps.build_targets()[VIEWED].image,
                AccessType::TransferRead,
            ),
            access(f.target_ids(r).0, AccessType::TransferWrite),
        ]
    }

    fn record(&self, r: &mut Renderer, scope: &mut PassScope<'_>, f: &FrameInputs) -> anyhow::Result<()> {
        let cmd = scope.cmd();
        let map = r.shadows.maps.build_targets()[VIEWED].image;
        let (w, h) = (map.extent().width as i32, map.extent().height as i32);
        let side = Self::corner(r.targets.width, r.targets.height) as i32;
        let layer = |l| {
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .mip_level(0)
                .base_array_layer(l)
                .layer_count(1)
        };
        let region = vk::ImageBlit::default()
            .src_subresource(layer(0))
            .src_offsets([vk::Offset3D::default(), vk::Offset3D { x: w, y: h, z: 1 }])
            .dst_subresource(layer(0))
            .dst_offsets([
                vk::Offset3D::default(),
                vk::Offset3D {
                    x: side,
                    y: side,
                    z: 1,
                },
            ]);
        let target = match f.targets {
            Some(t) => t.color_image,
            None => scope.image(&r.targets.color),
        };
        // SAFETY: cmd is recording outside a rendering scope; the graph put the map in
        // TRANSFER_SRC and the target in TRANSFER_DST layout; both images are live, and the
        // regions lie inside them.
        unsafe {
            r.ctx.device().cmd_blit_image(
                cmd,
                scope.image(map),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                target,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
                vk::Filter::NEAREST,
            )
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    /// The copy's CPU reference at corner pixel (`x`, `y`): the texels a nearest-filter blit of
    /// a `map_size` one-channel map into a `side` square may take there (the one under the pixel
    /// centre's image, both neighbours where that lands within 1 % of a texel edge), red encoded
    /// to sRGB 8-bit, green and blue 0, alpha 1.
    fn reference(map: &[f32], map_size: u32, side: u32, x: u32, y: u32) -> Vec<[u8; 4]> {
        let texels = |p: u32| -> Vec<u32> {
            let u = (p as f64 + 0.5) * map_size as f64 / side as f64;
            let mut t: Vec<u32> = [u - 0.01, u + 0.01]
                .iter()
                .map(|v| (v.floor().max(0.0) as u32).min(map_size - 1))
                .collect();
            t.dedup();
            t
        };
        let srgb = |c: f32| {
            let c = c.clamp(0.0, 1.0) as f64;
            let s = if c <= 0.003_130_8 {
                12.92 * c
            } else {
                1.055 * c.powf(1.0 / 2.4) - 0.055
            };
            (s * 255.0).round() as u8
        };
        let mut out = Vec::new();
        for ty in texels(y) {
            for tx in texels(x) {
                let v = map[(ty * map_size + tx) as usize];
                out.push([srgb(v), 0, 0, 255]);
            }
        }
        out
    }

    #[test]
    fn the_shadow_view_is_the_map_copied_into_the_corner() {
        let ctx = nalu_tests::gpu();
        {
            let mut scene = Scene::default();
            scene.sim.enabled = false;
            scene.shadows.map_size = 64;
            let (w, h) = (96, 72);
            let mut r = Renderer::new(&ctx, scene, w, h).unwrap();
            assert!(r.set_debug_view("no such view", true).is_err());
            r.frame(0.0).unwrap();
            let plain = r.read_pixels().unwrap();
            r.set_debug_view(PASS_SHADOW_VIEW, true).unwrap();
            assert_eq!(r.debug_options().views, [PASS_SHADOW_VIEW]);
            let refused = crate::renderer::DebugOptions {
                views: vec!["no such view".into()],
                ..r.debug_options().clone()
            };
            assert!(r.set_debug_options(refused).is_err());
            assert_eq!(
                r.debug_options().views,
                [PASS_SHADOW_VIEW],
                "a refusal changes nothing"
            );
            r.frame(0.0).unwrap();
            assert!(
                r.graph().ran().contains(&PASS_SHADOW_VIEW),
                "{}",
                r.graph().describe()
            );
            let viewed = r.read_pixels().unwrap();
            let last = r.target_access(r.shadows.maps.build_targets()[VIEWED].image);
            let bytes = r.shadows.maps.build_targets()[VIEWED]
                .image
                .download_layer(0, last, 4)
                .unwrap();
            let map: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
            let side = ShadowView::corner(w, h);
            let (mut dense, mut off) = (0, Vec::new());
            for y in 0..h {
                for x in 0..w {
                    let i = 4 * (y * w + x) as usize;
                    let px: [u8; 4] = viewed[i..i + 4].try_into().unwrap();
                    if x >= side || y >= side {
                        assert_eq!(&px[..], &plain[i..i + 4], "outside the corner at ({x}, {y})");
                        continue;
                    }
                    let want = reference(&map, 64, side, x, y);
                    let close = want
                        .iter()
                        .any(|t| t.iter().zip(&px).all(|(a, b)| a.abs_diff(*b) <= 1));
                    if !close {
                        off.push((x, y, px, want));
                    }
                    dense += usize::from(px[0] < 255);
                }
            }
            assert!(
                off.is_empty(),
                "{} corner pixels off the reference: {:?}",
                off.len(),
                &off[..off.len().min(4)]
            );
            assert!(dense > 20, "the map shows the head: {dense} pixels");
            r.set_debug_view(PASS_SHADOW_VIEW, false).unwrap();
            r.frame(0.0).unwrap();
            assert_eq!(
                r.read_pixels().unwrap(),
                plain,
                "switched off, the frame is the plain one"
            );
        }
        drop(ctx);
    }
}
