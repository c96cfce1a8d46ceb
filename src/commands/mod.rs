//! One file per command; `run` dispatches.

pub(crate) mod cassi;
mod characterise;
mod dof;
pub(crate) mod edof;
mod figures;
mod init;
mod lens;
pub(crate) mod lightfield;
pub(crate) mod multiaperture;
mod psf;
mod report;
mod simulate_options;
mod superres;
mod sweep;
mod through_focus;
pub(crate) mod tomography;
mod validate;

use crate::cli::{Cli, Command};
use anyhow::Result;

/// Runs the chosen command.
pub fn run(cli: Cli) -> Result<()> {
    if !(cli.max_memory_gb.is_finite() && cli.max_memory_gb > 0.0) {
        anyhow::bail!(
            "invalid --max-memory-gb = {}: must be a positive number of GB",
            cli.max_memory_gb
        );
    }
    match cli.command {
        Command::Dof(a) => dof::run(&a),
        Command::Psf(a) => psf::run(&a, cli.max_memory_gb),
        Command::ThroughFocus(a) => through_focus::run(&a, cli.max_memory_gb),
        Command::Report(a) => report::run(&a, cli.max_memory_gb, cli.quiet),
        Command::Edof(a) => edof::run(&a, cli.quiet),
        Command::Validate(a) => validate::run(&a),
        Command::Sweep(c) => sweep::run(c, cli.quiet),
        Command::Cassi(c) => cassi::run(&c),
        Command::Init(a) => init::run(&a),
        Command::Multiaperture(crate::cli::MultiapertureCommand::Analyze(a)) => {
            multiaperture::analyze(&a)
        }
        Command::Multiaperture(crate::cli::MultiapertureCommand::Simulate(a)) => {
            superres::simulate_cmd(&a)
        }
        Command::Multiaperture(crate::cli::MultiapertureCommand::Characterise(a)) => {
            characterise::run(&a)
        }
        Command::Superres(a) => superres::superres_cmd(&a),
        Command::Lens(a) => lens::run(&a),
        Command::LensScale(a) => lens::scale(&a),
        Command::Figures(a) => figures::run(&a, cli.quiet),
        Command::Completions(a) => {
            use clap::CommandFactory;
            let mut cmd = Cli::command();
            let mut buf = Vec::new();
            clap_complete::generate(a.shell, &mut cmd, "aperture", &mut buf);
            crate::say!("{}", String::from_utf8_lossy(&buf).trim_end());
            Ok(())
        }
        Command::Tomography(c) => tomography::run(&c),
        Command::Lightfield(c) => lightfield::run(&c),
    }
}

/// Prints warnings on stderr.
pub fn print_warnings(w: &[String]) {
    for m in w {
        eprintln!("warning: {m}");
    }
}
