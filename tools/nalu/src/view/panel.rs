//! The egui panel: every tweakable the scene exposes (camera, light, Marschner lobes and
//! absorption, opacity maps, simulation and head motion) and a GPU timing window. The panel
//! edits a [`Scene`] in place; the viewer compares it with the renderer's and applies changes.
//! Sliders never clamp values a scene file set outside their range (only edits are clamped).

use super::orbit::{angles_of, direction_of, PITCH_LIMIT_DEG};
use super::timings::TimingAverages;
use egui::emath::Numeric;
use egui::{CollapsingHeader, ComboBox, Slider, SliderClamping, Ui};
use hair_engine::scene::{BendKey, LutAxes, MotionPreset, PlaneMethod, RenderPath, Scene, Shading};
use std::ops::RangeInclusive;

/// Head motion presets the panel offers.
pub const MOTION_PRESETS: &[MotionPreset] = MotionPreset::ALL;
/// Opacity-map slice counts the renderer supports.
pub const SLICE_COUNTS: &[u32] = &[4, 8, 16, 32, 64];
/// Opacity-map sizes offered (texels per side).
pub const MAP_SIZES: &[u32] = &[128, 256, 512, 1024, 2048];
/// Lookup-table sizes offered (texels per side).
pub const LUT_SIZES: &[u32] = &[32, 64, 128, 256, 512];
/// The largest K the panel offers: what every path allows (the k-buffer's most slots).
pub const RESOLVE_K_MAX: u32 = hair_render::kbuffer::MAX_K;

/// Width of the docked panel, open (egui points).
pub const PANEL_WIDTH_PT: f32 = 300.0;
/// Width of the docked panel, collapsed to its open button (egui points).
pub const COLLAPSED_WIDTH_PT: f32 = 28.0;

/// Something the panel asks the viewer to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PanelAction {
    /// Write a screenshot of the next presented frame.
    Screenshot,
    /// Put the camera back where the scene file had it.
    ResetCamera,
    /// Put every setting back to the scene file's.
    ResetScene,
    /// Open or collapse the docked panel.
    TogglePanel,
    /// Switch a debug view (`hair_engine::Renderer::debug_views`) on or off.
    DebugView {
        /// The view's name.
        name: &'static str,
        /// On or off.
        on: bool,
    },
}

/// Facts the panel shows.
#[derive(Debug, Clone, Copy)]
pub struct PanelInfo<'a> {
    /// Device name.
    pub device: &'a str,
    /// Renderer image size (px).
    pub render_px: (u32, u32),
    /// Window size (px).
    pub window_px: (u32, u32),
    /// Moving averages of the timings.
    pub timings: &'a TimingAverages,
    /// A status line (last screenshot, rebuild in progress, errors).
    pub status: &'a str,
    /// Start with every section of the controls expanded (the viewer starts them collapsed).
    pub expand_sections: bool,
    /// Every debug view the renderer offers, and whether it is on.
    pub debug_views: &'a [(&'static str, bool)],
}

/// Draws the panel docked on the left of the view ([`PANEL_WIDTH_PT`] wide, or collapsed to a
/// [`COLLAPSED_WIDTH_PT`] strip with its open button when `open` is false): the controls, the
/// debug views and the GPU timings, beside the view and never over it.
pub fn show(root: &mut Ui, scene: &mut Scene, info: &PanelInfo<'_>, open: bool) -> Vec<PanelAction> {
    let mut actions = Vec::new();
    if !open {
        egui::Panel::left("controls collapsed")
            .exact_size(COLLAPSED_WIDTH_PT)
            .resizable(false)
            .show(root, |ui| {
                if ui.button(">").on_hover_text("show the controls").clicked() {
                    actions.push(PanelAction::TogglePanel);
                }
            });
        return actions;
    }
    egui::Panel::left("controls")
        .exact_size(PANEL_WIDTH_PT)
        .resizable(false)
        .show(root, |ui| {
            ui.horizontal(|ui| {
                if ui.button("<").on_hover_text("collapse the panel").clicked() {
                    actions.push(PanelAction::TogglePanel);
                }
                ui.strong("Controls");
            });
            egui::ScrollArea::vertical().show(ui, |ui| {
                controls(ui, scene, info.expand_sections, &mut actions);
                debug_views(ui, info, &mut actions);
                CollapsingHeader::new("GPU timings")
                    .default_open(true)
                    .show(ui, |ui| timings(ui, info));
            });
        });
    actions
}

fn slider<T: Numeric>(ui: &mut Ui, value: &mut T, range: RangeInclusive<T>, text: &str) -> bool {
    ui.add(
        Slider::new(value, range)
            .text(text)
            .clamping(SliderClamping::Edits),
    )
    .changed()
}

/// A slider over decades (stiffnesses span 0 and 1e2..1e7).
fn log_slider(ui: &mut Ui, value: &mut f64, range: RangeInclusive<f64>, text: &str) -> bool {
    ui.add(
        Slider::new(value, range)
            .logarithmic(true)
            .text(text)
            .clamping(SliderClamping::Edits),
    )
    .changed()
}

fn combo<T: PartialEq + Copy + std::fmt::Display>(ui: &mut Ui, label: &str, value: &mut T, options: &[T]) {
    ComboBox::from_label(label)
        .selected_text(value.to_string())
        .show_ui(ui, |ui| {
            for &o in options {
                ui.selectable_value(value, o, o.to_string());
            }
        });
}

/// The controls; `expand` opens every section initially.
pub fn controls(ui: &mut Ui, scene: &mut Scene, expand: bool, actions: &mut Vec<PanelAction>) {
    ui.horizontal(|ui| {
        if ui.button("Screenshot (F12)").clicked() {
            actions.push(PanelAction::Screenshot);
        }
        if ui.button("Reset scene").clicked() {
            actions.push(PanelAction::ResetScene);
        }
    });
    ui.weak("mouse and keys: hover here").on_hover_text(
        "Left-drag: orbit. Wheel: zoom. Right-drag: light. Middle- or shift-drag: pan.\n\
         F12/P: screenshot. H: hide the panel. R: reset the camera. Esc/Q: quit.",
    );

    CollapsingHeader::new("Light")
        .default_open(expand)
        .show(ui, |ui| {
            let l = &mut scene.light;
            let (mut az, mut el) = angles_of(l.toward);
            let a = slider(ui, &mut az, -180.0..=180.0, "azimuth (deg)");
            let e = slider(ui, &mut el, -PITCH_LIMIT_DEG..=PITCH_LIMIT_DEG, "elevation (deg)");
            if a || e {
                l.toward = direction_of(az, el);
            }
            let mut intensity = (l.radiance[0] + l.radiance[1] + l.radiance[2]) / 3.0;
            if slider(ui, &mut intensity, 0.0..=20.0, "intensity") {
                l.radiance = [intensity; 3];
            }
            let mut ambient = (l.ambient[0] + l.ambient[1] + l.ambient[2]) / 3.0;
            if slider(ui, &mut ambient, 0.0..=2.0, "ambient") {
                l.ambient = [ambient; 3];
            }
            slider(ui, &mut l.exposure, 0.1..=4.0, "exposure");
        });

    CollapsingHeader::new("Material (Marschner)")
        .default_open(expand)
        .show(ui, |ui| {
            let m = &mut scene.material;
            slider(ui, &mut m.shift_r_deg, -20.0..=0.0, "R shift (deg)");
            slider(ui, &mut m.width_r_deg, 1.0..=30.0, "R width (deg)");
            slider(ui, &mut m.strength[0], 0.0..=4.0, "R strength");
            slider(ui, &mut m.strength[1], 0.0..=4.0, "TT strength");
            slider(ui, &mut m.strength[2], 0.0..=4.0, "TRT strength");
            slider(ui, &mut m.absorption[0], 0.0..=3.0, "absorption R");
            slider(ui, &mut m.absorption[1], 0.0..=3.0, "absorption G");
            slider(ui, &mut m.absorption[2], 0.0..=3.0, "absorption B");
            slider(ui, &mut m.eta, 1.2..=2.5, "index of refraction");
            combo(ui, "LUT size", &mut m.lut_size, LUT_SIZES);
            combo(ui, "LUT axes", &mut m.lut_axes, LutAxes::ALL);
            combo(ui, "shading", &mut m.shading, Shading::ALL);
            ui.checkbox(&mut m.dual_scattering, "dual scattering (multiple scattering)");
            ui.add_enabled_ui(!m.dual_scattering, |ui| {
                slider(ui, &mut m.multiple_scattering, 0.0..=1.0, "stand-in strength");
            });
        });

    CollapsingHeader::new("Shadows (opacity maps)")
        .default_open(expand)
        .show(ui, |ui| {
            let s = &mut scene.shadows;
            ui.checkbox(&mut s.enabled, "shadows");
            combo(ui, "slices", &mut s.slices, SLICE_COUNTS);
            combo(ui, "planes", &mut s.method, PlaneMethod::ALL);
            slider(ui, &mut s.deep_span, 0.02..=1.0, "deep span (of depth range)");
            combo(ui, "map size", &mut s.map_size, MAP_SIZES);
            ui.add(
                Slider::new(&mut s.kappa_per_m, 0.0..=20000.0)
                    .logarithmic(true)
                    .text("kappa (1/m)")
                    .clamping(SliderClamping::Edits),
            );
            slider(ui, &mut s.z_bias_m, 0.0..=0.05, "z bias (m)");
            // The method's default until moved.
            let mut bias = s.z_bias_planes();
            if slider(ui, &mut bias, 0.0..=1.0, "z bias (plane spacings)") {
                s.z_bias_planes_set = Some(bias);
            }
        });

    CollapsingHeader::new("Main pass")
        .default_open(expand)
        .show(ui, |ui| {
            let r = &mut scene.render;
            combo(ui, "path", &mut r.path, RenderPath::ALL);
            slider(
                ui,
                &mut r.resolve_k,
                1..=RESOLVE_K_MAX,
                "K (nearest fragments sorted)",
            );
            ui.checkbox(&mut r.lod, "level of detail");
            if r.lod {
                slider(ui, &mut r.lod_coverage, 0.05..=1.0, "LOD coverage per kept hair");
                slider(ui, &mut r.lod_fade, 0.0..=1.0, "LOD fade band");
                slider(ui, &mut r.lod_curve_px, 0.0..=4.0, "LOD curve error (px)");
            }
        });

    CollapsingHeader::new("Simulation and motion")
        .default_open(expand)
        .show(ui, |ui| {
            let sim = &mut scene.sim;
            ui.checkbox(&mut sim.enabled, "simulate");
            slider(ui, &mut sim.iterations, 1..=16, "iterations");
            slider(ui, &mut sim.substeps, 1..=16, "substeps");
            slider(ui, &mut sim.damping_per_s, 0.0..=20.0, "damping (1/s)");
            slider(ui, &mut sim.gravity_mps2[1], -20.0..=0.0, "gravity y (m/s^2)");
            combo(ui, "bending", &mut sim.bend, BendKey::ALL);
            if sim.bend != BendKey::Off {
                log_slider(
                    ui,
                    &mut sim.bend_stiffness_root_per_s2,
                    0.0..=1e7,
                    "bend root (1/s^2)",
                );
                log_slider(
                    ui,
                    &mut sim.bend_stiffness_tip_per_s2,
                    0.0..=1e7,
                    "bend tip (1/s^2)",
                );
                slider(ui, &mut sim.bend_damping_ratio, 0.0..=2.0, "bend damping ratio");
            }
            combo(ui, "head motion", &mut scene.motion.preset, MOTION_PRESETS);
        });

    CollapsingHeader::new("Camera")
        .default_open(expand)
        .show(ui, |ui| {
            let c = &mut scene.camera;
            slider(ui, &mut c.yaw_deg, -180.0..=180.0, "yaw (deg)");
            slider(
                ui,
                &mut c.pitch_deg,
                -PITCH_LIMIT_DEG..=PITCH_LIMIT_DEG,
                "pitch (deg)",
            );
            slider(ui, &mut c.distance_m, 0.15..=5.0, "distance (m)");
            slider(ui, &mut c.fov_y_deg, 5.0..=90.0, "fov y (deg)");
            if ui.button("Reset camera (R)").clicked() {
                actions.push(PanelAction::ResetCamera);
            }
        });
}

/// The renderer's debug views, each a checkbox.
fn debug_views(ui: &mut Ui, info: &PanelInfo<'_>, actions: &mut Vec<PanelAction>) {
    CollapsingHeader::new("Debug views")
        .default_open(info.expand_sections)
        .show(ui, |ui| {
            for &(name, on) in info.debug_views {
                let mut checked = on;
                if ui.checkbox(&mut checked, name).changed() {
                    actions.push(PanelAction::DebugView { name, on: checked });
                }
            }
        });
}

fn timings(ui: &mut Ui, info: &PanelInfo<'_>) {
    let t = info.timings;
    ui.label(format!("render {}x{}", info.render_px.0, info.render_px.1))
        .on_hover_text(format!(
            "{}\nwindow {}x{}",
            info.device, info.window_px.0, info.window_px.1
        ));
    if let Some(ms) = t.frame_ms() {
        ui.label(format!("frame {ms:.1} ms ({:.1} fps)", 1000.0 / ms.max(1e-3)));
    }
    egui::Grid::new("timings").striped(true).show(ui, |ui| {
        ui.strong("pass");
        ui.strong("ms");
        ui.end_row();
        for row in t.rows() {
            ui.label(&row.name);
            if row.ran_last_frame {
                ui.monospace(format!("{:8.3}", row.mean_ms));
            } else {
                ui.weak("skipped");
            }
            ui.end_row();
        }
        ui.strong("GPU total");
        ui.monospace(format!("{:8.3}", t.gpu_total_ms()));
        ui.end_row();
    });
    if !info.status.is_empty() {
        ui.separator();
        ui.label(info.status);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(scene: &mut Scene, compact: bool, frames: usize) -> Vec<PanelAction> {
        let ctx = egui::Context::default();
        let timings = TimingAverages::new(4);
        let info = PanelInfo {
            device: "test",
            render_px: (320, 240),
            window_px: (640, 480),
            timings: &timings,
            status: "",
            expand_sections: true,
            debug_views: &[("shadow map view", false)],
        };
        let mut actions = Vec::new();
        for _ in 0..frames {
            let input = egui::RawInput {
                screen_rect: Some(egui::Rect::from_min_size(
                    egui::Pos2::ZERO,
                    egui::vec2(640.0, 480.0),
                )),
                ..Default::default()
            };
            let mut out = ctx.run_ui(input, |ui| {
                actions.extend(show(ui, scene, &info, !compact));
            });
            assert!(!out.shapes.is_empty());
            out.textures_delta.clear();
        }
        actions
    }

    #[test]
    fn the_panel_without_input_changes_nothing() {
        // Values outside the sliders' ranges (a scene file may set them) must survive too.
        let mut scene = Scene::default();
        scene.material.width_r_deg = 45.0;
        scene.shadows.kappa_per_m = 50_000.0;
        scene.sim.iterations = 40;
        let before = scene.clone();
        for compact in [false, true] {
            let actions = run(&mut scene, compact, 3);
            assert!(actions.is_empty(), "{actions:?}");
            assert_eq!(scene, before);
        }
    }

    #[test]
    fn every_offered_choice_is_a_valid_scene() {
        for &p in MOTION_PRESETS {
            let mut s = Scene::default();
            s.motion.preset = p;
            s.validate().unwrap_or_else(|e| panic!("preset {p}: {e:#}"));
        }
        for &path in RenderPath::ALL {
            for k in [1, RESOLVE_K_MAX] {
                let mut s = Scene::default();
                s.render.path = path;
                s.render.resolve_k = k;
                s.validate().unwrap_or_else(|e| panic!("{path} K={k}: {e:#}"));
            }
        }
        for &n in SLICE_COUNTS {
            let mut s = Scene::default();
            s.shadows.slices = n;
            s.validate().unwrap();
            s.shadows.method = PlaneMethod::Deep;
            s.validate().unwrap();
            s.shadows.method = PlaneMethod::Volume;
            s.validate().unwrap();
            s.shadows.method = PlaneMethod::DeepVolume;
            s.validate().unwrap();
        }
        for (&m, &l) in MAP_SIZES.iter().zip(LUT_SIZES) {
            let mut s = Scene::default();
            s.shadows.map_size = m;
            s.material.lut_size = l;
            s.validate().unwrap();
        }
    }
}
