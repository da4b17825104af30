//! `nalu`: the nalu-rs command line (device info, headless render).

mod cli;
mod info;
mod render;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Info => info::run(),
        cli::Command::Render(args) => render::run(&args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("nalu: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
