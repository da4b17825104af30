//! `nalu bench shadows`: opacity shadow maps against the exact transmittance (SPEC section 3).
//! GPU-built maps with their build time next to the CPU model with the device's line rule
//! ([`bench_gpu_osm`]), and the CPU model's variants (interpolated OSM, front / back plane,
//! deep opacity maps, unsliced, ideal resolution: [`bench_osm_error`]).

use anyhow::Context as _;
use glam::Vec3;
use hair_render::shadow::bench::{bench_osm_error, OsmErrorRow, OsmErrorScene, BENCH_Z_BIAS_M, DEEP_SPAN01};
use hair_render::shadow::gpu::{bench_gpu_osm, bench_gpu_osm_scene, GpuBenchConfig, GpuOsmRow};
use hair_render::shadow::{ErrorStats, Light, OsmMethod};

use super::output::{Cell, Plot, Scale, ScatterPlot, Series, SeriesStyle, SweepReport, Table};
use super::BenchEnv;
use vk_core::profiler::pareto_front;

/// The quick sweep's groom (strands x vertices); the full one is the library's 400 x 32.
const QUICK_GROOM: (usize, usize) = (120, 16);

/// The light of the library's benchmark (directional, from above-front), for the quick groom.
fn bench_light() -> Light {
    Light::Directional {
        toward_light: Vec3::new(0.3, 1.0, 0.5),
    }
}

fn stats_cells(s: &ErrorStats) -> [Cell; 5] {
    [
        Cell::Fixed(s.rms, 4),
        Cell::Fixed(s.bias, 4),
        Cell::Fixed(s.worst_1pct_mean_abs, 4),
        Cell::Fixed(s.p99_abs, 4),
        Cell::Fixed(s.max_abs, 4),
    ]
}

const STATS_COLUMNS: [(&str, &str); 5] = [
    ("RMS", "rms"),
    ("bias", "bias"),
    ("worst 1 % (mean)", "worst_1pct_mean_abs"),
    ("p99", "p99_abs"),
    ("max", "max_abs"),
];

/// GPU and CPU-model rows, and the CPU variant rows, for the quick groom.
fn quick_rows(env: &BenchEnv) -> anyhow::Result<(Vec<GpuOsmRow>, Vec<OsmErrorRow>)> {
    let scene = OsmErrorScene::draped(QUICK_GROOM.0, QUICK_GROOM.1, bench_light())?;
    let config = GpuBenchConfig {
        gpu_slices: vec![4, 16, 32],
        cpu_slices: vec![4, 16, 32],
        map_sizes: vec![256],
        ..GpuBenchConfig::default()
    };
    let gpu = bench_gpu_osm_scene(&env.ctx, &scene, &config)?;
    let slices = [4, 16, 32];
    let mut cpu = scene.ideal_rows(&slices, 0.0)?;
    cpu.extend(scene.rows(&slices, &[256], 0.0)?);
    Ok((gpu, cpu))
}

/// The default scene's render hairs (the f64 geometry chain: 4,095 hairs x 30 vertices on the
/// project's head) under the default scene's light: SPEC section 3's sample points are the
/// render-hair vertices. The strand radius is the scene's (half the strand width). The head is
/// not drawn into these maps (hair-on-hair error, as for the draped groom).
fn default_groom_scene() -> anyhow::Result<OsmErrorScene> {
    let (groom, light, _) = super::shadow_candidates::scene_groom(&hair_engine::scene::Scene::default())?;
    Ok(OsmErrorScene::new(groom, light)?)
}

/// The default groom's rows: ideal resolution (slicing alone) and GPU builds with the CPU model.
fn default_groom_rows(env: &BenchEnv) -> anyhow::Result<(Vec<OsmErrorRow>, Vec<GpuOsmRow>)> {
    let scene = default_groom_scene()?;
    let (slices, config) = if env.quick {
        (
            vec![4, 16],
            GpuBenchConfig {
                gpu_slices: vec![16],
                cpu_slices: vec![16],
                map_sizes: vec![256],
                ..GpuBenchConfig::default()
            },
        )
    } else {
        (
            vec![4, 8, 16, 32, 64],
            GpuBenchConfig {
                gpu_slices: vec![4, 16, 32, 64],
                cpu_slices: vec![],
                map_sizes: vec![512, 1024],
                z_biases_m: vec![0.0, 0.005, BENCH_Z_BIAS_M],
                // The span axis: too short a span lumps the long hair behind the crown into the
                // last layer (measured: 0.25 loses to uniform planes here, 0.5 wins).
                methods: vec![
                    OsmMethod::Uniform,
                    OsmMethod::Deep { span01: 0.25 },
                    OsmMethod::Deep { span01: 0.5 },
                    OsmMethod::Deep { span01: 1.0 },
                ],
            },
        )
    };
    let ideal = scene.ideal_rows(&slices, 0.0)?;
    let gpu = bench_gpu_osm_scene(&env.ctx, &scene, &config)?;
    Ok((ideal, gpu))
}

/// `source planes [span]`, e.g. `gpu deep 0.25`.
fn plane_label(r: &GpuOsmRow) -> String {
    if r.method == "deep" {
        format!("{} deep {}", r.source, r.deep_span01)
    } else {
        format!("{} {}", r.source, r.method)
    }
}

/// Which placement wins where: for every GPU (slices, map, z-bias) built both ways, whether
/// deep planes give the lower RMS, counted per deep span and per z-bias, with the best deep and
/// uniform rows at 16 slices.
fn deep_vs_uniform(label: &str, rows: &[GpuOsmRow]) -> String {
    let gpu = |r: &&GpuOsmRow| r.source == "gpu";
    let mut spans: Vec<f32> = rows
        .iter()
        .filter(gpu)
        .map(|r| r.deep_span01)
        .filter(|&s| s > 0.0)
        .collect();
    spans.sort_by(f32::total_cmp);
    spans.dedup();
    let mut biases: Vec<f32> = rows.iter().filter(gpu).map(|r| r.z_bias_m).collect();
    biases.sort_by(f32::total_cmp);
    biases.dedup();
    let mut parts = Vec::new();
    for &span in &spans {
        let per_bias: Vec<String> = biases
            .iter()
            .map(|&b| {
                let pairs: Vec<bool> = rows
                    .iter()
                    .filter(|d| gpu(d) && d.deep_span01 == span && d.z_bias_m == b)
                    .filter_map(|d| {
                        rows.iter()
                            .find(|u| {
                                gpu(u)
                                    && u.method == "osm"
                                    && u.slices == d.slices
                                    && u.map_size == d.map_size
                                    && u.z_bias_m == b
                            })
                            .map(|u| d.stats.rms < u.stats.rms)
                    })
                    .collect();
                format!(
                    "z-bias {b}: {} of {}",
                    pairs.iter().filter(|&&w| w).count(),
                    pairs.len()
                )
            })
            .collect();
        parts.push(format!("span {span}: {}", per_bias.join(", ")));
    }
    let best = |method: &str| {
        rows.iter()
            .filter(|r| gpu(r) && r.method == method && r.slices == 16)
            .min_by(|a, b| a.stats.rms.total_cmp(&b.stats.rms))
            .map_or_else(
                || "-".to_string(),
                |r| {
                    format!(
                        "{} {}² z-bias {} RMS {:.4} in {} ms",
                        plane_label(r),
                        r.map_size,
                        r.z_bias_m,
                        r.stats.rms,
                        r.build_ms.map_or("-".into(), |ms| format!("{ms:.1}"))
                    )
                },
            )
    };
    format!(
        "{label}: configurations where deep planes beat uniform ones (lower RMS at the same slices, \
         map and z-bias): {}. Best at 16 slices: {}; {}",
        parts.join("; "),
        best("deep"),
        best("osm")
    )
}

/// Runs the sweep.
pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport> {
    let (candidate_tables, candidate_notes) =
        super::shadow_candidates::candidate_tables(env).context("shadow candidates")?;
    let (gpu, cpu, groom) = if env.quick {
        let pb = env.spinner("shadows", "quick groom: GPU maps, CPU model, variants");
        let (g, c) = quick_rows(env).context("quick opacity-map benchmark")?;
        pb.finish_and_clear();
        (g, c, QUICK_GROOM)
    } else {
        let pb = env.bar(2, "shadows");
        pb.set_message("GPU opacity maps and CPU model (bench_gpu_osm)");
        let g = bench_gpu_osm(&env.ctx).context("GPU opacity-map benchmark")?;
        pb.inc(1);
        pb.set_message("CPU variants (bench_osm_error)");
        let c = bench_osm_error().context("CPU opacity-map benchmark")?;
        pb.inc(1);
        pb.finish_and_clear();
        (g, c, (400, 32))
    };

    // Front over the GPU rows: build time against RMS (what a frame pays and what it gets).
    let gpu_points: Vec<(usize, (f64, f64))> = gpu
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.build_ms.map(|ms| (i, (ms, r.stats.rms))))
        .collect();
    let flags = pareto_front(&gpu_points.iter().map(|p| [p.1 .0, p.1 .1]).collect::<Vec<_>>());
    let mut front = vec![false; gpu.len()];
    for (&(i, _), f) in gpu_points.iter().zip(flags) {
        front[i] = f;
    }

    let mut columns = vec![
        ("source", "source"),
        ("planes", "method"),
        ("deep span", "deep_span01"),
        ("slices", "slices"),
        ("map", "map_size"),
        ("z-bias m", "z_bias_m"),
        ("lines", "line_rule"),
        ("build ms", "build_ms"),
    ];
    columns.extend(STATS_COLUMNS);
    columns.push(("front", "pareto"));
    let mut gpu_table = Table::new(
        format!(
            "opacity maps: GPU builds and the CPU model with the device's line rule ({} x {} draped strands)",
            groom.0, groom.1
        ),
        "shadows_gpu",
        &columns,
    );
    for (r, &f) in gpu.iter().zip(&front) {
        let mut row = vec![
            Cell::text(r.source),
            Cell::text(r.method),
            Cell::Fixed(f64::from(r.deep_span01), 2),
            Cell::count(r.slices),
            Cell::count(r.map_size),
            Cell::Fixed(f64::from(r.z_bias_m), 3),
            Cell::text(format!("{:?}", r.line_rule)),
            Cell::opt(r.build_ms, 3),
        ];
        row.extend(stats_cells(&r.stats));
        row.push(Cell::Flag(f));
        gpu_table.push(row);
    }

    let mut columns = vec![
        ("variant", "variant"),
        ("slices", "slices"),
        ("map (0 = ideal)", "map_size"),
        ("z-bias m", "z_bias_m"),
    ];
    columns.extend(STATS_COLUMNS);
    let mut cpu_table = Table::new(
        format!(
            "opacity-map variants on the CPU model vs the exact reference ({} x {} draped strands)",
            groom.0, groom.1
        ),
        "shadows_cpu",
        &columns,
    );
    for r in &cpu {
        let mut row = vec![
            Cell::text(r.variant),
            Cell::count(r.slices),
            Cell::count(r.map_size),
            Cell::Fixed(f64::from(r.z_bias_m), 3),
        ];
        row.extend(stats_cells(&r.stats));
        cpu_table.push(row);
    }

    // The default groom: the SPEC's sample points (render-hair vertices of the real groom).
    let pb = env.spinner(
        "shadows",
        "default groom: exact reference, ideal slicing, GPU maps",
    );
    let (own_ideal, own_gpu) = default_groom_rows(env).context("opacity maps on the default groom")?;
    pb.finish_and_clear();
    let mut columns = vec![
        ("source", "source"),
        ("slices", "slices"),
        ("map (0 = ideal)", "map_size"),
        ("z-bias m", "z_bias_m"),
        ("build ms", "build_ms"),
    ];
    columns.extend(STATS_COLUMNS);
    let mut own_table = Table::new(
        "opacity maps on the default groom (4,095 render hairs x 30 vertices on the project's head, \
         the default light; samples: every render-hair vertex; head not drawn)",
        "shadows_default_groom",
        &columns,
    );
    for r in &own_ideal {
        let mut row = vec![
            Cell::text(format!("ideal {}", r.variant)),
            Cell::count(r.slices),
            Cell::count(r.map_size),
            Cell::Fixed(f64::from(r.z_bias_m), 3),
            Cell::Missing,
        ];
        row.extend(stats_cells(&r.stats));
        own_table.push(row);
    }
    for r in &own_gpu {
        let mut row = vec![
            Cell::text(plane_label(r)),
            Cell::count(r.slices),
            Cell::count(r.map_size),
            Cell::Fixed(f64::from(r.z_bias_m), 3),
            Cell::opt(r.build_ms, 3),
        ];
        row.extend(stats_cells(&r.stats));
        own_table.push(row);
    }
    let own16: Vec<String> = own_ideal
        .iter()
        .filter(|r| r.slices == 16 && r.variant == "osm")
        .map(|r| format!("ideal RMS {:.4}, bias {:+.4}", r.stats.rms, r.stats.bias))
        .chain(
            own_gpu
                .iter()
                .filter(|r| r.slices == 16 && r.source == "gpu" && r.z_bias_m == 0.0)
                .filter(|r| r.method == "osm" || r.deep_span01 == DEEP_SPAN01)
                .map(|r| {
                    format!(
                        "{} {}² z-bias {} m RMS {:.4}, bias {:+.4}",
                        plane_label(r),
                        r.map_size,
                        r.z_bias_m,
                        r.stats.rms,
                        r.stats.bias
                    )
                }),
        )
        .collect();

    let mut biases: Vec<f32> = gpu.iter().map(|r| r.z_bias_m).collect();
    biases.sort_by(f32::total_cmp);
    biases.dedup();
    let time_series = ["osm", "deep"]
        .iter()
        .flat_map(|&m| biases.iter().map(move |&b| (m, b)))
        .map(|(m, b)| {
            let (pts, fr): (Vec<_>, Vec<_>) = gpu
                .iter()
                .zip(&front)
                .filter(|(r, _)| r.z_bias_m == b && r.method == m)
                .filter_map(|(r, &f)| r.build_ms.map(|ms| ((ms, r.stats.rms), f)))
                .unzip();
            Series::new(format!("GPU {m}, z-bias {b} m"), pts, SeriesStyle::Points).with_front(fr)
        })
        .collect();
    let time_plot = Plot::Scatter(ScatterPlot {
        title: "opacity maps on the GPU: build time vs RMS of tau (slices x map size)".into(),
        file_stem: "shadows_time_vs_error".into(),
        x_label: "build ms (median of 3)".into(),
        y_label: "RMS tau error".into(),
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        series: time_series,
        join_front: true,
    });

    let largest_map = cpu.iter().map(|r| r.map_size).max().unwrap_or(0);
    let cpu_series = |variant: &str, map: usize| {
        let pts = cpu
            .iter()
            .filter(|r| r.variant == variant && r.map_size == map && r.z_bias_m == 0.0)
            .map(|r| (r.slices as f64, r.stats.rms))
            .collect();
        let at = if map == 0 {
            "ideal".to_string()
        } else {
            format!("{map}²")
        };
        Series::new(format!("{variant}, {at}"), pts, SeriesStyle::Line)
    };
    let mut slice_series = vec![
        cpu_series("osm", 0),
        cpu_series("front", 0),
        cpu_series("osm", largest_map),
        cpu_series("deep", largest_map),
    ];
    let mut maps: Vec<usize> = gpu.iter().map(|r| r.map_size).collect();
    maps.sort_unstable();
    maps.dedup();
    for m in maps {
        for method in ["osm", "deep"] {
            let pts = gpu
                .iter()
                .filter(|r| r.source == "gpu" && r.method == method && r.map_size == m && r.z_bias_m == 0.0)
                .map(|r| (r.slices as f64, r.stats.rms))
                .collect();
            slice_series.push(Series::new(format!("GPU {method}, {m}²"), pts, SeriesStyle::Line));
        }
    }
    let slice_plot = Plot::Scatter(ScatterPlot {
        title: "RMS of tau vs slices (z-bias 0)".into(),
        file_stem: "shadows_error_vs_slices".into(),
        x_label: "slicing planes".into(),
        y_label: "RMS tau error".into(),
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        series: slice_series,
        join_front: false,
    });

    let front_names: Vec<String> = gpu
        .iter()
        .zip(&front)
        .filter(|(_, &f)| f)
        .map(|(r, _)| {
            format!(
                "{} {} slices {}² z-bias {}",
                r.method, r.slices, r.map_size, r.z_bias_m
            )
        })
        .collect();
    let spec16: Vec<String> = cpu
        .iter()
        .filter(|r| r.map_size == 0 && r.slices == 16 && r.variant == "osm")
        .map(|r| format!("RMS {:.4}, bias {:+.4}", r.stats.rms, r.stats.bias))
        .collect();
    Ok(SweepReport {
        name: "shadows".into(),
        tables: [vec![gpu_table, cpu_table, own_table], candidate_tables].concat(),
        plots: vec![time_plot, slice_plot],
        notes: vec![
            format!(
                "Pareto front of the GPU rows (build ms, RMS): {}",
                front_names.join("; ")
            ),
            format!(
                "ideal resolution, 16 slices, osm: {} (SPEC's prototype: RMS 0.04-0.09, bias -0.004..-0.010)",
                if spec16.is_empty() {
                    "not in this sweep".to_string()
                } else {
                    spec16.join("; ")
                }
            ),
            format!(
                "default groom, 16 slices: {} (SPEC's prototype: RMS 0.04-0.09)",
                own16.join("; ")
            ),
            deep_vs_uniform("draped groom", &gpu),
            deep_vs_uniform("default groom", &own_gpu),
        ]
        .into_iter()
        .chain(candidate_notes)
        .collect(),
    })
}
