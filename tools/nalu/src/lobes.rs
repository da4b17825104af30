//! `nalu lobes`: the curves of the Marschner et al. 2003 model for the scene's material, in the
//! manner of the paper's figures, drawn from the f64 reference (not the GPU tables), so the
//! plot shows what the renderer's lookup tables approximate.
//!
//! Four panels in one PNG, top to bottom:
//! 1. M_R, M_TT, M_TRT against θ_H: the strength-weighted longitudinal terms exactly as the
//!    reference stores them (`s_p · ½ g(β_p; θ_H − α_p)`, per radian), so each lobe peaks at its
//!    shift α_p and the printed peaks check the shift relations.
//! 2. N_R, N_TT, N_TRT against φ in −180..180° at θ_D = 0 (light and eye both normal to the
//!    fibre): TT and TRT are RGB and are plotted as their Rec. 709 luminance; the CSV has the
//!    channels too.
//! 3. and 4. S(θ_i, θ_r, φ) in the incidence plane (φ = 0: eye on the light's side; φ = 180°:
//!    forward scattering) against θ_r at the fixed `--theta-i-deg`, per lobe and in total, as
//!    luminance (the total dashed). The two azimuths get their own panels because TT at
//!    φ = 180° is tens of times R at φ = 0, which would flatten R on a shared axis.
//!
//! The peaks are the largest sample of each curve (no interpolation), so they are exact to the
//! 0.25° sampling step and show what a reader of the plot would see.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context as _};
use hair_render::marschner::curves::{grid, luminance, peak};
use hair_render::marschner::params::MarschnerParams;
use hair_render::marschner::reference::{azimuthal_lobes, combine, longitudinal_lobes};

use crate::bench::output::{
    render_stacked, significant, Cell, Plot, Scale, ScatterPlot, Series, SeriesStyle, Table,
};
use crate::cli::LobesArgs;
use hair_engine::scene::Scene;

/// Sampling step of every curve, degrees: a divisor of the default shifts (−7.5°, 3.75°,
/// 11.25°), so the longitudinal peaks fall on samples.
pub const STEP_DEG: f64 = 0.25;

/// Pixel size of one panel of the PNG.
const PANEL_SIZE: (u32, u32) = (1000, 600);

/// Lobe names in the reference's order `[R, TT, TRT]`.
const LOBES: [&str; 3] = ["R", "TT", "TRT"];

/// Channel names for the CSV columns.
const CHANNELS: [&str; 3] = ["red", "green", "blue"];

/// One plotted curve: its label, CSV column and samples.
struct Curve {
    label: String,
    csv: String,
    points: Vec<(f64, f64)>,
}

impl Curve {
    fn new(label: impl Into<String>, csv: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            csv: csv.into(),
            points: Vec::new(),
        }
    }
}

/// Everything `nalu lobes` writes and prints.
struct LobePlots {
    plots: Vec<Plot>,
    /// `(file suffix, table)`: written as `<stem><suffix>.csv`.
    tables: Vec<(&'static str, Table)>,
    /// Peak lines for stdout.
    peaks: Vec<String>,
}

fn scatter(title: String, x_label: &str, y_label: &str, series: Vec<Series>) -> Plot {
    Plot::Scatter(ScatterPlot {
        title,
        file_stem: String::new(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series,
        join_front: false,
    })
}

/// The stdout line of a curve's peak, over the samples with x ≥ `from` (N is even in φ, so its
/// peak is reported on the φ ≥ 0 side rather than wherever a tie happens to fall).
fn peak_line(curve: &Curve, axis: &str, from: f64) -> String {
    let side: Vec<(f64, f64)> = curve.points.iter().copied().filter(|p| p.0 >= from).collect();
    match peak(&side) {
        // A lobe that cannot reach this geometry (TT at φ = 0) has no peak to report.
        Some((_, y)) if y <= 0.0 => format!("{} is zero at every sample", curve.label),
        Some((x, y)) => format!(
            "{} peaks at {axis} = {x:.2} deg (value {})",
            curve.label,
            significant(y, 5)
        ),
        None => format!("{} has no finite sample", curve.label),
    }
}

/// M_p(θ_H), θ_H in −90..90°.
fn longitudinal(params: &MarschnerParams, caption: &str) -> (Plot, Table, Vec<String>) {
    let mut curves = LOBES.map(|l| Curve::new(format!("M_{l}"), format!("m_{}", l.to_lowercase())));
    for h_deg in grid(-90.0, 90.0, STEP_DEG) {
        let m = longitudinal_lobes(params, h_deg.to_radians());
        for (c, v) in curves.iter_mut().zip(m) {
            c.points.push((h_deg, v));
        }
    }
    let mut columns = vec![("θ_H (deg)".to_string(), "theta_h_deg".to_string())];
    columns.extend(
        curves
            .iter()
            .map(|c| (format!("{} (1/rad)", c.label), c.csv.clone())),
    );
    let mut table = table("M_p against θ_H", &columns);
    for k in 0..curves[0].points.len() {
        let mut row = vec![Cell::Fixed(curves[0].points[k].0, 2)];
        row.extend(curves.iter().map(|c| Cell::Sig(c.points[k].1, 6)));
        table.push(row);
    }
    let peaks = curves.iter().map(|c| peak_line(c, "theta_h", -90.0)).collect();
    let plot = scatter(
        format!("Longitudinal M_p (strength-weighted) — {caption}"),
        "θ_H (deg)",
        "M_p (1/rad)",
        curves_to_series(&curves, SeriesStyle::Curve),
    );
    (plot, table, peaks)
}

/// N_p(θ_D = 0, φ), φ in −180..180°: both sides, so the symmetry shows and the forward TT peak
/// is not only at the right edge, where the legend sits.
fn azimuthal(params: &MarschnerParams, caption: &str) -> (Plot, Table, Vec<String>) {
    let mut curves = LOBES.map(|l| Curve::new(format!("N_{l}"), format!("n_{}", l.to_lowercase())));
    let mut columns = vec![("φ (deg)".to_string(), "phi_deg".to_string())];
    columns.extend(curves.iter().map(|c| {
        let what = if c.label == "N_R" { "" } else { ", luminance" };
        (format!("{} (1/rad{what})", c.label), c.csv.clone())
    }));
    for lobe in ["tt", "trt"] {
        for ch in CHANNELS {
            columns.push((
                format!("N_{} {ch}", lobe.to_uppercase()),
                format!("n_{lobe}_{ch}"),
            ));
        }
    }
    let mut table = table("N_p against φ at θ_D = 0", &columns);
    for phi_deg in grid(-180.0, 180.0, STEP_DEG) {
        let n = azimuthal_lobes(params, 0.0, phi_deg.to_radians());
        let plotted = [n.r, luminance(n.tt), luminance(n.trt)];
        for (c, v) in curves.iter_mut().zip(plotted) {
            c.points.push((phi_deg, v));
        }
        let mut row = vec![Cell::Fixed(phi_deg, 2)];
        row.extend(
            plotted
                .iter()
                .chain(&n.tt)
                .chain(&n.trt)
                .map(|&v| Cell::Sig(v, 6)),
        );
        table.push(row);
    }
    let peaks = curves.iter().map(|c| peak_line(c, "phi", 0.0)).collect();
    let plot = scatter(
        format!("Azimuthal N_p at θ_D = 0 (TT, TRT: luminance) — {caption}"),
        "φ (deg)",
        "N_p (1/rad)",
        curves_to_series(&curves, SeriesStyle::Curve),
    );
    (plot, table, peaks)
}

/// S(θ_i, θ_r, φ) for θ_r in −90..90° at φ = 0 and 180°, per lobe and in total.
fn incidence_plane(
    params: &MarschnerParams,
    theta_i_deg: f64,
    caption: &str,
) -> (Vec<Plot>, Table, Vec<String>) {
    let names = ["R", "TT", "TRT", "total"];
    let mut columns: Vec<(String, String)> = [
        ("φ (deg)", "phi_deg"),
        ("θ_r (deg)", "theta_r_deg"),
        ("θ_H (deg)", "theta_h_deg"),
        ("θ_D (deg)", "theta_d_deg"),
    ]
    .iter()
    .map(|&(h, c)| (h.to_string(), c.to_string()))
    .collect();
    columns.extend(names.iter().map(|n| {
        let what = if *n == "R" { "" } else { ", luminance" };
        (format!("S_{n} (1/sr{what})"), format!("s_{}", n.to_lowercase()))
    }));
    for n in &names[1..] {
        for ch in CHANNELS {
            columns.push((format!("S_{n} {ch}"), format!("s_{}_{ch}", n.to_lowercase())));
        }
    }
    let mut table = table(
        &format!("S in the incidence plane, θ_i = {theta_i_deg}°"),
        &columns,
    );
    let theta_i = theta_i_deg.to_radians();
    let mut plots = Vec::new();
    let mut peaks = Vec::new();
    for phi_deg in [0.0f64, 180.0] {
        let mut curves = names.map(|n| {
            Curve::new(
                format!("S_{n}, φ = {phi_deg}°"),
                format!("s_{}", n.to_lowercase()),
            )
        });
        for r_deg in grid(-90.0, 90.0, STEP_DEG) {
            let theta_r = r_deg.to_radians();
            let theta_h = 0.5 * (theta_i + theta_r);
            let theta_d = 0.5 * (theta_r - theta_i);
            let m = longitudinal_lobes(params, theta_h);
            let n = azimuthal_lobes(params, theta_d, phi_deg.to_radians());
            // Per lobe: the same combination as the full S with the other lobes' M zeroed, so
            // the lobes sum to the total exactly as the renderer adds them.
            let only = |p: usize| {
                let mut mp = [0.0; 3];
                mp[p] = m[p];
                combine(mp, &n, theta_d.cos())
            };
            let rgb = [only(0), only(1), only(2), combine(m, &n, theta_d.cos())];
            let plotted = rgb.map(luminance);
            for (c, v) in curves.iter_mut().zip(plotted) {
                c.points.push((r_deg, v));
            }
            let mut row = vec![
                Cell::Fixed(phi_deg, 0),
                Cell::Fixed(r_deg, 2),
                Cell::Fixed(theta_h.to_degrees(), 3),
                Cell::Fixed(theta_d.to_degrees(), 3),
            ];
            row.extend(plotted.iter().map(|&v| Cell::Sig(v, 6)));
            row.extend(rgb[1..].iter().flatten().map(|&v| Cell::Sig(v, 6)));
            table.push(row);
        }
        peaks.extend(curves.iter().map(|c| peak_line(c, "theta_r", -90.0)));
        let which = if phi_deg == 0.0 {
            "φ = 0 (eye on the light's side)"
        } else {
            "φ = 180° (forward)"
        };
        let mut series = curves_to_series(&curves, SeriesStyle::Curve);
        // The total dashed: where one lobe carries it all (TT forward) the two curves coincide,
        // and the dashes keep the lobe visible underneath.
        if let Some(total) = series.last_mut() {
            total.style = SeriesStyle::Reference;
        }
        plots.push(scatter(
            format!("S at θ_i = {theta_i_deg}°, {which} (luminance) — {caption}"),
            "θ_r (deg)",
            "S (1/sr)",
            series,
        ));
    }
    (plots, table, peaks)
}

fn table(title: &str, columns: &[(String, String)]) -> Table {
    let cols: Vec<(&str, &str)> = columns.iter().map(|(h, c)| (h.as_str(), c.as_str())).collect();
    Table::new(title, "", &cols)
}

fn curves_to_series(curves: &[Curve], style: SeriesStyle) -> Vec<Series> {
    curves
        .iter()
        .map(|c| Series::new(c.label.clone(), c.points.clone(), style))
        .collect()
}

/// All curves of `params`, with the S curves at `theta_i_deg`.
fn lobe_plots(params: &MarschnerParams, theta_i_deg: f64) -> LobePlots {
    let caption = format!(
        "η {}, α_R {:.2}°, β_R {:.2}°",
        params.eta,
        params.alpha_rad.r.to_degrees(),
        params.beta_rad.r.to_degrees()
    );
    let (m_plot, m_table, m_peaks) = longitudinal(params, &caption);
    let (n_plot, n_table, n_peaks) = azimuthal(params, &caption);
    let (s_plots, s_table, s_peaks) = incidence_plane(params, theta_i_deg, &caption);
    let mut plots = vec![m_plot, n_plot];
    plots.extend(s_plots);
    LobePlots {
        plots,
        tables: vec![("_m", m_table), ("_n", n_table), ("_s", s_table)],
        peaks: m_peaks.into_iter().chain(n_peaks).chain(s_peaks).collect(),
    }
}

/// `<dir>/<stem><suffix>.csv` beside the PNG `out`.
fn csv_path(out: &Path, suffix: &str) -> anyhow::Result<PathBuf> {
    let stem = out.file_stem().ok_or_else(|| {
        anyhow!(
            "--out {} has no file name to name the CSV files from",
            out.display()
        )
    })?;
    let mut name = stem.to_os_string();
    name.push(format!("{suffix}.csv"));
    Ok(out.with_file_name(name))
}

/// Runs `nalu lobes`.
pub fn run(args: &LobesArgs) -> anyhow::Result<()> {
    if !(args.theta_i_deg.is_finite() && (-90.0..=90.0).contains(&args.theta_i_deg)) {
        bail!("--theta-i-deg {} is outside -90..90", args.theta_i_deg);
    }
    let scene = Scene::load_or_default(args.scene.as_deref())?;
    let params = hair_engine::renderer::material_params(&scene.material)?;
    let out = &args.out;
    let png_out = crate::output::OutputFile::reserve("--out", out, &["png"])?;
    // Name every file before computing, so a bad --out fails fast.
    let csvs = ["_m", "_n", "_s"]
        .iter()
        .map(|s| csv_path(out, s))
        .collect::<anyhow::Result<Vec<_>>>()?;

    let lobes = lobe_plots(&params, args.theta_i_deg);
    let picture =
        render_stacked(&lobes.plots, PANEL_SIZE).with_context(|| format!("plotting {}", out.display()))?;
    png_out.write(|partial| Ok(picture.save_with_format(partial, image::ImageFormat::Png)?))?;
    println!("wrote {}", out.display());
    for ((_, table), path) in lobes.tables.iter().zip(&csvs) {
        crate::output::write_atomically(path, |partial| Ok(std::fs::write(partial, table.to_csv())?))?;
        println!("wrote {}", path.display());
    }
    println!(
        "curves sampled every {STEP_DEG} deg; S at theta_i = {} deg",
        args.theta_i_deg
    );
    for line in &lobes.peaks {
        println!("{line}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_lobes_peak_at_their_shifts() {
        // The paper's relations for α_R = −7.5°: α_TT = 3.75°, α_TRT = 11.25°.
        let lobes = lobe_plots(&MarschnerParams::default(), 30.0);
        for (lobe, deg) in [("M_R", -7.5), ("M_TT", 3.75), ("M_TRT", 11.25)] {
            let expect = format!("{lobe} peaks at theta_h = {deg:.2} deg");
            assert!(
                lobes.peaks.iter().any(|l| l.starts_with(&expect)),
                "{expect} not in {:#?}",
                lobes.peaks
            );
        }
        for l in &lobes.peaks {
            println!("{l}");
        }
    }

    #[test]
    fn csv_names_follow_the_png_stem() {
        let p = csv_path(Path::new("/tmp/x/lobes.png"), "_m").unwrap();
        assert_eq!(p, Path::new("/tmp/x/lobes_m.csv"));
        assert!(csv_path(Path::new("/"), "_m").is_err());
    }
}
