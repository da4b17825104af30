//! The embedding example (examples/embed.rs) with validation and synchronization validation on
//! the application's own instance: the application's device, queue, command buffer and targets,
//! every pass of the first frame recorded into them, the settled frames after it skipping what
//! did not change, hair on the application's colour target, and no validation message.

#[path = "../examples/embed.rs"]
#[allow(dead_code)]
mod embed;

#[test]
fn the_engine_records_its_frame_into_the_callers_command_buffer_and_targets() {
    let app = embed::AppDevice::new(true).unwrap();
    let (width, height) = (96, 72);
    let report = embed::run(app.ctx(), width, height, 3).unwrap();
    for (i, ran) in report.ran.iter().enumerate() {
        println!("frame {i}: {}", ran.join(", "));
    }
    // The first frame builds everything it draws with.
    for pass in [
        "tessellate",
        "interpolate",
        "marschner luts",
        "opacity maps",
        "main",
    ] {
        assert!(
            report.ran[0].iter().any(|p| p == pass),
            "frame 0 lacks {pass}: {:?}",
            report.ran[0]
        );
    }
    // The main pass draws into the caller's targets every frame (they may hold anything); the
    // tables, built once, are not rebuilt.
    for ran in &report.ran {
        assert!(ran.iter().any(|p| p == "main"), "{ran:?}");
    }
    assert!(
        !report.ran[2].iter().any(|p| p == "marschner luts"),
        "{:?}",
        report.ran[2]
    );
    // Hair and head cover part of the image; the rest is the background clear.
    let px: Vec<[u8; 4]> = report
        .pixels
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect();
    assert_eq!(px.len(), (width * height) as usize);
    let background = px[0];
    let covered = px
        .iter()
        .filter(|p| p.iter().zip(background).any(|(a, b)| a.abs_diff(b) > 6))
        .count();
    let fraction = covered as f64 / px.len() as f64;
    println!("{:.1} % of the caller's target covered", 100.0 * fraction);
    assert!((0.05..0.9).contains(&fraction), "{fraction}");
    drop(app);
    assert_eq!(
        embed::validation_messages(),
        0,
        "validation messages on the application's instance"
    );
}
