//! Output paths checked before the work that fills them, and files that appear whole or not at
//! all.
//!
//! - A render, an export or a plot that would fail to write is refused in milliseconds, not
//!   after the whole run (issue 18): extension, folder, writable, name length, dangling links.
//! - Every output is written to a partial file in its own folder and renamed into place (issue
//!   32), so an interrupted run (SIGINT, SIGKILL, a full disk) leaves the old file or none,
//!   never a torn one; a symbolic link is written through (the file it names is replaced).
//! - [`OutputFile::reserve`] takes an exclusive lock on the partial file for the whole run, so
//!   a second run asked to write the same path while the first is at work is refused up front.
//!   A partial file left by a killed run is not locked, and the next run to that path reuses it.

use anyhow::{bail, Context as _};
use std::fs::File;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};

/// Longest file name (one path component) in bytes that Linux file systems take (`NAME_MAX`).
pub const NAME_MAX_BYTES: usize = 255;
/// Longest whole path in bytes the kernel takes (`PATH_MAX`, with its terminating zero).
pub const PATH_MAX_BYTES: usize = 4095;

/// Checks that `path` (given as `flag`) can take a file of one of the `extensions` (lower case,
/// no dot): the extension is one of them, the name fits the file system, the path is not a
/// folder nor a dangling link, its folder exists and a file can be created there. Creates
/// nothing that outlives the check. Returns the path to write (a link's target).
pub fn check_output_file(flag: &str, path: &Path, extensions: &[&str]) -> anyhow::Result<PathBuf> {
    let shown = path.display();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext {
        Some(e) if extensions.contains(&e.as_str()) => {}
        Some(e) => bail!(
            "{flag} {shown}: nalu cannot write .{e} files here; use {}",
            list(extensions)
        ),
        None => bail!(
            "{flag} {shown}: the file name needs an extension: {}",
            list(extensions)
        ),
    }
    check_name_lengths(flag, path)?;
    let target = resolve_link(flag, path)?;
    if target.is_dir() {
        bail!("{flag} {shown} is a folder; give a file name inside it");
    }
    let dir = folder_of(&target);
    if !dir.is_dir() {
        if dir.exists() {
            bail!("{flag} {shown}: {} is not a folder", dir.display());
        }
        bail!("{flag} {shown}: the folder {} does not exist", dir.display());
    }
    // A probe file proves the folder is writable (permissions, read-only mounts) up front.
    let probe = dir.join(format!(".nalu-write-check-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .with_context(|| format!("{flag} {shown}: cannot create files in {}", dir.display()))?;
    std::fs::remove_file(&probe).ok();
    Ok(target)
}

/// An output file reserved for this run: checked, its partial file created and locked.
/// [`OutputFile::write`] fills the partial file and renames it into place; dropped unwritten
/// (an error on the way), it removes the partial file and leaves the old output as it was.
#[derive(Debug)]
pub struct OutputFile {
    flag: String,
    target: PathBuf,
    partial: PathBuf,
    /// Held open for its lock: released when the run ends, however it ends.
    _lock: File,
    written: bool,
}

impl OutputFile {
    /// Checks `path` as [`check_output_file`] does and reserves it, or refuses it when another
    /// run is writing the same file.
    pub fn reserve(flag: &str, path: &Path, extensions: &[&str]) -> anyhow::Result<Self> {
        let target = check_output_file(flag, path, extensions)?;
        let partial = partial_path(&target);
        let lock = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(&partial)
            .with_context(|| format!("{flag} {}: creating {}", path.display(), partial.display()))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => bail!(
                "{flag} {}: another nalu run is writing this file now (it holds {}); wait for it \
                 or give another path",
                path.display(),
                partial.display()
            ),
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(e)
                    .with_context(|| format!("{flag} {}: locking {}", path.display(), partial.display()))
            }
        }
        Ok(Self {
            flag: flag.to_string(),
            target,
            partial,
            _lock: lock,
            written: false,
        })
    }

    /// The file this run writes (a symbolic link's target).
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// `write` fills the partial file (a path with the output's extension, so encoders that go
    /// by it choose the same format); then it is synced and renamed over the output.
    pub fn write(mut self, write: impl FnOnce(&Path) -> anyhow::Result<()>) -> anyhow::Result<()> {
        write(&self.partial).with_context(|| format!("{} {}", self.flag, self.target.display()))?;
        publish(&self.partial, &self.target)
            .with_context(|| format!("{} {}", self.flag, self.target.display()))?;
        self.written = true;
        Ok(())
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if !self.written {
            std::fs::remove_file(&self.partial).ok();
        }
    }
}

/// Writes `path` through a partial file of this process in the same folder, renamed into place:
/// for outputs that need no reservation (bench reports, screenshots with unique names), so a
/// reader never sees a torn file.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> anyhow::Result<()>) -> anyhow::Result<()> {
    let target = resolve_link("the output", path)?;
    let partial = {
        let mut p = partial_path(&target).into_os_string();
        // Unique to this process and call: two of its writers never share a partial file.
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        p.push(format!(".{}-{n}.{}", std::process::id(), extension_of(&target)));
        PathBuf::from(p)
    };
    let result = write(&partial).and_then(|()| publish(&partial, &target));
    if result.is_err() {
        std::fs::remove_file(&partial).ok();
    }
    result.with_context(|| format!("writing {}", target.display()))
}

/// Syncs `partial` to disk and renames it over `target` (atomic within one file system).
fn publish(partial: &Path, target: &Path) -> anyhow::Result<()> {
    File::open(partial)
        .and_then(|f| f.sync_all())
        .with_context(|| format!("syncing {}", partial.display()))?;
    std::fs::rename(partial, target)
        .with_context(|| format!("renaming {} to {}", partial.display(), target.display()))
}

/// The partial file of `target`: hidden, in the same folder (a rename never crosses file
/// systems), short whatever the target's name length, with the target's extension.
fn partial_path(target: &Path) -> PathBuf {
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    target.file_name().hash(&mut hasher);
    let name = format!(".nalu-partial-{:016x}.{}", hasher.finish(), extension_of(target));
    folder_of(target).join(name)
}

fn extension_of(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("out")
        .to_string()
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Refuses a path whose file name, or any folder name in it, is longer than the file system
/// takes, or that is too long as a whole: such a run would fail only when it writes.
fn check_name_lengths(flag: &str, path: &Path) -> anyhow::Result<()> {
    let total = path.as_os_str().len();
    if total > PATH_MAX_BYTES {
        bail!("{flag}: the path is {total} bytes long, over the {PATH_MAX_BYTES} bytes Linux allows");
    }
    for part in path.components() {
        let bytes = part.as_os_str().len();
        if bytes > NAME_MAX_BYTES {
            let name = part.as_os_str().to_string_lossy();
            let start: String = name.chars().take(40).collect();
            bail!(
                "{flag}: the name \"{start}...\" is {bytes} bytes long, over the {NAME_MAX_BYTES} \
                 bytes a file name may have"
            );
        }
    }
    Ok(())
}

/// `path`, or the file a symbolic link at `path` names (followed to the end); a link to
/// nothing is refused, since writing through it would fail or create a file elsewhere.
fn resolve_link(flag: &str, path: &Path) -> anyhow::Result<PathBuf> {
    let is_link = path.symlink_metadata().is_ok_and(|m| m.file_type().is_symlink());
    if !is_link {
        return Ok(path.to_path_buf());
    }
    let pointee = std::fs::read_link(path).map_or_else(|_| "?".into(), |p| p.display().to_string());
    match std::fs::canonicalize(path) {
        Ok(target) => Ok(target),
        Err(_) => bail!(
            "{flag} {}: a symbolic link to {pointee}, which does not exist (a dangling link); \
             remove the link or give another path",
            path.display()
        ),
    }
}

fn list(extensions: &[&str]) -> String {
    extensions
        .iter()
        .map(|e| format!(".{e}"))
        .collect::<Vec<_>>()
        .join(" or ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("nalu-output-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn bad_outputs_are_named_before_any_work() {
        let tmp = temp("bad");
        let file = tmp.join("plain.txt");
        std::fs::write(&file, "x").unwrap();
        std::os::unix::fs::symlink(tmp.join("nowhere/x.png"), tmp.join("dangling.png")).unwrap();
        let long = "n".repeat(300);
        let cases = [
            (PathBuf::from("/no/such/dir/x.png"), "does not exist"),
            (tmp.join("x.jpg"), ".jpg"),
            (tmp.join("noext"), "extension"),
            (tmp.clone().join(".").join(""), "extension"),
            (file.join("x.png"), "is not a folder"),
            (tmp.join(format!("{long}.png")), "304 bytes"),
            (tmp.join(&long).join("x.png"), "bytes a file name may have"),
            (tmp.join("dangling.png"), "dangling"),
        ];
        for (path, want) in cases {
            let err = check_output_file("--out", &path, &["png"]).unwrap_err();
            let text = format!("{err:#}");
            assert!(
                text.contains(want) && text.contains("--out"),
                "{}: {text}",
                path.display()
            );
        }
        let dir_png = tmp.join("d.png");
        std::fs::create_dir_all(&dir_png).unwrap();
        let text = format!(
            "{:#}",
            check_output_file("--out", &dir_png, &["png"]).unwrap_err()
        );
        assert!(text.contains("is a folder"), "{text}");
        // A good path passes and leaves nothing behind.
        check_output_file("--out", &tmp.join("ok.PNG"), &["png"]).unwrap();
        assert_eq!(names(&tmp), ["d.png", "dangling.png", "plain.txt"]);
        std::fs::remove_dir_all(&tmp).ok();
    }

    #[test]
    fn a_reserved_output_appears_whole_and_a_second_writer_is_refused() {
        let tmp = temp("reserve");
        let out = tmp.join("a.png");
        std::fs::write(&out, "old").unwrap();
        let first = OutputFile::reserve("--out", &out, &["png"]).unwrap();
        // While the first run holds it, the same path is refused, naming the flag.
        let err = format!("{:#}", OutputFile::reserve("--out", &out, &["png"]).unwrap_err());
        assert!(err.contains("another nalu run") && err.contains("--out"), "{err}");
        // A failed write leaves the old file and no partial file.
        let failed = first.write(|p| {
            std::fs::write(p, "torn")?;
            bail!("disk full")
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
        assert_eq!(names(&tmp), ["a.png"]);
        // Released, the path can be reserved again; a good write replaces the file whole.
        let second = OutputFile::reserve("--out", &out, &["png"]).unwrap();
        second
            .write(|p| {
                assert_eq!(p.extension().unwrap(), "png", "encoders choose by extension");
                Ok(std::fs::write(p, "new")?)
            })
            .unwrap();
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "new");
        assert_eq!(names(&tmp), ["a.png"]);
        // A partial file left by a killed run is not locked: the next run takes it over.
        std::fs::write(partial_path(&out), "stale").unwrap();
        OutputFile::reserve("--out", &out, &["png"])
            .unwrap()
            .write(|p| Ok(std::fs::write(p, "newer")?))
            .unwrap();
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "newer");
        assert_eq!(names(&tmp), ["a.png"]);
        std::fs::remove_dir_all(&tmp).ok();
    }

    #[test]
    fn a_link_is_written_through_and_atomic_writes_leave_no_partial_file() {
        let tmp = temp("link");
        let real = tmp.join("real.png");
        std::fs::write(&real, "old").unwrap();
        let link = tmp.join("link.png");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let reserved = OutputFile::reserve("--out", &link, &["png"]).unwrap();
        assert_eq!(reserved.path(), real.canonicalize().unwrap());
        reserved.write(|p| Ok(std::fs::write(p, "new")?)).unwrap();
        assert!(
            link.symlink_metadata().unwrap().file_type().is_symlink(),
            "the link stays"
        );
        assert_eq!(std::fs::read_to_string(&link).unwrap(), "new");
        write_atomically(&tmp.join("r.csv"), |p| Ok(std::fs::write(p, "a,b\n")?)).unwrap();
        assert!(write_atomically(&tmp.join("s.csv"), |_| bail!("no")).is_err());
        assert_eq!(names(&tmp), ["link.png", "r.csv", "real.png"]);
        std::fs::remove_dir_all(&tmp).ok();
    }
}
