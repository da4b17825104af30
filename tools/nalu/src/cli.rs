//! Command-line arguments.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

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
    /// Per-pass GPU timestamps over N frames (median, min, max ms) and the frame graph.
    Profile(ProfileArgs),
}

/// `nalu profile` options.
#[derive(Debug, clap::Args)]
pub struct ProfileArgs {
    /// Frames to measure (after settling).
    #[arg(long, default_value_t = 20)]
    pub frames: u32,
    /// Image width.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value_t = 480)]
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
}

/// `nalu render` options.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Output PNG path.
    #[arg(long, default_value = "frame.png")]
    pub out: PathBuf,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 480)]
    pub height: u32,
    /// Scene file (TOML); the project's default head when omitted.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Frames to simulate and render after settling (the last one is written).
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// Render the foundation's test triangle instead of the hair (a device smoke test).
    #[arg(long)]
    pub triangle: bool,
}
