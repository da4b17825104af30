//! Wavefront OBJ reading (tobj, after a line-accurate pre-scan) and deterministic writing.
//!
//! tobj's errors carry no line number, so [`load_obj`] first scans the text itself: every `v`, `vn`,
//! `vt` and `f` line must parse and every face index must refer to an already defined element.
//! Only then does tobj triangulate and build a single-index mesh.

use std::fmt::Write as _;
use std::path::Path;

use glam::Vec3;

use crate::{GeomError, TriMesh};

/// Loads an OBJ file as one triangle mesh (all objects/groups merged). Missing normals are
/// computed from the winding (area-weighted). Errors name the file and, for syntax, the line.
pub fn load_obj(path: &Path) -> Result<TriMesh, GeomError> {
    load_obj_with_uvs(path).map(|(mesh, _)| mesh)
}

/// [`load_obj`] with the texture coordinates: one per vertex where every vertex of every object
/// has one (tobj's single index splits vertices at UV seams), else none.
pub fn load_obj_with_uvs(path: &Path) -> Result<(TriMesh, Vec<glam::Vec2>), GeomError> {
    let text = std::fs::read_to_string(path).map_err(|source| GeomError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    prescan_obj(path, &text)?;
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let (models, _) = tobj::load_obj_buf(&mut reader, &opts, |_| Ok((Vec::new(), Default::default())))
        .map_err(|e| GeomError::ObjLoad {
            path: path.to_path_buf(),
            what: e.to_string(),
        })?;
    let mut mesh = TriMesh::default();
    let mut uvs = Vec::new();
    let mut all_have_normals = true;
    let mut all_have_uvs = true;
    for m in &models {
        let base = mesh.positions.len() as u32;
        let mm = &m.mesh;
        mesh.positions
            .extend(mm.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])));
        if mm.normals.len() == mm.positions.len() {
            mesh.normals.extend(
                mm.normals
                    .chunks_exact(3)
                    .map(|n| Vec3::new(n[0], n[1], n[2]).normalize_or(Vec3::Y)),
            );
        } else {
            all_have_normals = false;
        }
        if mm.texcoords.len() / 2 == mm.positions.len() / 3 {
            uvs.extend(mm.texcoords.chunks_exact(2).map(|t| glam::Vec2::new(t[0], t[1])));
        } else {
            all_have_uvs = false;
        }
        mesh.indices.extend(mm.indices.iter().map(|i| i + base));
    }
    if !all_have_uvs {
        uvs.clear();
    }
    if mesh.indices.is_empty() {
        return Err(GeomError::EmptyMesh {
            what: path.display().to_string(),
        });
    }
    if !all_have_normals {
        mesh.normals = TriMesh::compute_vertex_normals(&mesh.positions, &mesh.indices);
    }
    mesh.validate(&path.display().to_string())?;
    Ok((mesh, uvs))
}

/// Checks each `v`/`vn`/`vt`/`f` line; the error names `path:line`.
fn prescan_obj(path: &Path, text: &str) -> Result<(), GeomError> {
    let err = |line: usize, what: String| GeomError::ObjSyntax {
        path: path.to_path_buf(),
        line,
        what,
    };
    let (mut nv, mut nvt, mut nvn) = (0usize, 0usize, 0usize);
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        let floats = |min: usize, max: usize| -> Result<(), GeomError> {
            if rest.len() < min || rest.len() > max {
                return Err(err(
                    line_no,
                    format!("'{key}' needs {min}..{max} numbers, found {}", rest.len()),
                ));
            }
            for w in &rest {
                match w.parse::<f32>() {
                    Ok(x) if x.is_finite() => {}
                    _ => return Err(err(line_no, format!("'{key}': bad number '{w}'"))),
                }
            }
            Ok(())
        };
        match key {
            // A 'v' line may carry 3 extra colour components.
            "v" => {
                floats(3, 7)?;
                nv += 1;
            }
            "vn" => {
                floats(3, 3)?;
                nvn += 1;
            }
            "vt" => {
                floats(1, 3)?;
                nvt += 1;
            }
            "f" => {
                if rest.len() < 3 {
                    return Err(err(
                        line_no,
                        format!("face needs at least 3 vertices, found {}", rest.len()),
                    ));
                }
                for w in &rest {
                    let parts: Vec<&str> = w.split('/').collect();
                    if parts.len() > 3 {
                        return Err(err(line_no, format!("bad face vertex '{w}'")));
                    }
                    let limits = [(nv, "vertex"), (nvt, "texture coordinate"), (nvn, "normal")];
                    for (slot, part) in parts.iter().enumerate() {
                        if part.is_empty() && slot > 0 {
                            continue;
                        }
                        let (count, what) = limits[slot];
                        let idx: i64 = part
                            .parse()
                            .map_err(|_| err(line_no, format!("bad {what} index '{part}' in '{w}'")))?;
                        let ok = if idx > 0 {
                            idx as usize <= count
                        } else {
                            idx < 0 && idx.unsigned_abs() as usize <= count
                        };
                        if !ok {
                            return Err(err(
                                line_no,
                                format!("{what} index {idx} out of range (1..={count} defined so far)"),
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Formats a mesh as OBJ text: `v` and `vn` lines with 6 decimals, `f a//a b//b c//c` (1-based).
/// The output depends only on the mesh, so regenerated assets are byte-identical.
pub fn obj_string(mesh: &TriMesh, comment: &str) -> String {
    let mut s = String::with_capacity(mesh.positions.len() * 64 + mesh.indices.len() * 10);
    for line in comment.lines() {
        let _ = writeln!(s, "# {line}");
    }
    // Negative zero would print as "-0.000000" on some values and not others: normalise it.
    let f = |x: f32| {
        let v = format!("{x:.6}");
        if v == "-0.000000" {
            "0.000000".to_string()
        } else {
            v
        }
    };
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", f(p.x), f(p.y), f(p.z));
    }
    for n in &mesh.normals {
        let _ = writeln!(s, "vn {} {} {}", f(n.x), f(n.y), f(n.z));
    }
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0] + 1, t[1] + 1, t[2] + 1];
        let _ = writeln!(s, "f {a}//{a} {b}//{b} {c}//{c}");
    }
    s
}

/// Writes [`obj_string`] to `path`.
pub fn write_obj(path: &Path, mesh: &TriMesh, comment: &str) -> Result<(), GeomError> {
    std::fs::write(path, obj_string(mesh, comment)).map_err(|source| GeomError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("hair-geom-obj-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";

    #[test]
    fn loads_and_triangulates_quad() {
        let d = temp_dir("quad");
        let m = load_obj(&write(&d, "quad.obj", QUAD)).unwrap();
        assert_eq!(m.triangle_count(), 2);
        // No vn lines: normals come from the CCW winding, +Z.
        assert!(m.normals.iter().all(|n| n.abs_diff_eq(Vec3::Z, 1e-6)));
        assert!((m.area() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn bad_float_names_file_and_line() {
        let d = temp_dir("badfloat");
        let p = write(&d, "bad.obj", "# c\nv 0 0 0\nv 1 0x 0\nv 0 1 0\nf 1 2 3\n");
        let e = load_obj(&p).unwrap_err();
        println!("{e}");
        assert!(matches!(e, GeomError::ObjSyntax { line: 3, .. }));
        assert!(e.to_string().contains("bad.obj:3:"));
    }

    #[test]
    fn out_of_range_index_names_line() {
        let d = temp_dir("range");
        let p = write(&d, "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n");
        let e = load_obj(&p).unwrap_err();
        println!("{e}");
        assert!(matches!(e, GeomError::ObjSyntax { line: 5, .. }));
        let p = write(
            &d,
            "range_n.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n",
        );
        let e = load_obj(&p).unwrap_err();
        println!("{e}");
        assert!(e.to_string().contains("normal index 2"));
    }

    #[test]
    fn negative_indices_accepted() {
        let d = temp_dir("neg");
        let p = write(&d, "neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
        assert_eq!(load_obj(&p).unwrap().triangle_count(), 1);
    }

    #[test]
    fn missing_file_is_io_error_naming_it() {
        let p = temp_dir("missing").join("nope.obj");
        let e = load_obj(&p).unwrap_err();
        println!("{e}");
        assert!(matches!(e, GeomError::Io { .. }));
        assert!(e.to_string().contains("nope.obj"));
    }

    #[test]
    fn empty_mesh_is_error() {
        let d = temp_dir("empty");
        let p = write(&d, "empty.obj", "# nothing\nv 0 0 0\n");
        let e = load_obj(&p).unwrap_err();
        println!("{e}");
        assert!(matches!(e, GeomError::EmptyMesh { .. }));
        assert!(e.to_string().contains("empty.obj"));
    }

    #[test]
    fn write_then_load_round_trips() {
        let d = temp_dir("rt");
        let p = write(&d, "quad.obj", QUAD);
        let m = load_obj(&p).unwrap();
        let out = d.join("out.obj");
        write_obj(&out, &m, "round trip").unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.starts_with("# round trip\nv 0.000000 0.000000 0.000000\n"));
        assert!(text.contains("f 1//1 2//2 3//3\n"));
        let back = load_obj(&out).unwrap();
        assert_eq!(back.positions, m.positions);
        assert_eq!(back.indices, m.indices);
    }
}
