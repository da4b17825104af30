//! Regenerates the committed `assets/head.obj` and `assets/scalp.obj`.

fn main() -> Result<(), hair_geom::GeomError> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    for p in hair_geom::head_model::write_default_assets(&dir)? {
        println!("wrote {}", p.display());
    }
    Ok(())
}
