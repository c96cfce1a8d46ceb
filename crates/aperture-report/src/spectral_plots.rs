//! Spectral plots: spectra against wavelength (reconstructed and true
//! spectra at a few pixels), drawn with the report's line charts.

use crate::plots::{line_chart_svg, Chart, Series};
use crate::ReportResult;

/// One spectrum to draw.
#[derive(Debug, Clone)]
pub struct Spectrum {
    /// Legend label, e.g. `"(64, 80) reconstructed"`.
    pub label: String,
    /// One value per band.
    pub values: Vec<f64>,
    /// Dashed (e.g. the true spectrum).
    pub dashed: bool,
}

/// An SVG chart of `spectra` over the band centres `bands_nm`.
///
/// # Errors
/// As [`line_chart_svg`].
pub fn spectra_svg(title: &str, bands_nm: &[f64], spectra: &[Spectrum]) -> ReportResult<String> {
    let chart = Chart {
        title: title.to_string(),
        x_label: "wavelength (nm)".into(),
        y_label: "radiance (cube units)".into(),
        series: spectra
            .iter()
            .map(|s| Series {
                label: s.label.clone(),
                points: bands_nm
                    .iter()
                    .cloned()
                    .zip(s.values.iter().cloned())
                    .collect(),
                dashed: s.dashed,
            })
            .collect(),
        markers: Vec::new(),
        log_y: false,
        y_range: None,
    };
    line_chart_svg(&chart, 720, 420)
}
