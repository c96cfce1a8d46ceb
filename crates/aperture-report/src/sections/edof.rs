//! "Extended depth of field: restored quality": the restored PSNR of each
//! design against object distance, one Wiener filter per design built at
//! the focus distance, beside the clear lens stopped down to cover the range
//! ([`aperture_workflows::report_edof`]). Its entry of `report.json` is
//! `edof`.

use crate::html::{Block, Section};
use crate::plots::{line_chart_svg, Chart, Marker, Series};
use crate::section::ReportSection;
use crate::ReportResult;
use aperture::edof::study::QualityRow;
use aperture_workflows::report_edof::{self, EdofStudy};
use serde::Serialize;

/// One distance of a curve.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct EdofRow {
    /// Object distance, m.
    pub distance_m: f64,
    /// Its defocus, waves.
    pub w20_waves: f64,
    /// Restored PSNR, dB.
    pub psnr_db: f64,
    /// Restored mean SSIM.
    pub ssim: f64,
}

impl From<&QualityRow> for EdofRow {
    fn from(q: &QualityRow) -> Self {
        EdofRow {
            distance_m: q.distance_m,
            w20_waves: q.w20_waves,
            psnr_db: q.psnr_db,
            ssim: q.ssim,
        }
    }
}

/// One curve's entry of `edof` in `report.json`.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum EdofEntry {
    /// A computed curve with its worst case.
    Computed {
        /// Design name.
        design: String,
        /// Worst PSNR over the range, dB.
        worst_psnr_db: f64,
        /// Worst SSIM over the range.
        worst_ssim: f64,
        /// The curve.
        rows: Vec<EdofRow>,
    },
    /// A curve that was not computed, and why.
    NotComputed {
        /// Design name.
        design: String,
        /// Why.
        error: String,
    },
}

/// The section.
///
/// # Errors
/// Drawing the chart, serialising the entries.
pub fn section(edof: &EdofStudy) -> ReportResult<ReportSection> {
    let mut files = Vec::new();
    let mut edof_json = Vec::new();
    let mut series = Vec::new();
    let mut rows = Vec::new();
    let mut csv_text = String::from("design,distance_m,w20_waves,psnr_db,ssim\n");
    for c in &edof.curves {
        match &c.rows {
            Ok(r) => {
                series.push(Series {
                    label: c.name.clone(),
                    points: r.iter().map(|q| (q.distance_m, q.psnr_db)).collect(),
                    dashed: c.name.starts_with("clear stopped"),
                });
                for q in r {
                    csv_text.push_str(&format!(
                        "{},{:.6},{:.6},{:.4},{:.5}\n",
                        c.name, q.distance_m, q.w20_waves, q.psnr_db, q.ssim
                    ));
                }
                let (wp, ws) = c.worst().unwrap_or((f64::NAN, f64::NAN));
                rows.push(vec![c.name.clone(), format!("{wp:.2}"), format!("{ws:.3}")]);
                edof_json.push(EdofEntry::Computed {
                    design: c.name.clone(),
                    worst_psnr_db: wp,
                    worst_ssim: ws,
                    rows: r.iter().map(EdofRow::from).collect(),
                });
            }
            Err(e) => {
                rows.push(vec![
                    c.name.clone(),
                    "—".into(),
                    format!("not computed: {e}"),
                ]);
                edof_json.push(EdofEntry::NotComputed {
                    design: c.name.clone(),
                    error: e.to_string(),
                });
            }
        }
    }
    files.push(("edof.csv".into(), csv_text.into_bytes()));
    let chart = Chart {
        title: "Restored PSNR against object distance".into(),
        x_label: "object distance (m)".into(),
        y_label: "PSNR (dB)".into(),
        series,
        markers: vec![Marker {
            label: "focus and filter distance".into(),
            x: report_edof::FOCUS_M,
        }],
        log_y: false,
        y_range: None,
    };
    let section = Section {
        id: "edof".into(),
        title: "Extended depth of field: restored quality".into(),
        blocks: vec![
            Block::Text(format!("A {n}² Siemens star (32 spokes) at each object distance, lens focused at {f} m, the range spanning W20 = +2 … −2 waves; {px}; noise {fw} e⁻ full well, {rn} e⁻ read noise, {b}-bit, seeded. Each design is restored with ONE Wiener filter built for its PSF at the focus distance, with the scene's own spectrum as prior (the same oracle prior for every design). The stopped-down clear lens covers the range geometrically (C = Airy diameter at the design f-number) and collects (N0/N)² of the light. Pupil sampling of the study: {ps} samples. Whether coding beats stopping down depends on the light level (Cossairt, Gupta & Nayar, IEEE TIP 2013): see the noise-regime map in the next section.", n = report_edof::SCENE, f = report_edof::FOCUS_M, fw = report_edof::NOISE.0, rn = report_edof::NOISE.1, b = report_edof::NOISE.2, ps = edof.pupil_samples, px = edof.pixel_note)),
            Block::Figure { svg: line_chart_svg(&chart, 620, 380)?, caption: "Restored PSNR against object distance, one filter per design.".into(), data_file: Some("edof.csv".into()) },
            Block::Table { header: ["design", "worst PSNR over the range (dB)", "worst SSIM"].iter().map(|s| s.to_string()).collect(), rows },
        ],
    };
    ReportSection::with_json(section, files, "edof", &edof_json)
}
