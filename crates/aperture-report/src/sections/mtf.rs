//! "MTF at focus": the optical MTF along x and y up to the cutoff 1/(λN),
//! the diffraction limit of a clear circular pupil
//! (2/π)(arccos ν − ν√(1−ν²)) for reference, and with a detector the system
//! MTF (optical × pixel) and the detector Nyquist frequency.

use crate::html::{Block, Section};
use crate::plots::{line_chart_svg, Chart, Marker, Series};
use crate::results::DesignResult;
use crate::section::ReportSection;
use crate::ReportResult;
use aperture::analytic::circular_mtf;

/// The section (no entry of its own in `report.json`: the MTF values are in
/// each design's PSF summary under `designs`).
///
/// # Errors
/// Drawing a chart.
pub fn section(results: &[DesignResult]) -> ReportResult<ReportSection> {
    let mut files = Vec::new();
    let mut mtf_blocks = Vec::new();
    for r in results {
        let sl = r.psf.mtf.slices();
        let cutoff = r.psf.mtf.cutoff_cyc_per_m;
        let keep: Vec<usize> = (0..sl.freq_cyc_per_m.len())
            .filter(|k| sl.freq_norm[*k] <= 1.0 + 1e-9)
            .collect();
        let pts = |v: &[f64]| {
            keep.iter()
                .map(|k| (sl.freq_cyc_per_m[*k] * 1e-3, v[*k]))
                .collect::<Vec<_>>()
        };
        let mut series = vec![
            Series {
                label: "MTF x".into(),
                points: pts(&sl.x),
                dashed: false,
            },
            Series {
                label: "MTF y".into(),
                points: pts(&sl.y),
                dashed: false,
            },
        ];
        if r.design.system.pupil.aperture.is_circular()
            || r.design.system.pupil.aperture.name() == "circle"
        {
            series.push(Series {
                label: "diffraction limit (clear circle)".into(),
                points: keep
                    .iter()
                    .map(|k| (sl.freq_cyc_per_m[*k] * 1e-3, circular_mtf(sl.freq_norm[*k])))
                    .collect(),
                dashed: true,
            });
        }
        let mut markers = Vec::new();
        if let Some(d) = r.design.system.detector {
            series.push(Series {
                label: "system x (× pixel)".into(),
                points: keep
                    .iter()
                    .map(|k| {
                        (
                            sl.freq_cyc_per_m[*k] * 1e-3,
                            sl.x[*k] * d.mtf_1d(sl.freq_cyc_per_m[*k]),
                        )
                    })
                    .collect(),
                dashed: false,
            });
            if d.nyquist_cyc_per_m() < cutoff {
                markers.push(Marker {
                    label: format!("detector Nyquist {:.0}/mm", d.nyquist_cyc_per_m() * 1e-3),
                    x: d.nyquist_cyc_per_m() * 1e-3,
                });
            }
        }
        let chart = Chart {
            title: format!("{}: MTF at focus", r.design.name),
            x_label: "spatial frequency (cycles/mm)".into(),
            y_label: "MTF".into(),
            series,
            markers,
            log_y: false,
            y_range: Some((0.0, 1.05)),
        };
        let file = format!("mtf_{}.csv", r.file_name);
        files.push((file.clone(), r.psf.mtf_csv().into_bytes()));
        mtf_blocks.push(Block::Figure { svg: line_chart_svg(&chart, 520, 340)?, caption: format!("{}: optical MTF (1 at zero frequency) along x and y; cutoff 1/(λN) = {:.0} cycles/mm.", r.design.name, cutoff * 1e-3), data_file: Some(file) });
    }
    let section = Section {
        id: "mtf".into(),
        title: "MTF at focus".into(),
        blocks: vec![Block::Row(mtf_blocks)],
    };

    Ok(ReportSection::without_json(section, files))
}
