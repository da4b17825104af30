//! AMD TressFX 4.x `.tfx` guide strands: read (hostile-input safe) and write.
//!
//! Layout (little-endian), TressFX's `TressFXTFXFileHeader`, [`TFX_HEADER_BYTES`] = 160 bytes:
//! `f32 version` @0 (4.x), `u32 numHairStrands` @4, `u32 numVerticesPerStrand` @8, then byte
//! offsets from the start of the file: `offsetVertexPosition` @12 (`float4` per vertex,
//! strand-major, xyz position, w inverse mass: 0 pins the vertex, TressFX's roots), `offsetStrandUV`
//! @16 (`float2` per strand, 0 = absent), `offsetVertexUV` @20, `offsetStrandThickness` @24,
//! `offsetVertexColor` @28, `u32 reserved[32]` @32.
//!
//! Read: positions, inverse masses and strand UVs; the per-vertex UV, thickness and colour arrays
//! are not used by nalu-rs and are ignored (a corrupt offset there does not stop a load).
//! Checked: header length, version in [4, 5), at least one strand, 2 to
//! [`TFX_MAX_VERTICES_PER_STRAND`] vertices per strand (TressFX's own limit; TressFX also wants a
//! power of two, which nothing here needs), arrays outside the header and inside the file (in
//! `u64`, so overflowing counts are caught before any allocation), finite positions, finite
//! non-negative inverse masses, finite UVs. Trailing or unreferenced bytes are allowed (exporters
//! pad to 8-byte alignment).

use std::path::Path;

use glam::{Vec2, Vec3};

use super::{f32s, push_f32s, read_file_limited, ByteReader, MAX_GROOM_FILE_BYTES};
use crate::{GeomError, GuideHairs};

/// Size of the TressFX 4 file header, bytes.
pub const TFX_HEADER_BYTES: u64 = 160;
/// Most vertices per strand accepted (TressFX's `TRESSFX_MAX_VERTICES_PER_STRAND`).
pub const TFX_MAX_VERTICES_PER_STRAND: u32 = 64;

/// The guide strands of a `.tfx` file, in the file's units and frame.
#[derive(Clone, Debug, PartialEq)]
pub struct TfxGroom {
    /// The header's version (4.x).
    pub version: f32,
    /// Vertices per strand, root first.
    pub vertices_per_strand: usize,
    /// Vertex positions, strand-major (file units).
    pub positions: Vec<Vec3>,
    /// TressFX inverse mass per vertex (0 = pinned; 0 at roots, 1 elsewhere in TressFX exports).
    pub inverse_mass: Vec<f32>,
    /// Per-strand texture coordinates, when the file has them.
    pub strand_uv: Option<Vec<Vec2>>,
}

impl TfxGroom {
    /// Number of strands.
    pub fn strand_count(&self) -> usize {
        self.positions.len() / self.vertices_per_strand.max(1)
    }

    /// Reads and checks a `.tfx` file (see the module docs).
    pub fn load(path: &Path) -> Result<Self, GeomError> {
        let bytes = read_file_limited(path, MAX_GROOM_FILE_BYTES)?;
        Self::parse(&bytes, path)
    }

    /// Parses `.tfx` bytes; `path` only names the file in errors.
    pub fn parse(bytes: &[u8], path: &Path) -> Result<Self, GeomError> {
        let r = ByteReader::new(bytes, path);
        if r.len() < TFX_HEADER_BYTES {
            return Err(r.error(format!(
                "truncated header: {} bytes, a TressFX 4 header is {TFX_HEADER_BYTES}",
                r.len()
            )));
        }
        let version = r.f32_at(0, "version")?;
        if !(4.0..5.0).contains(&version) {
            return Err(r.error(format!("version {version}: only TressFX 4.x files are supported")));
        }
        let strands = r.u32_at(4, "numHairStrands")?;
        let vps = r.u32_at(8, "numVerticesPerStrand")?;
        let pos_offset = r.u32_at(12, "offsetVertexPosition")?;
        let uv_offset = r.u32_at(16, "offsetStrandUV")?;
        if strands == 0 {
            return Err(r.error("numHairStrands is 0: no strands".into()));
        }
        if !(2..=TFX_MAX_VERTICES_PER_STRAND).contains(&vps) {
            return Err(r.error(format!(
                "numVerticesPerStrand {vps}: must be 2 to {TFX_MAX_VERTICES_PER_STRAND}"
            )));
        }
        for (name, offset) in [
            ("offsetVertexPosition", pos_offset),
            ("offsetStrandUV", uv_offset),
        ] {
            if offset != 0 && u64::from(offset) < TFX_HEADER_BYTES {
                return Err(r.error(format!(
                    "{name} {offset} points inside the {TFX_HEADER_BYTES}-byte header"
                )));
            }
        }
        if pos_offset == 0 {
            return Err(r.error("offsetVertexPosition is 0: the file has no positions".into()));
        }
        let vertex_count = u64::from(strands) * u64::from(vps);
        let raw = r.array(u64::from(pos_offset), vertex_count, 16, "vertex positions")?;
        let vps = vps as usize;
        let mut positions = Vec::with_capacity(vertex_count as usize);
        let mut inverse_mass = Vec::with_capacity(vertex_count as usize);
        for (i, v) in raw.chunks_exact(16).enumerate() {
            let [x, y, z, w] = {
                let mut it = f32s(v);
                [(); 4].map(|_| it.next().unwrap_or(f32::NAN))
            };
            let p = Vec3::new(x, y, z);
            if !p.is_finite() {
                return Err(r.error(format!(
                    "strand {} vertex {}: position {p} is not finite",
                    i / vps,
                    i % vps
                )));
            }
            if !(w.is_finite() && w >= 0.0) {
                return Err(r.error(format!(
                    "strand {} vertex {}: inverse mass {w} is not a finite number >= 0",
                    i / vps,
                    i % vps
                )));
            }
            positions.push(p);
            inverse_mass.push(w);
        }
        let strand_uv = if uv_offset == 0 {
            None
        } else {
            let raw = r.array(u64::from(uv_offset), u64::from(strands), 8, "strand UVs")?;
            let uv: Vec<Vec2> = raw
                .chunks_exact(8)
                .map(|c| {
                    let mut it = f32s(c);
                    Vec2::new(it.next().unwrap_or(f32::NAN), it.next().unwrap_or(f32::NAN))
                })
                .collect();
            if let Some(s) = uv.iter().position(|v| !v.is_finite()) {
                return Err(r.error(format!("strand {s}: UV {} is not finite", uv[s])));
            }
            Some(uv)
        };
        Ok(Self {
            version,
            vertices_per_strand: vps,
            positions,
            inverse_mass,
            strand_uv,
        })
    }

    /// The file's bytes: header, positions at offset 160, then the strand UVs if any.
    pub fn to_bytes(&self) -> Vec<u8> {
        let vertex_bytes = self.positions.len() * 16;
        let uv_bytes = self.strand_uv.as_ref().map_or(0, |u| u.len() * 8);
        let mut out = Vec::with_capacity(TFX_HEADER_BYTES as usize + vertex_bytes + uv_bytes);
        out.extend_from_slice(&self.version.to_le_bytes());
        for v in [
            self.strand_count() as u32,
            self.vertices_per_strand as u32,
            TFX_HEADER_BYTES as u32,
            if self.strand_uv.is_some() {
                (TFX_HEADER_BYTES as usize + vertex_bytes) as u32
            } else {
                0
            },
        ] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.resize(TFX_HEADER_BYTES as usize, 0);
        for (p, w) in self.positions.iter().zip(&self.inverse_mass) {
            push_f32s(&mut out, [p.x, p.y, p.z, *w]);
        }
        if let Some(uv) = &self.strand_uv {
            push_f32s(&mut out, uv.iter().flat_map(|v| [v.x, v.y]));
        }
        out
    }

    /// Writes [`Self::to_bytes`] to `path`.
    pub fn write(&self, path: &Path) -> Result<(), GeomError> {
        std::fs::write(path, self.to_bytes()).map_err(|source| GeomError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Guides as a TressFX 4.0 groom: roots pinned (inverse mass 0), every other vertex 1.
    pub fn from_guides(guides: &GuideHairs) -> Self {
        Self {
            version: 4.0,
            vertices_per_strand: guides.vertices_per_guide,
            positions: guides.positions.clone(),
            inverse_mass: crate::scene::root_pinned_inverse_masses(guides),
            strand_uv: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-built file: header fields written at their documented offsets, independent of
    /// [`TfxGroom::to_bytes`].
    fn hand_made(strands: u32, vps: u32, uv: bool) -> Vec<u8> {
        let mut b = vec![0u8; 160];
        b[0..4].copy_from_slice(&4.0f32.to_le_bytes());
        b[4..8].copy_from_slice(&strands.to_le_bytes());
        b[8..12].copy_from_slice(&vps.to_le_bytes());
        b[12..16].copy_from_slice(&160u32.to_le_bytes());
        let uv_at = 160 + strands * vps * 16;
        if uv {
            b[16..20].copy_from_slice(&uv_at.to_le_bytes());
        }
        for s in 0..strands {
            for v in 0..vps {
                for x in [s as f32, v as f32, -1.5, if v == 0 { 0.0 } else { 1.0 }] {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
        if uv {
            for s in 0..strands {
                b.extend_from_slice(&(s as f32 * 0.25).to_le_bytes());
                b.extend_from_slice(&0.5f32.to_le_bytes());
            }
        }
        b
    }

    fn err(bytes: &[u8]) -> String {
        let e = TfxGroom::parse(bytes, Path::new("bad.tfx")).unwrap_err();
        println!("{e}");
        assert!(matches!(e, GeomError::BadFile { .. }));
        let s = e.to_string();
        assert!(s.starts_with("bad.tfx: "), "{s}");
        s
    }

    #[test]
    fn reads_a_hand_made_file() {
        let g = TfxGroom::parse(&hand_made(3, 4, true), Path::new("t.tfx")).unwrap();
        assert_eq!((g.strand_count(), g.vertices_per_strand, g.version), (3, 4, 4.0));
        assert_eq!(g.positions[2 * 4 + 3], Vec3::new(2.0, 3.0, -1.5));
        assert_eq!(&g.inverse_mass[..5], &[0.0, 1.0, 1.0, 1.0, 0.0]);
        assert_eq!(g.strand_uv.as_ref().unwrap()[2], Vec2::new(0.5, 0.5));
        // The writer reproduces the hand-made bytes exactly.
        assert_eq!(g.to_bytes(), hand_made(3, 4, true));
        let no_uv = TfxGroom::parse(&hand_made(2, 2, false), Path::new("t.tfx")).unwrap();
        assert!(no_uv.strand_uv.is_none());
        assert_eq!(no_uv.to_bytes(), hand_made(2, 2, false));
    }

    #[test]
    fn bad_headers_and_counts_are_clean_errors() {
        let good = hand_made(3, 4, false);
        assert!(err(&good[..100]).contains("truncated header"));
        assert!(err(&good[..good.len() - 1]).contains("vertex positions"));
        let set = |at: usize, v: u32| {
            let mut b = good.clone();
            b[at..at + 4].copy_from_slice(&v.to_le_bytes());
            b
        };
        assert!(err(&set(0, 3.0f32.to_bits())).contains("version 3"));
        assert!(err(&set(0, f32::NAN.to_bits())).contains("version NaN"));
        assert!(err(&set(4, 0)).contains("no strands"));
        assert!(err(&set(8, 1)).contains("numVerticesPerStrand 1"));
        assert!(err(&set(8, 65)).contains("numVerticesPerStrand 65"));
        // u32::MAX strands x 64 x 16 bytes overflows 32 bits, not u64: caught by the length check.
        let e = err(&set(4, u32::MAX));
        assert!(e.contains("4294967295 x 16") || e.contains("do not fit"), "{e}");
        assert!(err(&set(12, 8)).contains("inside the 160-byte header"));
        assert!(err(&set(12, 0)).contains("no positions"));
        assert!(err(&set(16, u32::MAX)).contains("strand UVs"));
        // Vertex 1 of strand 2's y coordinate becomes NaN.
        let at = 160 + (2 * 4 + 1) * 16 + 4;
        assert!(err(&set(at, f32::NAN.to_bits())).contains("strand 2 vertex 1"));
        let at = 160 + 5 * 16 + 12;
        assert!(err(&set(at, (-1.0f32).to_bits())).contains("inverse mass -1"));
    }
}
