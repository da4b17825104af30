//! Hostile input for every groom loader: random bytes and randomly mutated valid files never
//! panic, and every failure is an error naming the file. A mutated file that still loads must
//! hold what the loader promises (finite values, consistent counts) and write back to bytes that
//! load to the same groom.

use std::path::{Path, PathBuf};

use glam::Vec3;
use hair_geom::formats::cem_hair::CemHair;
use hair_geom::formats::tfx::TfxGroom;
use hair_geom::{load_obj, GeomError};
use proptest::prelude::*;

/// A valid TressFX file of `strands` x `vps` vertices from closed-form positions.
fn valid_tfx(strands: usize, vps: usize, uv: bool) -> Vec<u8> {
    let positions = (0..strands * vps)
        .map(|i| Vec3::new(i as f32 * 0.5, -(i as f32), 2.0))
        .collect();
    TfxGroom {
        version: 4.0,
        vertices_per_strand: vps,
        positions,
        inverse_mass: (0..strands * vps)
            .map(|i| if i % vps == 0 { 0.0 } else { 1.0 })
            .collect(),
        strand_uv: uv.then(|| (0..strands).map(|s| glam::Vec2::new(s as f32, 0.5)).collect()),
    }
    .to_bytes()
}

/// A valid `.hair` file: strands of 1 + (s mod 3) segments, every optional array if `all`.
fn valid_hair(strands: usize, all: bool) -> Vec<u8> {
    let segments: Vec<u16> = (0..strands).map(|s| 1 + (s % 3) as u16).collect();
    let n: usize = segments.iter().map(|&s| usize::from(s) + 1).sum();
    CemHair {
        strand_count: strands,
        segments: Some(segments),
        points: (0..n).map(|i| Vec3::new(i as f32, 1.0, -0.25)).collect(),
        thickness: all.then(|| vec![0.5; n]),
        transparency: all.then(|| vec![0.25; n]),
        colours: all.then(|| vec![Vec3::new(0.1, 0.2, 0.3); n]),
        default_segments: 4,
        default_thickness: 1.0,
        default_transparency: 0.0,
        default_colour: Vec3::ONE,
        info: [b'x'; 88],
    }
    .to_bytes()
    .unwrap()
}

const VALID_OBJ: &str = "# a tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\n\
                         f 1//1 3//1 2//1\nf 1 2 4\nf 1 4 3\nf 2/ 3/ 4/\n";

/// Applies `edits` (position fraction, byte) and an optional truncation fraction to `bytes`.
fn mutate(mut bytes: Vec<u8>, edits: &[(f64, u8)], truncate: Option<f64>) -> Vec<u8> {
    for &(at, value) in edits {
        if !bytes.is_empty() {
            let i = ((at * bytes.len() as f64) as usize).min(bytes.len() - 1);
            bytes[i] = value;
        }
    }
    if let Some(t) = truncate {
        bytes.truncate((t * bytes.len() as f64) as usize);
    }
    bytes
}

fn assert_names_file(e: &GeomError, name: &str) {
    let s = e.to_string();
    assert!(s.contains(name), "error does not name {name}: {s}");
    assert!(!s.is_empty());
}

fn check_tfx(bytes: &[u8]) -> Result<(), TestCaseError> {
    match TfxGroom::parse(bytes, Path::new("fuzz.tfx")) {
        Ok(g) => {
            prop_assert!(g.vertices_per_strand >= 2);
            prop_assert_eq!(g.positions.len() % g.vertices_per_strand, 0);
            prop_assert!(g.positions.iter().all(|p| p.is_finite()));
            prop_assert!(g.inverse_mass.iter().all(|w| w.is_finite() && *w >= 0.0));
            let again = TfxGroom::parse(&g.to_bytes(), Path::new("again.tfx")).unwrap();
            prop_assert_eq!(again, g);
        }
        Err(e) => {
            prop_assert!(matches!(e, GeomError::BadFile { .. }), "{e:?}");
            assert_names_file(&e, "fuzz.tfx");
        }
    }
    Ok(())
}

fn check_hair(bytes: &[u8]) -> Result<(), TestCaseError> {
    match CemHair::parse(bytes, Path::new("fuzz.hair")) {
        Ok(h) => {
            h.validate().unwrap();
            prop_assert!(h.points.iter().all(|p| p.is_finite()));
            // A file that loads is its own writer's output: bit-exact both ways.
            prop_assert_eq!(h.to_bytes().unwrap(), bytes.to_vec());
        }
        Err(e) => {
            prop_assert!(matches!(e, GeomError::BadFile { .. }), "{e:?}");
            assert_names_file(&e, "fuzz.hair");
        }
    }
    Ok(())
}

fn temp_file(tag: &str, case: u64, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hair-geom-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{tag}-{case}.obj"));
    std::fs::write(&p, bytes).unwrap();
    p
}

fn check_obj(bytes: &[u8], case: u64) -> Result<(), TestCaseError> {
    let path = temp_file("fuzz", case, bytes);
    let result = load_obj(&path);
    std::fs::remove_file(&path).ok();
    match result {
        Ok(m) => {
            m.validate("fuzzed").unwrap();
            prop_assert!(m.positions.iter().all(|p| p.is_finite()));
            prop_assert!(m.normals.iter().all(|n| n.is_finite()));
        }
        Err(e) => assert_names_file(&e, &format!("fuzz-{case}.obj")),
    }
    Ok(())
}

fn edits() -> impl Strategy<Value = Vec<(f64, u8)>> {
    prop::collection::vec((0.0f64..1.0, any::<u8>()), 0..6)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn tfx_random_bytes(mut bytes in prop::collection::vec(any::<u8>(), 0..600), header in any::<bool>()) {
        if header && bytes.len() >= 4 {
            // Get past the version check often enough to reach the counts.
            bytes[..4].copy_from_slice(&4.0f32.to_le_bytes());
        }
        check_tfx(&bytes)?;
    }

    #[test]
    fn tfx_mutated(strands in 1usize..5, vps in 2usize..6, uv in any::<bool>(), e in edits(),
                   truncate in prop::option::of(0.0f64..1.0)) {
        check_tfx(&mutate(valid_tfx(strands, vps, uv), &e, truncate))?;
    }

    #[test]
    fn hair_random_bytes(mut bytes in prop::collection::vec(any::<u8>(), 0..600), magic in any::<bool>()) {
        if magic && bytes.len() >= 4 {
            bytes[..4].copy_from_slice(b"HAIR");
        }
        check_hair(&bytes)?;
    }

    #[test]
    fn hair_mutated(strands in 1usize..6, all in any::<bool>(), e in edits(),
                    truncate in prop::option::of(0.0f64..1.0)) {
        check_hair(&mutate(valid_hair(strands, all), &e, truncate))?;
    }

    /// Any finite values, signed zeros and subnormals included, survive write -> read -> write.
    #[test]
    fn hair_round_trip_is_bit_exact(
        segs in prop::collection::vec(0u16..4, 1..6),
        bits in prop::collection::vec(any::<u32>(), 64),
        flags in 0u32..16,
    ) {
        let n: usize = segs.iter().map(|&s| usize::from(s) + 1).sum();
        let finite = |i: usize| {
            let f = f32::from_bits(bits[i % bits.len()]);
            if f.is_finite() { f } else { -0.0 }
        };
        let v3 = |k: usize| (0..n).map(|i| Vec3::new(finite(3 * i + k), finite(3 * i + k + 1), finite(3 * i + k + 2))).collect::<Vec<_>>();
        let h = CemHair {
            strand_count: segs.len(),
            segments: Some(segs.clone()),
            points: v3(0),
            thickness: (flags & 1 != 0).then(|| (0..n).map(|i| finite(i + 7)).collect()),
            transparency: (flags & 2 != 0).then(|| (0..n).map(|i| finite(i + 11)).collect()),
            colours: (flags & 4 != 0).then(|| v3(5)),
            default_segments: bits[0],
            default_thickness: finite(1),
            default_transparency: finite(2),
            default_colour: Vec3::new(finite(3), finite(4), finite(5)),
            info: [7; 88],
        };
        let bytes = h.to_bytes().unwrap();
        let back = CemHair::parse(&bytes, Path::new("rt.hair")).unwrap();
        prop_assert_eq!(back.to_bytes().unwrap(), bytes);
        let bit_pattern = |p: &[Vec3]| p.iter().flat_map(|v| v.to_array().map(f32::to_bits)).collect::<Vec<u32>>();
        prop_assert_eq!(bit_pattern(&back.points), bit_pattern(&h.points));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn obj_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400), case in any::<u64>()) {
        check_obj(&bytes, case)?;
    }

    /// Valid OBJ text with bytes replaced, or with a whole token replaced by a hostile one
    /// (non-finite numbers, huge or negative indices, empty faces).
    #[test]
    fn obj_mutated(e in edits(), token in 0usize..8, at in 0.0f64..1.0, case in any::<u64>()) {
        let hostile = ["nan", "inf", "-1e39", "99999999999999999999", "-5", "0", "1/2/3/4", "f"][token];
        let mut words: Vec<String> = VALID_OBJ.split(' ').map(str::to_string).collect();
        let i = ((at * words.len() as f64) as usize).min(words.len() - 1);
        words[i] = hostile.to_string();
        let text = words.join(" ");
        check_obj(&mutate(text.into_bytes(), &e, None), case)?;
    }
}

#[test]
fn hostile_counts_fail_fast() {
    // 2^32 - 1 strands of 64 vertices claim 4 TiB of positions in a 160-byte file: the check
    // against the file length must reject it before allocating, i.e. at once.
    let mut b = valid_tfx(1, 2, false);
    b[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
    b[8..12].copy_from_slice(&64u32.to_le_bytes());
    let t = std::time::Instant::now();
    let e = TfxGroom::parse(&b, Path::new("huge.tfx")).unwrap_err();
    let ms = t.elapsed().as_secs_f64() * 1e3;
    println!("{e} ({ms:.3} ms)");
    assert!(e.to_string().contains("do not fit"), "{e}");
    assert!(ms < 100.0);
    let mut h = valid_hair(2, false);
    h[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = CemHair::parse(&h, Path::new("huge.hair")).unwrap_err();
    println!("{e}");
    assert!(e.to_string().contains("segments array"), "{e}");
}

#[test]
fn special_and_missing_files_are_errors() {
    // A character device reads forever; a folder is not a file; a missing file names itself.
    for p in ["/dev/zero", "/", "/nonexistent/groom.tfx"] {
        let e = TfxGroom::load(Path::new(p)).unwrap_err();
        println!("{e}");
        assert_names_file(&e, p);
        let e = CemHair::load(Path::new(p)).unwrap_err();
        assert_names_file(&e, p);
    }
    let e = hair_geom::groom_transform::load_obj_transformed(Path::new("/dev/zero"), &Default::default())
        .unwrap_err();
    println!("{e}");
    assert!(e.to_string().contains("not a regular file"), "{e}");
}

#[test]
fn zero_strand_files_are_errors() {
    let mut t = valid_tfx(1, 2, false);
    t[4..8].copy_from_slice(&0u32.to_le_bytes());
    let e = TfxGroom::parse(&t, Path::new("zero.tfx")).unwrap_err();
    println!("{e}");
    assert!(e.to_string().contains("no strands"));
    let mut h = valid_hair(1, false);
    h[4..8].copy_from_slice(&0u32.to_le_bytes());
    let e = CemHair::parse(&h, Path::new("zero.hair")).unwrap_err();
    println!("{e}");
    assert!(e.to_string().contains("no strands"));
    let path = temp_file("empty", 0, b"# nothing here\n");
    let e = load_obj(&path).unwrap_err();
    println!("{e}");
    assert!(matches!(e, GeomError::EmptyMesh { .. }));
}

#[test]
fn the_mutation_seeds_are_valid() {
    // Otherwise the mutated cases would only ever test the error path.
    TfxGroom::parse(&valid_tfx(3, 4, true), Path::new("seed.tfx")).unwrap();
    CemHair::parse(&valid_hair(4, true), Path::new("seed.hair")).unwrap();
    let path = temp_file("seed", 0, VALID_OBJ.as_bytes());
    let m = load_obj(&path).unwrap();
    assert_eq!(m.triangle_count(), 4);
}
