//! `aperture report`: the architect's report ([`aperture_report::build_report`]).
//! This file loads the designs (the embedded defaults when none is given),
//! drives the progress bar and writes `index.html`, `report.json` and the
//! section files atomically.

use crate::cli::ReportArgs;
use crate::output::{ensure_dir, write_json, write_text};
use anyhow::Result;
use aperture_io::design::Design;
use aperture_io::lens::LensDesign;
use aperture_io::multiaperture::MultiapertureDesign;
use aperture_report::build::EdofScene;
use aperture_report::{build_report, ReportSpec};
use aperture_workflows::lens_imaging::report_design;
use aperture_workflows::Progress;
use indicatif::ProgressBar;

/// The progress bar as the report's [`Progress`], with the start of each
/// stage (for `--timings`).
struct Bar(
    ProgressBar,
    std::sync::Mutex<Vec<(String, std::time::Instant)>>,
);

impl Progress for Bar {
    fn stage(&self, message: &str, _total: u64) {
        self.0.set_message(message.to_string());
        if let Ok(mut starts) = self.1.lock() {
            starts.push((message.to_string(), std::time::Instant::now()));
        }
    }
    fn advance(&self, steps: u64) {
        self.0.inc(steps);
    }
}

/// Reads the design files: those with a `[multiaperture]` section are
/// lenslet arrays, those with `[lens]` traced lenses (at their first field
/// and primary wavelength), the others imaging designs.
/// Imaging designs, lenslet arrays and the traced lenses (each also among the imaging designs).
type Loaded = (Vec<Design>, Vec<MultiapertureDesign>, Vec<LensDesign>);

/// Splits the CASSI designs (`[cassi]`) off the paths; they gain the
/// report's spectral section, the other files are loaded by [`load`].
fn split_cassi(
    paths: &[std::path::PathBuf],
) -> Result<(
    Vec<std::path::PathBuf>,
    Vec<aperture_io::cassi::CassiDesign>,
)> {
    let (mut rest, mut cassi) = (Vec::new(), Vec::new());
    for p in paths {
        let (text, _, _) = aperture_io::design::read_text(p)?;
        if aperture_io::cassi::is_cassi_design(&text) {
            cassi.push(aperture_io::cassi::load(p)?);
        } else {
            rest.push(p.clone());
        }
    }
    Ok((rest, cassi))
}

fn load(paths: &[std::path::PathBuf]) -> Result<Loaded> {
    let (mut designs, mut arrays, mut lenses) = (Vec::new(), Vec::new(), Vec::new());
    for p in paths {
        let (text, _, _) = aperture_io::design::read_text(p)?;
        if aperture_io::design::any::is_multiaperture(&text) {
            arrays.push(aperture_io::multiaperture::load(p)?);
        } else if aperture_io::lens::is_lens_design(&text) {
            let lens = aperture_io::lens::load(p)?;
            let d = report_design(&lens, &p.display().to_string())?;
            designs.push(d);
            lenses.push(lens);
        } else {
            designs.push(aperture_io::design::load(p)?);
        }
    }
    Ok((designs, arrays, lenses))
}

/// The scene of the EDOF search section when the first design's `[edof]`
/// names one (read here: the report library does no file I/O).
fn edof_scene(design: &Design) -> Result<Option<EdofScene>> {
    let Some(settings) = &design.edof else {
        return Ok(None);
    };
    let Some(path) = &settings.scene else {
        return Ok(None);
    };
    let sys = &design.system;
    let sample_m = sys.spectrum.reference_m * sys.f_number / sys.sampling.padding;
    Ok(Some(EdofScene {
        image: super::edof::load_scene(settings, sample_m, Default::default())?,
        note: path.display().to_string(),
    }))
}

pub fn run(a: &ReportArgs, max_memory_gb: f64, quiet: bool) -> Result<()> {
    // CASSI designs alone: the embedded imaging designs carry the other sections
    let (paths, cassi) = split_cassi(&a.designs)?;
    let spec = if paths.is_empty() {
        ReportSpec::embedded_defaults(max_memory_gb)?
    } else {
        let (designs, arrays, lenses) = load(&paths)?;
        let mut spec = ReportSpec::new(designs, arrays, max_memory_gb)?;
        spec.lenses = lenses;
        spec
    };
    let mut spec = spec;
    spec.cassi = cassi;
    spec.edof_scene = edof_scene(&spec.designs[0])?;
    let bar = Bar(
        if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(spec.steps())
        },
        Default::default(),
    );
    bar.0.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let page = build_report(&spec, Vec::new(), &bar)
        .map_err(|e| anyhow::anyhow!("building the report: {e}"))?;
    bar.0.finish_and_clear();
    if a.timings {
        print_timings(&bar.1.lock().map(|s| s.clone()).unwrap_or_default());
    }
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

/// Wall seconds of each stage (from its start to the next one's, the last
/// to now) on stderr, in page order.
fn print_timings(starts: &[(String, std::time::Instant)]) {
    let end = std::time::Instant::now();
    eprintln!("stage wall times (s):");
    for (k, (name, t)) in starts.iter().enumerate() {
        let next = starts.get(k + 1).map_or(end, |s| s.1);
        eprintln!("{:8.2}  {name}", next.duration_since(*t).as_secs_f64());
    }
}
