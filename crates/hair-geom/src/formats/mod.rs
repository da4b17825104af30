//! Groom files made by other tools: AMD TressFX `.tfx` guides ([`tfx`]) and their `.tfxmesh`
//! head meshes ([`tfxmesh`]), and Cem Yuksel's `.hair` strands ([`cem_hair`], read and write).
//!
//! Both readers treat the file as hostile: the whole file is read once (at most
//! [`MAX_GROOM_FILE_BYTES`], regular files only, so `/dev/zero` or a huge file cannot exhaust
//! memory), every count and offset is checked against the file length in `u64` arithmetic before
//! anything is allocated, and every float must be finite. Errors are [`GeomError::BadFile`]
//! naming the file and the problem; nothing panics.

pub mod cem_hair;
pub mod tfx;
pub mod tfxmesh;

use std::io::Read as _;
use std::path::Path;

use crate::GeomError;

/// Largest groom (or OBJ) file the loaders read, bytes (1 GiB: 30 million hair vertices).
pub const MAX_GROOM_FILE_BYTES: u64 = 1 << 30;

/// Reads a regular file of at most `limit` bytes.
pub fn read_file_limited(path: &Path, limit: u64) -> Result<Vec<u8>, GeomError> {
    let io = |source| GeomError::Io {
        path: path.to_path_buf(),
        source,
    };
    let bad = |what: String| GeomError::BadFile {
        path: path.to_path_buf(),
        what,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(bad("not a regular file".into()));
    }
    if meta.len() > limit {
        return Err(bad(format!(
            "{} bytes: larger than the {limit}-byte limit",
            meta.len()
        )));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    // The length may change between the check and the read: never read past the limit.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(bad(format!("grew past the {limit}-byte limit while being read")));
    }
    Ok(bytes)
}

/// Bounds-checked little-endian reads from a file's bytes; every error names the file.
pub(crate) struct ByteReader<'a> {
    bytes: &'a [u8],
    path: &'a Path,
}

impl<'a> ByteReader<'a> {
    pub(crate) fn new(bytes: &'a [u8], path: &'a Path) -> Self {
        Self { bytes, path }
    }

    /// A [`GeomError::BadFile`] for this file.
    pub(crate) fn error(&self, what: String) -> GeomError {
        GeomError::BadFile {
            path: self.path.to_path_buf(),
            what,
        }
    }

    pub(crate) fn len(&self) -> u64 {
        self.bytes.len() as u64
    }

    /// The `count * elem_bytes` bytes at `offset`, or an error naming `what` when they do not
    /// fit in the file (overflowing products included).
    pub(crate) fn array(
        &self,
        offset: u64,
        count: u64,
        elem_bytes: u64,
        what: &str,
    ) -> Result<&'a [u8], GeomError> {
        let end = count.checked_mul(elem_bytes).and_then(|s| offset.checked_add(s));
        match end {
            Some(end) if end <= self.len() => Ok(&self.bytes[offset as usize..end as usize]),
            _ => Err(self.error(format!(
                "{what}: {count} x {elem_bytes} bytes at offset {offset} do not fit in the {}-byte file \
                 (truncated, or a corrupt count)",
                self.len()
            ))),
        }
    }

    pub(crate) fn u32_at(&self, offset: u64, what: &str) -> Result<u32, GeomError> {
        let b = self.array(offset, 1, 4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    pub(crate) fn f32_at(&self, offset: u64, what: &str) -> Result<f32, GeomError> {
        Ok(f32::from_bits(self.u32_at(offset, what)?))
    }
}

/// Little-endian `f32`s of `bytes` (a multiple of 4 long).
pub(crate) fn f32s(bytes: &[u8]) -> impl Iterator<Item = f32> + '_ {
    bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

/// Appends `values` as little-endian `f32`s.
pub(crate) fn push_f32s(out: &mut Vec<u8>, values: impl IntoIterator<Item = f32>) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}
