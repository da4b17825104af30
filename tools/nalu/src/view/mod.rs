//! `nalu view`: the interactive viewer. A winit window with a Vulkan swapchain; each frame the
//! [`Renderer`] renders the hair into its own colour image (one submission, waited), then the
//! [`composite::Compositor`] blits that image into the acquired swapchain image, draws the
//! egui panel over it and presents (a second submission, fenced).
//!
//! Controls: left-drag orbits, the wheel zooms, right-drag swings the light, middle-drag (or
//! shift + left-drag) pans; F12 or P writes a screenshot, H hides the panel, R resets the
//! camera, Esc or Q quits. `--exit-after N --screenshot FILE` presents N frames, writes the
//! last presented frame and exits (the viewer test and CI use it under Xvfb).

pub mod composite;
pub mod orbit;
pub mod panel;
pub mod scene_controls;
pub mod screenshot;
pub mod timings;
pub mod window;

use crate::cli::ViewArgs;
use anyhow::{bail, Context as _};
use composite::{CompositeFrame, Compositor};
use hair_engine::renderer::Renderer;
use hair_engine::scene::Scene;
use orbit::{DragMode, OrbitInput};
use panel::{PanelAction, PanelInfo};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};
use timings::TimingAverages;
use vk_core::{vk, Context, ContextOptions};
use window::WindowTarget;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

/// Frames the timing panel averages over.
const TIMING_WINDOW_FRAMES: usize = 30;
/// A resize rebuilds the renderer at the new size once the window has kept its size this long
/// (until then the old render is scaled into the window).
const RESIZE_SETTLE: Duration = Duration::from_millis(300);
/// Windows narrower than this start with the panel collapsed so the hair stays visible.
const COMPACT_BELOW_PX: u32 = 500;
/// `--exit-after` gives up when the window has not presented its frames in this time (a
/// window that never becomes visible must not hang CI).
const EXIT_AFTER_TIMEOUT: Duration = Duration::from_secs(300);

/// The render size for a window of `window_px` at `scale` (at least 1 x 1).
/// The bounding sphere of the head and the guides at rest (centre, radius in m).
fn groom_bounds(geometry: &hair_geom::scene::SceneGeometry) -> (glam::Vec3, f32) {
    let points: Vec<glam::Vec3> = geometry
        .head
        .positions
        .iter()
        .chain(&geometry.guides.positions)
        .copied()
        .collect();
    let sphere = hair_render::shadow::light_space::BoundingSphere::from_points(&points, 0.0);
    (sphere.center, sphere.radius_m)
}

/// Where the 3D view goes in a `window` px window beside a docked panel `panel_px` wide on the
/// left: `[x0, y0, x1, y1]`, at least a pixel wide.
pub fn view_rect(window: vk::Extent2D, panel_px: u32) -> [i32; 4] {
    let x0 = panel_px.min(window.width.saturating_sub(1));
    [x0 as i32, 0, window.width as i32, window.height as i32]
}

/// The size of a [`view_rect`].
pub fn view_extent(rect: [i32; 4]) -> vk::Extent2D {
    vk::Extent2D {
        width: (rect[2] - rect[0]).max(1) as u32,
        height: (rect[3] - rect[1]).max(1) as u32,
    }
}

/// The docked panel's width in px: open, collapsed to its button strip, or hidden (H).
pub fn panel_px(ui_visible: bool, open: bool, pixels_per_point: f32) -> u32 {
    let points = match (ui_visible, open) {
        (false, _) => 0.0,
        (true, true) => panel::PANEL_WIDTH_PT,
        (true, false) => panel::COLLAPSED_WIDTH_PT,
    };
    (points * pixels_per_point).ceil() as u32
}

pub fn render_size(window_px: vk::Extent2D, scale: f32) -> (u32, u32) {
    let s = |v: u32| ((v as f32 * scale).round() as u32).clamp(1, 16384);
    (s(window_px.width), s(window_px.height))
}

/// Runs the viewer until the window closes (or `--exit-after` frames were presented).
pub fn run(args: &ViewArgs) -> anyhow::Result<()> {
    if let Some(s) = args.render_scale {
        if !(s.is_finite() && s > 0.0 && s <= 4.0) {
            bail!("--render-scale must be in (0, 4] (got {s})");
        }
    }
    if let Some(path) = &args.screenshot {
        crate::output::check_output_file("--screenshot", path, &["png"])?;
    }
    let scene = Scene::load_or_default(args.scene.as_deref())?;
    let event_loop = EventLoop::new().context(
        "opening the display for the viewer window (is DISPLAY set? headless machines can run it under Xvfb)",
    )?;
    let mut options = ContextOptions::from_env();
    options.instance_extensions = window::surface_extensions(&event_loop)?;
    options.swapchain = true;
    let ctx = Context::new(&options).context("creating the Vulkan context")?;
    let validation = ctx.info().validation;
    let log = ctx.validation_log();
    let scale = args
        .render_scale
        .unwrap_or(if ctx.info().device_type == vk::PhysicalDeviceType::CPU {
            0.5
        } else {
            1.0
        });
    let mut app = App {
        gpu: None,
        error: None,
        args: args.clone(),
        scale,
        file_scene: scene.clone(),
        scene,
        presented: 0,
        mean_frame_ms: None,
        started: Instant::now(),
        shot_requests: Vec::new(),
        shot_names: screenshot::ScreenshotNames::new(Path::new("."), args.screenshot.as_deref()),
        debug_views: Vec::new(),
        ctx,
    };
    event_loop.set_control_flow(ControlFlow::Poll);
    let run = event_loop.run_app(&mut app);
    let error = app.error.take();
    let (presented, mean_frame_ms) = (app.presented, app.mean_frame_ms);
    // Everything on the device goes before the context, so leak reports reach the log.
    drop(app);
    if validation {
        let messages = log.messages();
        println!("validation messages: {}", messages.len());
        for m in &messages {
            eprintln!("validation: {}: {}", m.id_name, m.text);
        }
        if error.is_none() && !messages.is_empty() {
            bail!("{} validation message(s) (listed above)", messages.len());
        }
    }
    if let Some(e) = error {
        return Err(e);
    }
    run.context("the window's event loop failed")?;
    match mean_frame_ms {
        Some(ms) => {
            println!("presented {presented} frames, {ms:.1} ms per frame (last {TIMING_WINDOW_FRAMES})")
        }
        None => println!("presented {presented} frames"),
    }
    Ok(())
}

/// Where a requested screenshot goes.
#[derive(Debug, Clone)]
struct ShotRequest {
    path: PathBuf,
}

/// Device state that exists once the window does. Field order is drop order: the compositor
/// (waits for its fence), the renderer, then the swapchain and the window.
struct Gpu {
    compositor: Compositor,
    renderer: Renderer,
    target: WindowTarget,
    egui_state: egui_winit::State,
    egui_ctx: egui::Context,
    orbit: OrbitInput,
    shift: bool,
    timings: TimingAverages,
    last_frame: Option<Instant>,
    resized_at: Option<Instant>,
    /// The window size the renderer was built for (a settled resize builds it again for the
    /// view beside the panel; opening or collapsing the panel only refits it).
    built_for: vk::Extent2D,
    /// The docked panel is open (else collapsed to its button strip).
    panel_open: bool,
    ui_visible: bool,
    /// The screenshots whose readback is in the composite now in flight.
    shot_in_flight: Vec<ShotRequest>,
    status: String,
}

struct App {
    gpu: Option<Gpu>,
    error: Option<anyhow::Error>,
    args: ViewArgs,
    scale: f32,
    /// The scene as loaded (what "reset" goes back to).
    file_scene: Scene,
    /// The scene as edited by the panel and the mouse.
    scene: Scene,
    presented: u32,
    /// Mean frame time over the last frames, kept when the window goes.
    mean_frame_ms: Option<f64>,
    started: Instant,
    /// Screenshots asked for since the last frame, each with its own file.
    shot_requests: Vec<ShotRequest>,
    shot_names: screenshot::ScreenshotNames,
    /// The debug views switched on in the panel (kept when the renderer is rebuilt).
    debug_views: Vec<&'static str>,
    ctx: Arc<Context>,
}

fn build_renderer(
    ctx: &Arc<Context>,
    scene: &Scene,
    size: (u32, u32),
    debug_views: &[&str],
) -> anyhow::Result<Renderer> {
    let mut r = crate::progress::with_spinner("building the scene", || {
        Renderer::new(ctx, scene.clone(), size.0, size.1)
    })?;
    for view in debug_views {
        r.set_debug_view(view, true)?;
    }
    if r.scene().sim.enabled {
        crate::progress::settle_with_bar(&mut r, scene.sim.settle_s)?;
    }
    Ok(r)
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    fn create_gpu(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<Gpu> {
        let attrs = Window::default_attributes()
            .with_title(format!("nalu - {}", self.ctx.info().name))
            .with_inner_size(winit::dpi::PhysicalSize::new(self.args.width, self.args.height));
        let window = Arc::new(event_loop.create_window(attrs).context("creating the window")?);
        let target = WindowTarget::new(&self.ctx, Arc::clone(&window), !self.args.no_vsync)?;
        let mut px = target.size_px();
        if px.width == 0 || px.height == 0 {
            px = vk::Extent2D {
                width: self.args.width,
                height: self.args.height,
            };
        }
        let ui_visible = !self.args.hide_ui;
        let panel_open = px.width >= COMPACT_BELOW_PX;
        let ppp = window.scale_factor() as f32;
        let view = view_extent(view_rect(px, panel_px(ui_visible, panel_open, ppp)));
        let renderer = build_renderer(
            &self.ctx,
            &self.scene,
            render_size(view, self.scale),
            &self.debug_views,
        )?;
        // The head and hair in full view on start: the scene's camera unless it cuts them.
        let (centre, radius) = groom_bounds(renderer.geometry());
        let aspect = view.width as f32 / view.height.max(1) as f32;
        if !scene_controls::sphere_in_view(&self.scene.camera, centre, radius, aspect) {
            self.scene.camera =
                scene_controls::frame_sphere(&self.scene.camera, centre, radius, aspect, 0.92);
        }
        let format = if target.swapchain.format().format == vk::Format::UNDEFINED {
            vk::Format::B8G8R8A8_SRGB
        } else {
            target.swapchain.format().format
        };
        let compositor = Compositor::new(&self.ctx, format)?;
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &*window,
            Some(window.scale_factor() as f32),
            None,
            Some(4096),
        );
        Ok(Gpu {
            compositor,
            renderer,
            target,
            egui_state,
            egui_ctx,
            orbit: OrbitInput::default(),
            shift: false,
            timings: TimingAverages::new(TIMING_WINDOW_FRAMES),
            last_frame: None,
            resized_at: None,
            built_for: px,
            panel_open,
            ui_visible,
            shot_in_flight: Vec::new(),
            status: String::new(),
        })
    }

    fn request_screenshot(&mut self) {
        let path = self.shot_names.next();
        self.shot_requests.push(ShotRequest { path });
    }

    /// Finishes the previous composite; writes its screenshot, if it carried one.
    fn finish_composite(&mut self) -> anyhow::Result<()> {
        let Some(gpu) = self.gpu.as_mut() else {
            return Ok(());
        };
        let image = gpu.compositor.wait()?;
        let shots = std::mem::take(&mut gpu.shot_in_flight);
        if let Some(image) = image {
            for req in &shots {
                screenshot::write_png(&req.path, &image)?;
                let msg = format!(
                    "screenshot: wrote {} ({}x{})",
                    req.path.display(),
                    image.width(),
                    image.height()
                );
                println!("{msg}");
                gpu.status = msg;
            }
        }
        Ok(())
    }

    /// Applies the edited scene to the renderer (which re-runs only the passes that depend on
    /// what changed). A scene the renderer refuses is reported in the panel and the edit is
    /// undone, so one bad value does not end the session.
    fn apply_scene(&mut self) -> anyhow::Result<()> {
        let Some(gpu) = self.gpu.as_mut() else {
            return Ok(());
        };
        if *gpu.renderer.scene() == self.scene {
            return Ok(());
        }
        if let Err(e) = gpu.renderer.apply_scene(self.scene.clone()) {
            gpu.status = format!("scene change refused: {e:#}");
            eprintln!("nalu view: {}", gpu.status);
            self.scene = gpu.renderer.scene().clone();
        }
        Ok(())
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        self.finish_composite()?;
        let Some(gpu) = self.gpu.as_mut() else {
            return Ok(());
        };
        let now = Instant::now();
        let frame_ms = gpu
            .last_frame
            .replace(now)
            .map_or(0.0, |t| (now - t).as_secs_f64() * 1e3);
        let window_px = gpu.target.size_px();
        if window_px.width == 0 || window_px.height == 0 {
            // Minimised: nothing to show; do not burn the CPU.
            std::thread::sleep(Duration::from_millis(50));
            return Ok(());
        }

        // A settled resize renders at the new size of the view beside the panel.
        let ppp = gpu.target.window.scale_factor() as f32;
        let view = view_rect(window_px, panel_px(gpu.ui_visible, gpu.panel_open, ppp));
        let want = render_size(view_extent(view), self.scale);
        let resized = window_px != gpu.built_for && want != gpu.renderer.size();
        if resized && gpu.resized_at.is_none_or(|t| t.elapsed() >= RESIZE_SETTLE) {
            gpu.resized_at = None;
            gpu.built_for = window_px;
            self.ctx.wait_idle()?;
            let scene = gpu.renderer.scene().clone();
            gpu.renderer = build_renderer(&self.ctx, &scene, want, &self.debug_views)?;
        }

        // The panel.
        let window = Arc::clone(&gpu.target.window);
        let raw = gpu.egui_state.take_egui_input(&window);
        let mut actions = Vec::new();
        let debug_views: Vec<(&'static str, bool)> = Renderer::debug_views()
            .into_iter()
            .map(|v| (v, self.debug_views.contains(&v)))
            .collect();
        let info = PanelInfo {
            debug_views: &debug_views,
            device: &self.ctx.info().name,
            render_px: gpu.renderer.size(),
            window_px: (window_px.width, window_px.height),
            timings: &gpu.timings,
            status: &gpu.status,
            expand_sections: false,
        };
        let (scene, visible, open) = (&mut self.scene, gpu.ui_visible, gpu.panel_open);
        let output = gpu.egui_ctx.run_ui(raw, |ui| {
            if visible {
                actions = panel::show(ui, scene, &info, open);
            }
        });
        gpu.egui_state
            .handle_platform_output(&window, output.platform_output);
        let primitives = gpu.egui_ctx.tessellate(output.shapes, output.pixels_per_point);
        gpu.compositor.update_textures(output.textures_delta)?;
        let mut switched = Vec::new();
        let mut toggle_panel = false;
        for action in actions {
            match action {
                PanelAction::Screenshot => self.request_screenshot(),
                PanelAction::ResetCamera => self.scene.camera = self.file_scene.camera.clone(),
                PanelAction::ResetScene => self.scene = self.file_scene.clone(),
                PanelAction::TogglePanel => toggle_panel = !toggle_panel,
                PanelAction::DebugView { name, on } => {
                    self.debug_views.retain(|v| *v != name);
                    if on {
                        self.debug_views.push(name);
                    }
                    switched.push((name, on));
                }
            }
        }

        self.apply_scene()?;
        let Some(gpu) = self.gpu.as_mut() else {
            return Ok(());
        };
        for (name, on) in switched {
            gpu.renderer.set_debug_view(name, on)?;
        }
        gpu.panel_open ^= toggle_panel;
        let passes = gpu.renderer.frame(self.scene.motion.dt_s)?;

        let Some(acquired) = gpu.target.swapchain.acquire(window_px)? else {
            return Ok(());
        };
        let last_frame = self.args.exit_after.is_some_and(|n| self.presented + 1 >= n);
        if last_frame {
            if let Some(path) = self.args.screenshot.clone() {
                self.shot_requests.push(ShotRequest { path });
            }
        }
        let shots = std::mem::take(&mut self.shot_requests);
        let copyable = gpu
            .target
            .swapchain
            .usage()
            .contains(vk::ImageUsageFlags::TRANSFER_SRC);
        let (source, source_last) = gpu.renderer.color_target();
        gpu.compositor.submit(&CompositeFrame {
            source,
            source_last,
            target: &acquired,
            target_copyable: copyable,
            view,
            primitives: &primitives,
            pixels_per_point: output.pixels_per_point,
            screenshot: !shots.is_empty(),
        })?;
        gpu.target.swapchain.present(&acquired)?;
        self.presented += 1;
        if !shots.is_empty() {
            if copyable {
                gpu.shot_in_flight = shots;
            } else {
                // The surface cannot be read back: write the 3D view without the panel.
                let (w, h) = gpu.renderer.size();
                let pixels = gpu.renderer.read_pixels()?;
                let image =
                    image::RgbaImage::from_raw(w, h, pixels).context("readback has the wrong size")?;
                for req in &shots {
                    screenshot::write_png(&req.path, &image)?;
                    println!(
                        "screenshot: wrote {} ({w}x{h}, render only: the surface has no TRANSFER_SRC)",
                        req.path.display()
                    );
                }
            }
        }
        let mut all = passes;
        all.extend_from_slice(gpu.compositor.timings());
        gpu.timings.push_frame(&all, frame_ms);

        if last_frame {
            self.finish_composite()?;
            event_loop.exit();
        }
        Ok(())
    }

    fn handle_event(&mut self, event_loop: &ActiveEventLoop, event: WindowEvent) -> anyhow::Result<()> {
        let Some(gpu) = self.gpu.as_mut() else {
            return Ok(());
        };
        let consumed = gpu
            .egui_state
            .on_window_event(&gpu.target.window, &event)
            .consumed;
        let egui_pointer = gpu.ui_visible && gpu.egui_ctx.egui_wants_pointer_input();
        let egui_keys = gpu.ui_visible && gpu.egui_ctx.egui_wants_keyboard_input();
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(_) => {
                gpu.target.swapchain.invalidate();
                gpu.resized_at = Some(Instant::now());
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop)?,
            WindowEvent::ModifiersChanged(m) => gpu.shift = m.state().shift_key(),
            WindowEvent::KeyboardInput { event, .. }
                if !consumed && !egui_keys && event.state == ElementState::Pressed && !event.repeat =>
            {
                match event.physical_key {
                    PhysicalKey::Code(KeyCode::F12 | KeyCode::KeyP) => self.request_screenshot(),
                    PhysicalKey::Code(KeyCode::KeyH) => gpu.ui_visible = !gpu.ui_visible,
                    PhysicalKey::Code(KeyCode::KeyR) => {
                        self.scene.camera = self.file_scene.camera.clone();
                    }
                    PhysicalKey::Code(KeyCode::Escape | KeyCode::KeyQ) => event_loop.exit(),
                    _ => {}
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let mode = match button {
                    MouseButton::Left if gpu.shift => Some(DragMode::Pan),
                    MouseButton::Left => Some(DragMode::Orbit),
                    MouseButton::Right => Some(DragMode::Light),
                    MouseButton::Middle => Some(DragMode::Pan),
                    _ => None,
                };
                match state {
                    ElementState::Pressed if !egui_pointer && !consumed => gpu.orbit.set_drag(mode),
                    ElementState::Released => gpu.orbit.set_drag(None),
                    ElementState::Pressed => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let h = gpu.target.size_px().height as f32;
                gpu.orbit.cursor_moved(
                    (position.x, position.y),
                    h,
                    &mut self.scene.camera,
                    &mut self.scene.light,
                );
            }
            WindowEvent::MouseWheel { delta, .. } if !egui_pointer && !consumed => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                orbit::zoom(&mut self.scene.camera, lines);
            }
            _ => {}
        }
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_some() || self.error.is_some() {
            return;
        }
        match self.create_gpu(event_loop) {
            Ok(gpu) => {
                gpu.target.window.request_redraw();
                self.gpu = Some(gpu);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.handle_event(event_loop, event) {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if self.args.exit_after.is_some() && self.started.elapsed() > EXIT_AFTER_TIMEOUT {
            let n = self.presented;
            self.fail(
                event_loop,
                anyhow::anyhow!(
                    "--exit-after: only {n} frames presented in {} s (is the window visible?)",
                    EXIT_AFTER_TIMEOUT.as_secs()
                ),
            );
            return;
        }
        if let Some(gpu) = &self.gpu {
            gpu.target.window.request_redraw();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        // Let the last composite finish, then release the swapchain and window while the
        // display connection is certainly still open.
        if let Err(e) = self.finish_composite() {
            if self.error.is_none() {
                self.error = Some(e);
            }
        }
        self.mean_frame_ms = self.gpu.as_ref().and_then(|g| g.timings.frame_ms());
        self.gpu = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_view_lies_beside_the_panel() {
        let e = |width, height| vk::Extent2D { width, height };
        let open = panel_px(true, true, 1.0);
        assert_eq!(open, 300);
        let view = view_rect(e(1280, 720), open);
        assert_eq!(view, [300, 0, 1280, 720], "the whole window right of the panel");
        assert_eq!(view_extent(view), e(980, 720));
        assert_eq!(
            view_rect(e(1280, 720), panel_px(false, true, 2.0)),
            [0, 0, 1280, 720]
        );
        assert_eq!(panel_px(true, false, 2.0), 56, "the collapsed strip, at 2x");
        // A window narrower than the panel keeps a pixel of view.
        assert_eq!(view_extent(view_rect(e(200, 100), open)), e(1, 100));
    }

    #[test]
    fn render_size_scales_and_stays_positive() {
        let e = |width, height| vk::Extent2D { width, height };
        assert_eq!(render_size(e(640, 480), 0.5), (320, 240));
        assert_eq!(render_size(e(641, 481), 0.5), (321, 241));
        assert_eq!(render_size(e(1, 1), 0.1), (1, 1));
        assert_eq!(render_size(e(320, 240), 1.0), (320, 240));
    }
}
