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
}
