//! The frame's skin in its Lambert mode against the path tracer's over skin pixels (issue 31):
//! the project's head and, where the shared data is, Sintel with her colour maps; 8 x 8-block
//! relative luminance error at most 0.05. Validation on.

use hair_engine::scene::Scene;
use nalu_lab::skin_check::skin_agreement;
use nalu_tests::gpu;

fn check(name: &str, scene: &Scene) {
    let gpu = gpu();
    // NALU_SKIN_PICTURES=dir writes each scene's reference, frame and block errors there.
    let picture = std::env::var_os("NALU_SKIN_PICTURES")
        .map(|d| std::path::Path::new(&d).join(format!("{name}_skin.png")));
    let a = skin_agreement(&gpu, name, scene, (240, 180), 16, picture.as_deref()).unwrap();
    println!(
        "{name}: {} skin pixels, {} blocks, block error {:.4} (the reference's own noise {:.4}), luminance ratio {:.4}",
        a.skin_pixels, a.blocks, a.block_rel_mean, a.noise_block_rel_mean, a.luminance_ratio
    );
    assert!(a.blocks >= 20, "{name}: only {} skin blocks in view", a.blocks);
    assert!(
        a.block_rel_mean <= 0.05,
        "{name}: block error {:.4}",
        a.block_rel_mean
    );
    let messages = gpu.finish();
    assert!(messages.is_empty(), "{}", nalu_tests::describe(&messages));
}

#[test]
fn lambert_skin_agrees_with_the_tracer_on_the_projects_head() {
    check("default", &Scene::default());
}

#[test]
fn lambert_skin_agrees_with_the_tracer_on_sintel() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/sintel.toml");
    if hair_geom::groom_scene::shared_sintel_dir().is_none() {
        println!("skipped: ../shared/data/sintel is not beside the repository");
        return;
    }
    check("sintel", &Scene::load(&path).unwrap());
}
