//! This frame's level of detail: the render hairs' coverage at the groom's nearest point decides
//! how many of them the frame draws (`hair_render::strand_lod`), and the size of a pixel there
//! how coarsely their curves are sampled (`hair_geom::curve_lod`).

use super::*;
use hair_geom::curve_lod::CurveLevels;
use hair_render::strand_lod::{LodSettings, StrandLod};

impl Renderer {
    /// This frame's levels from `camera`: the hairs drawn, their samples (a new level lays every
    /// hair out anew) and the opacity maps' side (new maps where it changed); the scene's own
    /// with `render.lod` off. Returns the frame uniforms' `lod` vector.
    pub(super) fn plan_level_of_detail(
        &mut self,
        camera: &Camera,
        lighting: &FrameLighting,
    ) -> anyhow::Result<[f32; 4]> {
        let (height, sphere) = (self.targets.height, self.shadows.sphere);
        let render = &self.scene.render;
        let hairs = self.geom.written.len() as u32;
        self.geom.lod = frame_strand_lod(camera, height, &sphere, lighting, &render.lod_settings(), hairs);
        let scene_map = self.scene.shadows.map_size;
        let (removed, map_size) = if render.lod {
            let removed = frame_curve_level(camera, height, &sphere, &self.geom.curve, render.lod_curve_px);
            let map = frame_shadow_map_size(camera, height, &sphere, scene_map, self.shadows.map_size);
            (removed, map)
        } else {
            (0, scene_map)
        };
        self.geom.set_curve_level(&self.ctx, removed)?;
        self.shadows.map_size = map_size;
        self.fit_opacity_maps()?;
        Ok(self.geom.lod.uniform())
    }
}

/// How far `sphere` comes to the eye of `camera`, m (0 or less with the eye inside it).
fn nearest_m(camera: &Camera, sphere: &BoundingSphere) -> f32 {
    camera.eye_m.distance(sphere.center) - sphere.radius_m
}

/// The level of detail for `hair_count` render hairs inside `sphere`, seen by `camera` at
/// `height_px` rows: the full-detail coverage of a hair (`strand_width_m` over a pixel's width,
/// clamped to `[min_coverage, 1]` as the shading clamps it) taken where the sphere comes
/// nearest the eye, so no part of the groom gets less than the level aims at. An eye inside the
/// sphere sees the groom at full detail.
pub(super) fn frame_strand_lod(
    camera: &Camera,
    height_px: u32,
    sphere: &BoundingSphere,
    lighting: &FrameLighting,
    settings: &LodSettings,
    hair_count: u32,
) -> StrandLod {
    let nearest_m = nearest_m(camera, sphere);
    if nearest_m <= 0.0 {
        return StrandLod::full(hair_count);
    }
    let pixel_m = camera.pixel_size_m(nearest_m, height_px);
    let coverage = (lighting.strand_width_m / pixel_m).clamp(lighting.min_coverage, 1.0);
    StrandLod::for_coverage(hair_count, coverage, settings)
}

/// The curve level: how many samples `curve` may remove while the rest groom's curves stray at
/// most `tolerance_px` pixels where `sphere` comes nearest the eye; none with the eye inside the
/// sphere or a tolerance of 0.
pub(super) fn frame_curve_level(
    camera: &Camera,
    height_px: u32,
    sphere: &BoundingSphere,
    curve: &CurveLevels,
    tolerance_px: f32,
) -> usize {
    let nearest_m = nearest_m(camera, sphere);
    if nearest_m <= 0.0 || tolerance_px.is_nan() || tolerance_px <= 0.0 {
        return 0;
    }
    curve.removable(f64::from(
        camera.pixel_size_m(nearest_m, height_px) * tolerance_px,
    ))
}

/// The smallest opacity-map side the level of detail uses, texels.
pub(super) const MIN_SHADOW_MAP: u32 = 32;

/// The opacity maps' side for this frame: a texel about a screen pixel where the groom is (the
/// power of two at or above the sphere's diameter in pixels), at least [`MIN_SHADOW_MAP`], at
/// most the scene's `scene_map`. From `current`, a smaller side is taken only once the diameter
/// is a fifth inside it, so a groom hovering at a size does not reallocate the maps each frame.
pub(super) fn frame_shadow_map_size(
    camera: &Camera,
    height_px: u32,
    sphere: &BoundingSphere,
    scene_map: u32,
    current: u32,
) -> u32 {
    let distance_m = camera.eye_m.distance(sphere.center);
    if distance_m <= sphere.radius_m {
        return scene_map;
    }
    let diameter_px = 2.0 * sphere.radius_m / camera.pixel_size_m(distance_m, height_px);
    let floor = MIN_SHADOW_MAP.min(scene_map);
    let wanted = (diameter_px.ceil().max(1.0) as u32)
        .next_power_of_two()
        .clamp(floor, scene_map);
    if wanted < current && current <= scene_map && diameter_px > 0.8 * wanted as f32 {
        current
    } else {
        wanted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_follows_the_pixels_the_groom_covers() {
        let sphere = BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.2,
        };
        let lighting = FrameLighting::default();
        let settings = LodSettings {
            coverage: 0.5,
            ..LodSettings::default()
        };
        let lod_at = |distance_m: f32, height: u32| {
            let camera = Camera::orbit(Vec3::ZERO, distance_m, 0.3, 0.1);
            frame_strand_lod(&camera, height, &sphere, &lighting, &settings, 4095)
        };
        // Coverage by hand: 0.6 mm strands, the nearest point 0.75 m away, 240 rows at the
        // default field of view.
        let camera = Camera::orbit(Vec3::ZERO, 0.95, 0.3, 0.1);
        let pixel_m = camera.pixel_size_m(0.75, 240);
        let want = (0.6e-3 / pixel_m / settings.coverage * 4095.0).max(64.0);
        let lod = lod_at(0.95, 240);
        assert!((lod.kept - want).abs() < 0.5, "{} vs {want}", lod.kept);
        assert!(lod.drawn < 4095);
        // Half the rows, half the hairs; far away, the floor; inside the sphere, all.
        let half = lod_at(0.95, 120);
        assert!((lod.kept / half.kept - 2.0).abs() < 1e-3, "{half:?}");
        assert!(lod_at(0.95, 4000).is_full());
        // Far away the shading's minimum coverage holds the hairs' alpha, so the level keeps
        // that share of them (the full-detail picture is that dense too).
        let far = lod_at(50.0, 240);
        let floor = lighting.min_coverage / settings.coverage * 4095.0;
        assert!((far.kept - floor).abs() < 0.5, "{far:?}");
        assert!(lod_at(0.1, 240).is_full());
        // Switched off: every hair, anywhere.
        let off = LodSettings {
            enabled: false,
            ..settings
        };
        let camera = Camera::orbit(Vec3::ZERO, 50.0, 0.3, 0.1);
        assert!(frame_strand_lod(&camera, 240, &sphere, &lighting, &off, 4095).is_full());
    }

    #[test]
    fn the_curves_coarsen_as_their_pixels_grow() {
        let sphere = BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.2,
        };
        // Levels by hand: removing k samples strays 0.1 mm x 2^k.
        let curve = CurveLevels {
            points_per_hair: 12,
            removal: (1..11).collect(),
            error_m: (0..10).map(|k| 1e-4 * 2f64.powi(k)).collect(),
        };
        let level_at = |distance_m: f32, tol: f32| {
            let camera = Camera::orbit(Vec3::ZERO, distance_m, 0.3, 0.1);
            frame_curve_level(&camera, 240, &sphere, &curve, tol)
        };
        // 0.95 m: the nearest point 0.75 m off, a pixel 1.67 mm; half of it (0.84 mm) allows
        // 0.1, 0.2, 0.4 and 0.8 mm: four samples.
        assert_eq!(level_at(0.95, 0.5), 4);
        assert!(level_at(5.0, 0.5) > 4 && level_at(500.0, 0.5) == 10);
        assert_eq!(level_at(0.1, 0.5), 0, "inside the sphere");
        assert_eq!(level_at(50.0, 0.0), 0, "a tolerance of 0 keeps every sample");
    }

    #[test]
    fn the_shadow_maps_follow_the_groom_on_screen() {
        let sphere = BoundingSphere {
            center: Vec3::ZERO,
            radius_m: 0.2,
        };
        let side_at = |distance_m: f32, current: u32| {
            let camera = Camera::orbit(Vec3::ZERO, distance_m, 0.3, 0.1);
            frame_shadow_map_size(&camera, 720, &sphere, 256, current)
        };
        let diameter_px = |distance_m: f32| {
            let camera = Camera::orbit(Vec3::ZERO, distance_m, 0.3, 0.1);
            0.4 / camera.pixel_size_m(distance_m, 720)
        };
        // Close: the scene's side; a tenth of the screen (72 px): 128; far: the floor.
        assert_eq!(side_at(1.0, 256), 256);
        let tenth = 0.4 / (720.0 * 0.1 * Camera::orbit(Vec3::ZERO, 1.0, 0.3, 0.1).pixel_size_m(1.0, 720));
        assert!((diameter_px(tenth) - 72.0).abs() < 0.5);
        assert_eq!(side_at(tenth, 256), 128);
        assert_eq!(side_at(1000.0, 64), MIN_SHADOW_MAP);
        // Hysteresis: at 110 px (power of two 128) the 256 map stays until the diameter is 102
        // px or less (0.8 x 128).
        let at_px = |px: f32| tenth * 72.0 / px;
        assert_eq!(side_at(at_px(110.0), 256), 256);
        assert_eq!(side_at(at_px(100.0), 256), 128);
        assert_eq!(side_at(at_px(140.0), 128), 256, "growing is immediate");
        // Inside the sphere: the scene's.
        assert_eq!(side_at(0.1, 32), 256);
    }
}
