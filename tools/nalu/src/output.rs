//! Output paths checked before the work that fills them: a render, an export or a plot that
//! would fail to write is refused in milliseconds, not after the whole run (issue 18).

use anyhow::{bail, Context as _};
use std::path::{Path, PathBuf};

/// Checks that `path` (given as `flag`) can take a file of one of the `extensions` (lower case,
/// no dot): the extension is one of them, the path is not a folder, its folder exists and a
/// file can be created there. Creates nothing that outlives the check.
pub fn check_output_file(flag: &str, path: &Path, extensions: &[&str]) -> anyhow::Result<()> {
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
    if path.is_dir() {
        bail!("{flag} {shown} is a folder; give a file name inside it");
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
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
    Ok(())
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

    #[test]
    fn bad_outputs_are_named_before_any_work() {
        let tmp = std::env::temp_dir().join(format!("nalu-output-test-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).unwrap();
        let file = tmp.join("plain.txt");
        std::fs::write(&file, "x").unwrap();
        let cases = [
            (PathBuf::from("/no/such/dir/x.png"), "does not exist"),
            (tmp.join("x.jpg"), ".jpg"),
            (tmp.join("noext"), "extension"),
            (tmp.clone().join(".").join(""), "extension"),
            (file.join("x.png"), "is not a folder"),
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
        let left: Vec<_> = std::fs::read_dir(&tmp)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left.len(), 2, "{left:?}");
        std::fs::remove_dir_all(&tmp).ok();
    }
}
