//! An embedder can tell what went wrong from the error's kind (on a real device, validation on).

use super::*;
use crate::EngineError;

#[test]
fn each_failure_has_its_kind() {
    let ctx = nalu_tests::gpu();
    {
        // A pool over the device's range: refused as a scene key, before any GPU resource.
        let mut big = Scene::default();
        big.render.path = crate::scene::RenderPath::Resolve;
        big.render.fragments_per_pixel = 64;
        let e = Renderer::new(&ctx, big.clone(), 4096, 4096).err().unwrap();
        assert!(matches!(e, EngineError::Scene(_)), "{e:?}");
        assert!(e.to_string().contains("render.fragments_per_pixel"), "{e}");
        // A groom file that is not there: the geometry, naming the file.
        let mut missing = Scene::parse(
            "[groom]\nsource = \"hair\"\nhair = \"/no/such/groom.hair\"\n[head]\nobj = \"/no/such/head.obj\"\n",
        )
        .unwrap();
        missing.sim.enabled = false;
        let e = Renderer::new(&ctx, missing, 32, 32).err().unwrap();
        assert!(matches!(e, EngineError::Geometry(_)), "{e:?}");
        assert!(e.to_string().contains("/no/such/"), "{e}");
        let mut scene = Scene::default();
        scene.sim.enabled = false;
        scene.shadows.map_size = 64;
        let mut r = Renderer::new(&ctx, scene.clone(), 32, 32).unwrap();
        // A bad value through apply_scene: the scene, and the renderer keeps its own.
        let mut bad = scene.clone();
        bad.shadows.slices = 300;
        let e = r.apply_scene(bad).unwrap_err();
        assert!(
            matches!(e, EngineError::Scene(_)) && e.to_string().contains("shadows.slices"),
            "{e}"
        );
        assert_eq!(r.scene(), &scene);
        // A call out of order: usage.
        let e = r.finish_frame().unwrap_err();
        assert!(matches!(e, EngineError::Usage(_)), "{e:?}");
        assert!(e.vk_error().is_none());
        r.frame(0.0).unwrap();
    }
    drop(ctx);
}
