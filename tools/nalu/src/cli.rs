//! Command-line arguments.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Largest image or window side the flags accept, pixels (Vulkan's `maxImageDimension2D` on the
/// devices we target is at least this).
pub const MAX_IMAGE_SIDE: i64 = 16384;

/// nalu-rs: a real-time strand-hair engine on Vulkan.
#[derive(Debug, Parser)]
#[command(name = "nalu", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the Vulkan device, driver, API version and the limits the engine relies on.
    Info,
    /// Render one frame headless and write it as PNG.
    Render(RenderArgs),
    /// Interactive viewer: orbit camera, light, head motion, the tweakables panel and GPU timings.
    View(ViewArgs),
    /// Per-pass GPU timestamps over N frames (median, min, max ms) and the frame graph.
    Profile(ProfileArgs),
    /// Time-against-error sweeps (geom, sim, shading, shadows): Markdown tables on stdout, CSV and
    /// PNG plots in --out.
    Bench(crate::bench::BenchArgs),
    /// Write the render hairs (read back from the GPU) or the guides as a .hair or .tfx file.
    Export(crate::export::ExportArgs),
    /// Plot the Marschner lobes of the scene's material (M_p against θ_H, N_p against φ, S in the
    /// incidence plane) as one PNG of four panels, with the curves as CSV beside it. CPU only.
    Lobes(LobesArgs),
    /// Compare a test image with a reference (PNG as sRGB, EXR as linear): relative luminance
    /// error (mean, p99), mean RGB error in linear and sRGB, FLIP, and a FLIP heat-map.
    Compare(crate::compare::CompareArgs),
    /// Path-trace the scene's ground truth (CPU, every core): fibres as cylinders with the
    /// f64 Marschner model, multiple scattering, exact shadows; linear EXR or PFM.
    Trace(crate::trace::TraceArgs),
}

/// `nalu lobes` options.
///
/// Writes `--out` (a PNG of four panels, top to bottom: M_p(θ_H); N_p(θ_D = 0, φ); S at φ = 0;
/// S at φ = 180°) and, beside it, `<stem>_m.csv`, `<stem>_n.csv` and `<stem>_s.csv` with the same
/// curves (plus the RGB channels the plot shows as luminance). Curves are sampled every 0.25°.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Files: --out is a PNG of four panels, top to bottom: M_R, M_TT, M_TRT \
against θ_H (strength-weighted, as rendered); N_R, N_TT, N_TRT against φ (−180..180°) at \
θ_D = 0 (TT and TRT as Rec. 709 luminance of their RGB); S(θ_i, θ_r, φ = 0) and \
S(θ_i, θ_r, φ = 180°) against θ_r per lobe and in total (luminance, total dashed). Beside it, \
with the same stem: <stem>_m.csv, <stem>_n.csv and <stem>_s.csv hold the plotted curves and \
the RGB channels. Sampling step 0.25°."
)]
pub struct LobesArgs {
    /// Output PNG path; the CSV files go beside it, named from its stem.
    #[arg(long, default_value = "lobes.png")]
    pub out: PathBuf,
    /// Scene file (TOML) whose material is plotted; the project's default material when omitted.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Incident elevation θ_i of the S curves, degrees (−90..90; 0 = light normal to the fibre).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub theta_i_deg: f64,
}

/// `nalu profile` options.
#[derive(Debug, clap::Args)]
pub struct ProfileArgs {
    /// Frames to measure (after settling), 1..=100000.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: u32,
    /// Image width.
    #[arg(long, default_value_t = 640, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value_t = 480, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    pub height: u32,
    /// Scene file.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Print the frame graph (passes, resources, barriers, skips) of the last frame.
    #[arg(long)]
    pub print_graph: bool,
    /// Settle for the scene's `sim.settle_s` only and measure the hair while it still moves.
    /// By default a still scene (no head motion, no wind) is settled on until the hair is at
    /// rest (at most 60 s simulated, with progress), so the frames measure a settled scene.
    #[arg(long)]
    pub moving: bool,
    /// After each measured frame, run one more with every pass in its own submission behind a
    /// fence: each pass's wall-clock and GPU time on its own (per-pass costs to trust where the
    /// device's timestamps misplace work), and their sum against the frame's wall time.
    #[arg(long)]
    pub isolate: bool,
}

/// `nalu render` options.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Output PNG path.
    #[arg(long, default_value = "frame.png")]
    pub out: PathBuf,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 480, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    pub height: u32,
    /// Scene file (TOML); the project's default head when omitted.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Frames to simulate and render after settling (the last one is written).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: u32,
    /// Head motion preset for the rendered frames, overriding the scene's `motion.preset`:
    /// none, shake, nod, dash, spin, wind or drape.
    #[arg(long)]
    pub motion: Option<String>,
    /// Debug views drawn over the frame, by name (repeatable; `shadow map view`: the opacity
    /// maps seen from the light, in the top-left corner).
    #[arg(long = "debug-view", value_name = "NAME")]
    pub debug_views: Vec<String>,
    /// Render the foundation's test triangle instead of the hair (a device smoke test).
    #[arg(long)]
    pub triangle: bool,
}

/// `nalu view` options.
#[derive(Debug, Clone, clap::Args)]
pub struct ViewArgs {
    /// Window width in pixels.
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    pub width: u32,
    /// Window height in pixels.
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    pub height: u32,
    /// Scene file (TOML); the project's default head when omitted.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Render size as a fraction of the view (the window beside the docked panel) (default: 0.5 on a CPU device such as lavapipe,
    /// 1 on a GPU); the render is scaled to the window.
    #[arg(long)]
    pub render_scale: Option<f32>,
    /// Present N frames (at least 1), write --screenshot (if given) from the last one, and exit.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub exit_after: Option<u32>,
    /// Screenshot PNG path: written after --exit-after frames, and by F12/P (default
    /// nalu-screenshot-NNN.png in the current folder).
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Present without waiting for vertical blank (mailbox/immediate when offered).
    #[arg(long)]
    pub no_vsync: bool,
    /// Start with the panel hidden (H toggles it).
    #[arg(long)]
    pub hide_ui: bool,
}
