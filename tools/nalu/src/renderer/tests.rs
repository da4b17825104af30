//! The skipping on a real device (lavapipe in CI), with validation and synchronization
//! validation on: a settled frame runs only what it needs and looks like a frame that ran every
//! pass; one changed parameter re-runs exactly the passes that depend on it; culled hairs
//! change nothing on screen; a zero-strength lobe left out of the shader changes nothing.

use super::*;
use crate::scene::Scene;

/// Small and quick on lavapipe.
const W: u32 = 96;
const H: u32 = 72;
const DT: f64 = 1.0 / 60.0;
/// Frames a settled default scene may need to come to rest (measured: see the printout).
const MAX_FRAMES_TO_REST: usize = 240;

/// A validated context; [`finish`] fails the test on any validation message.
fn gpu() -> Arc<Context> {
    let mut options = vk_core::ContextOptions::from_env();
    options.validation = true;
    Context::new(&options).unwrap_or_else(|e| panic!("cannot create a Vulkan context: {e}"))
}

fn finish(ctx: Arc<Context>) {
    let log = ctx.validation_log();
    drop(ctx);
    let messages = log.take();
    let text: Vec<String> = messages
        .iter()
        .map(|m| format!("  [{:?}] {}: {}", m.severity, m.id_name, m.text))
        .collect();
    assert!(
        messages.is_empty(),
        "validation reported {} message(s):\n{}",
        messages.len(),
        text.join("\n")
    );
}

fn test_scene() -> Scene {
    let mut s = Scene::default();
    // Smaller maps: the opacity-map build is the slowest pass on lavapipe.
    s.shadows.map_size = 128;
    s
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

fn ran(r: &Renderer) -> Vec<String> {
    r.graph().ran().into_iter().map(String::from).collect()
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// Largest per-channel difference of two RGBA8 images, in 1/255 steps.
fn max_diff(a: &[u8], b: &[u8]) -> u8 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

/// Pixels that differ from the background: the frame shows something.
fn lit_pixels(p: &[u8]) -> usize {
    p.chunks(4)
        .filter(|px| px[0].abs_diff(px[1]) > 4 || px[0] > 40)
        .count()
}

/// Renders one frame forced (every pass, no culling) and returns its pixels; back to skipping.
fn forced_pixels(r: &mut Renderer) -> Vec<u8> {
    r.set_force_all(true);
    r.frame(DT).unwrap();
    let ran_forced = ran(r);
    assert_eq!(ran_forced, names(&ALL_PASSES), "{}", r.graph().describe());
    let p = r.read_pixels().unwrap();
    r.set_force_all(false);
    p
}

#[test]
fn settled_frame_runs_only_the_main_pass_and_matches_a_forced_frame() {
    let ctx = gpu();
    {
        let (mut r, _) = settled(&ctx, test_scene());
        r.frame(DT).unwrap();
        println!("{}", r.graph().describe());
        assert_eq!(ran(&r), names(&[PASS_MAIN]), "{}", r.graph().describe());
        // Every other pass is logged as skipped with a reason.
        let skipped: Vec<&str> = r.graph().skipped().iter().map(|s| s.0).collect();
        assert_eq!(skipped.len(), ALL_PASSES.len() - 1, "{skipped:?}");
        let reason = r.graph().entry(PASS_SIM).unwrap().status.clone();
        assert!(
            matches!(&reason, vk_core::graph::PassStatus::Skipped(w) if w.contains("at rest")),
            "{reason:?}"
        );
        let skipping = r.read_pixels().unwrap();
        let all = forced_pixels(&mut r);
        let d = max_diff(&skipping, &all);
        println!(
            "settled frame vs every-pass frame: max difference {d}/255, {} lit pixels",
            lit_pixels(&all)
        );
        assert!(lit_pixels(&all) > 200, "the frame shows the head and hair");
        assert!(d <= 1, "max difference {d}/255");
        // The forced frame left everything consistent: skipping resumes at once (the maps
        // were rebuilt by the forced frame with the same light frame, so they stay).
        r.frame(DT).unwrap();
        assert_eq!(ran(&r), names(&[PASS_MAIN]), "{}", r.graph().describe());
        let again = r.read_pixels().unwrap();
        assert!(max_diff(&again, &all) <= 1);
    }
    finish(ctx);
}

#[test]
fn one_changed_parameter_reruns_exactly_its_passes() {
    let ctx = gpu();
    {
        let (mut r, _) = settled(&ctx, test_scene());
        r.frame(DT).unwrap();
        assert_eq!(ran(&r), names(&[PASS_MAIN]));
        let base = r.scene.clone();

        // Each change, then a quiet frame: the change's passes ran once.
        let check = |r: &mut Renderer, what: &str, expect: &[&str]| {
            r.frame(DT).unwrap();
            println!("{what}: ran {:?}", r.graph().ran());
            assert_eq!(ran(r), names(expect), "{what}:\n{}", r.graph().describe());
        };

        let mut s = base.clone();
        s.material.strength[2] = 0.5;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "TRT strength", &[PASS_LUTS, PASS_MAIN]);
        check(&mut r, "after TRT strength", &[PASS_MAIN]);

        s.material.strength[0] = 0.0;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "R strength to 0", &[PASS_LUTS, PASS_MAIN]);

        s.light.toward = [0.2, 0.9, 0.4];
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "light direction", &[PASS_OSM, PASS_MAIN]);
        check(&mut r, "after light direction", &[PASS_MAIN]);

        s.light.radiance = [4.0, 4.0, 4.0];
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "light radiance", &[PASS_MAIN]);

        s.shadows.kappa_per_m *= 0.5;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "kappa", &[PASS_MAIN]);

        s.camera.yaw_deg += 3.0;
        r.apply_scene(s.clone()).unwrap();
        check(&mut r, "camera yaw", &[PASS_MAIN]);

        // The head turns (one frame of the nod preset, then held where it is): everything
        // downstream of the guides, and the maps' occluder.
        let before = r.pose;
        s.motion.preset = "nod".into();
        r.apply_scene(s.clone()).unwrap();
        check(
            &mut r,
            "head pose",
            &[
                PASS_SIM,
                PASS_TESSELLATE,
                PASS_INTERPOLATE,
                PASS_GUIDE_BOUNDS,
                PASS_HOST_READ,
                PASS_OSM,
                PASS_MAIN,
            ],
        );
        assert_ne!(r.pose, before, "the nod moved the head");
        s.motion.preset = "none".into();
        r.apply_scene(s.clone()).unwrap();
        // The hair swings after the turn: the simulation stays awake (not at rest yet).
        r.frame(DT).unwrap();
        assert!(r.graph().ran().contains(&PASS_SIM), "{}", r.graph().describe());

        // The simulation switched off: it is skipped with that reason, and the guides stop.
        s.sim.enabled = false;
        r.apply_scene(s.clone()).unwrap();
        r.frame(DT).unwrap();
        let why = r.graph().entry(PASS_SIM).unwrap().status.clone();
        assert_eq!(
            why,
            vk_core::graph::PassStatus::Skipped("simulation switched off".into())
        );
        // Tessellation caught up with the last simulated positions in the frame before.
        check(&mut r, "sim off", &[PASS_MAIN]);

        // A simulation parameter wakes it.
        s.sim.enabled = true;
        s.sim.damping_per_s = 3.0;
        r.apply_scene(s.clone()).unwrap();
        r.frame(DT).unwrap();
        let sim = r.graph().entry(PASS_SIM).unwrap();
        assert_eq!(sim.status, vk_core::graph::PassStatus::Ran);
        println!("wake: {:?}", sim.why);
        assert!(r.graph().ran().contains(&PASS_TESSELLATE));
    }
    finish(ctx);
}

#[test]
fn culled_hairs_change_nothing_on_screen() {
    let ctx = gpu();
    {
        // Close up on the left of the head: part of the groom is out of view.
        let mut scene = test_scene();
        scene.camera.distance_m = 0.3;
        scene.camera.target_m = [0.1, 0.05, 0.0];
        scene.camera.yaw_deg = 80.0;
        let (mut r, _) = settled(&ctx, scene.clone());
        r.frame(DT).unwrap();
        let culled = r.culled_hairs();
        let hairs = r.geometry().layout.hairs.len();
        println!("close-up: {culled} of {hairs} hairs culled");
        assert!(culled > hairs / 10, "the close-up culls a good part ({culled})");
        assert!(culled < hairs, "but not everything ({culled})");
        assert_eq!(ran(&r), names(&[PASS_MAIN]), "{}", r.graph().describe());
        let skipping = r.read_pixels().unwrap();
        let all = forced_pixels(&mut r);
        let d = max_diff(&skipping, &all);
        println!("close-up, culled vs every hair: max difference {d}/255, {} lit pixels", lit_pixels(&all));
        assert!(d <= 1, "max difference {d}/255");

        // After the forced frame the hidden hairs are collapsed once...
        r.frame(DT).unwrap();
        assert_eq!(ran(&r), names(&[PASS_INTERPOLATE, PASS_OSM, PASS_MAIN]));
        let why = r.graph().entry(PASS_INTERPOLATE).unwrap().why.clone().unwrap();
        assert!(why.starts_with(&format!("{culled} hairs to write")), "{why}");
        // ...then the camera turns to the other side: hairs come into view and are written.
        let mut other = scene.clone();
        other.camera.yaw_deg = -80.0;
        other.camera.target_m = [-0.1, 0.05, 0.0];
        r.apply_scene(other).unwrap();
        r.frame(DT).unwrap();
        println!(
            "other side: {} culled; {:?}",
            r.culled_hairs(),
            r.graph().entry(PASS_INTERPOLATE).unwrap()
        );
        assert!(r.graph().ran().contains(&PASS_INTERPOLATE));
        let turned = r.read_pixels().unwrap();
        let all = forced_pixels(&mut r);
        let d = max_diff(&turned, &all);
        println!("other side, culled vs every hair: max difference {d}/255");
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
        for shading in ["lut", "analytic"] {
            scene.material.shading = shading.into();
            let mut r = Renderer::new(&ctx, scene.clone(), W, H).unwrap();
            r.frame(DT).unwrap();
            let masked = r.read_pixels().unwrap();
            r.mask_lobes = false;
            r.frame(DT).unwrap();
            assert_eq!(ran(&r), names(&[PASS_MAIN]));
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
            r.mask_lobes = true;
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
