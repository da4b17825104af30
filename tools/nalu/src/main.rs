//! `nalu`: the nalu-rs command line (device info, headless render).

mod cli;
mod info;
mod profile;
mod render;
mod renderer;
mod scene;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Info => info::run(),
        cli::Command::Render(args) => render::run(&args),
        cli::Command::Profile(args) => profile::run(&args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("nalu: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
