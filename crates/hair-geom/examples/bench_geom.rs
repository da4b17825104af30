//! Prints the timings of [`hair_geom::scene::bench_default_geometry`].

fn main() -> Result<(), hair_geom::GeomError> {
    for (name, ms) in hair_geom::scene::bench_default_geometry()? {
        println!("{name}: {ms:.1} ms");
    }
    Ok(())
}
