//! A panel of x–z maps: each map as a PNG (viridis; rows flipped so that
//! the vertical axis increases upwards), an SVG with plotters axes in units
//! around each image (the SVG links the PNG beside it) and a colour bar as
//! the legend, one composite PNG of all the maps side by side, and each
//! map's array for `.npy`.

use super::Rendered;
use crate::error::{ReportError, ReportResult};
use aperture_figures::{Map, MapPanel, MapScale};
use image::{ImageBuffer, Rgb};
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

/// Width of one map's chart and of the SVG's height, pixels.
const MAP_W: u32 = 250;
const CHART_H: u32 = 260;
const BAR_H: u32 = 64;
/// White columns between maps in the composite PNG.
const GAP: u32 = 6;

/// Position on the colour scale, 0 (bottom) to 1 (top), of `v` for a map whose peak is `peak`.
pub fn scale_position(v: f64, peak: f64, scale: MapScale) -> f64 {
    let t = match scale {
        MapScale::Log { decades } => {
            if peak > 0.0 && v > 0.0 {
                1.0 + (v / peak).log10() / decades
            } else {
                0.0
            }
        }
        MapScale::Linear { lo, hi } => (v - lo) / (hi - lo),
    };
    if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

fn colour(t: f64) -> Rgb<u8> {
    let c = ViridisRGB::get_color(t as f32);
    Rgb([c.0, c.1, c.2])
}

/// The RGB pixels of a map, top row = largest row coordinate.
fn pixels(m: &Map, scale: MapScale) -> ImageBuffer<Rgb<u8>, Vec<u8>> {
    let (rows, cols) = m.values.dim();
    let peak = m.values.iter().cloned().fold(0.0, f64::max);
    ImageBuffer::from_fn(cols as u32, rows as u32, |x, y| {
        colour(scale_position(
            m.values[[rows - 1 - y as usize, x as usize]],
            peak,
            scale,
        ))
    })
}

fn encode(img: &ImageBuffer<Rgb<u8>, Vec<u8>>, what: &str) -> ReportResult<Vec<u8>> {
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| ReportError::Image {
            what: what.to_string(),
            reason: e.to_string(),
        })?;
    Ok(out.into_inner())
}

/// All the maps side by side, top-aligned, white between and below.
fn composite(maps: &[ImageBuffer<Rgb<u8>, Vec<u8>>]) -> ImageBuffer<Rgb<u8>, Vec<u8>> {
    let w: u32 = maps.iter().map(|m| m.width()).sum::<u32>() + GAP * (maps.len().max(1) as u32 - 1);
    let h = maps.iter().map(|m| m.height()).max().unwrap_or(1);
    let mut out = ImageBuffer::from_pixel(w.max(1), h, Rgb([255, 255, 255]));
    let mut x0 = 0;
    for m in maps {
        for (x, y, p) in m.enumerate_pixels() {
            out.put_pixel(x0 + x, y, *p);
        }
        x0 += m.width() + GAP;
    }
    out
}

fn bounds(v: &[f64]) -> (f64, f64) {
    let lo = v.first().copied().unwrap_or(0.0);
    let hi = v.last().copied().unwrap_or(1.0);
    if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, lo + 0.5)
    }
}

/// Tick labels of the colour bar: bottom, middle, top.
fn bar_labels(scale: MapScale) -> [String; 3] {
    match scale {
        MapScale::Log { decades } => [
            format!("−{decades}"),
            format!("−{}", decades / 2.0),
            "0".into(),
        ],
        MapScale::Linear { lo, hi } => [
            format!("{lo}"),
            format!("{}", 0.5 * (lo + hi)),
            format!("{hi}"),
        ],
    }
}

/// A rectangle in pixels: left, top, width, height.
type PixelRect = (i32, i32, i32, i32);

/// Draws the axes of every map and the colour bar; returns the SVG and the
/// pixel rectangles `(x, y, w, h)` of the plotting areas.
fn axes_svg(p: &MapPanel) -> ReportResult<(String, Vec<PixelRect>)> {
    crate::plots::ensure_font();
    let k = p.maps.len().max(1) as u32;
    let size = (MAP_W * k, CHART_H + BAR_H);
    let e = |err: DrawingAreaErrorKind<std::io::Error>| ReportError::Plot {
        chart: p.title.clone(),
        reason: err.to_string(),
    };
    let mut svg = String::new();
    let mut rects = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let (top, bar) = root.split_vertically(CHART_H);
        for (area, m) in top.split_evenly((1, k as usize)).iter().zip(&p.maps) {
            let (x0, x1) = bounds(&m.x);
            let (y0, y1) = bounds(&m.y);
            let mut ctx = ChartBuilder::on(area)
                .caption(&m.label, ("sans-serif", 14))
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(48)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(e)?;
            ctx.configure_mesh()
                .disable_mesh()
                .x_desc(p.x.label())
                .y_desc(p.y.label())
                .x_labels(5)
                .y_labels(5)
                .label_style(("sans-serif", 11))
                .axis_desc_style(("sans-serif", 12))
                .draw()
                .map_err(e)?;
            let (xr, yr) = ctx.plotting_area().get_pixel_range();
            rects.push((xr.start, yr.start, xr.end - xr.start, yr.end - yr.start));
        }
        // the colour bar: the legend of the maps
        let (w, _) = bar.dim_in_pixel();
        let (bx0, bx1) = (w as i32 / 4, 3 * w as i32 / 4);
        let (by0, by1) = (CHART_H as i32 + 8, CHART_H as i32 + 24);
        let steps = 120;
        for s in 0..steps {
            let xa = bx0 + (bx1 - bx0) * s / steps;
            let xb = bx0 + (bx1 - bx0) * (s + 1) / steps;
            let c = ViridisRGB::get_color(s as f32 / (steps - 1) as f32);
            root.draw(&Rectangle::new(
                [(xa, by0), (xb + 1, by1)],
                RGBColor(c.0, c.1, c.2).filled(),
            ))
            .map_err(e)?;
        }
        let font = ("sans-serif", 12).into_font();
        for (i, label) in bar_labels(p.scale).iter().enumerate() {
            let x = bx0 + (bx1 - bx0) * i as i32 / 2 - 8;
            root.draw(&Text::new(label.clone(), (x, by1 + 4), font.clone()))
                .map_err(e)?;
        }
        root.draw(&Text::new(p.colour.label(), (bx0, by1 + 22), font))
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok((svg, rects))
}

/// File name of map `k` (from 1) of a panel.
pub fn map_file(stem: &str, k: usize) -> String {
    format!("{stem}_map{k}")
}

/// Renders the panel.
///
/// # Errors
/// Drawing or encoding.
pub(crate) fn render(p: &MapPanel) -> ReportResult<Rendered> {
    let (mut svg, rects) = axes_svg(p)?;
    let mut files = Vec::new();
    let mut arrays = Vec::new();
    let mut images = Vec::new();
    let mut links = String::new();
    for (k, (m, r)) in p.maps.iter().zip(&rects).enumerate() {
        let name = map_file(&p.stem, k + 1);
        let img = pixels(m, p.scale);
        files.push((format!("{name}.png"), encode(&img, &name)?));
        images.push(img);
        arrays.push((format!("{name}.npy"), m.values.clone()));
        links.push_str(&format!(
            "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" href=\"{name}.png\"/>\n",
            r.0, r.1, r.2, r.3
        ));
    }
    let at = svg.rfind("</svg>").unwrap_or(svg.len());
    svg.insert_str(at, &links);
    files.push((
        format!("{}.png", p.stem),
        encode(&composite(&images), &p.stem)?,
    ));
    files.push((format!("{}.svg", p.stem), svg.clone().into_bytes()));
    Ok(Rendered {
        svg,
        files,
        arrays,
        data_file: format!("{}.npy", map_file(&p.stem, 1)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_scale_positions() {
        let s = MapScale::Log { decades: 3.0 };
        assert_eq!(scale_position(1.0, 1.0, s), 1.0);
        assert!((scale_position(1e-3, 1.0, s)).abs() < 1e-12);
        assert!((scale_position(10f64.powf(-1.5), 1.0, s) - 0.5).abs() < 1e-12);
        assert_eq!(scale_position(0.0, 1.0, s), 0.0);
        assert_eq!(
            scale_position(f64::NAN, 1.0, MapScale::Linear { lo: 0.0, hi: 1.0 }),
            0.0
        );
        assert_eq!(
            scale_position(0.25, 9.0, MapScale::Linear { lo: 0.0, hi: 0.5 }),
            0.5
        );
    }
}
