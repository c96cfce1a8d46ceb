//! `aperture`: the command line. Thin: arguments → validated library types →
//! run → outputs. Exit codes: 0 success, 2 bad input or any error.

mod cli;
mod cli_sweep;
mod color;
mod commands;
mod output;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match commands::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
