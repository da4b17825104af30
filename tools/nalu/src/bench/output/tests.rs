//! Tests of `output`.

use super::*;

#[test]
fn markdown_and_csv_of_a_table() {
    let mut t = Table::new("T", "t", &[("name", "name"), ("ms", "ms"), ("front", "front")]);
    t.push(vec![
        Cell::text("a, b"),
        Cell::Fixed(1.23456, 2),
        Cell::Flag(true),
    ]);
    t.push(vec![Cell::text("c|d"), Cell::Missing, Cell::Flag(false)]);
    assert_eq!(
        t.to_markdown(),
        "### T\n\n| name | ms | front |\n|---|---|---|\n| a, b | 1.23 | yes |\n| c\\|d | - |  |\n"
    );
    assert_eq!(t.to_csv(), "name,ms,front\n\"a, b\",1.23456,1\nc|d,,0\n");
}

#[test]
fn significant_digits_and_csv_numbers() {
    assert_eq!(significant(29.784, 3), "29.8");
    assert_eq!(significant(0.0123456, 3), "0.0123");
    assert_eq!(significant(8.881784197001252e-14, 3), "8.88e-14");
    assert_eq!(significant(123456.0, 2), "1.2e5");
    assert_eq!(significant(0.0, 3), "0");
    assert_eq!(csv_number(8.881784197001252e-14), "8.881784197001252e-14");
    assert_eq!(csv_number(0.25), "0.25");
    assert_eq!(csv_number(0.0), "0");
    // Round trip at full precision either way.
    for v in [8.881784197001252e-14, 0.1 + 0.2, 1.0 / 3.0, -2.5e20] {
        assert_eq!(csv_number(v).parse::<f64>().unwrap(), v);
    }
}

#[test]
fn log_axis_ignores_non_positive_values() {
    let r = axis_range([0.0, -1.0, 1.0, 100.0].into_iter(), Scale::Log);
    assert!(r.start > 0.0 && r.start < 1.0 && r.end > 100.0, "{r:?}");
    // Linear: starts at zero when the data come within 30 % of the span of it, else pads.
    let r = axis_range([0.5, 4.0].into_iter(), Scale::Linear);
    assert!(r.start == 0.0 && r.end > 4.0, "{r:?}");
    let r = axis_range([2.0, 4.0].into_iter(), Scale::Linear);
    assert!(r.start > 0.0 && r.start < 2.0 && r.end > 4.0, "{r:?}");
}

#[test]
fn tick_labels_have_three_significant_digits() {
    assert_eq!(format_tick(0.1 + 0.2), "0.3");
    assert_eq!(format_tick(10f64.powf(1.2)), "15.8");
    assert_eq!(format_tick(1000.0), "1000");
    assert_eq!(format_tick(0.012345), "0.0123");
    assert_eq!(format_tick(-2.5), "-2.5");
    assert_eq!(format_tick(1.5e-7), "1.50e-7");
}

#[test]
fn plots_render_with_the_compiled_in_font() {
    let scatter = Plot::Scatter(ScatterPlot {
        title: "t".into(),
        file_stem: "t".into(),
        x_label: "ms".into(),
        y_label: "error".into(),
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        series: vec![
            Series::new("a", vec![(1.0, 2.0), (2.0, 1.0)], SeriesStyle::Points).with_front(vec![true, true]),
        ],
        join_front: true,
    });
    let bars = Plot::Bars(BarChart {
        title: "b".into(),
        file_stem: "b".into(),
        value_label: "ms".into(),
        scale: Scale::Linear,
        bars: vec![("one".into(), 1.0, 0), ("two".into(), 2.0, 1)],
    });
    for p in [scatter, bars] {
        let img = p.render((320, 240)).unwrap();
        // Something other than the white background was drawn (axes, text, markers).
        let dark = img.pixels().filter(|px| px.0.iter().all(|&c| c < 128)).count();
        println!("{}: {dark} dark pixels of {}", p.file_stem(), 320 * 240);
        assert!(dark > 200);
    }
}

#[test]
fn stacked_panels_are_the_single_renders_one_below_the_other() {
    let plot = |name: &str, y: f64| {
        Plot::Scatter(ScatterPlot {
            title: name.into(),
            file_stem: name.into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: vec![Series::new(name, vec![(0.0, 0.0), (1.0, y)], SeriesStyle::Curve)],
            join_front: false,
        })
    };
    let (a, b) = (plot("a", 1.0), plot("b", -3.0));
    let size = (200, 150);
    let stacked = render_stacked(&[a.clone(), b.clone()], size).unwrap();
    assert_eq!(stacked.dimensions(), (200, 300));
    let (ra, rb) = (a.render(size).unwrap(), b.render(size).unwrap());
    assert_ne!(
        ra, rb,
        "the two panels must differ for the placement to be checked"
    );
    let top = image::imageops::crop_imm(&stacked, 0, 0, 200, 150).to_image();
    let bottom = image::imageops::crop_imm(&stacked, 0, 150, 200, 150).to_image();
    assert!(top == ra && bottom == rb);
    // The curve is drawn in the first palette colour (line and legend swatch).
    let curve_px = ra.pixels().filter(|px| px.0 == [0, 114, 178]).count();
    println!("curve pixels in a 200x150 panel: {curve_px}");
    assert!(curve_px > 50);
    assert_eq!(render_stacked(&[], size).unwrap().dimensions(), (200, 0));
}
