//! Long runs and bad input through the `nalu` binary (issue 18): resident memory stays flat
//! while the opacity maps are rebuilt every frame, the default scene is at rest in `nalu
//! profile`, every bad scene value and flag is refused before a Vulkan device is made, and a bad
//! output path is refused before any rendering.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn nalu(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_nalu"));
    c.env("NALU_VALIDATION", "1").args(args);
    c
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nalu-robustness-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `nalu profile --json` with `extra` arguments, parsed.
fn profile_json(extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["profile", "--json", "--width", "32", "--height", "24"];
    args.extend_from_slice(extra);
    let out = nalu(&args).output().unwrap();
    // The binary exits non-zero (3) on any validation message, printed or not.
    assert!(out.status.success(), "nalu {args:?} failed:\n{}", stderr(&out));
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stdout)))
}

/// Frames a pass ran in, from the profile's pass table.
fn frames_of(doc: &serde_json::Value, pass: &str) -> u64 {
    doc["passes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == pass)
        .map_or(0, |p| p["frames"].as_u64().unwrap())
}

#[test]
fn memory_stays_flat_while_the_opacity_maps_are_rebuilt_every_frame() {
    // The default density volume, then the deep one (their walk once branched on the uniform
    // block and leaked 0.4 MB a frame the same way).
    memory_stays_flat_with("volume", 300);
    memory_stays_flat_with("deep-volume", 200);
}

fn memory_stays_flat_with(method: &str, frames: u64) {
    // A small groom whose head shakes: the simulation, the opacity maps and the main pass run
    // in every frame. Before the fix each frame leaked a recompiled shader (~4 MB).
    let dir = temp_dir(&format!("rss-{method}"));
    let scene = dir.join("shake.toml");
    std::fs::write(
        &scene,
        format!(
            "[groom]\nguide_count = 60\nhair_count = 200\n[shadows]\nmap_size = 64\nmethod = \"{method}\"\n\
             [motion]\npreset = \"shake\"\n[sim]\nsettle_s = 0.0\n"
        ),
    )
    .unwrap();
    let doc = profile_json(&[
        "--frames",
        &frames.to_string(),
        "--scene",
        scene.to_str().unwrap(),
    ]);
    assert_eq!(
        frames_of(&doc, "opacity maps"),
        frames,
        "the maps must be rebuilt every frame"
    );
    let first = doc["rss_mib"]["after_first_frame"]
        .as_f64()
        .expect("RSS after the first frame");
    let last = doc["rss_mib"]["after_last_frame"]
        .as_f64()
        .expect("RSS after the last frame");
    println!("{method}: resident memory over {frames} frames: {first:.1} -> {last:.1} MiB");
    assert!(
        last - first <= 32.0,
        "grew {:.1} MiB over {frames} frames",
        last - first
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_default_scene_is_at_rest_in_profile() {
    let doc = profile_json(&["--frames", "5"]);
    assert_eq!(doc["settle"]["at_rest"], true, "{}", doc["settle"]);
    let sim = doc["graph"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "sim")
        .expect("the graph lists the simulation");
    let status = sim["status"].as_str().unwrap();
    assert!(
        status.starts_with("Skipped") && status.contains("at rest"),
        "last frame: {status}"
    );
    // The rest test needs a few frames of its own before the simulation sleeps.
    assert!(frames_of(&doc, "sim") < 5, "{}", doc["passes"]);
}

/// One bad scene: its text, and what the error must name.
struct BadScene {
    text: &'static str,
    key: &'static str,
}

#[test]
fn every_bad_scene_value_is_refused_before_the_device_naming_its_key() {
    let rows = [
        BadScene {
            text: "[light]\nexposure = nan",
            key: "light.exposure",
        },
        BadScene {
            text: "[light]\nexposure = inf",
            key: "light.exposure",
        },
        BadScene {
            text: "[light]\nexposure = 0.0",
            key: "light.exposure",
        },
        BadScene {
            text: "[light]\nexposure = -1.0",
            key: "light.exposure",
        },
        BadScene {
            text: "[light]\nradiance = [-1.0, 1.0, 1.0]",
            key: "light.radiance",
        },
        BadScene {
            text: "[light]\nambient = [0.1, -0.1, 0.1]",
            key: "light.ambient",
        },
        BadScene {
            text: "[light]\ntoward = [1.0, 0.0, 0.0, 5.0]",
            key: "toward",
        },
        BadScene {
            text: "[light]\ntoward = [1e-30, 0.0, 0.0]",
            key: "light.toward",
        },
        BadScene {
            text: "[light]\ntoward = [1e30, 1e30, 0.0]",
            key: "light.toward",
        },
        BadScene {
            text: "[light]\ntoward = [0.0, 0.0, 0.0]",
            key: "light.toward",
        },
        BadScene {
            text: "[material]\neta = 0.5",
            key: "material.eta",
        },
        BadScene {
            text: "[material]\nabsorption = [0.1, -1.0, 0.2]",
            key: "material.absorption",
        },
        BadScene {
            text: "[material]\nshift_r_deg = 45.0",
            key: "material.shift_r_deg",
        },
        BadScene {
            text: "[material]\nwidth_r_deg = 0.1",
            key: "material.width_r_deg",
        },
        BadScene {
            text: "[material]\nwidth_r_deg = 40.0",
            key: "material.width_r_deg",
        },
        BadScene {
            text: "[material]\nstrength = [1.0, -1.0, 1.0]",
            key: "material.strength",
        },
        BadScene {
            text: "[material]\nstrand_width_m = 0.0",
            key: "material.strand_width_m",
        },
        BadScene {
            text: "[material]\nlut_size = 4",
            key: "material.lut_size",
        },
        BadScene {
            text: "[shadows]\nmap_size = 100000",
            key: "shadows.map_size",
        },
        BadScene {
            text: "[shadows]\nkappa_per_m = -1.0",
            key: "shadows.kappa_per_m",
        },
        BadScene {
            text: "[groom]\nguide_count = 100000",
            key: "groom.guide_count",
        },
        BadScene {
            text: "[groom]\nhair_count = 1000000000000",
            key: "groom.hair_count",
        },
        BadScene {
            text: "[groom]\nhair_count = 0",
            key: "groom.hair_count",
        },
        BadScene {
            text: "[groom]\nlength_m = 1e9",
            key: "groom.length_m",
        },
        BadScene {
            text: "[sim]\nsettle_s = 1e9",
            key: "sim.settle_s",
        },
        BadScene {
            text: "[sim]\nsettle_s = -1.0",
            key: "sim.settle_s",
        },
        BadScene {
            text: "[sim]\ndamping_per_s = -1.0",
            key: "sim.damping_per_s",
        },
        BadScene {
            text: "[sim]\ndamping_per_s = nan",
            key: "sim.damping_per_s",
        },
        BadScene {
            text: "[sim]\ngravity_mps2 = [0.0, -1e9, 0.0]",
            key: "sim.gravity_mps2",
        },
        BadScene {
            text: "[motion]\ndt_s = 1e9",
            key: "motion.dt_s",
        },
        BadScene {
            text: "[camera]\ndistance_m = 0.0",
            key: "camera.distance_m",
        },
        BadScene {
            text: "[camera]\npitch_deg = 95.0",
            key: "camera.pitch_deg",
        },
        BadScene {
            text: "[camera]\ntarget_m = [0.0, 1e30, 0.0]",
            key: "camera.target_m",
        },
        BadScene {
            text: "[head]\nscale = 2.0",
            key: "head.scale",
        },
        BadScene {
            text: "[head]\noffset_m = [0.0, 0.1, 0.0]",
            key: "head.offset_m",
        },
        BadScene {
            text: "[groom]\nsource = \"hair\"\nhair = \"g.hair\"\n[head]\nobj = \"h.obj\"\nscale = 1e300",
            key: "head.scale",
        },
    ];
    let dir = temp_dir("scenes");
    let scene = dir.join("bad.toml");
    for (i, row) in rows.iter().enumerate() {
        std::fs::write(&scene, format!("{}\n", row.text)).unwrap();
        for command in ["render", "profile"] {
            // No device can be had: an error about the scene proves it came first.
            let started = Instant::now();
            let out = nalu(&[command, "--scene", scene.to_str().unwrap()])
                .env("NALU_DEVICE", "no-such-device")
                .output()
                .unwrap();
            let err = stderr(&out);
            assert!(!out.status.success(), "row {i} {:?} was accepted", row.text);
            assert!(
                err.contains(row.key) && err.contains("bad.toml"),
                "row {i} {:?}: the error must name {} and the file:\n{err}",
                row.text,
                row.key
            );
            assert!(
                !err.contains("no-such-device") && !err.contains("panicked"),
                "row {i}: {err}"
            );
            assert!(
                started.elapsed() < Duration::from_secs(5),
                "row {i} took {:?}",
                started.elapsed()
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_flags_are_named() {
    for (args, flag) in [
        (&["profile", "--width", "0"][..], "--width"),
        (&["profile", "--frames", "0"][..], "--frames"),
        (&["render", "--height", "0"][..], "--height"),
        (&["render", "--width", "100000"][..], "--width"),
    ] {
        let out = nalu(args).env("NALU_DEVICE", "no-such-device").output().unwrap();
        let err = stderr(&out);
        assert!(!out.status.success() && err.contains(flag), "{args:?}:\n{err}");
    }
}

#[test]
fn a_bad_output_path_fails_before_rendering() {
    let dir = temp_dir("out");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    std::os::unix::fs::symlink(dir.join("gone/x.png"), dir.join("dangling.png")).unwrap();
    let long_name = format!("{}.png", "a".repeat(300));
    let cases: [(Vec<&str>, PathBuf, &str); 8] = [
        (
            vec!["render"],
            PathBuf::from("/no/such/dir/x.png"),
            "does not exist",
        ),
        (vec!["render"], dir.join("x.jpg"), ".jpg"),
        (vec!["render"], dir.clone(), "extension"),
        (vec!["render"], file.join("x.png"), "is not a folder"),
        (vec!["export", "--format", "tfx"], dir.join("x.hair"), ".hair"),
        (vec!["render"], dir.join(&long_name), "304 bytes"),
        (vec!["render"], dir.join("dangling.png"), "dangling"),
        (
            vec!["trace"],
            dir.join(format!("{}.exr", "b".repeat(300))),
            "bytes",
        ),
    ];
    for (command, path, want) in cases {
        let started = Instant::now();
        let mut args = command.clone();
        args.push("--out");
        let out = nalu(&args).arg(&path).output().unwrap();
        let took = started.elapsed();
        let err = stderr(&out);
        assert!(
            !out.status.success(),
            "{command:?} {} was accepted",
            path.display()
        );
        assert!(
            err.contains(want) && err.contains("--out"),
            "{}: {err}",
            path.display()
        );
        assert!(
            took < Duration::from_secs(1),
            "{}: refused only after {took:?}",
            path.display()
        );
        assert!(!dir.join("x.jpg").exists(), "a refused output must leave no file");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_missing_file_is_reported_once() {
    let out = nalu(&["render", "--scene", "/no/such/scene.toml"])
        .output()
        .unwrap();
    let err = stderr(&out);
    assert!(!out.status.success());
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
    let dir = temp_dir("obj");
    let scene = dir.join("s.toml");
    std::fs::write(
        &scene,
        "[groom]\nsource = \"tfx\"\ntfx = \"missing.tfx\"\n[head]\nobj = \"missing.obj\"\n",
    )
    .unwrap();
    let out = nalu(&[
        "render",
        "--width",
        "16",
        "--height",
        "16",
        "--scene",
        scene.to_str().unwrap(),
    ])
    .output()
    .unwrap();
    let err = stderr(&out);
    assert!(!out.status.success() && err.contains("missing."), "{err}");
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A PNG that is not what `nalu render` writes: a run that replaced it is detected.
fn old_png(path: &Path) -> Vec<u8> {
    image::RgbaImage::from_pixel(4, 4, image::Rgba([1, 2, 3, 255]))
        .save(path)
        .unwrap();
    std::fs::read(path).unwrap()
}

#[test]
fn a_render_killed_while_writing_leaves_the_old_file() {
    // Issue 32: SIGINT during a 4096 x 4096 PNG left a truncated file at --out. The encoder
    // writes a partial file beside it now; kill the run once that file has bytes in it.
    let dir = temp_dir("kill");
    let out = dir.join("frame.png");
    let old = old_png(&out);
    let scene = dir.join("still.toml");
    std::fs::write(&scene, "[sim]\nenabled = false\n[shadows]\nenabled = false\n").unwrap();
    let mut killed_mid_write = false;
    for attempt in 0..3 {
        let mut child = nalu(&["render", "--width", "4096", "--height", "4096", "--scene"])
            .arg(&scene)
            .arg("--out")
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let started = Instant::now();
        loop {
            let writing = std::fs::read_dir(&dir).unwrap().any(|e| {
                let e = e.unwrap();
                e.file_name().to_string_lossy().starts_with(".nalu-partial")
                    && e.metadata().is_ok_and(|m| m.len() > 0)
            });
            if writing {
                child.kill().unwrap();
                killed_mid_write = true;
                break;
            }
            if child.try_wait().unwrap().is_some() || started.elapsed() > Duration::from_secs(120) {
                child.kill().ok();
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        child.wait().unwrap();
        if killed_mid_write {
            println!("killed in attempt {attempt} after {:?}", started.elapsed());
            break;
        }
        // The run finished before the poll saw its partial file: put the old file back.
        old_png(&out);
    }
    assert!(killed_mid_write, "never caught the render while it wrote its PNG");
    assert_eq!(
        std::fs::read(&out).unwrap(),
        old,
        "the old file must survive the kill"
    );
    // The next run to the same path takes over the dead run's partial file and leaves none.
    let done = nalu(&["render", "--width", "32", "--height", "32", "--scene"])
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(done.status.success(), "{}", stderr(&done));
    assert_eq!(image::open(&out).unwrap().width(), 32);
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_second_run_writing_the_same_file_is_refused_while_the_first_works() {
    let dir = temp_dir("twice");
    let out = dir.join("frame.png");
    let scene = dir.join("still.toml");
    std::fs::write(&scene, "[sim]\nenabled = false\n").unwrap();
    let first = nalu(&[
        "render", "--width", "64", "--height", "64", "--frames", "40", "--scene",
    ])
    .arg(&scene)
    .arg("--out")
    .arg(&out)
    .stdout(std::process::Stdio::null())
    .stderr(std::process::Stdio::piped())
    .spawn()
    .unwrap();
    // Wait for the first run's reservation (its partial file), then start the second.
    let started = Instant::now();
    while !std::fs::read_dir(&dir).unwrap().any(|e| {
        e.unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(".nalu-partial")
    }) {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "the first run never reserved"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let second = nalu(&["render", "--width", "64", "--height", "64", "--scene"])
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let first = first.wait_with_output().unwrap();
    assert!(first.status.success(), "{}", stderr(&first));
    let err = stderr(&second);
    assert!(
        !second.status.success() && err.contains("another nalu run") && err.contains("--out"),
        "{err}"
    );
    assert_eq!(image::open(&out).unwrap().width(), 64);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_long_settle_off_a_terminal_reports_progress_every_few_seconds() {
    // Issue 32: `settle_s = 60` with stderr in a pipe ran for minutes without a word. Watch 25 s
    // of it (the whole settle takes about 85 s here) and stop it.
    let dir = temp_dir("progress");
    let scene = dir.join("settle.toml");
    std::fs::write(&scene, "[sim]\nsettle_s = 60\n").unwrap();
    let mut child = nalu(&["render", "--width", "32", "--height", "32", "--scene"])
        .arg(&scene)
        .arg("--out")
        .arg(dir.join("s.png"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        use std::io::BufRead as _;
        std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
            .map(|line| (started.elapsed(), line))
            .collect::<Vec<_>>()
    });
    std::thread::sleep(Duration::from_secs(25));
    child.kill().unwrap();
    child.wait().unwrap();
    let lines = reader.join().unwrap();
    let progress: Vec<&(Duration, String)> = lines
        .iter()
        .filter(|(_, l)| l.starts_with("nalu: settling:"))
        .collect();
    for (t, l) in &lines {
        println!("{:5.1} s  {l}", t.as_secs_f64());
    }
    assert!(progress.len() >= 3, "{lines:?}");
    assert!(
        progress
            .iter()
            .all(|(_, l)| l.contains("of 600") && l.contains("left")),
        "{progress:?}"
    );
    let mut last = Duration::ZERO;
    for (t, _) in &progress {
        assert!(
            *t - last <= Duration::from_secs(10),
            "a gap of {:?} before {t:?}",
            *t - last
        );
        last = *t;
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn profile_isolate_times_each_pass_and_checks_the_sum_against_the_frame() {
    // Moving hair: every pass runs in every frame, in the whole frames and the isolated ones.
    let doc = profile_json(&["--moving", "--isolate", "--frames", "3"]);
    let iso = &doc["isolated"];
    let passes = iso["passes"].as_array().unwrap();
    let names: Vec<&str> = passes.iter().map(|p| p["name"].as_str().unwrap()).collect();
    for pass in ["sim", "tessellate", "interpolate", "opacity maps", "main"] {
        assert!(names.contains(&pass), "{pass} missing: {names:?}");
        assert!(
            frames_of(&doc, pass) >= 1,
            "{pass} did not run in the whole frames"
        );
    }
    for p in passes {
        let wall = p["wall_median_ms"].as_f64().unwrap();
        assert!(wall > 0.0 && wall.is_finite(), "{p}");
    }
    let ratio = iso["sum_over_frame_wall"].as_f64().unwrap();
    let frame = doc["frame_wall_ms"].as_f64().unwrap();
    println!("isolated sum / frame wall = {ratio:.3} (frame {frame:.1} ms)");
    // At 32x24 a submission's own overhead is a fair share of a pass; the bar of 10 % is for
    // real sizes (`nalu profile --isolate` prints it), this only holds the two to one frame.
    assert!((0.5..2.0).contains(&ratio), "{ratio}");
    assert_eq!(
        iso["within_10_percent"].as_bool(),
        Some((ratio - 1.0).abs() <= 0.10)
    );
}
