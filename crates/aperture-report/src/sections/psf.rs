//! "Point-spread functions": each design's PSF at focus on a log10 colour
//! scale over four decades below its peak, cropped to the region holding 99%
//! of the energy (at least ±16 λN), with the colour bar.

use crate::html::{Block, Section};
use crate::image_map::{colorbar_png, log_png};
use crate::results::DesignResult;
use crate::section::ReportSection;
use crate::ReportResult;

/// Decades of the log PSF images.
pub const DECADES: f64 = 4.0;

/// Central crop of a PSF holding 99% of its energy (with margin), at least ±16 λN.
fn crop(r: &DesignResult) -> (Vec<f64>, usize) {
    let p = &r.psf.psf;
    let m = p.grid.cols;
    let lam_n = p.reference_wavelength_m * p.f_number;
    let radius = (p.encircled_radius(0.99) * 1.3).max(16.0 * lam_n);
    let half = ((radius / p.grid.dx).ceil() as usize).min(m / 2);
    let c = m / 2;
    let (lo, n) = (c - half, (2 * half).min(m - (c - half)));
    let mut out = Vec::with_capacity(n * n);
    for i in lo..lo + n {
        for j in lo..lo + n {
            out.push(p.data[[i, j]]);
        }
    }
    (out, n)
}
/// The section (no entry of its own in `report.json`: the PSF summaries are
/// under `designs`).
///
/// # Errors
/// Encoding a PNG.
pub fn section(results: &[DesignResult]) -> ReportResult<ReportSection> {
    let mut files = Vec::new();
    let mut psf_blocks = Vec::new();
    for r in results {
        let (data, n) = crop(r);
        let png = log_png(&data, n, n, DECADES)?;
        let file = format!("psf_{}.png", r.file_name);
        files.push((file.clone(), png));
        let width_um = n as f64 * r.psf.psf.sample_um();
        psf_blocks.push(Block::Image {
            file,
            alt: format!("PSF of {}", r.design.name),
            caption: format!("{}: PSF at focus, central {:.1} µm × {:.1} µm ({n}² samples of {:.3} µm), log10 scale over {DECADES} decades below the peak; Strehl {:.4}.", r.design.name, width_um, width_um, r.psf.psf.sample_um(), r.psf.psf.strehl),
            width: 280,
        });
    }
    files.push(("colorbar.png".into(), colorbar_png(256, 16)?));
    let section = Section {
        id: "psf".into(),
        title: "Point-spread functions".into(),
        blocks: vec![
            Block::Row(psf_blocks),
            Block::Image {
                file: "colorbar.png".into(),
                alt: "colour scale".into(),
                caption: format!("Colour scale: left 10^-{DECADES} of the peak, right the peak."),
                width: 256,
            },
        ],
    };

    Ok(ReportSection::without_json(section, files))
}
