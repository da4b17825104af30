//! Degenerate but well-formed grooms on the project's own head: each is refused with an error
//! naming the groom file and what is wrong with it (or, where usable, loads).

use glam::Vec3;
use hair_geom::formats::tfx::TfxGroom;
use hair_geom::groom_scene::{build_scene_geometry, GroomSource, GuideSource};
use hair_geom::scene::{default_assets_dir, default_scene_geometry, SceneParams};
use std::path::PathBuf;

fn temp_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("hair-geom-degenerate-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The project's groom as a .tfx file, edited by `edit`, loaded on the project's head.
fn load_edited(name: &str, edit: impl FnOnce(&mut TfxGroom)) -> Result<(), String> {
    let assets = default_assets_dir();
    let scene = default_scene_geometry(&assets, &SceneParams::default()).unwrap();
    let mut groom = TfxGroom::from_guides(&scene.guides);
    edit(&mut groom);
    let path = temp_dir().join(format!("{name}.tfx"));
    groom.write(&path).unwrap();
    let source = GroomSource {
        guides: GuideSource::Tfx(path.clone()),
        head_obj: Some(assets.join("head.obj")),
        ..Default::default()
    };
    let result = build_scene_geometry(&source, &SceneParams::default())
        .map(|_| ())
        .map_err(|e| e.to_string());
    if let Err(e) = &result {
        assert!(
            e.contains(&path.display().to_string()),
            "{name}: the error names the file: {e}"
        );
    }
    result
}

fn keep_strands(g: &mut TfxGroom, count: usize) {
    let n = g.vertices_per_strand;
    g.positions.truncate(count * n);
    g.inverse_mass.truncate(count * n);
}

#[test]
fn the_untouched_groom_loads() {
    load_edited("untouched", |_| {}).unwrap();
}

#[test]
fn one_or_two_strands_are_too_few() {
    for count in [1, 2] {
        let e = load_edited(&format!("strands{count}"), |g| keep_strands(g, count)).unwrap_err();
        assert!(
            e.contains(&format!("{count} strand(s)")) && e.contains("at least 3"),
            "{e}"
        );
    }
}

#[test]
fn strands_whose_points_are_all_equal_are_refused() {
    let e = load_edited("all_equal", |g| {
        let n = g.vertices_per_strand;
        for s in 0..g.strand_count() {
            let root = g.positions[s * n];
            g.positions[s * n..(s + 1) * n].fill(root);
        }
    })
    .unwrap_err();
    assert!(e.contains("zero length"), "{e}");
    let e = load_edited("one_point", |g| g.positions.fill(Vec3::new(0.0, 0.1, 0.0))).unwrap_err();
    assert!(e.contains("zero length"), "{e}");
}

#[test]
fn huge_coordinates_and_a_groom_beside_the_head_are_refused() {
    let e = load_edited("huge", |g| g.positions.iter_mut().for_each(|p| *p *= 1e30)).unwrap_err();
    assert!(e.contains("coordinates reach"), "{e}");
    let e = load_edited("beside", |g| {
        g.positions
            .iter_mut()
            .for_each(|p| *p += Vec3::new(1.0, 0.0, 0.0))
    })
    .unwrap_err();
    assert!(e.contains("miss the head"), "{e}");
}

/// A .hair file whose strands have every point count from 2 to 100 (the project's guides
/// resampled along their arc length), on the project's head: it loads, every strand becomes a
/// guide of the file's largest count capped at TressFX's limit (64), and each keeps its length.
#[test]
fn a_hair_file_of_2_to_100_point_strands_loads() {
    use hair_geom::formats::cem_hair::CemHair;
    let assets = default_assets_dir();
    let scene = default_scene_geometry(&assets, &SceneParams::default()).unwrap();
    let g = &scene.guides;
    let (mut points, mut segments, mut lengths) = (Vec::new(), Vec::new(), Vec::new());
    for s in 0..g.guide_count() {
        let count = 2 + s % 99;
        let guide = g.guide(s);
        // `count` points along the guide's polyline, evenly in its parameter.
        let strand: Vec<Vec3> = (0..count)
            .map(|k| {
                let t = k as f32 / (count - 1) as f32 * (guide.len() - 1) as f32;
                let i = (t.floor() as usize).min(guide.len() - 2);
                guide[i].lerp(guide[i + 1], t - i as f32)
            })
            .collect();
        lengths.push(strand.windows(2).map(|w| w[0].distance(w[1])).sum::<f32>());
        points.extend(strand);
        segments.push((count - 1) as u16);
    }
    let mut hair = CemHair::from_uniform_strands(
        g.guide(0).to_vec(),
        g.vertices_per_guide,
        1e-4,
        Vec3::ONE,
        "mixed",
    )
    .unwrap();
    hair.strand_count = segments.len();
    hair.segments = Some(segments);
    hair.points = points;
    let path = temp_dir().join("mixed_2_to_100.hair");
    hair.write(&path).unwrap();
    let source = GroomSource {
        guides: GuideSource::CemHair(path),
        head_obj: Some(assets.join("head.obj")),
        ..Default::default()
    };
    let loaded = build_scene_geometry(&source, &SceneParams::default()).unwrap();
    let n = loaded.guides.vertices_per_guide;
    assert_eq!(n, hair_geom::formats::tfx::TFX_MAX_VERTICES_PER_STRAND as usize);
    assert_eq!(loaded.guides.guide_count(), g.guide_count());
    // Resampling along the file's polylines keeps each strand's length but for the corners it
    // cuts (at most a few per cent).
    for (s, want) in lengths.iter().enumerate() {
        let got: f32 = loaded
            .guides
            .guide(s)
            .windows(2)
            .map(|w| w[0].distance(w[1]))
            .sum();
        assert!((got - want).abs() <= 0.03 * want, "strand {s}: {got} vs {want}");
    }
}

#[test]
fn no_strands_one_point_strands_and_non_finite_points_are_refused() {
    let e = load_edited("no_strands", |g| keep_strands(g, 0)).unwrap_err();
    println!("no strands: {e}");
    let e = load_edited("one_point", |g| {
        let n = g.vertices_per_strand;
        g.positions = g.positions.iter().step_by(n).copied().collect();
        g.inverse_mass = vec![0.0; g.positions.len()];
        g.vertices_per_strand = 1;
    })
    .unwrap_err();
    println!("one point per strand: {e}");
    let e = load_edited("nan", |g| g.positions[10].y = f32::NAN).unwrap_err();
    println!("a NaN coordinate: {e}");
    assert!(e.to_lowercase().contains("nan") || e.contains("finite"), "{e}");
}
