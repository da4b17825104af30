//! AMD TressFX's `.tfxmesh`: the text mesh its Maya exporter writes beside a `.tfx` groom (the
//! collision or skin mesh the strands grow from), read here as a head mesh.
//!
//! Lines starting with `#` and blank lines are skipped. Three sections, each a count line then
//! that many data lines:
//! - `numOfBones N`, then `index name` per bone (skinning data; read past, not used);
//! - `numOfVertices N`, then `index px py pz nx ny nz` per vertex (TressFX writes four bone
//!   indices and four weights after the normal: accepted and ignored);
//! - `numOfTriangles N`, then `index i0 i1 i2` per triangle.
//!
//! The file is hostile input like the groom formats: at most [`MAX_GROOM_FILE_BYTES`], every
//! count checked against the lines left before anything is reserved, every index in order and
//! in range, every number finite. Errors are [`GeomError::BadFile`] naming the file and line.

use std::path::Path;

use glam::Vec3;

use super::{read_file_limited, MAX_GROOM_FILE_BYTES};
use crate::{GeomError, TriMesh};

/// Reads a `.tfxmesh` file (see the module docs). Normals of zero length are recomputed from the
/// triangles.
pub fn load_tfxmesh(path: &Path) -> Result<TriMesh, GeomError> {
    let bytes = read_file_limited(path, MAX_GROOM_FILE_BYTES)?;
    let bad = |what: String| GeomError::BadFile {
        path: path.to_path_buf(),
        what,
    };
    let text = std::str::from_utf8(&bytes).map_err(|e| bad(format!("not UTF-8 text: {e}")))?;
    // (line number, words) of every line that carries data.
    let lines: Vec<(usize, Vec<&str>)> = text
        .lines()
        .enumerate()
        .filter_map(|(k, raw)| {
            let line = raw.trim();
            (!line.is_empty() && !line.starts_with('#')).then(|| (k + 1, line.split_whitespace().collect()))
        })
        .collect();
    let mut mesh = TriMesh::default();
    let (mut vertices, mut triangles) = (None::<usize>, None::<usize>);
    let mut at = 0;
    while at < lines.len() {
        let (line_no, words) = &lines[at];
        let at_line = |what: String| bad(format!("line {line_no}: {what}"));
        let section = words[0];
        if !matches!(section, "numOfBones" | "numOfVertices" | "numOfTriangles") {
            return Err(at_line(format!(
                "expected numOfBones, numOfVertices or numOfTriangles, found {section:?}"
            )));
        }
        let count: usize = match words.get(1).map(|w| w.parse()) {
            Some(Ok(n)) if words.len() == 2 => n,
            _ => {
                return Err(at_line(format!(
                    "{section} needs one count, found {:?}",
                    &words[1..]
                )))
            }
        };
        let left = lines.len() - at - 1;
        if count > left {
            return Err(at_line(format!(
                "{section} {count}, but only {left} data lines follow"
            )));
        }
        let rows = &lines[at + 1..at + 1 + count];
        match section {
            "numOfBones" => {}
            "numOfVertices" => {
                if vertices.replace(count).is_some() {
                    return Err(at_line("a second numOfVertices section".into()));
                }
                mesh.positions.reserve(count);
                mesh.normals.reserve(count);
                for (i, (n, w)) in rows.iter().enumerate() {
                    let v = numbers(w, 7, *n, i).map_err(&bad)?;
                    let p = Vec3::new(v[0], v[1], v[2]);
                    let normal = Vec3::new(v[3], v[4], v[5]);
                    mesh.positions.push(p);
                    mesh.normals.push(normal.normalize_or_zero());
                }
            }
            _ => {
                if triangles.replace(count).is_some() {
                    return Err(at_line("a second numOfTriangles section".into()));
                }
                mesh.indices.reserve(3 * count);
                for (i, (n, w)) in rows.iter().enumerate() {
                    if w.len() != 4 {
                        return Err(bad(format!(
                            "line {n}: a triangle is `index i0 i1 i2`, found {} words",
                            w.len()
                        )));
                    }
                    check_index(w[0], i, *n).map_err(&bad)?;
                    for c in &w[1..] {
                        let k: u32 = c
                            .parse()
                            .map_err(|_| bad(format!("line {n}: bad vertex index {c:?}")))?;
                        mesh.indices.push(k);
                    }
                }
            }
        }
        at += 1 + count;
    }
    let (Some(nv), Some(_)) = (vertices, triangles) else {
        return Err(bad("needs a numOfVertices and a numOfTriangles section".into()));
    };
    if let Some(k) = mesh.indices.iter().find(|&&k| k as usize >= nv) {
        return Err(bad(format!(
            "a triangle uses vertex {k}, but the file has {nv} vertices"
        )));
    }
    if mesh.indices.is_empty() {
        return Err(GeomError::EmptyMesh {
            what: path.display().to_string(),
        });
    }
    if mesh.normals.contains(&Vec3::ZERO) {
        mesh.normals = TriMesh::compute_vertex_normals(&mesh.positions, &mesh.indices);
    }
    mesh.validate(&path.display().to_string())?;
    Ok(mesh)
}

/// The row's index must be `expected` (the files number their rows from 0).
fn check_index(word: &str, expected: usize, line: usize) -> Result<(), String> {
    match word.parse::<usize>() {
        Ok(k) if k == expected => Ok(()),
        _ => Err(format!("line {line}: row index {word:?}, expected {expected}")),
    }
}

/// The first `min - 1` numbers after the row index, all finite.
fn numbers(words: &[&str], min: usize, line: usize, expected: usize) -> Result<Vec<f32>, String> {
    if words.len() < min {
        return Err(format!(
            "line {line}: a vertex is `index px py pz nx ny nz [bones weights]`, found {} words",
            words.len()
        ));
    }
    check_index(words[0], expected, line)?;
    words[1..min]
        .iter()
        .map(|w| match w.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!("line {line}: bad number {w:?}")),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRA: &str = "# TressFX collision mesh\nnumOfBones 1\n0 head\n\n# vertices\nnumOfVertices 4\n\
        0 0 0 0 0 0 -1 0 0 0 0 1 0 0 0\n1 1 0 0 1 0 0 0 0 0 0 1 0 0 0\n2 0 1 0 0 1 0 0 0 0 0 1 0 0 0\n\
        3 0 0 1 0 0 0 0 0 0 0 1 0 0 0\nnumOfTriangles 4\n0 0 2 1\n1 0 1 3\n2 0 3 2\n3 1 2 3\n";

    fn temp_dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("hair-geom-tfxmesh-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn a_tetrahedron_reads_with_its_positions_triangles_and_normals() {
        let dir = temp_dir("tetra");
        let m = load_tfxmesh(&write(&dir, "t.tfxmesh", TETRA)).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.positions[1], Vec3::X);
        assert_eq!(m.indices, [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]);
        // Vertex 3's normal is zero in the file: all normals are recomputed, unit length.
        assert!(m.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
    }

    #[test]
    fn broken_files_name_the_file_and_the_line() {
        let dir = temp_dir("broken");
        for (name, text, expect) in [
            (
                "count.tfxmesh",
                TETRA.replace("numOfVertices 4", "numOfVertices 40"),
                "only",
            ),
            ("index.tfxmesh", TETRA.replace("1 0 1 3", "1 0 1 9"), "vertex 9"),
            (
                "nan.tfxmesh",
                TETRA.replace("1 1 0 0", "1 nan 0 0"),
                "line 8: bad number",
            ),
            (
                "order.tfxmesh",
                TETRA.replace("\n2 0 1 0", "\n5 0 1 0"),
                "row index",
            ),
            ("word.tfxmesh", TETRA.replace("numOfBones 1", "bones 1"), "line 2"),
            (
                "short.tfxmesh",
                TETRA.replace("2 0 3 2", "2 0 3"),
                "found 3 words",
            ),
            (
                "none.tfxmesh",
                "numOfBones 0\n".to_string(),
                "numOfVertices and a numOfTriangles",
            ),
        ] {
            let path = write(&dir, name, &text);
            let e = load_tfxmesh(&path).unwrap_err().to_string();
            println!("{name}: {e}");
            assert!(e.contains(name) && e.contains(expect), "{name}: {e}");
        }
    }

    #[test]
    fn the_projects_head_written_as_tfxmesh_reads_back_as_the_same_head_mesh() {
        // The head OBJ written in TressFX's layout (with its bone columns) and read through the
        // scene's head loader gives the OBJ's mesh, transform included.
        let obj = crate::scene::default_assets_dir().join("head.obj");
        let transform = crate::groom_transform::GroomTransform {
            scale: 0.5,
            ..Default::default()
        };
        let want = crate::groom_transform::load_obj_transformed(&obj, &transform).unwrap();
        let raw = crate::load_obj(&obj).unwrap();
        let mut text = format!("numOfBones 1\n0 head\nnumOfVertices {}\n", raw.positions.len());
        for (i, (p, n)) in raw.positions.iter().zip(&raw.normals).enumerate() {
            text += &format!(
                "{i} {:?} {:?} {:?} {:?} {:?} {:?} 0 0 0 0 1 0 0 0\n",
                p.x, p.y, p.z, n.x, n.y, n.z
            );
        }
        text += &format!("numOfTriangles {}\n", raw.triangle_count());
        for (t, c) in raw.indices.chunks_exact(3).enumerate() {
            text += &format!("{t} {} {} {}\n", c[0], c[1], c[2]);
        }
        let dir = temp_dir("head");
        let path = write(&dir, "head.tfxmesh", &text);
        let got = crate::groom_transform::load_head_mesh_transformed(&path, &transform).unwrap();
        println!(
            "head.obj as .tfxmesh: {} vertices, {} triangles",
            got.positions.len(),
            got.triangle_count()
        );
        assert_eq!(got.indices, want.indices);
        assert_eq!(got.positions, want.positions);
        let worst = got
            .normals
            .iter()
            .zip(&want.normals)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-6, "normals differ by {worst}");
    }
}
