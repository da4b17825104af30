//! `nalu`: the nalu-rs command line (device info, headless render, viewer, profile, bench,
//! export, lobe plots).

mod bench;
mod cli;
mod compare;
mod export;
mod info;
mod lobes;
mod output;
mod profile;
mod progress;
mod render;
mod trace;
mod view;

use clap::Parser;

/// Exit status of a run that did its work but drew Vulkan validation messages.
const VALIDATION_EXIT_CODE: u8 = 3;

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
        cli::Command::Compare(args) => compare::run(&args),
        cli::Command::Trace(args) => trace::run(&args),
    };
    // Validation messages fail the run whatever it did, so scripts and tests rest on the exit
    // status rather than on how (or whether) the messages were printed.
    let messages = vk_core::validation::process_message_count();
    match result {
        Ok(()) if messages == 0 => std::process::ExitCode::SUCCESS,
        Ok(()) => {
            eprintln!("nalu: error: the Vulkan validation layer reported {messages} message(s)");
            std::process::ExitCode::from(VALIDATION_EXIT_CODE)
        }
        Err(e) => {
            eprintln!("nalu: error: {e:#}");
            if messages > 0 {
                eprintln!("nalu: the Vulkan validation layer also reported {messages} message(s)");
            }
            std::process::ExitCode::FAILURE
        }
    }
}
