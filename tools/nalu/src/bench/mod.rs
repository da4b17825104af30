//! `nalu bench`: the time-against-error sweeps of every stage in one place. Each sweep calls the
//! benchmark functions its crate exports and returns a [`SweepReport`] (tables, plots, notes);
//! this module prints the Markdown on stdout and writes the CSV, PNG and `.md` files.
//!
//! Adding a sweep: a file here with `pub fn run(env: &BenchEnv) -> anyhow::Result<SweepReport>`,
//! a [`BenchKind`] variant, its arm in [`run_sweep`] and, if `all` should run it, an entry in
//! [`BenchKind::SWEEPS`].

pub mod frame;
pub mod geom;
pub mod light;
pub mod lod;
pub mod main_pass;
pub mod output;
pub mod scale;
pub mod shading;
pub mod shadow_candidates;
pub mod shadows;
pub mod sim;
pub mod sim_style;
pub mod strand_aa;

use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::progress::Progress;
use anyhow::{bail, Context as _};
use indicatif::{ProgressBar, ProgressStyle};
use vk_core::{Context, ContextOptions};

pub use output::SweepReport;

/// Which sweep `nalu bench` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchKind {
    /// Geometry: GPU tessellation and interpolation timings, f64 CPU timings, GPU-vs-f64 error.
    Geom,
    /// Simulation: solvers x iterations x substeps on shake and dash, GPU ms against strain and
    /// penetration, Pareto front (`--long` adds T12, one hour simulated).
    Sim,
    /// Shading: Marschner LUT size and indexing against SPEC section 2's accuracy metric, GPU
    /// build time.
    Shading,
    /// Shadows: opacity-map slices x map size x variant against the exact transmittance, GPU
    /// build time.
    Shadows,
    /// Frame: dynamic (head shaking) vs settled (hair at rest) vs every-pass-forced frame, per
    /// pass GPU ms and the ratios (the frame graph's skipping).
    Frame,
    /// Main: the main pass's paths (forward, vertex-shaded unsorted, resolve and k-buffer at each K) with the
    /// head shaking, per-pass GPU ms, wall clock and the error against the exact sort.
    Main,
    /// AA: strand anti-aliasing of the forward and k-buffer paths against a supersampled
    /// reference under a slow orbit, with the frame-to-frame shimmer. Not part of `all`.
    Aa,
    /// Scale: GPU cost per pass and device memory against render-hair count (1k to 128k and
    /// beyond where the device allows), log-log slopes. Not part of `all` (minutes on a CPU).
    Scale,
    /// Light: the frame's light transport (single scattering, the stand-in) against a
    /// path-traced reference of the default, backlit, dark and sintel scenes, with each one's
    /// cost and side-by-side pictures. Not part of `all` (minutes of tracing on a CPU).
    Light,
    /// LOD: the strand level of detail with the groom at 100, 50, 25 and 10 % of the screen
    /// height, on and off: frame wall ms, isolated per-pass ms, the picture against full detail
    /// and a slow dolly's popping. Not part of `all` (minutes on a CPU).
    Lod,
    /// Every sweep of [`BenchKind::SWEEPS`] in turn.
    All,
}

impl BenchKind {
    /// The sweeps `all` runs, in order.
    pub const SWEEPS: [BenchKind; 5] = [
        BenchKind::Geom,
        BenchKind::Shading,
        BenchKind::Shadows,
        BenchKind::Sim,
        BenchKind::Frame,
    ];

    /// Name on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            BenchKind::Geom => "geom",
            BenchKind::Sim => "sim",
            BenchKind::Shading => "shading",
            BenchKind::Shadows => "shadows",
            BenchKind::Frame => "frame",
            BenchKind::Main => "main",
            BenchKind::Aa => "aa",
            BenchKind::Scale => "scale",
            BenchKind::Light => "light",
            BenchKind::Lod => "lod",
            BenchKind::All => "all",
        }
    }
}

/// `nalu bench` options.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Which sweep to run.
    #[arg(value_enum, default_value_t = BenchKind::All)]
    pub kind: BenchKind,
    /// Folder for the CSV tables, PNG plots and Markdown reports (created if missing).
    #[arg(long, default_value = "bench-out")]
    pub out: PathBuf,
    /// Smaller sweeps and coarser metrics (seconds instead of minutes; for tests).
    #[arg(long)]
    pub quick: bool,
    /// `sim` also runs T12: one hour simulated at 60 Hz on the f64 reference (one minute with
    /// `--quick`).
    #[arg(long)]
    pub long: bool,
    /// No progress (off a terminal, progress is a plain line on stderr every few seconds).
    #[arg(long)]
    pub quiet: bool,
}

/// What every sweep gets.
pub struct BenchEnv {
    /// The device.
    pub ctx: Arc<Context>,
    /// Smaller sweeps.
    pub quick: bool,
    /// Run the long benchmarks too.
    pub long: bool,
    /// The output folder (sweeps that write pictures of their own put them here).
    pub out: PathBuf,
    /// Spinners (terminal only, when stdout is one and not `--quiet`).
    show_progress: bool,
    /// Progress reports (not `--quiet`): a bar on a terminal, plain lines elsewhere.
    show_lines: bool,
}

/// A progress report over `len` steps on stderr, hidden unless `show` (a bar on a terminal,
/// plain lines every few seconds elsewhere: [`Progress`]).
pub fn progress_bar(len: u64, prefix: &str, show: bool) -> Progress {
    Progress::new(len, prefix, "steps", show)
}

impl BenchEnv {
    /// A progress report over `len` steps (hidden with `--quiet`; plain lines off a terminal).
    pub fn bar(&self, len: u64, prefix: &str) -> Progress {
        progress_bar(len, prefix, self.show_lines)
    }

    /// A spinner for a step that reports no progress of its own (hidden when progress is off).
    pub fn spinner(&self, prefix: &str, message: &str) -> ProgressBar {
        if !self.show_progress {
            return ProgressBar::hidden();
        }
        let style = ProgressStyle::with_template("{prefix:>8} [{elapsed_precise}] {spinner} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner());
        let pb = ProgressBar::new_spinner()
            .with_style(style)
            .with_prefix(prefix.to_string())
            .with_message(message.to_string());
        pb.enable_steady_tick(Duration::from_millis(200));
        pb
    }
}

/// Runs one sweep.
pub fn run_sweep(kind: BenchKind, env: &BenchEnv) -> anyhow::Result<SweepReport> {
    match kind {
        BenchKind::Geom => geom::run(env),
        BenchKind::Sim => sim::run(env),
        BenchKind::Shading => shading::run(env),
        BenchKind::Shadows => shadows::run(env),
        BenchKind::Frame => frame::run(env),
        BenchKind::Main => main_pass::run(env),
        BenchKind::Aa => strand_aa::run(env),
        BenchKind::Scale => scale::run(env),
        BenchKind::Light => light::run(env, &env.out),
        BenchKind::Lod => lod::run(env),
        BenchKind::All => bail!("`all` is a list of sweeps, not one sweep"),
    }
}

/// Creates `dir` and checks that a file can be written there, before any sweep runs (a sweep
/// can take minutes; finding the folder unwritable afterwards would waste them).
fn prepare_out_dir(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating the output folder {}", dir.display()))?;
    let probe = dir.join(".nalu-bench-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("the output folder {} is not writable", dir.display()))?;
    std::fs::remove_file(&probe).with_context(|| format!("removing {}", probe.display()))?;
    Ok(())
}

/// Fails when the validation layer (on with `NALU_VALIDATION=1`) recorded any message.
fn check_validation(ctx: &Context, after: &str) -> anyhow::Result<()> {
    let messages = ctx.validation_messages();
    if messages.is_empty() {
        return Ok(());
    }
    let list: Vec<String> = messages
        .iter()
        .take(5)
        .map(|m| format!("{:?} {}: {}", m.severity, m.id_name, m.text))
        .collect();
    bail!(
        "the validation layer reported {} message(s) during bench {after}:\n{}",
        messages.len(),
        list.join("\n")
    )
}

/// Runs `nalu bench`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    prepare_out_dir(&args.out)?;
    let ctx = Context::new(&ContextOptions::from_env())
        .context("creating the Vulkan context (nalu bench needs a Vulkan device; see `nalu info`)")?;
    let env = BenchEnv {
        ctx,
        quick: args.quick,
        long: args.long,
        out: args.out.clone(),
        show_progress: !args.quiet && std::io::stdout().is_terminal(),
        show_lines: !args.quiet,
    };
    let kinds: &[BenchKind] = if args.kind == BenchKind::All {
        &BenchKind::SWEEPS
    } else {
        std::slice::from_ref(&args.kind)
    };
    let info = env.ctx.info();
    println!(
        "# nalu bench\n\ndevice: {} ({}), {} sweeps{}\n",
        info.name,
        info.driver,
        if env.quick { "quick" } else { "full" },
        if info.validation { ", validation on" } else { "" }
    );
    for &kind in kinds {
        let start = Instant::now();
        let report = run_sweep(kind, &env).with_context(|| format!("bench {}", kind.name()))?;
        check_validation(&env.ctx, kind.name())?;
        print!("{}", report.to_markdown());
        let files = report.write(&args.out)?;
        let names: Vec<String> = files
            .iter()
            .map(|p| p.file_name().unwrap_or_default().to_string_lossy().into_owned())
            .collect();
        println!(
            "{} took {:.1} s; wrote {} in {}\n",
            kind.name(),
            start.elapsed().as_secs_f64(),
            names.join(", "),
            args.out.display()
        );
    }
    Ok(())
}
