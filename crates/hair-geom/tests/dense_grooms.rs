//! A dense loaded groom is simulated through guides chosen from its strands
//! (`hair_geom::guide_selection`): 6,000 strands grown on the project's scalp, written as a
//! TressFX file and loaded on its head.

use hair_geom::formats::tfx::TfxGroom;
use hair_geom::groom_scene::{build_scene_geometry, GroomSource, GuideSource};
use hair_geom::guide_selection::{coverage_radius_m, select_guides, AUTO_LOADED_GUIDES};
use hair_geom::scene::{default_assets_dir, SceneParams};

#[test]
fn a_dense_groom_loads_as_guides_spread_over_its_strands() {
    let assets = default_assets_dir();
    let scalp = hair_geom::load_obj(&assets.join("scalp.obj")).unwrap();
    let strands = 6_000;
    let dense = hair_geom::guides::grow_guides(
        &scalp,
        &hair_geom::GroomParams {
            guide_count: strands,
            vertices_per_guide: 8,
            ..hair_geom::GroomParams::default()
        },
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("hair-geom-dense-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dense.tfx");
    TfxGroom::from_guides(&dense).write(&path).unwrap();
    let source = GroomSource {
        guides: GuideSource::Tfx(path.clone()),
        head_obj: Some(assets.join("head.obj")),
        ..Default::default()
    };
    // Automatic: above AUTO_LOADED_GUIDES strands, that many guides.
    let auto = build_scene_geometry(&source, &SceneParams::default()).unwrap();
    assert_eq!(auto.loaded_strand_count, strands);
    assert_eq!(auto.guides.guide_count(), AUTO_LOADED_GUIDES);
    // Asked for: 600 guides, every one a strand of the file, spread over the scalp.
    let params = SceneParams {
        loaded_guide_count: 600,
        ..SceneParams::default()
    };
    let few = build_scene_geometry(&source, &params).unwrap();
    assert_eq!(few.guides.guide_count(), 600);
    let picked = select_guides(&dense, 600);
    for (k, &s) in picked.iter().enumerate() {
        assert_eq!(
            few.guides.guide(k),
            dense.guide(s),
            "guide {k} is strand {s} of the file"
        );
    }
    assert_eq!(few.guide_inverse_masses.len(), 600 * 8);
    // Coverage: no strand farther from a guide than a strided pick leaves it, and about the
    // spacing of 600 even points on the scalp.
    let fps = coverage_radius_m(&dense, &picked);
    let strided: Vec<usize> = (0..600).map(|k| k * 10).collect();
    let naive = coverage_radius_m(&dense, &strided);
    println!(
        "{strands} strands: {} guides automatic, 600 asked; coverage radius {fps:.4} m (every \
         10th strand: {naive:.4} m); {} render hairs",
        auto.guides.guide_count(),
        few.layout.hairs.len()
    );
    assert!(fps < naive);
    // Every strand kept when asked for at least as many.
    let all = SceneParams {
        loaded_guide_count: strands,
        ..SceneParams::default()
    };
    assert_eq!(
        build_scene_geometry(&source, &all).unwrap().guides.guide_count(),
        strands
    );
    std::fs::remove_file(&path).ok();
}
