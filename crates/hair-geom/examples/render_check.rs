//! Renders check images of the committed head (normals, scalp tinted) and, when asked, the default
//! groom's render hairs, to /tmp. Usage: `cargo run -p hair-geom --example render_check [hair]`.

use glam::{Mat3, Vec3};
use hair_geom::TriMesh;

const SIZE: u32 = 512;
const HALF_EXTENT_M: f32 = 0.2;

struct View {
    name: &'static str,
    /// Rotation from the head frame into the camera frame (camera looks along -Z).
    rot: Mat3,
}

fn to_px(p: Vec3) -> (f32, f32, f32) {
    let s = SIZE as f32 / (2.0 * HALF_EXTENT_M);
    ((p.x + HALF_EXTENT_M) * s, (HALF_EXTENT_M - (p.y + 0.03)) * s, p.z)
}

fn raster(mesh: &TriMesh, tint: &[bool], view: &View, img: &mut image::RgbImage, zbuf: &mut [f32]) {
    for (idx, &tinted) in mesh.indices.chunks_exact(3).zip(tint) {
        let p: Vec<_> = idx
            .iter()
            .map(|&i| to_px(view.rot * mesh.positions[i as usize]))
            .collect();
        let n: Vec<_> = idx.iter().map(|&i| view.rot * mesh.normals[i as usize]).collect();
        let (x0, x1) = (
            p.iter().map(|q| q.0).fold(f32::MAX, f32::min),
            p.iter().map(|q| q.0).fold(f32::MIN, f32::max),
        );
        let (y0, y1) = (
            p.iter().map(|q| q.1).fold(f32::MAX, f32::min),
            p.iter().map(|q| q.1).fold(f32::MIN, f32::max),
        );
        let area = (p[1].0 - p[0].0) * (p[2].1 - p[0].1) - (p[2].0 - p[0].0) * (p[1].1 - p[0].1);
        if area.abs() < 1e-9 {
            continue;
        }
        for y in (y0.floor().max(0.0) as u32)..=(y1.ceil().min(SIZE as f32 - 1.0) as u32) {
            for x in (x0.floor().max(0.0) as u32)..=(x1.ceil().min(SIZE as f32 - 1.0) as u32) {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let w0 = ((p[1].0 - px) * (p[2].1 - py) - (p[2].0 - px) * (p[1].1 - py)) / area;
                let w1 = ((p[2].0 - px) * (p[0].1 - py) - (p[0].0 - px) * (p[2].1 - py)) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let z = w0 * p[0].2 + w1 * p[1].2 + w2 * p[2].2;
                let k = (y * SIZE + x) as usize;
                if z <= zbuf[k] {
                    continue;
                }
                zbuf[k] = z;
                let nn = (n[0] * w0 + n[1] * w1 + n[2] * w2).normalize_or_zero();
                let shade = nn.dot(Vec3::new(0.3, 0.5, 0.8).normalize()).max(0.0) * 0.8 + 0.2;
                let mut c = (nn * 0.5 + Vec3::splat(0.5)) * 0.5 + Vec3::splat(shade * 0.5);
                if tinted {
                    c *= Vec3::new(1.0, 0.75, 0.55);
                }
                let c = (c.clamp(Vec3::ZERO, Vec3::ONE) * 255.0).as_uvec3();
                img.put_pixel(x, y, image::Rgb([c.x as u8, c.y as u8, c.z as u8]));
            }
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let assets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    let head = hair_geom::load_obj(&assets.join("head.obj"))?;
    let tint: Vec<bool> = (0..head.triangle_count())
        .map(|t| {
            head.triangle(t)
                .iter()
                .all(|p| hair_geom::head_model::is_scalp_point(*p))
        })
        .collect();
    let with_hair = std::env::args().any(|a| a == "hair");
    let hair = if with_hair {
        let scene = hair_geom::scene::default_scene_geometry(&assets, &Default::default())?;
        let smooth = hair_geom::tessellate::tessellate_ref(
            &hair_geom::tessellate::guides_f64(&scene.guides),
            scene.guides.vertices_per_guide,
            scene.params.points_per_segment,
        )?;
        Some(hair_geom::interpolate::interpolate_ref(
            &smooth,
            scene.guides.guide_count(),
            scene.points_per_hair(),
            &scene.layout,
        )?)
    } else {
        None
    };
    let views = [
        View {
            name: "front",
            rot: Mat3::IDENTITY,
        },
        View {
            name: "side",
            rot: Mat3::from_rotation_y(-std::f32::consts::FRAC_PI_2),
        },
        View {
            name: "back",
            rot: Mat3::from_rotation_y(std::f32::consts::PI),
        },
        View {
            name: "three_quarter",
            rot: Mat3::from_rotation_x(0.3) * Mat3::from_rotation_y(-0.7),
        },
    ];
    for v in &views {
        let mut img = image::RgbImage::from_pixel(SIZE, SIZE, image::Rgb([30, 30, 40]));
        let mut zbuf = vec![f32::NEG_INFINITY; (SIZE * SIZE) as usize];
        raster(&head, &tint, v, &mut img, &mut zbuf);
        if let Some(h) = &hair {
            for w in h.windows(2) {
                if w[0].hair_id != w[1].hair_id {
                    continue;
                }
                let (a, b) = (
                    to_px(v.rot * w[0].position.as_vec3()),
                    to_px(v.rot * w[1].position.as_vec3()),
                );
                let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
                for s in 0..=steps {
                    let f = s as f32 / steps as f32;
                    let (x, y, z) = (
                        a.0 + (b.0 - a.0) * f,
                        a.1 + (b.1 - a.1) * f,
                        a.2 + (b.2 - a.2) * f,
                    );
                    if x < 0.0 || y < 0.0 || x >= SIZE as f32 || y >= SIZE as f32 {
                        continue;
                    }
                    let k = (y as u32 * SIZE + x as u32) as usize;
                    if z + 0.001 >= zbuf[k] {
                        let c = 120.0 + 135.0 * w[0].s as f32;
                        img.put_pixel(x as u32, y as u32, image::Rgb([c as u8, (c * 0.8) as u8, 60]));
                    }
                }
            }
        }
        let suffix = if with_hair { "_hair" } else { "" };
        let path = format!("/tmp/geom_{}{suffix}.png", v.name);
        img.save(&path)?;
        println!("wrote {path}");
    }
    Ok(())
}
