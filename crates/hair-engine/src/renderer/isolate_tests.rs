//! A frame run pass by pass ([`Renderer::frame_isolated`], `nalu profile --isolate`) on a real
//! device under validation: the same passes as the whole frame, the same picture, and a time
//! for each.

use super::*;

#[test]
fn an_isolated_frame_runs_the_same_passes_and_draws_the_same_picture() {
    let ctx = nalu_tests::gpu();
    {
        let mut scene = Scene::default();
        scene.sim.enabled = false;
        scene.shadows.map_size = 128;
        let mut r = Renderer::new(&ctx, scene, 96, 72).unwrap();
        r.set_force_all(true);
        r.frame(0.0).unwrap();
        let whole = r.read_pixels().unwrap();
        let ran = r.graph().ran().iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let passes = r.frame_isolated(0.0).unwrap();
        let names: Vec<String> = passes.iter().map(|p| p.name.clone()).collect();
        assert_eq!(
            names, ran,
            "the isolated frame runs the whole frame's passes, in order"
        );
        assert_eq!(r.read_pixels().unwrap(), whole, "and draws the same picture");
        for p in &passes {
            assert!(p.wall_ms > 0.0 && p.wall_ms.is_finite(), "{p:?}");
            if let Some(g) = p.gpu_ms {
                // The submission's wall time holds its GPU work (timestamps round to ticks).
                assert!(g >= 0.0 && g <= p.wall_ms + 0.5, "{p:?}");
            }
        }
        assert!(passes.iter().any(|p| p.name == PASS_MAIN && p.gpu_ms.is_some()));
    }
    drop(ctx);
}
