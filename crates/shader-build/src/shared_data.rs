//! The shared data beside the repository (`../shared`: the Sintel groom, SPEC.md), as `cfg`s for
//! the crates whose tests read it: where it is absent those tests are `#[ignore]`d with the
//! reason (which the test runner lists); where it is present they run, and fail if it cannot
//! be read.

use std::path::Path;

/// Emits `cfg(nalu_shared_sintel)` when `../shared/data/sintel` holds the bust OBJ and the
/// TressFX guides, and `cfg(nalu_shared_spec)` when `../shared/SPEC.md` exists, both relative to
/// the workspace root two folders above `manifest_dir`; re-runs when they appear or go.
pub fn emit_shared_data_cfgs(manifest_dir: &Path) {
    let shared = manifest_dir.join("../../../shared");
    let sintel = shared.join("data/sintel");
    let spec = shared.join("SPEC.md");
    let present = [
        (
            "nalu_shared_sintel",
            sintel.join("sintel.obj").is_file() && sintel.join("sintel_hair.tfx").is_file(),
        ),
        ("nalu_shared_spec", spec.is_file()),
    ];
    for (cfg, there) in present {
        println!("cargo::rustc-check-cfg=cfg({cfg})");
        if there {
            println!("cargo::rustc-cfg={cfg}");
        }
    }
    println!("cargo::rerun-if-changed={}", sintel.display());
    println!("cargo::rerun-if-changed={}", spec.display());
}
