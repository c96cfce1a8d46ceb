//! "Systems as specified": one column per design (wavelengths, F, N, D,
//! pupil, phase terms, sampling, PSF sample, cutoff 1/(λN), detector). Its
//! entry of `report.json` is `designs`: each design's PSF and through-focus
//! summaries, as `aperture psf` and `aperture through-focus` write them.

use crate::html::{Block, Section};
use crate::results::DesignResult;
use crate::section::ReportSection;
use crate::ReportResult;
use aperture_workflows::psf::PsfSummary;
use aperture_workflows::through_focus::ThroughFocusSummary;
use serde::Serialize;

/// One design's entry of `designs` in `report.json`.
#[derive(Debug, Serialize)]
pub struct DesignEntry<'a> {
    /// Design name.
    pub name: &'a str,
    /// The summary of `aperture psf`.
    pub psf: &'a PsfSummary,
    /// The summary of `aperture through-focus` over the report's planes.
    pub through_focus: &'a ThroughFocusSummary,
}

/// The section.
///
/// # Errors
/// Serialising the summaries.
pub fn section(results: &[DesignResult]) -> ReportResult<ReportSection> {
    let header: Vec<String> = std::iter::once("quantity".to_string())
        .chain(results.iter().map(|r| r.design.name.clone()))
        .collect();
    let row = |name: &str, f: &dyn Fn(&DesignResult) -> String| -> Vec<String> {
        std::iter::once(name.to_string())
            .chain(results.iter().map(f))
            .collect()
    };
    let sys_rows = vec![
        row("wavelengths (nm)", &|r| {
            r.design
                .system
                .spectrum
                .wavelengths_m
                .iter()
                .map(|l| format!("{:.1}", l * 1e9))
                .collect::<Vec<_>>()
                .join(", ")
        }),
        row("focal length (mm)", &|r| {
            format!("{:.3}", r.design.system.focal_length_m * 1e3)
        }),
        row("f-number N = F/D", &|r| {
            format!("{:.3}", r.design.system.f_number)
        }),
        row("pupil width D (mm)", &|r| {
            format!("{:.3}", r.design.system.diameter_m() * 1e3)
        }),
        row("pupil shape", &|r| {
            r.design.system.pupil.aperture.name().to_string()
        }),
        row("phase terms", &|r| {
            let t: Vec<&str> = r
                .design
                .system
                .pupil
                .phase
                .iter()
                .map(|p| p.name())
                .collect();
            if t.is_empty() {
                "none".into()
            } else {
                t.join(" + ")
            }
        }),
        row("pupil samples × padding Q", &|r| {
            format!(
                "{} × {}",
                r.design.system.sampling.pupil_samples, r.design.system.sampling.padding
            )
        }),
        row("PSF sample (µm)", &|r| {
            format!("{:.4}", r.psf.psf.sample_um())
        }),
        row("cutoff 1/(λN) (cycles/mm)", &|r| {
            format!("{:.1}", r.design.system.cutoff_cyc_per_m() * 1e-3)
        }),
        row(
            "pixel pitch (µm), fill factor",
            &|r| match r.design.system.detector {
                Some(d) => format!("{:.2}, {:.2}", d.pixel_pitch_m * 1e6, d.fill_factor),
                None => "no detector".into(),
            },
        ),
    ];
    let section = Section {
        id: "systems".into(),
        title: "Systems as specified".into(),
        blocks: vec![Block::Table {
            header: header.clone(),
            rows: sys_rows,
        }],
    };
    let entries: Vec<DesignEntry> = results
        .iter()
        .map(|r| DesignEntry {
            name: &r.design.name,
            psf: &r.psf.summary,
            through_focus: &r.focus.summary,
        })
        .collect();
    ReportSection::with_json(section, Vec::new(), "designs", &entries)
}
