//! Colour-mapped images of 2D arrays (PSFs on a log scale), encoded as PNG,
//! with the scale they were drawn on.

use crate::error::{ReportError, ReportResult};
use image::{ImageBuffer, Rgb};
use plotters::style::colors::colormaps::ViridisRGB;

/// A PNG of a log10-scaled array: `decades` below the peak map to the
/// bottom of the viridis colour map, the peak to its top.
///
/// # Errors
/// The encoder's message.
pub fn log_png(data: &[f64], rows: usize, cols: usize, decades: f64) -> ReportResult<Vec<u8>> {
    let peak = data.iter().cloned().fold(0.0, f64::max);
    let img: ImageBuffer<Rgb<u8>, Vec<u8>> =
        ImageBuffer::from_fn(cols as u32, rows as u32, |x, y| {
            let v = data[y as usize * cols + x as usize];
            let t = if peak > 0.0 && v > 0.0 {
                1.0 + (v / peak).log10() / decades
            } else {
                0.0
            };
            let c = ViridisRGB::get_color(t.clamp(0.0, 1.0) as f32);
            Rgb([c.0, c.1, c.2])
        });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| png_error(&e))?;
    Ok(out.into_inner())
}

/// A horizontal colour bar (PNG) of the viridis map, for the legend of [`log_png`].
///
/// # Errors
/// The encoder's message.
pub fn colorbar_png(width: u32, height: u32) -> ReportResult<Vec<u8>> {
    let img: ImageBuffer<Rgb<u8>, Vec<u8>> = ImageBuffer::from_fn(width, height, |x, _| {
        let c = ViridisRGB::get_color(x as f32 / (width.max(2) - 1) as f32);
        Rgb([c.0, c.1, c.2])
    });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| png_error(&e))?;
    Ok(out.into_inner())
}

/// An 8-bit grayscale PNG of an array on the linear scale `[lo, hi]` (black
/// to white; values outside are clipped), for image panels.
///
/// # Errors
/// The encoder's message, or `hi ≤ lo`.
pub fn gray_png(data: &[f64], rows: usize, cols: usize, lo: f64, hi: f64) -> ReportResult<Vec<u8>> {
    if hi.is_nan() || lo.is_nan() || hi <= lo || data.len() != rows * cols {
        return Err(ReportError::Image {
            what: format!("gray_png of {rows}×{cols}"),
            reason: format!(
                "range [{lo}, {hi}] is empty or the size differs from the {} samples given",
                data.len()
            ),
        });
    }
    let img: ImageBuffer<image::Luma<u8>, Vec<u8>> =
        ImageBuffer::from_fn(cols as u32, rows as u32, |x, y| {
            let v = data[y as usize * cols + x as usize];
            let t = if v.is_finite() {
                (v - lo) / (hi - lo)
            } else {
                0.0
            };
            image::Luma([(t.clamp(0.0, 1.0) * 255.0).round() as u8])
        });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| png_error(&e))?;
    Ok(out.into_inner())
}

fn png_error(e: &image::ImageError) -> ReportError {
    ReportError::Image {
        what: "PNG".into(),
        reason: e.to_string(),
    }
}
