//! One file per command; `run` dispatches.

mod characterise;
mod dof;
pub(crate) mod edof;
mod init;
pub(crate) mod multiaperture;
mod psf;
mod report;
mod report_edof;
mod report_page;
mod report_regimes;
mod report_scaling;
mod report_superres;
mod report_xz;
mod scenes;
mod simulate_options;
mod superres;
mod through_focus;
mod validate;

use crate::cli::{Cli, Command};
use anyhow::Result;
use aperture_io::design::Design;
use serde_json::{json, Value};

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
        Command::Completions(a) => {
            use clap::CommandFactory;
            let mut cmd = Cli::command();
            let mut buf = Vec::new();
            clap_complete::generate(a.shell, &mut cmd, "aperture", &mut buf);
            crate::say!("{}", String::from_utf8_lossy(&buf).trim_end());
            Ok(())
        }
    }
}

/// The system of a design as JSON, with units in the keys.
pub fn design_json(d: &Design) -> Value {
    let s = &d.system;
    let phase: Vec<Value> = s.pupil.phase.iter().map(|t| json!({ "kind": t.name(), "term": format!("{t:?}").chars().take(200).collect::<String>() })).collect();
    json!({
        "name": d.name,
        "wavelengths_nm": s.spectrum.wavelengths_m.iter().map(|l| l * 1e9).collect::<Vec<_>>(),
        "weights": s.spectrum.weights,
        "reference_wavelength_nm": s.spectrum.reference_m * 1e9,
        "focal_length_mm": s.focal_length_m * 1e3,
        "f_number": s.f_number,
        "pupil_diameter_mm": s.diameter_m() * 1e3,
        "pupil_shape": s.pupil.aperture.name(),
        "phase_terms": phase,
        "pupil_samples": s.sampling.pupil_samples,
        "padding": s.sampling.padding,
        "cutoff_cyc_per_mm": s.cutoff_cyc_per_m() * 1e-3,
        "detector": s.detector.map(|dt| json!({"pixel_pitch_um": dt.pixel_pitch_m * 1e6, "fill_factor": dt.fill_factor, "nyquist_cyc_per_mm": dt.nyquist_cyc_per_m() * 1e-3})),
    })
}

/// Prints warnings on stderr.
pub fn print_warnings(w: &[String]) {
    for m in w {
        eprintln!("warning: {m}");
    }
}
