//! The report's "PSF against defocus" section (Brady §10.2, Figs. 10.4–10.5):
//! for each design, PSFs at a few defocus planes side by side, the x–z
//! cross section of the 3D PSF (the row through the axis, plane by plane,
//! from the through-focus stack) and the on-axis intensity against W20 with
//! its max/min ratio over the range.

use crate::html::{Block, Section};
use crate::image_map::log_png;
use crate::plots::{line_chart_svg, Chart, Series};
use crate::results::DesignResult;
use crate::section::ReportSection;
use crate::ReportResult;
use serde::Serialize;

/// Decades of the log images.
const DECADES: f64 = 4.0;

/// Half-range of W20 (waves) over which the on-axis variation is reported:
/// the ±1.5-wave local-focus range of the embedded log-asphere design.
pub const ON_AXIS_HALF_RANGE_WAVES: f64 = 1.5;

/// One design's entry of `psf_against_defocus` in `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct OnAxisEntry {
    /// Design name.
    pub name: String,
    /// Largest on-axis intensity over |W20| ≤ the half range.
    pub on_axis_max: f64,
    /// Smallest.
    pub on_axis_min: f64,
    /// Their ratio (`null` when the minimum is zero).
    pub max_over_min: Option<f64>,
    /// The half range, waves.
    pub half_range_waves: f64,
}

/// Half-width of the shown window in samples: 16 λN or the PSF grid.
fn half_width(r: &DesignResult) -> usize {
    let g = &r.focus.tf.grid;
    let lam_n = r.psf.psf.reference_wavelength_m * r.psf.psf.f_number;
    ((16.0 * lam_n / g.dx).ceil() as usize)
        .min(g.cols / 2)
        .max(4)
}

/// The x–z cross section of one design and its PSFs at five planes, with
/// their PNG files.
fn images(r: &DesignResult, files: &mut Vec<(String, Vec<u8>)>) -> ReportResult<Block> {
    let tf = &r.focus.tf;
    let m = tf.grid.cols;
    let plane = m * m;
    let planes = tf.w20_waves.len();
    let half = half_width(r);
    let (c, lo) = (m / 2, m / 2 - half);
    let w = 2 * half;
    // x–z: the central row of every plane
    let mut xz = Vec::with_capacity(planes * w);
    for p in 0..planes {
        let row0 = p * plane + c * m;
        xz.extend_from_slice(&tf.stack[row0 + lo..row0 + lo + w]);
    }
    let file = format!("xz_{}.png", r.file_name);
    files.push((file.clone(), log_png(&xz, planes, w, DECADES)?));
    // PSFs at five planes
    let mut strip = Vec::new();
    for target in [-2.0, -1.0, 0.0, 1.0, 2.0] {
        let Some(p) = (0..planes).min_by(|a, b| {
            (tf.w20_waves[*a] - target)
                .abs()
                .total_cmp(&(tf.w20_waves[*b] - target).abs())
        }) else {
            continue;
        };
        let mut img = Vec::with_capacity(w * w);
        for i in lo..lo + w {
            let start = p * plane + i * m + lo;
            img.extend_from_slice(&tf.stack[start..start + w]);
        }
        let f = format!("psf_{}_w20_{:+.1}.png", r.file_name, tf.w20_waves[p])
            .replace('+', "p")
            .replace('-', "m");
        files.push((f.clone(), log_png(&img, w, w, DECADES)?));
        strip.push(Block::Image {
            file: f,
            alt: format!("{} PSF at W20 = {:+.2}", r.design.name, tf.w20_waves[p]),
            caption: format!("W20 = {:+.2}", tf.w20_waves[p]),
            width: 110,
        });
    }
    Ok(Block::Row(vec![
        Block::Image {
            file,
            alt: format!("x–z cross section of {}", r.design.name),
            caption: format!(
                "{}: x–z cross section ({planes} planes × {w} samples of {:.3} µm)",
                r.design.name,
                tf.grid.dx * 1e6
            ),
            width: 220,
        },
        Block::Row(strip),
    ]))
}

/// The section.
///
/// # Errors
/// Encoding an image, drawing the chart, serialising the entries.
pub fn section(results: &[DesignResult]) -> ReportResult<ReportSection> {
    let mut files = Vec::new();
    let mut blocks = vec![Block::Text(format!(
        "Each row of an x–z image is the PSF's row through the axis at one defocus plane (W20 from {:+.1} to {:+.1} waves, top to bottom; W20 = Δz/(8N²), positive for nearer objects), log10 over {DECADES} decades below the image's peak, ±16 λN wide. The on-axis intensity is the PSF's value at the chief-ray point relative to the aberration-free peak of the same pupil amplitude (the Strehl ratio of each plane). A clear lens's on-axis intensity falls to zero at W20 = ±1 wave; an EDOF pupil trades peak for constancy (compare max/min over |W20| ≤ {ON_AXIS_HALF_RANGE_WAVES} waves).",
        results[0].focus.tf.w20_waves.first().copied().unwrap_or(0.0),
        results[0].focus.tf.w20_waves.last().copied().unwrap_or(0.0),
    ))];
    let mut series = Vec::new();
    let mut rows = Vec::new();
    let mut json_rows = Vec::new();
    let mut csv = String::from("design,w20_waves,on_axis_relative\n");
    for r in results {
        blocks.push(images(r, &mut files)?);
        // on-axis intensity = Strehl of each plane
        let tf = &r.focus.tf;
        let pts: Vec<(f64, f64)> = tf
            .w20_waves
            .iter()
            .copied()
            .zip(tf.strehl.iter().copied())
            .collect();
        for (w20, s) in &pts {
            csv.push_str(&format!("{},{w20:.6},{s:.6e}\n", r.design.name));
        }
        let inside: Vec<f64> = pts
            .iter()
            .filter(|p| p.0.abs() <= ON_AXIS_HALF_RANGE_WAVES + 1e-9)
            .map(|p| p.1)
            .collect();
        let max = inside.iter().cloned().fold(0.0, f64::max);
        let min = inside.iter().cloned().fold(f64::INFINITY, f64::min);
        let ratio = if min > 0.0 { max / min } else { f64::INFINITY };
        rows.push(vec![
            r.design.name.clone(),
            format!("{max:.4}"),
            format!("{min:.3e}"),
            if ratio.is_finite() {
                format!("{ratio:.1}")
            } else {
                "∞".into()
            },
        ]);
        json_rows.push(OnAxisEntry {
            name: r.design.name.clone(),
            on_axis_max: max,
            on_axis_min: min,
            max_over_min: ratio.is_finite().then_some(ratio),
            half_range_waves: ON_AXIS_HALF_RANGE_WAVES,
        });
        series.push(Series {
            label: r.design.name.clone(),
            points: pts,
            dashed: false,
        });
    }
    let chart = Chart {
        title: "On-axis intensity against defocus".into(),
        x_label: "W20 (waves)".into(),
        y_label: "on-axis intensity / aberration-free peak".into(),
        series,
        markers: vec![],
        log_y: true,
        y_range: None,
    };
    blocks.push(Block::Figure {
        svg: line_chart_svg(&chart, 620, 360)?,
        caption: "On-axis intensity (Strehl ratio of each plane), log scale.".into(),
        data_file: Some("on_axis.csv".into()),
    });
    blocks.push(Block::Table {
        header: [
            "design",
            &format!("max over |W20| ≤ {ON_AXIS_HALF_RANGE_WAVES}"),
            "min",
            "max / min",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows,
    });
    files.push(("on_axis.csv".into(), csv.into_bytes()));
    let section = Section {
        id: "psf-defocus".into(),
        title: "PSF against defocus and the x–z cross section".into(),
        blocks,
    };
    let mut out = ReportSection::with_json(section, files, "psf_against_defocus", &json_rows)?;
    out.after = Some("through-focus");
    Ok(out)
}
