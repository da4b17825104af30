//! The scene file's parsing and the groom keys (the scene check's own messages:
//! `message_tests.rs`).

use super::*;

#[test]
fn empty_file_is_the_default_scene() {
    assert_eq!(Scene::parse("").unwrap(), Scene::default());
}

#[test]
fn unknown_keys_are_errors_with_line_and_column() {
    let err = Scene::parse("[camera]\ndistance_m = 1.0\nzoom = 3\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("line 3") && err.contains("zoom"), "{err}");
}

#[test]
fn wrong_types_name_the_place() {
    let err = Scene::parse("[shadows]\nslices = \"many\"\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("line 2"), "{err}");
}

#[test]
fn bad_values_name_the_key() {
    let err = Scene::parse("[shadows]\nslices = 300\n").unwrap_err().to_string();
    assert!(err.contains("shadows.slices"), "{err}");
    let err = Scene::parse("[shadows]\nmethod = \"uniform\"\nslices = 12\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("shadows.slices"), "{err}");
    // A density volume takes any slab count in 4..=256; the rasterised planes do not.
    let volume = Scene::parse("[shadows]\nmethod = \"volume\"\nslices = 48\n").unwrap();
    assert_eq!(volume.shadows.method, crate::scene::PlaneMethod::Volume);
    let err = Scene::parse("[shadows]\nmethod = \"volume\"\nslices = 512\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("shadows.slices") && err.contains("4..=256"), "{err}");
    let err = Scene::parse("[shadows]\nmethod = \"deep\"\nslices = 128\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("volume"), "{err}");
    let err = Scene::parse("[material]\neta = nan\n").unwrap_err().to_string();
    assert!(err.contains("material"), "{err}");
    // The compute rasterizer is the k-buffer's (and "auto"'s, the default); the k-buffer
    // holds at most 16 slots.
    assert!(Scene::parse("[render]\nraster = \"compute\"\n").is_ok());
    let err = Scene::parse("[render]\npath = \"forward\"\nraster = \"compute\"\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("render.raster") && err.contains("kbuffer"), "{err}");
    let err = Scene::parse("[render]\npath = \"kbuffer\"\nresolve_k = 24\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("render.resolve_k") && err.contains("16"), "{err}");
    let err = Scene::parse("[render]\nresolve_k = 24\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("render.resolve_k") && err.contains("auto"), "{err}");
    Scene::parse("[render]\npath = \"kbuffer\"\nraster = \"compute\"\nresolve_k = 16\n").unwrap();
}

#[test]
fn bending_keys_reach_the_simulation_and_bad_ones_name_the_key() {
    let scene = Scene::parse(
        "[sim]\nbend = \"xpbd\"\nbend_stiffness_root_per_s2 = 1e6\nbend_stiffness_tip_per_s2 = 1e5\n\
         shape_stiffness_tip_per_s2 = 10.0\n",
    )
    .unwrap();
    let p = crate::renderer::sim_params_of(&scene);
    assert_eq!(p.bend.model, hair_sim::BendModel::Xpbd);
    assert_eq!(
        (p.bend.stiffness_root_per_s2, p.bend.stiffness_tip_per_s2),
        (1e6, 1e5)
    );
    assert_eq!(p.shape_stiffness_tip_per_s2, 10.0);
    // The default scene keeps the simulation's defaults: no bending, the global term's values.
    let d = crate::renderer::sim_params_of(&Scene::default());
    assert_eq!(d.bend.model, hair_sim::BendModel::Off);
    assert!(!d.bend.is_active());
    assert_eq!(
        d.shape_stiffness_root_per_s2,
        hair_sim::SimParams::default().shape_stiffness_root_per_s2
    );
    let err = Scene::parse("[sim]\nbend = \"cosserat\"\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("sim.bend") && err.contains("\"xpbd\""), "{err}");
    let err = Scene::parse("[sim]\nbend_stiffness_tip_per_s2 = -1.0\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("sim.bend_stiffness_tip_per_s2"), "{err}");
    let err = Scene::parse("[sim]\nshape_stiffness_root_per_s2 = nan\n")
        .unwrap_err()
        .to_string();
    assert!(err.contains("sim.shape_stiffness_root_per_s2"), "{err}");
}

#[test]
fn the_groom_takes_a_transform_of_its_own_falling_back_to_the_heads() {
    let loaded = "[groom]\nsource = \"tfx\"\ntfx = \"g.tfx\"\n[head]\nobj = \"h.obj\"\nscale = 0.01\n\
                  rotation_deg = [0.0, 90.0, 0.0]\noffset_m = [0.0, -0.3, 0.0]\n";
    let same = Scene::parse(loaded).unwrap().groom_source().unwrap();
    assert_eq!(same.transform.rotation_deg, glam::Vec3::new(0.0, 90.0, 0.0));
    assert!(
        same.guide_transform.is_none(),
        "no groom keys: the guides take the head's transform"
    );
    let with_own = loaded.replace(
        "tfx = \"g.tfx\"\n",
        "tfx = \"g.tfx\"\nscale = 0.02\nrotation_deg = [10.0, 0.0, 0.0]\n",
    );
    let src = Scene::parse(&with_own).unwrap().groom_source().unwrap();
    let g = src
        .guide_transform
        .expect("groom keys give the guides their own transform");
    assert_eq!(g.scale, 0.02);
    assert_eq!(g.rotation_deg, glam::Vec3::new(10.0, 0.0, 0.0));
    // Keys not given fall back to the head's.
    assert_eq!(g.offset_m, src.transform.offset_m);
    assert_eq!(g.up, src.transform.up);
    assert_eq!(src.transform.scale, 0.01);
    // Checked: ranges name the key, and the generated groom takes no transform.
    let e = Scene::parse(&with_own.replace("[10.0, 0.0, 0.0]", "[1000.0, 0.0, 0.0]"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("groom.rotation_deg"), "{e}");
    let e = Scene::parse("[groom]\nrotation_deg = [0.0, 5.0, 0.0]\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("generated") && e.contains("groom.rotation_deg"), "{e}");
    let e = Scene::parse("[groom]\noffset_m = [0.0, 5.0]\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("exactly 3"), "{e}");
}

#[test]
fn shipped_scenes_parse() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            match Scene::load(&path) {
                Ok(_) => {}
                // Without the shared data beside the repository, Sintel's scene is refused
                // naming the first of her files it misses.
                Err(e) if hair_geom::groom_scene::shared_sintel_dir().is_none() => {
                    let e = format!("{e:#}");
                    assert!(
                        e.contains("shared/data/sintel/sintel_"),
                        "{}: {e}",
                        path.display()
                    );
                }
                Err(e) => panic!("{}: {e:#}", path.display()),
            }
            n += 1;
        }
    }
    assert!(n >= 3, "default + at least two variants, found {n}");
}

mod groom_source_tests {
    use super::*;
    use hair_geom::groom_scene::GuideSource;

    #[test]
    fn loaded_groom_keys_resolve_against_the_scene_folder() {
        let dir = std::env::temp_dir().join(format!("nalu-scene-groom-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.toml");
        std::fs::write(
            &path,
            "[groom]\nsource = \"tfx\"\ntfx = \"hair/g.tfx\"\n[head]\nobj = \"/abs/head.obj\"\n\
             scale = 0.01\nup = \"z\"\noffset_m = [0.0, -0.3, 0.0]\n",
        )
        .unwrap();
        let s = Scene::load(&path).unwrap();
        let src = s.groom_source().unwrap();
        assert_eq!(src.guides, GuideSource::Tfx(dir.join("hair/g.tfx")));
        assert_eq!(src.head_obj, Some(PathBuf::from("/abs/head.obj")));
        assert_eq!(src.transform.up, hair_geom::groom_transform::UpAxis::Z);
        assert_eq!(
            (src.transform.scale, src.transform.offset_m),
            (0.01, glam::Vec3::new(0.0, -0.3, 0.0))
        );
        // The default scene is the generated groom without a head OBJ.
        let d = Scene::default().groom_source().unwrap();
        assert_eq!((d.guides, d.head_obj), (GuideSource::Generated, None));
    }

    #[test]
    fn inconsistent_groom_keys_are_errors_naming_them() {
        for (text, key) in [
            (
                "[groom]\nsource = \"tfx\"\n[head]\nobj = \"h.obj\"\n",
                "groom.tfx",
            ),
            (
                "[groom]\nsource = \"hair\"\n[head]\nobj = \"h.obj\"\n",
                "groom.hair",
            ),
            ("[groom]\nsource = \"fbx\"\n", "groom.source"),
            ("[head]\nobj = \"h.obj\"\n", "head.obj"),
            ("[groom]\nsource = \"tfx\"\ntfx = \"g.tfx\"\n", "head.obj"),
            ("[head]\nscale = -1.0\n", "head.scale"),
            ("[head]\nup = \"x\"\n", "head.up"),
            ("[groom]\npoints_per_segment = 65\n", "groom.points_per_segment"),
        ] {
            let err = Scene::parse(text).unwrap_err().to_string();
            assert!(err.contains(key), "{text:?}: {err}");
        }
    }

    #[test]
    fn the_sintel_scene_uses_the_library_numbers() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/sintel.toml");
        // Parsed, not loaded: the numbers are checked whether or not her files are beside us.
        let mut scene = Scene::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
        scene.resolve_paths(path.parent().unwrap());
        let src = scene.groom_source().unwrap();
        let want = hair_geom::groom_scene::sintel_source(Path::new("/x"));
        assert_eq!(src.transform, want.transform);
        let name = |p: &Path| p.file_name().map(|n| n.to_os_string());
        match (&src.guides, &want.guides) {
            (GuideSource::Tfx(a), GuideSource::Tfx(b)) => assert_eq!(name(a), name(b)),
            other => panic!("sintel.toml guides: {other:?}"),
        }
        // Relative to the scene file: assets/scenes/../../../shared is the folder beside the repo.
        let obj = src.head_obj.unwrap();
        assert!(
            obj.ends_with("../../../shared/data/sintel/sintel.obj"),
            "{}",
            obj.display()
        );
    }

    #[test]
    #[cfg_attr(
        not(nalu_shared_sintel),
        ignore = "needs ../shared/data/sintel beside the repository"
    )]
    fn the_sintel_scene_points_at_the_shared_bust() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/sintel.toml");
        let obj = Scene::load(&path)
            .unwrap()
            .groom_source()
            .unwrap()
            .head_obj
            .unwrap();
        let dir = hair_geom::groom_scene::shared_sintel_dir().expect("the build saw the shared data");
        assert_eq!(
            obj.canonicalize().unwrap(),
            dir.join("sintel.obj").canonicalize().unwrap()
        );
    }
}

mod surface_tests {
    use super::*;

    fn temp_dir(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("nalu-scene-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A 2 x 2 PNG, written with the image crate.
    fn write_png(path: &Path) {
        image::RgbaImage::from_raw(2, 2, vec![200; 16])
            .unwrap()
            .save(path)
            .unwrap();
    }

    #[test]
    fn missing_or_broken_textures_are_refused_at_load_naming_key_and_file() {
        let dir = temp_dir("textures");
        write_png(&dir.join("skin.png"));
        std::fs::write(dir.join("broken.jpg"), b"\xff\xd8 not a jpeg").unwrap();
        std::fs::write(dir.join("eye.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let head = "[groom]\nsource = \"tfx\"\ntfx = \"g.tfx\"\n[head]\nobj = \"h.obj\"\n";
        for (extra, key, file) in [
            (
                "diffuse = \"no_such_skin.jpg\"\n",
                "head.diffuse",
                "no_such_skin.jpg",
            ),
            ("specular = \"broken.jpg\"\n", "head.specular", "broken.jpg"),
            (
                "[[head.parts]]\nobj = \"eye.obj\"\nkind = \"eye\"\ndiffuse = \"missing_eye.png\"\n",
                "head.parts[0].diffuse",
                "missing_eye.png",
            ),
            (
                "[[head.parts]]\nobj = \"no_eyes.obj\"\nkind = \"eye\"\n",
                "head.parts[0].obj",
                "no_eyes.obj",
            ),
        ] {
            let path = dir.join("s.toml");
            std::fs::write(&path, format!("{head}{extra}")).unwrap();
            let e = format!("{:#}", Scene::load(&path).unwrap_err());
            assert!(
                e.contains(key) && e.contains(file) && e.contains("s.toml"),
                "{extra:?}: {e}"
            );
        }
        // A readable map loads, resolved against the scene's folder.
        let path = dir.join("ok.toml");
        std::fs::write(&path, format!("{head}diffuse = \"skin.png\"\n")).unwrap();
        assert_eq!(
            Scene::load(&path).unwrap().head.diffuse,
            Some(dir.join("skin.png"))
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_map_on_a_mesh_without_texture_coordinates_is_refused_by_name() {
        let dir = temp_dir("no-uvs");
        write_png(&dir.join("eye.png"));
        std::fs::write(dir.join("eye.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let path = dir.join("s.toml");
        std::fs::write(
            &path,
            "[groom]\nsource = \"tfx\"\ntfx = \"g.tfx\"\n[head]\nobj = \"eye.obj\"\n\
             [[head.parts]]\nobj = \"eye.obj\"\nkind = \"eye\"\ndiffuse = \"eye.png\"\n",
        )
        .unwrap();
        let scene = Scene::load(&path).unwrap();
        let head = hair_geom::load_obj(&dir.join("eye.obj")).unwrap();
        let e = format!("{:#}", scene.surface_specs(&head).unwrap_err());
        assert!(
            e.contains("head.parts[0].diffuse") && e.contains("eye.obj") && e.contains("texture coordinates"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_project_head_is_plain_skin_and_lambert_turns_every_surface_lambert() {
        let head = hair_geom::head_model::generate_head(20, 24).unwrap();
        let surfaces = Scene::default().surface_specs(&head).unwrap();
        assert!(surfaces
            .iter()
            .any(|s| s.model == hair_render::surface::SurfaceModel::Skin));
        assert_eq!(surfaces[0].tint, crate::scene::PLAIN_SKIN_ALBEDO);
        let mut lambert = Scene::default();
        lambert.head.shading = SurfaceShadingKey::Lambert;
        let surfaces = lambert.surface_specs(&head).unwrap();
        assert!(surfaces
            .iter()
            .all(|s| s.model == hair_render::surface::SurfaceModel::Lambert));
    }
}
