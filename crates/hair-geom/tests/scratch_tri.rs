#![allow(missing_docs)]
use hair_geom::groom_scene::*;
use hair_geom::root_triangulation::*;
use hair_geom::scalp_triangulation::*;
#[test]
fn scratch() {
    let dir = shared_sintel_dir().unwrap();
    let src = sintel_source(&dir);
    let g = load_guides(&src.guides, &src.transform).unwrap();
    for (e, a, s) in [(2.5, 12.0, 100.0), (1e9, 0.0, 180.0), (1e9, 12.0, 180.0), (2.5, 0.0, 180.0), (1e9, 0.0, 100.0), (3.0, 8.0, 120.0)] {
        let p = TriangulationParams { max_edge_factor: e, min_angle_rad: f32::to_radians(a), max_spread_rad: f32::to_radians(s), ..Default::default() };
        let t = triangulate_loaded_guides(&g, &p).unwrap();
        let area: f64 = t.triangles.iter().map(|&tr| root_triangle_area(&g, tr)).sum();
        println!("edge {e} angle {a} spread {s}: {} tris area {:.4} m2", t.triangles.len(), area);
    }
}
