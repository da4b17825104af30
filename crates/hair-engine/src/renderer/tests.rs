//! The skipping on a real device (lavapipe in CI), with validation and synchronization
//! validation on: a settled frame runs nothing (its image is last frame's) and looks like a
//! frame that ran every pass; one changed parameter re-runs exactly the passes that depend on it; culled hairs
//! change nothing on screen; a zero-strength lobe left out of the shader changes nothing.

use super::*;
use crate::scene::Shading;

/// Small and quick on lavapipe.
const W: u32 = 96;
const H: u32 = 72;
const DT: f64 = 1.0 / 60.0;
/// Frames a settled default scene may need to come to rest (measured: see the printout).
const MAX_FRAMES_TO_REST: usize = 240;

/// The shared harness: validation and synchronization validation on, and the test fails on any
/// message, those reported while the device is destroyed included ([`finish`]).
fn gpu() -> nalu_tests::Gpu {
    nalu_tests::gpu()
}

/// Destroys the context; the harness fails the test if the layer reported anything.
fn finish(ctx: nalu_tests::Gpu) {
    drop(ctx);
}

fn test_scene() -> Scene {
    let mut s = Scene::default();
    // Smaller maps: the opacity-map build is the slowest pass on lavapipe.
    s.shadows.map_size = 128;
    // Settling is simulation only (no rendering): most of the way to rest there, so that few
    // rendered frames are needed to see the hair still. The default groom on the fitted
    // ellipsoids creeps below the rest speed (1e-4 m/s) after about 9 s (measured on lavapipe:
    // 2.1e-4 m/s at 8 s, 9.4e-5 at 9 s, 3.8e-5 at 10 s, then the f32 floor ~2e-5).
    s.sim.settle_s = 10.0;
    s
}

/// The default scene, gravity and all: its hair comes to rest on the head (hair-sim's contacts
/// are continuous, see tests/tests/sim_head.rs T10), so the simulation can sleep.
fn resting_scene() -> Scene {
    test_scene()
}

/// Builds, settles, and runs frames until the simulation sleeps; returns the frames it took.
fn settled(ctx: &Arc<Context>, scene: Scene) -> (Renderer, usize) {
    let settle = scene.sim.settle_s;
    let mut r = Renderer::new(ctx, scene, W, H).unwrap();
    r.settle(settle).unwrap();
    for n in 1..=MAX_FRAMES_TO_REST {
        r.frame(DT).unwrap();
        if r.hair_motion().at_rest {
            let m = r.hair_motion();
            println!(
                "at rest after {n} frames: max speed {:.3e} m/s, kinetic energy {:.3e} J/kg",
                m.max_speed_mps.unwrap_or(f64::NAN),
                m.kinetic_energy_per_kg.unwrap_or(f64::NAN)
            );
            return (r, n);
        }
    }
    panic!(
        "the hair did not come to rest in {MAX_FRAMES_TO_REST} frames: {:?}",
        r.hair_motion()
    );
}

/// Builds and settles, then switches the simulation off: a still scene that does not depend on
/// the hair coming to rest. Two frames: the first catches up with the settled guides.
fn still(ctx: &Arc<Context>, mut scene: Scene) -> Renderer {
    let settle = scene.sim.settle_s;
    let mut r = Renderer::new(ctx, scene.clone(), W, H).unwrap();
    r.settle(settle).unwrap();
    scene.sim.enabled = false;
    r.apply_scene(scene).unwrap();
    r.frame(DT).unwrap();
    r.frame(DT).unwrap();
    assert_eq!(ran(&r), names(&[]), "{}", r.graph().describe());
    r
}

fn ran(r: &Renderer) -> Vec<String> {
    r.graph().ran().into_iter().map(String::from).collect()
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// The passes that redraw the hair on `r`'s path when the main pass does, in frame order: its
/// frame's passes after those it shares with the forward path (whose frame ends with the main
/// pass and the debug views), without the debug views (off).
fn main_group(r: &Renderer) -> Vec<&'static str> {
    let shared: Vec<&str> = frame_passes(DrawPath::Forward)
        .into_iter()
        .filter(|&p| p != PASS_MAIN)
        .collect();
    let views = Renderer::debug_views();
    frame_passes(r.render_path())
        .into_iter()
        .filter(|p| !shared.contains(p) && !views.contains(p))
        .collect()
}

/// `list` with the main pass standing for its path's [`main_group`].
fn main_names(r: &Renderer, list: &[&str]) -> Vec<String> {
    list.iter()
        .flat_map(|&p| if p == PASS_MAIN { main_group(r) } else { vec![p] })
        .map(String::from)
        .collect()
}

/// Largest per-channel difference of two RGBA8 images, in 1/255 steps.
fn max_diff(a: &[u8], b: &[u8]) -> u8 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

/// The clear colour as stored in the sRGB target.
fn background_srgb8() -> [u8; 3] {
    let enc = |c: f32| {
        let s = if c <= 0.003_130_8 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    };
    [enc(BACKGROUND[0]), enc(BACKGROUND[1]), enc(BACKGROUND[2])]
}

/// Pixels that differ from the clear colour by more than 8/255 in a channel: the frame shows
/// something.
fn lit_pixels(p: &[u8]) -> usize {
    let bg = background_srgb8();
    p.chunks(4)
        .filter(|px| (0..3).any(|k| px[k].abs_diff(bg[k]) > 8))
        .count()
}

/// Renders one frame forced (every pass, no culling) after `dt_s` and returns its pixels; back
/// to skipping. At `dt_s = 0` the simulation pass runs but has no step to take, so the frame
/// recomputes everything from the state the skipping frame reused: the fair comparison (a real
/// step moves resting hair by up to 1e-4 m/s x dt, which flips a few line pixels).
fn forced_pixels(r: &mut Renderer, dt_s: f64) -> Vec<u8> {
    r.set_force_all(true);
    r.frame(dt_s).unwrap();
    // Everything but a simulation that is switched off, and the deep maps' pre-pass for
    // uniform planes.
    let sim_on = r.scene.sim.enabled;
    let deep = r.scene.shadows.method == PlaneMethod::Deep;
    let volume = r.scene.shadows.method.is_volume();
    // The debug views are off.
    let views = Renderer::debug_views();
    let expect: Vec<&str> = frame_passes(r.render_path())
        .into_iter()
        .filter(|p| !views.contains(p))
        .filter(|&p| sim_on || p != PASS_SIM)
        .filter(|&p| deep || p != PASS_OSM_FIRST_DEPTH)
        .filter(|&p| volume || p != PASS_OSM_VOLUME)
        .collect();
    assert_eq!(ran(r), names(&expect), "{}", r.graph().describe());
    let p = r.read_pixels().unwrap();
    r.set_force_all(false);
    p
}

#[test]
fn settled_frame_runs_nothing_and_matches_a_forced_frame() {
    let ctx = gpu();
    {
        let (mut r, _) = settled(&ctx, resting_scene());
        r.frame(DT).unwrap();
        assert_eq!(ran(&r), names(&[]), "{}", r.graph().describe());
        // Every pass is logged as skipped with a reason.
        let skipped: Vec<&str> = r.graph().skipped().iter().map(|s| s.0).collect();
        assert_eq!(skipped, frame_passes(r.render_path()), "{skipped:?}");
        let main_why = r.graph().entry(PASS_MAIN).unwrap().status.clone();
        assert!(
            matches!(&main_why, vk_core::graph::PassStatus::Skipped(w) if w.contains("image unchanged")),
            "{main_why:?}"
        );
        let reason = r.graph().entry(PASS_SIM).unwrap().status.clone();
        assert!(
            matches!(&reason, vk_core::graph::PassStatus::Skipped(w) if w.contains("at rest")),
            "{reason:?}"
        );
        let skipping = r.read_pixels().unwrap();
        let all = forced_pixels(&mut r, 0.0);
        let d = max_diff(&skipping, &all);
        println!(
            "settled frame vs every-pass frame: max difference {d}/255, {} lit pixels",
            lit_pixels(&all)
        );
        assert!(lit_pixels(&all) > 200, "the frame shows the head and hair");
        assert!(d <= 1, "max difference {d}/255");
        // A forced frame with a real step: the resting hair creeps a little.
        let stepped = forced_pixels(&mut r, DT);
        println!(
            "settled frame vs every-pass frame one step later: max difference {}/255",
            max_diff(&skipping, &stepped)
        );
        // The forced frames left everything consistent: skipping resumes at once and shows
        // what the last forced frame computed.
        r.frame(DT).unwrap();
        assert_eq!(ran(&r), names(&[]), "{}", r.graph().describe());
        let again = r.read_pixels().unwrap();
        let d = max_diff(&again, &stepped);
        println!("next skipping frame vs that forced frame: max difference {d}/255");
        assert!(d <= 1, "max difference {d}/255");
    }
    finish(ctx);
}

/// Runs a frame and checks which passes ran.
fn check(r: &mut Renderer, what: &str, expect: &[&str]) {
    r.frame(DT).unwrap();
    println!("{what}: ran {:?}", r.graph().ran());
    assert_eq!(ran(r), main_names(r, expect), "{what}:\n{}", r.graph().describe());
}

#[test]
fn one_changed_parameter_reruns_exactly_its_passes() {
    let ctx = gpu();
    {
        // From the seed's 16 rasterised planes (the walk below goes through the other kinds).
        let mut scene = test_scene();
        scene.shadows.method = PlaneMethod::Uniform;
        scene.shadows.slices = 16;
        // Without the strand level of detail first (a camera move would change the hairs drawn:
        // the last steps below turn it on).
        scene.render.lod = false;
        let mut r = still(&ctx, scene);
        let mut s = r.scene.clone();

        // Each change, then (for some) a quiet frame: the change's passes ran once.
        s.material.strength[2] = 0.5;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "TRT strength", &[PASS_LUTS, PASS_MAIN]);
        check(&mut r, "after TRT strength", &[]);

        s.material.strength[0] = 0.0;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "R strength to 0", &[PASS_LUTS, PASS_MAIN]);

        s.material.eta = 1.6;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "eta", &[PASS_LUTS, PASS_MAIN]);

        s.light.toward = [0.2, 0.9, 0.4];
        r.apply_scene(s.clone()).unwrap();
        // The character's shadow map follows the light too.
        check(
            &mut r,
            "light direction",
            &[PASS_OSM, PASS_SURFACE_SHADOW, PASS_MAIN],
        );
        check(&mut r, "after light direction", &[]);

        s.light.radiance = [4.0, 4.0, 4.0];
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "light radiance", &[PASS_MAIN]);

        s.shadows.kappa_per_m *= 0.5;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "kappa", &[PASS_MAIN]);

        s.shadows.slices = 8;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "shadow slices", &[PASS_OSM, PASS_MAIN]);

        // Beyond the seed: 32 planes (two build layers, new maps), then deep planes (the
        // first-depth pre-pass joins the build), then back to the seed's 16.
        s.shadows.slices = 32;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "32 slices", &[PASS_OSM, PASS_MAIN]);
        s.shadows.method = PlaneMethod::Deep;
        r.apply_scene(s.clone()).unwrap();
        check(
            &mut r,
            "deep planes",
            &[PASS_OSM_FIRST_DEPTH, PASS_OSM, PASS_MAIN],
        );
        check(&mut r, "after deep planes", &[]);
        // A density volume: new maps, the head's occluder and the compute build.
        s.shadows.method = PlaneMethod::Volume;
        s.shadows.slices = 48;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "density volume", &[PASS_OSM, PASS_OSM_VOLUME, PASS_MAIN]);
        check(&mut r, "after the volume", &[]);
        // The head alone moves (one frame of the nod preset; the simulation is off, so the
        // guides stay): the occluder is redrawn, the hair's volume kept.
        s.motion.preset = MotionPreset::Nod;
        r.apply_scene(s.clone()).unwrap();
        check(
            &mut r,
            "head pose, volume",
            &[PASS_OSM, PASS_SURFACE_SHADOW, PASS_MAIN],
        );
        s.motion.preset = MotionPreset::None;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "head held, volume", &[]);
        s.shadows.method = PlaneMethod::Uniform;
        s.shadows.slices = 16;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "16 uniform slices", &[PASS_OSM, PASS_MAIN]);

        s.camera.yaw_deg += 3.0;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "camera yaw", &[PASS_MAIN]);

        // The head turns (one frame of the nod preset, then held where it is). With the
        // simulation off the guides stay: only the opacity maps' occluder (the head) moved.
        let before = r.frame.head_pose;
        s.motion.preset = MotionPreset::Nod;
        r.apply_scene(s.clone()).unwrap();
        check(
            &mut r,
            "head pose, sim off",
            &[PASS_OSM, PASS_SURFACE_SHADOW, PASS_MAIN],
        );
        assert_ne!(r.frame.head_pose, before, "the nod moved the head");
        s.motion.preset = MotionPreset::None;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "head held", &[]);
        let why = r.graph().entry(PASS_SIM).unwrap().status.clone();
        assert_eq!(
            why,
            vk_core::graph::PassStatus::Skipped("simulation switched off".into())
        );

        // The level of detail: a share of the hairs drawn, carrying the groom's mass into the
        // maps, each through fewer samples (so laid out anew).
        s.render.lod = true;
        r.apply_scene(s.clone()).unwrap();
        check(
            &mut r,
            "level of detail on",
            &[PASS_INTERPOLATE, PASS_OSM, PASS_MAIN],
        );
        let near = r.strand_lod();
        assert!(near.drawn < near.hair_count, "{near:?}");
        assert!(r.curve_points() < r.geometry().points_per_hair() as u32);
        check(&mut r, "after level of detail on", &[]);
        let near_points = r.curve_points();
        // Dolly out: fewer hairs, and coarser curves (every hair laid out anew); back in: the
        // first level again.
        s.camera.distance_m *= 1.5;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "dolly out", &[PASS_INTERPOLATE, PASS_OSM, PASS_MAIN]);
        assert!(r.strand_lod().drawn < near.drawn);
        assert!(r.curve_points() < near_points, "{} points", r.curve_points());
        s.camera.distance_m /= 1.5;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "dolly in", &[PASS_INTERPOLATE, PASS_OSM, PASS_MAIN]);
        assert_eq!((r.strand_lod(), r.curve_points()), (near, near_points));
        // Curves only (no fewer hairs): the hairs at the coarser stride, nothing else drawn anew
        // but what they feed.
        s.render.lod_coverage = 0.05;
        s.camera.distance_m *= 1.5;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "coarser curves", &[PASS_INTERPOLATE, PASS_OSM, PASS_MAIN]);
        // (The shading's minimum coverage, 0.08, is above 0.05: every hair is drawn.)
        assert!(r.strand_lod().is_full() && r.curve_points() < near_points);
    }
    finish(ctx);
}

#[test]
fn the_simulation_sleeps_at_rest_and_wakes_on_head_motion_and_new_settings() {
    let ctx = gpu();
    {
        let (mut r, _) = settled(&ctx, resting_scene());
        check(&mut r, "at rest", &[]);
        let mut s = r.scene.clone();

        // The head turns (one frame of the nod preset, then held where it is): everything
        // downstream of the guides, the maps' occluder and the hair's density volume.
        s.motion.preset = MotionPreset::Nod;
        r.apply_scene(s.clone()).unwrap();
        let moved = [
            PASS_SIM,
            PASS_TESSELLATE,
            PASS_INTERPOLATE,
            PASS_GUIDE_BOUNDS,
            PASS_HOST_READ,
            PASS_OSM,
            PASS_OSM_VOLUME,
            PASS_SURFACE_SHADOW,
            PASS_MAIN,
        ];
        check(&mut r, "head pose", &moved);
        s.motion.preset = MotionPreset::None;
        r.apply_scene(s.clone()).unwrap();
        // The hair swings after the turn: the simulation stays awake; fast-forwarded (simulated
        // without rendering), it comes to rest and sleeps again. The head is held: the
        // character's shadow map stays.
        let swinging: Vec<&str> = moved
            .iter()
            .copied()
            .filter(|&p| p != PASS_SURFACE_SHADOW)
            .collect();
        check(&mut r, "swing", &swinging);
        r.settle(10.0).unwrap();
        let mut frames = 0;
        while !r.hair_motion().at_rest {
            frames += 1;
            assert!(frames < 30, "no rest after the nod: {:?}", r.hair_motion());
            r.frame(DT).unwrap();
            assert!(r.graph().ran().contains(&PASS_SIM));
        }
        println!("asleep again {frames} frames after settling the nod");
        check(&mut r, "asleep", &[]);

        // A simulation parameter wakes it.
        s.sim.damping_per_s = 3.0;
        r.apply_scene(s.clone()).unwrap();
        r.frame(DT).unwrap();
        let sim = r.graph().entry(PASS_SIM).unwrap();
        assert_eq!(sim.status, vk_core::graph::PassStatus::Ran);
        assert_eq!(sim.why.as_deref(), Some("simulation settings changed"));
        assert!(r.graph().ran().contains(&PASS_TESSELLATE));

        // Switched off, it is skipped with that reason.
        s.sim.enabled = false;
        r.apply_scene(s.clone()).unwrap();
        r.frame(DT).unwrap();
        let why = r.graph().entry(PASS_SIM).unwrap().status.clone();
        assert_eq!(
            why,
            vk_core::graph::PassStatus::Skipped("simulation switched off".into())
        );
    }
    finish(ctx);
}

#[test]
fn culled_hairs_change_nothing_on_screen() {
    let ctx = gpu();
    {
        // Looking at the head's right edge from the front: the far side of the groom is out of
        // view, and the light (from the upper right) throws its shadows away from the view.
        let mut scene = test_scene();
        scene.camera.target_m = [0.19, -0.05, 0.0];
        scene.camera.distance_m = 0.3;
        scene.camera.yaw_deg = 0.0;
        scene.camera.pitch_deg = 0.0;
        // Culling alone: with the level of detail a camera move may also change the hairs drawn
        // and their samples (the pass-rerun walk checks that).
        scene.render.lod = false;
        let mut r = still(&ctx, scene.clone());
        let culled = r.culled_hairs();
        let hairs = r.geometry().layout.hairs.len();
        println!("right side: {culled} of {hairs} hairs culled");
        assert!(culled > hairs / 20, "the view culls a part ({culled})");
        assert!(culled < hairs, "but not everything ({culled})");
        let skipping = r.read_pixels().unwrap();
        let all = forced_pixels(&mut r, 0.0);
        let d = max_diff(&skipping, &all);
        println!(
            "right side, culled vs every hair: max difference {d}/255, {} lit pixels",
            lit_pixels(&all)
        );
        assert!(lit_pixels(&all) > 200, "the view shows hair");
        assert!(d <= 1, "max difference {d}/255");

        // After the forced frame the hidden hairs are collapsed once...
        r.frame(DT).unwrap();
        assert_eq!(
            ran(&r),
            main_names(&r, &[PASS_INTERPOLATE, PASS_OSM, PASS_OSM_VOLUME, PASS_MAIN])
        );
        let why = r.graph().entry(PASS_INTERPOLATE).unwrap().why.clone().unwrap();
        assert!(why.starts_with(&format!("{culled} hairs to write")), "{why}");
        check(&mut r, "right side, still", &[]);

        // ...then the camera moves to the left edge, where the hairs on the right shadow the
        // view: the collapsed hairs are kept again and written.
        let mut other = r.scene.clone();
        other.camera.target_m = [-0.19, -0.05, 0.0];
        r.apply_scene(other).unwrap();
        r.frame(DT).unwrap();
        let entry = r.graph().entry(PASS_INTERPOLATE).unwrap().clone();
        println!(
            "left side: {} culled; interpolate {:?} {:?}",
            r.culled_hairs(),
            entry.status,
            entry.why
        );
        assert!(r.culled_hairs() < culled);
        // Exactly the hairs that were collapsed and are kept now are written.
        let back = culled - r.culled_hairs();
        assert!(
            entry
                .why
                .as_deref()
                .unwrap_or("")
                .starts_with(&format!("{back} hairs to write")),
            "{entry:?}"
        );
        assert_eq!(
            ran(&r),
            main_names(&r, &[PASS_INTERPOLATE, PASS_OSM, PASS_OSM_VOLUME, PASS_MAIN])
        );
        let turned = r.read_pixels().unwrap();
        let all = forced_pixels(&mut r, 0.0);
        let d = max_diff(&turned, &all);
        println!("left side, culled vs every hair: max difference {d}/255");
        assert!(d <= 1, "max difference {d}/255");
    }
    finish(ctx);
}

#[test]
fn a_lobe_left_out_of_the_shader_changes_nothing() {
    let ctx = gpu();
    {
        let mut scene = test_scene();
        scene.sim.enabled = false;
        scene.material.strength = [0.0, 1.0, 0.0];
        for shading in [Shading::Lut, Shading::Analytic] {
            scene.material.shading = shading;
            let mut r = Renderer::new(&ctx, scene.clone(), W, H).unwrap();
            r.frame(DT).unwrap();
            let masked = r.read_pixels().unwrap();
            r.main.mask_lobes = false;
            r.frame(DT).unwrap();
            assert_eq!(ran(&r), main_names(&r, &[PASS_MAIN]));
            let full = r.read_pixels().unwrap();
            let d = max_diff(&masked, &full);
            println!(
                "{shading}: TT only, masked shader vs full shader: max difference {d}/255, {} lit",
                lit_pixels(&full)
            );
            assert!(d <= 1, "{shading}: max difference {d}/255");
            // And the lobes matter: all three lobes look different.
            let mut all = scene.clone();
            all.material.strength = [1.0, 1.0, 1.0];
            r.main.mask_lobes = true;
            r.apply_scene(all).unwrap();
            r.frame(DT).unwrap();
            let three = r.read_pixels().unwrap();
            let d3 = max_diff(&three, &full);
            println!("{shading}: all lobes vs TT only: max difference {d3}/255");
            assert!(d3 > 8, "{shading}: R and TRT change the image ({d3}/255)");
        }
    }
    finish(ctx);
}

/// Every render path and K the viewer's panel offers, switched on one renderer between frames
/// (the panel's way): each frame runs its path's passes, draws hair, and leaves no validation
/// message; switching back gives the first path's image again.
#[test]
fn the_render_path_switches_between_frames() {
    use crate::scene::RenderPath;
    let ctx = gpu();
    {
        let mut scene = test_scene();
        scene.sim.enabled = false;
        scene.shadows.method = crate::scene::PlaneMethod::Deep;
        let mut r = Renderer::new(&ctx, scene.clone(), W, H).unwrap();
        r.frame(DT).unwrap();
        let first = r.read_pixels().unwrap();
        for &path in RenderPath::ALL {
            for k in [1, 16] {
                let mut s = scene.clone();
                s.render.path = path;
                s.render.resolve_k = k;
                r.apply_scene(s).unwrap();
                r.frame(DT).unwrap();
                let ran = r.graph().ran();
                assert!(ran.contains(&PASS_MAIN), "{path} K={k}: {ran:?}");
                for p in main_group(&r) {
                    assert!(ran.contains(&p), "{path} K={k}: {p} did not run: {ran:?}");
                }
                assert!(
                    lit_pixels(&r.read_pixels().unwrap()) > 200,
                    "{path} K={k} draws the view"
                );
            }
        }
        r.apply_scene(scene.clone()).unwrap();
        r.frame(DT).unwrap();
        let d = max_diff(&first, &r.read_pixels().unwrap());
        assert!(d <= 1, "back to the first path: max difference {d}/255");
    }
    finish(ctx);
}

/// The density volume (`shadows.method = "volume"`) is what the frame's look-up reads: its
/// picture is within a fraction of the 64 uniform planes' distance from the unshadowed one, and
/// a forced frame reruns its build to the same image.
#[test]
fn the_density_volume_shadows_the_frame_as_the_planes_do() {
    let ctx = gpu();
    {
        let mut scene = test_scene();
        scene.sim.enabled = false;
        scene.shadows.slices = 64;
        let frame = |s: &Scene| {
            let mut r = Renderer::new(&ctx, s.clone(), W, H).unwrap();
            r.frame(DT).unwrap();
            (r.read_pixels().unwrap(), r)
        };
        let (planes, _) = frame(&scene);
        let mut v = scene.clone();
        v.shadows.method = PlaneMethod::Volume;
        let (volume, mut r) = frame(&v);
        let mut off = scene.clone();
        off.shadows.enabled = false;
        let (unshadowed, _) = frame(&off);
        let mean = |a: &[u8], b: &[u8]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| f64::from(x.abs_diff(*y)))
                .sum::<f64>()
                / a.len() as f64
        };
        let (to_planes, shadow) = (mean(&planes, &volume), mean(&planes, &unshadowed));
        println!("mean |volume - planes| {to_planes:.3} levels, |planes - unshadowed| {shadow:.3}");
        assert!(shadow > 0.5, "the planes shadow the test scene: {shadow}");
        assert!(to_planes < 0.35 * shadow, "{to_planes} against {shadow}");
        let forced = forced_pixels(&mut r, 0.0);
        assert!(
            max_diff(&volume, &forced) <= 1,
            "the rebuilt volume draws the same frame"
        );
    }
    finish(ctx);
}
