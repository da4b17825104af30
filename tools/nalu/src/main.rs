//! `nalu`: the nalu-rs command line (device info, headless render, viewer, profile, bench,
//! export, lobe plots).

mod bench;
mod cli;
mod export;
mod info;
mod lobes;
mod output;
mod profile;
mod render;
mod renderer;
mod scene;
mod view;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Info => info::run(),
        cli::Command::Render(args) => render::run(&args),
        cli::Command::View(args) => view::run(&args),
        cli::Command::Profile(args) => profile::run(&args),
        cli::Command::Bench(args) => bench::run(&args),
        cli::Command::Export(args) => export::run(&args),
        cli::Command::Lobes(args) => lobes::run(&args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("nalu: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
