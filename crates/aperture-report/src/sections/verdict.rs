//! "Verdict": one row per design: the Strehl ratio at focus, the W20 width
//! with Strehl ≥ 0.8, the worst MTF at the common comparison frequency over
//! |W20| ≤ 1 wave, the worst restored PSNR of the EDOF study, the depth of
//! field at the hyperfocal focus, the light collected and the camera length.

use super::dof::{strehl_range, DofEntry};
use crate::html::{Block, Section};
use crate::results::{f3, f4, DesignResult};
use crate::section::ReportSection;
use crate::ReportResult;
use aperture_workflows::report_edof::EdofStudy;
use serde::Serialize;

/// One design's entry of `verdict` in `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct VerdictEntry {
    /// Design name.
    pub name: String,
    /// Strehl ratio at focus.
    pub strehl_at_focus: f64,
    /// Width of the W20 interval with Strehl ≥ 0.8, waves.
    pub strehl_0_8_w20_width_waves: Option<f64>,
    /// Smallest MTF along x at the comparison frequency over |W20| ≤ 1 wave.
    pub worst_mtf_within_1_wave: f64,
    /// The comparison frequency, cycles/mm.
    pub mtf_frequency_cyc_per_mm: f64,
    /// Worst restored PSNR over the EDOF range, dB.
    pub worst_restored_psnr_db: Option<f64>,
    /// Near limit of the depth of field at the hyperfocal focus, m.
    pub depth_of_field_near_m: Option<f64>,
    /// Transmitting pupil area relative to the first design's.
    pub light_collected_relative: f64,
    /// Camera length ≈ F, mm.
    pub camera_length_mm: f64,
}

/// The section, with one console line per design. The common comparison
/// frequency is the last of every design's list (appended by
/// [`crate::build::ReportSpec::new`]).
///
/// # Errors
/// Serialising the entries.
pub fn section(
    results: &[DesignResult],
    dof: &[DofEntry],
    edof: &EdofStudy,
) -> ReportResult<ReportSection> {
    let f_ref = results[0]
        .focus
        .tf
        .frequencies_cyc_per_m
        .last()
        .copied()
        .unwrap_or(f64::NAN);
    let mut verdict_rows = Vec::new();
    let mut verdict_json = Vec::new();
    let mut console = Vec::new();
    let light0 = pupil_light(&results[0]);
    for r in results {
        let s = &r.design.system;
        let worst = worst_mtf_within(r, 1.0);
        let range = strehl_range(&r.focus.tf.w20_waves, &r.focus.tf.strehl, 0.8);
        let light = pupil_light(r) / light0;
        // worst restored PSNR over the EDOF range (the Siemens-star study, one filter per design)
        let worst_psnr = edof
            .curves
            .iter()
            .find(|c| c.name == r.design.name)
            .and_then(|c| c.worst())
            .map(|w| w.0);
        // depth-of-field range: the hyperfocal near limit to infinity, as in the depth-of-field table
        let near = dof
            .iter()
            .find(|d| d.name == r.design.name)
            .map(|d| d.near_at_hyperfocal_m);
        verdict_rows.push(vec![
            r.design.name.clone(),
            f4(r.psf.psf.strehl),
            range.map(|(a, b)| f3(b - a)).unwrap_or_else(|| "—".into()),
            f4(worst),
            worst_psnr
                .map(|p| format!("{p:.2}"))
                .unwrap_or_else(|| "—".into()),
            near.map(|n| format!("{n:.2} m – ∞"))
                .unwrap_or_else(|| "—".into()),
            f3(light),
            format!("{:.1}", s.focal_length_m * 1e3),
        ]);
        verdict_json.push(VerdictEntry {
            name: r.design.name.clone(),
            strehl_at_focus: r.psf.psf.strehl,
            strehl_0_8_w20_width_waves: range.map(|(a, b)| b - a),
            worst_mtf_within_1_wave: worst,
            mtf_frequency_cyc_per_mm: f_ref * 1e-3,
            worst_restored_psnr_db: worst_psnr,
            depth_of_field_near_m: near,
            light_collected_relative: light,
            camera_length_mm: s.focal_length_m * 1e3,
        });
        console.push(format!("{:<16} Strehl {:.4}  Strehl≥0.8 over {} waves  worst MTF@{:.0}/mm within ±1 wave {:.4}", r.design.name, r.psf.psf.strehl, range.map(|(a, b)| f3(b - a)).unwrap_or_else(|| "—".into()), f_ref * 1e-3, worst));
    }
    let section = Section {
        id: "verdict".into(),
        title: "Verdict".into(),
        blocks: vec![
            Block::Table {
                header: ["design", "Strehl at focus", "W20 width with Strehl ≥ 0.8 (waves)", &format!("worst MTF at {:.0} cycles/mm over |W20| ≤ 1 wave", f_ref * 1e-3), "worst restored PSNR over the EDOF range (dB)", "depth of field at the hyperfocal focus", "light collected (relative)", "camera length ≈ F (mm)"].iter().map(|s| s.to_string()).collect(),
                rows: verdict_rows,
            },
            Block::Text("Coded pupils (cubic, log asphere) trade peak contrast for contrast that holds through focus; their images need restoration: the EDOF sections below give the restored quality against object distance, the searched masks, the stopped-down alternative and the noise regimes where each wins.".into()),
        ],
    };

    let mut out = ReportSection::with_json(section, Vec::new(), "verdict", &verdict_json)?;
    out.console = console;
    Ok(out)
}

/// Light collected: the transmitting pupil area (m²), which for equal focal
/// lengths and object distances sets the flux on the detector.
fn pupil_light(r: &DesignResult) -> f64 {
    let s = &r.design.system;
    let n = s.sampling.pupil_samples;
    let dx = s.diameter_m() / n as f64;
    s.pupil.sample(n, s.diameter_m()).energy() * dx * dx
}

/// Smallest MTF along x at the common comparison frequency (the last of the
/// list) over the planes with |W20| ≤ `w_max`.
fn worst_mtf_within(r: &DesignResult, w_max: f64) -> f64 {
    r.focus
        .tf
        .w20_waves
        .iter()
        .zip(&r.focus.tf.mtf_x)
        .filter(|(w, _)| w.abs() <= w_max + 1e-12)
        .filter_map(|(_, m)| m.last().copied())
        .fold(f64::INFINITY, f64::min)
}
