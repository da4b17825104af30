//! Cem Yuksel's `.hair` strand format (cemyuksel.com/research/hairmodels): read (hostile-input
//! safe) and write, bit-exact both ways.
//!
//! Layout (little-endian). Header, [`HAIR_HEADER_BYTES`] = 128 bytes: `"HAIR"` @0, `u32` strand
//! count @4, `u32` total point count @8, `u32` flags @12 (bit 0 segments array, bit 1 points
//! array, bit 2 thickness array, bit 3 transparency array, bit 4 colour array), `u32` default
//! segments per strand @16, `f32` default thickness @20, `f32` default transparency @24, `3 x f32`
//! default colour @28, 88 bytes of free-form information @40. Then the present arrays, in this
//! order: segments (`u16` per strand), points (`3 x f32` per point), thickness (`f32` per point),
//! transparency (`f32` per point), colours (`3 x f32` per point). Strand `s` has `segments[s]`
//! (or the default) segments and one more point; points are strand after strand.
//!
//! Checked: header length and magic, at least one strand, the points bit set (a file without
//! points has no geometry), no reserved flag bits, the point count equal to the sum of the
//! strands' segments + 1 (in `u64`), every array inside the file before it is allocated, no
//! trailing bytes (so write(read(file)) is the file), every float finite.

use std::path::Path;

use glam::Vec3;

use super::{f32s, push_f32s, read_file_limited, ByteReader, MAX_GROOM_FILE_BYTES};
use crate::GeomError;

/// Size of the `.hair` header, bytes.
pub const HAIR_HEADER_BYTES: u64 = 128;
/// Length of the header's information field, bytes.
pub const HAIR_INFO_BYTES: usize = 88;
/// Flag bit: the file has a segments array.
pub const HAIR_HAS_SEGMENTS: u32 = 1 << 0;
/// Flag bit: the file has a points array (required).
pub const HAIR_HAS_POINTS: u32 = 1 << 1;
/// Flag bit: the file has a thickness array.
pub const HAIR_HAS_THICKNESS: u32 = 1 << 2;
/// Flag bit: the file has a transparency array.
pub const HAIR_HAS_TRANSPARENCY: u32 = 1 << 3;
/// Flag bit: the file has a colour array.
pub const HAIR_HAS_COLOURS: u32 = 1 << 4;

/// The contents of a `.hair` file. Optional arrays are `None` when the file relies on the
/// header's default instead.
#[derive(Clone, Debug, PartialEq)]
pub struct CemHair {
    /// Number of strands (the header's; equals `segments.len()` when present).
    pub strand_count: usize,
    /// Segments per strand; `None` = every strand has [`Self::default_segments`].
    pub segments: Option<Vec<u16>>,
    /// All points, strand after strand (file units; nalu-rs writes metres).
    pub points: Vec<Vec3>,
    /// Thickness per point; `None` = [`Self::default_thickness`].
    pub thickness: Option<Vec<f32>>,
    /// Transparency per point; `None` = [`Self::default_transparency`].
    pub transparency: Option<Vec<f32>>,
    /// RGB colour per point; `None` = [`Self::default_colour`].
    pub colours: Option<Vec<Vec3>>,
    /// Segments of every strand without a segments array.
    pub default_segments: u32,
    /// Thickness without a thickness array.
    pub default_thickness: f32,
    /// Transparency without a transparency array.
    pub default_transparency: f32,
    /// Colour without a colour array.
    pub default_colour: Vec3,
    /// The header's information bytes (zero-padded text by convention).
    pub info: [u8; HAIR_INFO_BYTES],
}

fn vec3s(bytes: &[u8]) -> Vec<Vec3> {
    let f: Vec<f32> = f32s(bytes).collect();
    f.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect()
}

impl CemHair {
    /// Uniform strands of `vertices_per_strand` points each (no segments array), with the given
    /// default thickness and colour, and `info` (truncated to 88 bytes) in the header.
    pub fn from_uniform_strands(
        points: Vec<Vec3>,
        vertices_per_strand: usize,
        thickness: f32,
        colour: Vec3,
        info: &str,
    ) -> Result<Self, GeomError> {
        let bad = |what: String| GeomError::InvalidInput {
            what: format!(".hair from strands: {what}"),
        };
        if !(2..=usize::from(u16::MAX) + 1).contains(&vertices_per_strand)
            || points.is_empty()
            || !points.len().is_multiple_of(vertices_per_strand)
        {
            return Err(bad(format!(
                "{} points at {vertices_per_strand} per strand (need 2..=65536 per strand and a \
                 non-zero multiple)",
                points.len()
            )));
        }
        let strand_count = points.len() / vertices_per_strand;
        if u32::try_from(points.len()).is_err() {
            return Err(bad(format!("{} points do not fit in u32", points.len())));
        }
        let mut info_bytes = [0u8; HAIR_INFO_BYTES];
        let n = info.len().min(HAIR_INFO_BYTES);
        info_bytes[..n].copy_from_slice(&info.as_bytes()[..n]);
        Ok(Self {
            strand_count,
            segments: None,
            points,
            thickness: None,
            transparency: None,
            colours: None,
            default_segments: vertices_per_strand as u32 - 1,
            default_thickness: thickness,
            default_transparency: 0.0,
            default_colour: colour,
            info: info_bytes,
        })
    }

    /// Segments of strand `s`.
    pub fn segment_count(&self, s: usize) -> usize {
        self.segments
            .as_ref()
            .map_or(self.default_segments as usize, |v| usize::from(v[s]))
    }

    /// The points of each strand, in order.
    pub fn strands(&self) -> Vec<&[Vec3]> {
        let mut out = Vec::with_capacity(self.strand_count);
        let mut at = 0;
        for s in 0..self.strand_count {
            let n = self.segment_count(s) + 1;
            out.push(&self.points[at..at + n]);
            at += n;
        }
        out
    }

    /// Points per strand when every strand has the same count.
    pub fn uniform_vertices_per_strand(&self) -> Option<usize> {
        let first = self.segment_count(0);
        (0..self.strand_count)
            .all(|s| self.segment_count(s) == first)
            .then_some(first + 1)
    }

    /// The header's flags for the arrays present.
    pub fn flags(&self) -> u32 {
        let mut f = HAIR_HAS_POINTS;
        for (has, bit) in [
            (self.segments.is_some(), HAIR_HAS_SEGMENTS),
            (self.thickness.is_some(), HAIR_HAS_THICKNESS),
            (self.transparency.is_some(), HAIR_HAS_TRANSPARENCY),
            (self.colours.is_some(), HAIR_HAS_COLOURS),
        ] {
            if has {
                f |= bit;
            }
        }
        f
    }

    /// Reads and checks a `.hair` file (see the module docs).
    pub fn load(path: &Path) -> Result<Self, GeomError> {
        let bytes = read_file_limited(path, MAX_GROOM_FILE_BYTES)?;
        Self::parse(&bytes, path)
    }

    /// Parses `.hair` bytes; `path` only names the file in errors.
    pub fn parse(bytes: &[u8], path: &Path) -> Result<Self, GeomError> {
        let r = ByteReader::new(bytes, path);
        if r.len() < HAIR_HEADER_BYTES {
            return Err(r.error(format!(
                "truncated header: {} bytes, a .hair header is {HAIR_HEADER_BYTES}",
                r.len()
            )));
        }
        if &bytes[0..4] != b"HAIR" {
            return Err(r.error(format!(
                "not a .hair file: starts with {:?}, not \"HAIR\"",
                String::from_utf8_lossy(&bytes[0..4])
            )));
        }
        let strands = r.u32_at(4, "strand count")?;
        let point_count = r.u32_at(8, "point count")?;
        let flags = r.u32_at(12, "flags")?;
        let default_segments = r.u32_at(16, "default segments")?;
        let default_thickness = r.f32_at(20, "default thickness")?;
        let default_transparency = r.f32_at(24, "default transparency")?;
        let default_colour = Vec3::new(
            r.f32_at(28, "default colour")?,
            r.f32_at(32, "default colour")?,
            r.f32_at(36, "default colour")?,
        );
        let mut info = [0u8; HAIR_INFO_BYTES];
        info.copy_from_slice(&bytes[40..128]);
        if strands == 0 {
            return Err(r.error("strand count is 0: no strands".into()));
        }
        if flags & !0x1f != 0 {
            return Err(r.error(format!("flags {flags:#x}: unknown bits above bit 4")));
        }
        if flags & HAIR_HAS_POINTS == 0 {
            return Err(r.error(format!("flags {flags:#x}: no points array")));
        }
        if !default_thickness.is_finite() || !default_transparency.is_finite() || !default_colour.is_finite()
        {
            return Err(r.error(format!(
                "header defaults not finite: thickness {default_thickness}, transparency \
                 {default_transparency}, colour {default_colour}"
            )));
        }
        let mut at = HAIR_HEADER_BYTES;
        let segments = if flags & HAIR_HAS_SEGMENTS != 0 {
            let raw = r.array(at, u64::from(strands), 2, "segments array")?;
            at += raw.len() as u64;
            Some(
                raw.chunks_exact(2)
                    .map(|c| u16::from_le_bytes([c[0], c[1]]))
                    .collect::<Vec<u16>>(),
            )
        } else {
            None
        };
        let implied: u64 = match &segments {
            Some(s) => s.iter().map(|&n| u64::from(n) + 1).sum(),
            None => u64::from(strands) * (u64::from(default_segments) + 1),
        };
        if implied != u64::from(point_count) {
            return Err(r.error(format!(
                "point count {point_count} does not match the strands' segments ({strands} strands \
                 need {implied} points)"
            )));
        }
        let n = u64::from(point_count);
        // Every array must fit before the first is allocated.
        let per_point: u64 = 12
            + if flags & HAIR_HAS_THICKNESS != 0 { 4 } else { 0 }
            + if flags & HAIR_HAS_TRANSPARENCY != 0 { 4 } else { 0 }
            + if flags & HAIR_HAS_COLOURS != 0 { 12 } else { 0 };
        r.array(at, n, per_point, "point arrays")?;
        let expected_end = at + n * per_point;
        if r.len() != expected_end {
            return Err(r.error(format!(
                "{} trailing bytes after the arrays (the arrays end at byte {expected_end})",
                r.len() - expected_end
            )));
        }
        let check = |what: &str, values: &[f32], per: usize| -> Result<(), GeomError> {
            match values.iter().position(|v| !v.is_finite()) {
                Some(i) => Err(r.error(format!(
                    "{what} of point {}: {} is not finite",
                    i / per,
                    values[i]
                ))),
                None => Ok(()),
            }
        };
        let raw = r.array(at, n, 12, "points array")?;
        at += raw.len() as u64;
        check("position", &f32s(raw).collect::<Vec<f32>>(), 3)?;
        let points = vec3s(raw);
        let mut scalar = |bit: u32, what: &str| -> Result<Option<Vec<f32>>, GeomError> {
            if flags & bit == 0 {
                return Ok(None);
            }
            let raw = r.array(at, n, 4, what)?;
            at += raw.len() as u64;
            let v: Vec<f32> = f32s(raw).collect();
            check(what, &v, 1)?;
            Ok(Some(v))
        };
        let thickness = scalar(HAIR_HAS_THICKNESS, "thickness")?;
        let transparency = scalar(HAIR_HAS_TRANSPARENCY, "transparency")?;
        let colours = if flags & HAIR_HAS_COLOURS != 0 {
            let raw = r.array(at, n, 12, "colour array")?;
            check("colour", &f32s(raw).collect::<Vec<f32>>(), 3)?;
            Some(vec3s(raw))
        } else {
            None
        };
        Ok(Self {
            strand_count: strands as usize,
            segments,
            points,
            thickness,
            transparency,
            colours,
            default_segments,
            default_thickness,
            default_transparency,
            default_colour,
            info,
        })
    }

    /// Checks the lengths that [`Self::to_bytes`] relies on.
    pub fn validate(&self) -> Result<(), GeomError> {
        let bad = |what: String| GeomError::InvalidInput {
            what: format!(".hair: {what}"),
        };
        if self.strand_count == 0 || u32::try_from(self.strand_count).is_err() {
            return Err(bad(format!("{} strands (need 1..2^32)", self.strand_count)));
        }
        if let Some(s) = &self.segments {
            if s.len() != self.strand_count {
                return Err(bad(format!(
                    "{} segment counts for {} strands",
                    s.len(),
                    self.strand_count
                )));
            }
        }
        let implied: u64 = (0..self.strand_count)
            .map(|s| self.segment_count(s) as u64 + 1)
            .sum();
        if implied != self.points.len() as u64 || u32::try_from(self.points.len()).is_err() {
            return Err(bad(format!(
                "{} points, the strands' segments need {implied} (and at most 2^32 - 1)",
                self.points.len()
            )));
        }
        let n = self.points.len();
        for (what, len) in [
            ("thickness", self.thickness.as_ref().map(Vec::len)),
            ("transparency", self.transparency.as_ref().map(Vec::len)),
            ("colours", self.colours.as_ref().map(Vec::len)),
        ] {
            if len.is_some_and(|l| l != n) {
                return Err(bad(format!("{} {what} for {n} points", len.unwrap_or(0))));
            }
        }
        Ok(())
    }

    /// The file's bytes (header, then the present arrays in the format's order).
    pub fn to_bytes(&self) -> Result<Vec<u8>, GeomError> {
        self.validate()?;
        let n = self.points.len();
        let mut out = Vec::with_capacity(HAIR_HEADER_BYTES as usize + self.strand_count * 2 + n * 32);
        out.extend_from_slice(b"HAIR");
        for v in [
            self.strand_count as u32,
            n as u32,
            self.flags(),
            self.default_segments,
        ] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        let c = self.default_colour;
        push_f32s(
            &mut out,
            [self.default_thickness, self.default_transparency, c.x, c.y, c.z],
        );
        out.extend_from_slice(&self.info);
        if let Some(s) = &self.segments {
            for v in s {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        push_f32s(&mut out, self.points.iter().flat_map(|p| p.to_array()));
        for a in [&self.thickness, &self.transparency].into_iter().flatten() {
            push_f32s(&mut out, a.iter().copied());
        }
        if let Some(cs) = &self.colours {
            push_f32s(&mut out, cs.iter().flat_map(|p| p.to_array()));
        }
        Ok(out)
    }

    /// Writes [`Self::to_bytes`] to `path`.
    pub fn write(&self, path: &Path) -> Result<(), GeomError> {
        let bytes = self.to_bytes()?;
        std::fs::write(path, bytes).map_err(|source| GeomError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// The strands resampled to one point count, for use as guides: unchanged when every strand
    /// already has the same count; otherwise each strand with at least one segment of non-zero
    /// length is resampled uniformly in arc length to the largest point count in the file
    /// (capped at `max_vertices`), and the other strands are dropped. Returns guide-major
    /// positions and the vertices per strand.
    pub fn uniform_strands(&self, max_vertices: usize) -> Result<(Vec<Vec3>, usize), GeomError> {
        self.validate()?;
        if let Some(n) = self.uniform_vertices_per_strand() {
            if n >= 2 && n <= max_vertices {
                return Ok((self.points.clone(), n));
            }
        }
        let strands = self.strands();
        let target = strands
            .iter()
            .map(|s| s.len())
            .max()
            .unwrap_or(0)
            .min(max_vertices);
        if target < 2 {
            return Err(GeomError::InvalidInput {
                what: format!(
                    ".hair to guides: strands have at most {target} points (need 2, and \
                     max_vertices {max_vertices} >= 2)"
                ),
            });
        }
        let mut out = Vec::with_capacity(strands.len() * target);
        for s in strands {
            if let Some(resampled) = resample_arc_length(s, target) {
                out.extend(resampled);
            }
        }
        if out.is_empty() {
            return Err(GeomError::InvalidInput {
                what: ".hair to guides: every strand has zero length".into(),
            });
        }
        Ok((out, target))
    }
}

/// `count` points uniformly spaced in arc length along the polyline `p` (first and last kept);
/// `None` when `p` has under 2 points or zero length.
fn resample_arc_length(p: &[Vec3], count: usize) -> Option<Vec<Vec3>> {
    if p.len() < 2 {
        return None;
    }
    let mut cumulative = Vec::with_capacity(p.len());
    let mut total = 0.0f64;
    cumulative.push(0.0);
    for w in p.windows(2) {
        total += f64::from(w[0].distance(w[1]));
        cumulative.push(total);
    }
    if !(total > 0.0 && total.is_finite()) {
        return None;
    }
    let mut out = Vec::with_capacity(count);
    let mut seg = 0;
    for k in 0..count {
        let target = total * k as f64 / (count - 1) as f64;
        while seg + 2 < p.len() && cumulative[seg + 1] < target {
            seg += 1;
        }
        let len = cumulative[seg + 1] - cumulative[seg];
        let t = if len > 0.0 {
            ((target - cumulative[seg]) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(p[seg].lerp(p[seg + 1], t as f32));
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-strand file with every array, written field by field from the format description
    /// (independent of [`CemHair::to_bytes`]).
    fn hand_made() -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(b"HAIR");
        for v in [2u32, 5, 0x1f, 7] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        for v in [0.1f32, 0.2, 1.0, 0.5, 0.25] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let mut info = [0u8; 88];
        info[..5].copy_from_slice(b"hello");
        b.extend_from_slice(&info);
        // Strand 0: 1 segment (2 points), strand 1: 2 segments (3 points).
        for v in [1u16, 2] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        for p in 0..5 {
            for x in [p as f32, -(p as f32), 0.5] {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        for p in 0..5 {
            b.extend_from_slice(&(0.01 * p as f32).to_le_bytes());
        }
        for p in 0..5 {
            b.extend_from_slice(&(0.1 * p as f32).to_le_bytes());
        }
        for p in 0..5 {
            for x in [1.0f32, 0.5, p as f32 / 4.0] {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b
    }

    fn err(bytes: &[u8]) -> String {
        let e = CemHair::parse(bytes, Path::new("bad.hair")).unwrap_err();
        println!("{e}");
        assert!(matches!(e, GeomError::BadFile { .. }));
        let s = e.to_string();
        assert!(s.starts_with("bad.hair: "), "{s}");
        s
    }

    #[test]
    fn reads_and_rewrites_a_hand_made_file() {
        let bytes = hand_made();
        let h = CemHair::parse(&bytes, Path::new("t.hair")).unwrap();
        assert_eq!(h.strand_count, 2);
        assert_eq!(h.segments.as_deref(), Some(&[1u16, 2][..]));
        assert_eq!(h.points[4], Vec3::new(4.0, -4.0, 0.5));
        assert_eq!(h.thickness.as_ref().unwrap()[3], 0.03);
        assert_eq!(h.transparency.as_ref().unwrap()[2], 0.2);
        assert_eq!(h.colours.as_ref().unwrap()[4], Vec3::new(1.0, 0.5, 1.0));
        assert_eq!(
            (h.default_segments, h.default_thickness, h.default_colour),
            (7, 0.1, Vec3::new(1.0, 0.5, 0.25))
        );
        assert_eq!(&h.info[..6], b"hello\0");
        assert_eq!(h.strands()[1].len(), 3);
        assert_eq!(h.uniform_vertices_per_strand(), None);
        assert_eq!(h.to_bytes().unwrap(), bytes);
    }

    #[test]
    fn uniform_files_omit_the_segments_array() {
        let pts: Vec<Vec3> = (0..6).map(|i| Vec3::splat(i as f32)).collect();
        let h = CemHair::from_uniform_strands(pts.clone(), 3, 1e-4, Vec3::ONE, "nalu").unwrap();
        let bytes = h.to_bytes().unwrap();
        // 128-byte header + 6 points x 12 bytes, flags = points only, default segments 2.
        assert_eq!(bytes.len(), 128 + 72);
        assert_eq!(&bytes[12..20], &[2, 0, 0, 0, 2, 0, 0, 0]);
        let back = CemHair::parse(&bytes, Path::new("u.hair")).unwrap();
        assert_eq!(back, h);
        assert_eq!(back.uniform_strands(64).unwrap(), (pts, 3));
    }

    #[test]
    fn resampling_is_uniform_in_arc_length() {
        // An L: 3 m along x, then 1 m along y (4 m); 5 points are 1 m apart along it.
        let p = [Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0), Vec3::new(3.0, 1.0, 0.0)];
        let r = resample_arc_length(&p, 5).unwrap();
        let want = [
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(3.0, 1.0, 0.0),
        ];
        let worst = r
            .iter()
            .zip(&want)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0, f32::max);
        println!("max resampling error {worst:.2e} m");
        assert!(worst < 1e-6);
        assert!(resample_arc_length(&[Vec3::ONE, Vec3::ONE], 4).is_none());
        // The mixed file becomes 2 strands of 3 points.
        let h = CemHair::parse(&hand_made(), Path::new("t.hair")).unwrap();
        let (pts, n) = h.uniform_strands(64).unwrap();
        assert_eq!((pts.len(), n), (6, 3));
        assert!(pts[1].distance(Vec3::new(0.5, -0.5, 0.5)) < 1e-6);
    }

    #[test]
    fn bad_files_are_clean_errors() {
        let good = hand_made();
        assert!(err(&good[..127]).contains("truncated header"));
        assert!(err(&good[..good.len() - 4]).contains("point arrays"));
        let mut long = good.clone();
        long.push(0);
        assert!(err(&long).contains("1 trailing bytes"));
        let set = |at: usize, v: u32| {
            let mut b = good.clone();
            b[at..at + 4].copy_from_slice(&v.to_le_bytes());
            b
        };
        assert!(err(&set(0, 0)).contains("not a .hair file"));
        assert!(err(&set(4, 0)).contains("no strands"));
        assert!(err(&set(8, 6)).contains("point count 6"));
        assert!(err(&set(12, 0x3f)).contains("unknown bits"));
        assert!(err(&set(12, 0x1d)).contains("no points array"));
        assert!(err(&set(20, f32::INFINITY.to_bits())).contains("not finite"));
        // 2^32 - 1 strands: the segments array cannot fit in the file.
        assert!(err(&set(4, u32::MAX)).contains("segments array"));
        // Without a segments array: u32::MAX strands x (u32::MAX + 1) points overflows u32 but
        // not u64, and cannot match the u32 point count.
        let mut b = set(12, 0x1e);
        b[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
        b[16..20].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(err(&b).contains("does not match"));
        // Point 3's z becomes NaN; point 2's colour blue becomes infinite.
        let at = 128 + 4 + 3 * 12 + 8;
        assert!(err(&set(at, f32::NAN.to_bits())).contains("position of point 3"));
        let at = 128 + 4 + 5 * 12 + 5 * 4 + 5 * 4 + 2 * 12 + 8;
        assert!(err(&set(at, f32::INFINITY.to_bits())).contains("colour of point 2"));
    }
}
