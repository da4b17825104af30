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
