//! `aperture report`: the architect's report. For each design (the embedded
//! defaults when none is given): the system, depth of field, PSF, MTF at
//! focus and through focus, and a verdict table, as a self-contained
//! `index.html` with inline SVG figures, PSF images beside it, every number
//! in `report.json` and every figure's data in a CSV.

use super::report_page::{build_page, DesignResult};
use crate::cli::ReportArgs;
use crate::output::{ensure_dir, write_json, write_text};
use anyhow::Result;
use aperture::through_focus::linspace;
use aperture_io::design::{parse, Design};
use aperture_workflows::multiaperture::{analyze, AnalysisSpec};
use aperture_workflows::psf::{psf, PsfSpec};
use aperture_workflows::through_focus::{through_focus, ThroughFocusSpec};

/// The embedded default designs: a clear f/2 lens, the same lens with a cubic
/// mask, and with a logarithmic asphere.
pub const DEFAULT_DESIGNS: [(&str, &str); 3] = [
    ("clear_f2", include_str!("../../examples/clear_f2.toml")),
    ("cubic_f2", include_str!("../../examples/cubic_f2.toml")),
    (
        "log_asphere_f2",
        include_str!("../../examples/log_asphere_f2.toml"),
    ),
];

/// The embedded default lenslet array: 4×4 TOMBO at M = 0.25 (Brady §10.4, case a).
pub const DEFAULT_MULTIAPERTURE: (&str, &str) = (
    "tombo_4x4_case_a",
    include_str!("../../examples/tombo_analysis_a.toml"),
);

/// Defocus planes of the through-focus part, waves.
pub const W20_RANGE: (f64, f64, usize) = (-2.0, 2.0, 33);

fn file_safe_unique(designs: &[Design]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for d in designs {
        let stem = crate::output::file_safe(&d.name);
        let (mut name, mut k) = (stem.clone(), 2);
        while names.contains(&name) {
            name = format!("{stem}_{k}");
            k += 1;
        }
        names.push(name);
    }
    names
}

pub fn run(a: &ReportArgs, max_memory_gb: f64, quiet: bool) -> Result<()> {
    let mut designs: Vec<Design> = Vec::new();
    let mut arrays = Vec::new();
    if a.designs.is_empty() {
        for (name, text) in DEFAULT_DESIGNS {
            let d = parse(text, std::path::Path::new("."), name).map_err(|p| {
                aperture_io::IoError::Design {
                    path: format!("(embedded default {name})"),
                    problems: p,
                }
            })?;
            designs.push(d);
        }
        let (name, text) = DEFAULT_MULTIAPERTURE;
        arrays.push(aperture_io::multiaperture::parse(text, name).map_err(|p| {
            aperture_io::IoError::Design {
                path: format!("(embedded default {name})"),
                problems: p,
            }
        })?);
    } else {
        for p in &a.designs {
            // a file with a [multiaperture] section is a lenslet-array design
            let text = std::fs::read_to_string(p).map_err(|e| aperture_io::IoError::Read {
                path: p.display().to_string(),
                reason: e.to_string(),
            })?;
            if text.lines().any(|l| l.trim() == "[multiaperture]") {
                arrays.push(aperture_io::multiaperture::load(p)?);
            } else {
                designs.push(aperture_io::design::load(p)?);
            }
        }
    }
    if designs.is_empty() {
        anyhow::bail!("the report needs at least one imaging design (a file with [optics] and [pupil]) besides any multiaperture design");
    }
    // file-safe, unique names, settled before anything is written
    let names = file_safe_unique(&designs);
    let w20 = linspace(W20_RANGE.0, W20_RANGE.1, W20_RANGE.2);
    // one comparison frequency for the verdict, a quarter of the first design's cutoff, appended to every list
    let f_ref = 0.25 * designs[0].system.cutoff_cyc_per_m();
    for d in designs.iter_mut() {
        if d.mtf_frequencies_cyc_per_m.last() != Some(&f_ref) {
            d.mtf_frequencies_cyc_per_m.push(f_ref);
        }
    }
    let steps = 2 * designs.len() + arrays.len() + 3;
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(steps as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut results = Vec::new();
    for (d, fname) in designs.iter().zip(&names) {
        bar.set_message(format!("PSF and MTF of {}", d.name));
        let p = psf(&PsfSpec {
            design: d.clone(),
            max_memory_gb,
        })?;
        bar.inc(1);
        bar.set_message(format!("through focus of {}", d.name));
        let t = through_focus(&ThroughFocusSpec {
            design: d.clone(),
            w20_waves: w20.clone(),
            max_memory_gb,
        })?;
        let (tf_csv, tf_summary) = (t.csv(), serde_json::to_value(&t.summary)?);
        bar.inc(1);
        let mtf_csv = p.mtf_csv();
        results.push(DesignResult {
            design: d.clone(),
            file_name: fname.clone(),
            psf: p,
            tf: t.tf,
            tf_csv,
            tf_summary,
            mtf_csv,
        });
    }
    let mut analyses = Vec::new();
    for m in &arrays {
        bar.set_message(format!("multiaperture analysis of {}", m.name));
        analyses.push((m.clone(), analyze(&AnalysisSpec { design: m.clone() })?));
        bar.inc(1);
    }
    bar.set_message("EDOF study: restored quality against distance");
    let edof = super::report_edof::run(&designs)?;
    bar.inc(1);
    bar.set_message("EDOF: mask search and noise regimes");
    let sub = indicatif::ProgressBar::hidden();
    let regimes = super::report_regimes::run(&designs[0], &sub)?;
    bar.inc(1);
    let mut extras = vec![
        super::report_regimes::section(&regimes)
            .map_err(|e| anyhow::anyhow!("building the EDOF search section: {e}"))?,
        super::report_xz::section(&results)
            .map_err(|e| anyhow::anyhow!("building the PSF-against-defocus section: {e}"))?,
        super::report_scaling::section(&designs, &arrays)
            .map_err(|e| anyhow::anyhow!("building the aperture-scaling section: {e}"))?,
    ];
    if !arrays.is_empty() {
        bar.set_message("superresolution of the acceptance array");
        extras.push(super::report_superres::section());
    }
    bar.set_message("plots and page");
    let page = build_page(&results, &analyses, &edof, extras)
        .map_err(|e| anyhow::anyhow!("building the report: {e}"))?;
    bar.finish_and_clear();
    for line in &page.console {
        crate::say!("{line}");
    }
    ensure_dir(&a.out)?;
    for (name, bytes) in &page.files {
        aperture_io::atomic::write_bytes(&a.out.join(name), bytes)?;
    }
    write_json(&a.out.join("report.json"), &page.json)?;
    write_text(&a.out.join("index.html"), &page.html)?;
    if a.json {
        crate::say!("{}", page.json);
    }
    crate::say!("report written to {}", a.out.join("index.html").display());
    Ok(())
}
