//! Sintel's real groom (shared/data/sintel: the bust OBJ and 228 x 32 TressFX guides) through the
//! loaders, the root triangulation and the GPU geometry stage, with validation on. Ignored, with
//! the reason shown by the runner, where the build found no shared data folder.
//!
//! Expected values come from the data's README (counts, strand lengths in units) times the
//! chosen scale, not from the code under test.

use std::path::PathBuf;

use glam::Vec3;
use hair_geom::formats::cem_hair::CemHair;
use hair_geom::formats::tfx::TfxGroom;
use hair_geom::gpu::{guide_position_buffer, run_geometry, GeomBuffers, GeomPasses};
use hair_geom::gpu_layout::RenderVertex;
use hair_geom::groom_scene::{
    build_scene_geometry, shared_sintel_dir, sintel_source, SINTEL_SCALE_M_PER_UNIT,
};
use hair_geom::interpolate::interpolate_ref;
use hair_geom::mesh::distance_to_mesh;
use hair_geom::root_triangulation::fit_root_sphere;
use hair_geom::scene::SceneParams;
use hair_geom::tessellate::{guides_f64, tessellate_ref};
use vk_core::{Context, ContextOptions};

/// The shared Sintel folder. The tests below are ignored (with the reason) when the build found
/// no data; when it did, data that cannot be found now is a failure, not a pass.
fn sintel() -> PathBuf {
    shared_sintel_dir().expect("the build saw ../shared/data/sintel but it is not readable now")
}

#[test]
#[cfg_attr(
    not(nalu_shared_sintel),
    ignore = "needs ../shared/data/sintel beside the repository"
)]
fn sintel_tfx_rewrites_to_the_same_bytes() {
    let dir = sintel();
    let path = dir.join("sintel_hair.tfx");
    let bytes = std::fs::read(&path).unwrap();
    let t = TfxGroom::load(&path).unwrap();
    // The README: 228 strands x 32 vertices, w = 0 at each root and 1 elsewhere.
    assert_eq!((t.strand_count(), t.vertices_per_strand), (228, 32));
    for (i, w) in t.inverse_mass.iter().enumerate() {
        assert_eq!(*w, if i % 32 == 0 { 0.0 } else { 1.0 });
    }
    assert!(t.strand_uv.is_none());
    // Header + positions and nothing else: the writer gives back the file exactly.
    assert_eq!(t.to_bytes(), bytes);
    // And through .hair: positions bit-exact.
    let h = CemHair::from_uniform_strands(t.positions.clone(), 32, 1.0, Vec3::ONE, "sintel").unwrap();
    let back = CemHair::parse(&h.to_bytes().unwrap(), &dir.join("sintel.hair")).unwrap();
    let bits = |p: &[Vec3]| {
        p.iter()
            .flat_map(|v| v.to_array().map(f32::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&back.points), bits(&t.positions));
    println!("sintel_hair.tfx: {} bytes re-written identically", bytes.len());
}

#[test]
#[cfg_attr(
    not(nalu_shared_sintel),
    ignore = "needs ../shared/data/sintel beside the repository"
)]
fn sintel_loads_triangulates_and_interpolates_on_the_gpu() {
    let dir = sintel();
    let t = std::time::Instant::now();
    let scene = build_scene_geometry(&sintel_source(&dir), &SceneParams::default()).unwrap();
    println!("sintel scene built in {:.0} ms", t.elapsed().as_secs_f64() * 1e3);
    let g = &scene.guides;
    assert_eq!((g.guide_count(), g.vertices_per_guide), (228, 32));

    // The README's strand lengths (5.1 to 28.6 units, mean 15.0) at the chosen scale.
    let lengths: Vec<f32> = (0..228)
        .map(|i| g.guide(i).windows(2).map(|w| w[0].distance(w[1])).sum())
        .collect();
    let (min, max) = lengths
        .iter()
        .fold((f32::INFINITY, 0.0f32), |(lo, hi), &l| (lo.min(l), hi.max(l)));
    let mean = lengths.iter().sum::<f32>() / 228.0;
    println!(
        "strand lengths {:.1} to {:.1} cm, mean {:.2} cm (README x {SINTEL_SCALE_M_PER_UNIT} m: 4.8 to 27.2, 14.25)",
        min * 100.0,
        max * 100.0,
        mean * 100.0
    );
    let s = SINTEL_SCALE_M_PER_UNIT;
    assert!((min / s - 5.1).abs() < 0.05 && (max / s - 28.6).abs() < 0.05 && (mean / s - 15.0).abs() < 0.05);

    // Her hair sits on her bust: roots within millimetres of the head surface.
    let mut d: Vec<f32> = (0..228)
        .map(|i| distance_to_mesh(&scene.head, g.root(i)))
        .collect();
    d.sort_by(f32::total_cmp);
    println!(
        "root to bust surface: median {:.2} mm, max {:.2} mm",
        d[114] * 1e3,
        d[227] * 1e3
    );
    assert!(d[114] < 1e-3 && d[227] < 1e-2);
    // The skull (root sphere) is centred at the origin by the scene's offset, radius 8.8 cm.
    let roots: Vec<Vec3> = (0..228).map(|i| g.root(i)).collect();
    let sphere = fit_root_sphere(&roots, Vec3::NEG_Y).unwrap();
    println!(
        "root sphere centre {} m, radius {:.4} m",
        sphere.centre, sphere.radius
    );
    assert!(sphere.centre.length() < 1e-3 && (sphere.radius - 0.088).abs() < 0.002);

    // A scalp triangulation from the roots alone.
    let used: std::collections::HashSet<u32> =
        scene.triangulation.triangles.iter().flatten().copied().collect();
    println!(
        "{} root triangles over {} of 228 guides; {} colliders; {} render hairs x {} points",
        scene.triangulation.triangles.len(),
        used.len(),
        scene.colliders.len(),
        scene.layout.hairs.len(),
        scene.points_per_hair()
    );
    let area = |t: &hair_geom::ScalpTriangulation| -> f64 {
        t.triangles
            .iter()
            .map(|&tr| hair_geom::scalp_triangulation::root_triangle_area(g, tr))
            .sum()
    };
    let generated_filters = hair_geom::root_triangulation::triangulate_loaded_guides(
        g,
        &hair_geom::scalp_triangulation::TriangulationParams::default(),
    )
    .unwrap();
    println!(
        "root-triangle area {:.4} m^2 (with the generated groom's edge limit: {:.4} m^2, {} triangles)",
        area(&scene.triangulation),
        area(&generated_filters),
        generated_filters.triangles.len()
    );
    assert!(used.len() >= 216, "at least 95 % of the guides take part");
    assert!(scene.triangulation.triangles.len() <= 2 * 228 - 5);
    assert_eq!(scene.layout.hairs.len(), 4095);
    // 32-vertex guides: 1 sample per segment, 31 per hair (the seed's ~30).
    assert_eq!(scene.points_per_hair(), 31);

    // The GPU geometry stage on the rest pose, validation on.
    let ctx = Context::new(&ContextOptions {
        validation: true,
        ..ContextOptions::from_env()
    })
    .unwrap();
    let passes = GeomPasses::new(&ctx).unwrap();
    let bufs = GeomBuffers::for_scene(&ctx, &scene).unwrap();
    let positions = guide_position_buffer(&ctx, g).unwrap();
    run_geometry(&ctx, &passes, &positions, &bufs).unwrap();
    let verts: Vec<RenderVertex> = bufs.vertices().download().unwrap();
    assert_eq!(verts.len(), 4095 * 31);
    assert!(verts
        .iter()
        .all(|v| v.position.iter().chain(&v.tangent).all(|x| x.is_finite())));
    // Against the f64 chain, and each render hair's root at the weighted guide roots.
    let smooth = tessellate_ref(&guides_f64(g), 32, 1).unwrap();
    let reference = interpolate_ref(&smooth, 228, 31, &scene.layout).unwrap();
    let worst = verts
        .iter()
        .zip(&reference)
        .map(|(v, r)| Vec3::from_array(v.position).as_dvec3().distance(r.position))
        .fold(0.0, f64::max);
    let worst_root = scene
        .layout
        .hairs
        .iter()
        .enumerate()
        .map(|(h, hair)| {
            let want: Vec3 = (0..3)
                .map(|k| g.root(hair.guides[k] as usize) * hair.weights[k])
                .sum();
            want.distance(Vec3::from_array(verts[h * 31].position))
        })
        .fold(0.0, f32::max);
    println!(
        "GPU vs f64: max position error {worst:.2e} m; render-hair roots off the weighted guide roots by {worst_root:.2e} m"
    );
    assert!(worst < 5e-6 && worst_root < 1e-6);
    drop((bufs, positions, passes));
    let messages = ctx.validation_messages();
    assert!(messages.is_empty(), "validation: {messages:?}");
}

#[test]
#[cfg_attr(
    not(nalu_shared_sintel),
    ignore = "needs ../shared/data/sintel beside the repository"
)]
fn the_head_and_the_groom_take_transforms_of_their_own() {
    // Turning the head by 90 degrees about X (about the asset's origin at her feet) turns the guides with it (they share its transform
    // unless given their own), so the groom still grows from the scalp; giving the guides the
    // unturned transform of their own leaves them off the head, and the refusal says by how much
    // and which keys to check; giving them the same turn of their own loads again.
    let dir = sintel();
    let base = sintel_source(&dir);
    let mut turned = base.clone();
    turned.transform.rotation_deg = Vec3::new(90.0, 0.0, 0.0);
    let params = SceneParams::default();
    let shared = build_scene_geometry(&turned, &params).unwrap();
    let plain = build_scene_geometry(&base, &params).unwrap();
    // The first root, turned about the asset's origin before the offset (T R S): with
    // q = a - offset, (x, y, z) -> (x, -z, y) about X.
    let (a, b) = (plain.guides.root(0), shared.guides.root(0));
    let q = a - base.transform.offset_m;
    println!("root 0 unturned {a}, turned with the head {b}");
    assert!(b.abs_diff_eq(Vec3::new(q.x, -q.z, q.y) + base.transform.offset_m, 1e-5));

    let mut apart = turned.clone();
    apart.guide_transform = Some(base.transform);
    let e = build_scene_geometry(&apart, &params).unwrap_err().to_string();
    println!("guides left unturned on the turned head: {e}");
    assert!(
        e.contains("miss the head") && e.contains("median root lies") && e.contains("groom.*"),
        "{e}"
    );

    apart.guide_transform = Some(turned.transform);
    let own = build_scene_geometry(&apart, &params).unwrap();
    assert_eq!(own.guides.positions, shared.guides.positions);
}
