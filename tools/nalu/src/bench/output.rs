//! What a sweep hands back ([`SweepReport`]: tables, plots, notes) and how it is written:
//! Markdown on stdout, one CSV per table and one PNG per plot in the output folder.
//!
//! The plots are drawn by plotters into an in-memory RGB buffer and saved with the `image`
//! crate, so no plotters image encoder (and no second `image` version) is built. Text uses a
//! font compiled into the binary (`epaint_default_fonts`' Ubuntu Light, through plotters'
//! `ab_glyph` feature): plotters' default `ttf` feature looks fonts up on the system, which a
//! bare Debian does not have.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{anyhow, Context as _};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One value of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number shown with a fixed count of decimals in Markdown (full precision in CSV).
    Fixed(f64, usize),
    /// A number shown in scientific notation with this many decimals (full precision in CSV).
    Sci(f64, usize),
    /// A number shown with this many significant digits (scientific below 1e-3 and from 1e5 on;
    /// full precision in CSV): for values spanning decades, such as strains.
    Sig(f64, usize),
    /// An integer.
    Int(i64),
    /// A label.
    Text(String),
    /// A yes/no mark: `yes` or empty in Markdown, 1 or 0 in CSV.
    Flag(bool),
    /// No value: `-` in Markdown, an empty field in CSV.
    Missing,
}

impl Cell {
    /// A text cell.
    pub fn text(s: impl Into<String>) -> Self {
        Cell::Text(s.into())
    }

    /// An integer cell from any unsigned count.
    pub fn count(n: usize) -> Self {
        Cell::Int(i64::try_from(n).unwrap_or(i64::MAX))
    }

    /// A fixed-decimals cell, or [`Cell::Missing`] for `None`.
    pub fn opt(v: Option<f64>, decimals: usize) -> Self {
        v.map_or(Cell::Missing, |v| Cell::Fixed(v, decimals))
    }

    fn markdown(&self) -> String {
        match self {
            Cell::Fixed(v, d) => format!("{v:.d$}"),
            Cell::Sci(v, d) => format!("{v:.d$e}"),
            Cell::Sig(v, d) => significant(*v, *d),
            Cell::Int(n) => n.to_string(),
            Cell::Text(s) => s.replace('|', "\\|"),
            Cell::Flag(true) => "yes".into(),
            Cell::Flag(false) => String::new(),
            Cell::Missing => "-".into(),
        }
    }

    fn csv(&self) -> String {
        match self {
            Cell::Fixed(v, _) | Cell::Sci(v, _) | Cell::Sig(v, _) => csv_number(*v),
            Cell::Int(n) => n.to_string(),
            Cell::Text(s) => csv_quote(s),
            Cell::Flag(f) => u8::from(*f).to_string(),
            Cell::Missing => String::new(),
        }
    }
}

/// `v` with `digits` significant digits: fixed notation from 1e-3 up to 1e5, scientific outside.
pub fn significant(v: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor();
    if (-3.0..5.0).contains(&mag) {
        let decimals = (digits as f64 - 1.0 - mag).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.prec$e}", prec = digits - 1)
    }
}

/// Full precision (the shortest string that parses back to the same f64), in scientific
/// notation for very small or large magnitudes so tiny strains do not print 15 zeros.
fn csv_number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// Quotes a CSV field when it holds a separator, a quote or a line break (RFC 4180).
fn csv_quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One column: its Markdown header (words and units) and its CSV name (snake_case with units).
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Markdown header.
    pub header: String,
    /// CSV header.
    pub csv: String,
}

/// A table of one sweep, written as Markdown and as `<file_stem>.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Heading above the Markdown table.
    pub title: String,
    /// CSV file name without extension.
    pub file_stem: String,
    /// Columns.
    pub columns: Vec<Column>,
    /// Rows, each as long as `columns` (shorter rows are padded with [`Cell::Missing`]).
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// An empty table with `(markdown header, csv name)` columns.
    pub fn new(title: impl Into<String>, file_stem: impl Into<String>, columns: &[(&str, &str)]) -> Self {
        Self {
            title: title.into(),
            file_stem: file_stem.into(),
            columns: columns
                .iter()
                .map(|&(header, csv)| Column {
                    header: header.into(),
                    csv: csv.into(),
                })
                .collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.columns.len(), "row width of table {}", self.title);
        self.rows.push(row);
    }

    fn padded(&self, row: &[Cell]) -> Vec<Cell> {
        let mut r = row.to_vec();
        r.resize(self.columns.len(), Cell::Missing);
        r
    }

    /// The table in GitHub Markdown, preceded by its title.
    pub fn to_markdown(&self) -> String {
        let mut out = format!("### {}\n\n|", self.title);
        for c in &self.columns {
            let _ = write!(out, " {} |", c.header);
        }
        out.push_str("\n|");
        out.push_str(&"---|".repeat(self.columns.len()));
        out.push('\n');
        for row in &self.rows {
            out.push('|');
            for cell in self.padded(row) {
                let _ = write!(out, " {} |", cell.markdown());
            }
            out.push('\n');
        }
        out
    }

    /// The table as CSV (header line, then one line per row).
    pub fn to_csv(&self) -> String {
        let mut out = self
            .columns
            .iter()
            .map(|c| csv_quote(&c.csv))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
        for row in &self.rows {
            out.push_str(
                &self
                    .padded(row)
                    .iter()
                    .map(Cell::csv)
                    .collect::<Vec<_>>()
                    .join(","),
            );
            out.push('\n');
        }
        out
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// Markers only.
    Points,
    /// Markers joined in the given order.
    Line,
    /// A dashed line without markers (a reference, such as SPEC's figures).
    Reference,
    /// A solid line without markers: a densely sampled function, where markers at every sample
    /// would merge into a band.
    Curve,
}

/// One named set of points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Per point: on the Pareto front (ringed in the plot). Empty: no marks.
    pub front: Vec<bool>,
    /// Drawing style.
    pub style: SeriesStyle,
}

impl Series {
    /// A series of points without front marks.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: SeriesStyle) -> Self {
        Self {
            name: name.into(),
            points,
            front: Vec::new(),
            style,
        }
    }

    /// With per-point Pareto marks.
    pub fn with_front(mut self, front: Vec<bool>) -> Self {
        self.front = front;
        self
    }
}

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Base-10 logarithmic (non-positive values are left out of the plot).
    Log,
}

/// A scatter / line plot, written as `<file_stem>.png`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterPlot {
    /// Caption.
    pub title: String,
    /// PNG file name without extension.
    pub file_stem: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// X scale.
    pub x_scale: Scale,
    /// Y scale.
    pub y_scale: Scale,
    /// The series.
    pub series: Vec<Series>,
    /// Join the front points of all series (sorted by x) with a line: right for a front in
    /// exactly the plotted two quantities, misleading for a front in more (then only rings).
    pub join_front: bool,
}

/// A horizontal bar chart (long labels fit on the left), written as `<file_stem>.png`.
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    /// Caption.
    pub title: String,
    /// PNG file name without extension.
    pub file_stem: String,
    /// Value axis label.
    pub value_label: String,
    /// Value scale.
    pub scale: Scale,
    /// (label, value, colour group) per bar, top to bottom.
    pub bars: Vec<(String, f64, usize)>,
}

/// A plot of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub enum Plot {
    /// Scatter / line plot.
    Scatter(ScatterPlot),
    /// Horizontal bars.
    Bars(BarChart),
}

impl Plot {
    /// PNG file name without extension.
    pub fn file_stem(&self) -> &str {
        match self {
            Plot::Scatter(p) => &p.file_stem,
            Plot::Bars(b) => &b.file_stem,
        }
    }

    /// Renders the plot to RGB pixels of `size` (width, height).
    pub fn render(&self, size: (u32, u32)) -> anyhow::Result<image::RgbImage> {
        register_font()?;
        let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            root.fill(&WHITE).map_err(plot_err)?;
            match self {
                Plot::Scatter(p) => draw_scatter(&root, p)?,
                Plot::Bars(b) => draw_bars(&root, b)?,
            }
            root.present().map_err(plot_err)?;
        }
        image::RgbImage::from_raw(size.0, size.1, buf)
            .ok_or_else(|| anyhow!("plot buffer has the wrong size"))
    }
}

/// Renders `plots` as panels of `panel` (width, height) pixels stacked top to bottom in one
/// image, for a figure whose curves belong together (such as `nalu lobes`' M, N and S panels),
/// viewed and shared as one file.
pub fn render_stacked(plots: &[Plot], panel: (u32, u32)) -> anyhow::Result<image::RgbImage> {
    let height = u32::try_from(plots.len())
        .ok()
        .and_then(|n| n.checked_mul(panel.1))
        .ok_or_else(|| {
            anyhow!(
                "{} panels of height {} do not fit one image",
                plots.len(),
                panel.1
            )
        })?;
    let mut out = image::RgbImage::new(panel.0, height);
    for (k, p) in (0u32..).zip(plots) {
        let img = p.render(panel)?;
        image::imageops::replace(&mut out, &img, 0, i64::from(k * panel.1));
    }
    Ok(out)
}

/// Pixel size of every PNG.
pub const PLOT_SIZE: (u32, u32) = (1000, 700);

/// Font family name the plots ask for.
const FONT: &str = "sans-serif";

/// Series colours, in order (colour-blind-safe Okabe-Ito palette).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn plot_err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("drawing a plot: {e}")
}

/// Registers the compiled-in font with plotters once per process.
fn register_font() -> anyhow::Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(anyhow!("the compiled-in plot font (Ubuntu Light) did not parse"))
    }
}

/// Axis range covering `values` with a margin; on a log axis only positive values count.
fn axis_range(values: impl Iterator<Item = f64>, scale: Scale) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    match scale {
        Scale::Log => {
            if !lo.is_finite() {
                return 0.1..10.0;
            }
            if hi <= lo * 1.01 {
                return lo / 2.0..hi * 2.0;
            }
            let pad = (hi / lo).powf(0.06);
            lo / pad..hi * pad
        }
        Scale::Linear => {
            if !lo.is_finite() {
                return 0.0..1.0;
            }
            let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
            let lo = if lo >= 0.0 && lo < 0.3 * span {
                0.0
            } else {
                lo - 0.05 * span
            };
            lo..hi + 0.05 * span
        }
    }
}

/// Whether a point can be drawn on the plot's axes.
fn drawable(p: &ScatterPlot, (x, y): (f64, f64)) -> bool {
    x.is_finite()
        && y.is_finite()
        && (p.x_scale == Scale::Linear || x > 0.0)
        && (p.y_scale == Scale::Linear || y > 0.0)
}

impl Scale {
    /// Where a value sits on the drawn (linear) axis: log axes are drawn as log10 of the value
    /// on a linear axis, so every range, even one inside a decade, gets evenly spaced ticks.
    fn to_axis(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log => v.log10(),
        }
    }

    /// The tick label of a drawn-axis position.
    fn label(self, axis: f64) -> String {
        match self {
            Scale::Linear => format_tick(axis),
            Scale::Log => format_tick(10f64.powf(axis)),
        }
    }

    fn range(self, r: std::ops::Range<f64>) -> std::ops::Range<f64> {
        self.to_axis(r.start)..self.to_axis(r.end)
    }
}

/// A tick value with three significant digits, without float noise (0.30000000000000004).
fn format_tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor();
    if !(-3.0..5.0).contains(&mag) {
        return format!("{v:.2e}");
    }
    let decimals = (2.0 - mag).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn draw_scatter(root: &DrawingArea<BitMapBackend<'_>, Shift>, p: &ScatterPlot) -> anyhow::Result<()> {
    let all = || p.series.iter().flat_map(|s| s.points.iter().copied());
    let xr = p.x_scale.range(axis_range(all().map(|q| q.0), p.x_scale));
    let yr = p.y_scale.range(axis_range(all().map(|q| q.1), p.y_scale));
    let at = |q: (f64, f64)| (p.x_scale.to_axis(q.0), p.y_scale.to_axis(q.1));
    let mut chart = ChartBuilder::on(root)
        .caption(&p.title, (FONT, 24))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(xr, yr)
        .map_err(plot_err)?;
    let x_label = |v: &f64| p.x_scale.label(*v);
    let y_label = |v: &f64| p.y_scale.label(*v);
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()
        .map_err(plot_err)?;
    let mut front_points = Vec::new();
    for (i, s) in p.series.iter().enumerate() {
        let c = colour(i);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|&q| drawable(p, q))
            .map(at)
            .collect();
        match s.style {
            SeriesStyle::Reference => {
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
                    .map_err(plot_err)?
                    .label(&s.name)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
            }
            SeriesStyle::Curve => {
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(plot_err)?
                    .label(&s.name)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
            }
            SeriesStyle::Line | SeriesStyle::Points => {
                if s.style == SeriesStyle::Line {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), c.stroke_width(1)))
                        .map_err(plot_err)?;
                }
                chart
                    .draw_series(pts.iter().map(|&q| Circle::new(q, 4, c.filled())))
                    .map_err(plot_err)?
                    .label(&s.name)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
            }
        }
        front_points.extend(
            s.points
                .iter()
                .zip(&s.front)
                .filter(|&(&q, &f)| f && drawable(p, q))
                .map(|(&q, _)| at(q)),
        );
    }
    if !front_points.is_empty() {
        if p.join_front {
            front_points.sort_by(|a, b| a.0.total_cmp(&b.0));
            chart
                .draw_series(LineSeries::new(front_points.clone(), BLACK.stroke_width(1)))
                .map_err(plot_err)?;
        }
        chart
            .draw_series(
                front_points
                    .iter()
                    .map(|&q| Circle::new(q, 8, BLACK.stroke_width(2))),
            )
            .map_err(plot_err)?
            .label("Pareto front")
            .legend(|(x, y)| Circle::new((x + 10, y), 7, BLACK.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

fn draw_bars(root: &DrawingArea<BitMapBackend<'_>, Shift>, b: &BarChart) -> anyhow::Result<()> {
    let range = b.scale.range(axis_range(b.bars.iter().map(|x| x.1), b.scale));
    let base = range.start;
    // One segment per bar (the integer range is inclusive: 0..=n-1); bar k, top to bottom, sits
    // in segment n - 1 - k.
    let n = i32::try_from(b.bars.len()).unwrap_or(i32::MAX).max(1);
    let label_px = b
        .bars
        .iter()
        .map(|x| x.0.chars().count())
        .max()
        .unwrap_or(0)
        .clamp(4, 60) as u32
        * 8
        + 16;
    let mut chart = ChartBuilder::on(root)
        .caption(&b.title, (FONT, 24))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(label_px)
        .build_cartesian_2d(range, (0..n - 1).into_segmented())
        .map_err(plot_err)?;
    let value_label = |v: &f64| b.scale.label(*v);
    let bar_label = |v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(i) => usize::try_from(n - 1 - *i)
            .ok()
            .and_then(|k| b.bars.get(k))
            .map(|x| x.0.clone())
            .unwrap_or_default(),
        SegmentValue::Exact(_) | SegmentValue::Last => String::new(),
    };
    chart
        .configure_mesh()
        .disable_y_mesh()
        .x_desc(b.value_label.as_str())
        .x_label_formatter(&value_label)
        .y_labels(b.bars.len().max(1))
        .y_label_formatter(&bar_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 17))
        .draw()
        .map_err(plot_err)?;
    chart
        .draw_series(
            b.bars
                .iter()
                .enumerate()
                .filter(|(_, x)| x.1.is_finite() && (b.scale == Scale::Linear || x.1 > 0.0))
                .map(|(k, x)| {
                    let seg = n - 1 - i32::try_from(k).unwrap_or(0);
                    let top = if seg == n - 1 {
                        SegmentValue::Last
                    } else {
                        SegmentValue::Exact(seg + 1)
                    };
                    let mut r = Rectangle::new(
                        [(base, SegmentValue::Exact(seg)), (b.scale.to_axis(x.1), top)],
                        colour(x.2).filled(),
                    );
                    r.set_margin(4, 4, 0, 0);
                    r
                }),
        )
        .map_err(plot_err)?;
    Ok(())
}

/// What one sweep produced.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepReport {
    /// Sweep name (`geom`, `sim`, ...): the Markdown heading and the `<name>.md` file.
    pub name: String,
    /// Tables, in print order.
    pub tables: Vec<Table>,
    /// Plots.
    pub plots: Vec<Plot>,
    /// Lines printed under the tables (findings, the default the front picks, caveats).
    pub notes: Vec<String>,
}

impl SweepReport {
    /// The whole report as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut out = format!("## {}\n\n", self.name);
        for t in &self.tables {
            out.push_str(&t.to_markdown());
            out.push('\n');
        }
        for n in &self.notes {
            let _ = writeln!(out, "- {n}");
        }
        if !self.notes.is_empty() {
            out.push('\n');
        }
        out
    }

    /// Writes `<name>.md`, one CSV per table and one PNG per plot into `dir`; returns the paths.
    pub fn write(&self, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
        let mut written = Vec::new();
        let mut put = |name: String, bytes: &[u8]| -> anyhow::Result<()> {
            let path = dir.join(name);
            crate::output::write_atomically(&path, |p| Ok(std::fs::write(p, bytes)?))?;
            written.push(path);
            Ok(())
        };
        put(format!("{}.md", self.name), self.to_markdown().as_bytes())?;
        for t in &self.tables {
            put(format!("{}.csv", t.file_stem), t.to_csv().as_bytes())?;
        }
        for p in &self.plots {
            let path = dir.join(format!("{}.png", p.file_stem()));
            let picture = p
                .render(PLOT_SIZE)
                .with_context(|| format!("plotting {}", path.display()))?;
            crate::output::write_atomically(&path, |partial| Ok(picture.save(partial)?))?;
            written.push(path);
        }
        Ok(written)
    }
}

#[cfg(test)]
mod tests;
