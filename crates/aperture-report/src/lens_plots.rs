//! The figures of a traced lens: spot diagrams with the Airy circle
//! (`spots.svg`), transverse ray fans (`ray_fans.svg`), the lens drawn with
//! its traced meridional rays (`layout.svg`, as Brady's Fig. 10.23), and the
//! lens-scale plot beside Lohmann's rule (`lens_scale.svg`, Fig. 10.24).

use crate::error::{ReportError, ReportResult};
use crate::plots::{ensure_font, line_chart_log_x_svg, line_chart_svg, Chart, Series};
use aperture_lens::prescription::Lens;
use aperture_workflows::lens::LensResult;
use aperture_workflows::lens_scale::LensScaleResult;
use plotters::prelude::*;

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn plot_error(chart: &str) -> impl Fn(String) -> ReportError + '_ {
    move |reason| ReportError::Plot {
        chart: chart.to_string(),
        reason,
    }
}

/// A colour for a wavelength: blue below 500 nm, green to 600 nm, red above.
fn wavelength_colour(nm: f64) -> RGBColor {
    if nm < 500.0 {
        COLOURS[0]
    } else if nm < 600.0 {
        COLOURS[1]
    } else {
        COLOURS[2]
    }
}

/// `spots.svg`, `ray_fans.svg` and `layout.svg` of a traced lens.
///
/// # Errors
/// The drawing backend's message.
pub fn lens_figures(r: &LensResult, lens: &Lens) -> ReportResult<Vec<(String, String)>> {
    Ok(vec![
        ("spots.svg".into(), spots_svg(r)?),
        ("ray_fans.svg".into(), fans_svg(r)?),
        ("layout.svg".into(), layout_svg(r, lens)?),
    ])
}

/// Spot diagrams, one panel per field (rows) and wavelength (columns), about
/// the chief ray, each with the Airy circle (radius 1.21967·λN at the
/// primary wavelength).
///
/// # Errors
/// The drawing backend's message.
pub fn spots_svg(r: &LensResult) -> ReportResult<String> {
    ensure_font();
    let fields: Vec<f64> = dedup(r.spot_points.iter().map(|s| s.field_deg));
    let waves: Vec<f64> = dedup(r.spot_points.iter().map(|s| s.wavelength_nm));
    let (panel, rows, cols) = (220u32, fields.len().max(1), waves.len().max(1));
    let mut svg = String::new();
    let title = "spot diagrams";
    let e = plot_error(title);
    {
        let root =
            SVGBackend::with_string(&mut svg, (panel * cols as u32, panel * rows as u32 + 30))
                .into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (top, body) = root.split_vertically(30);
        top.titled(
            &format!(
                "Spot diagrams about the chief ray; circle: Airy radius {:.2} µm",
                r.summary.airy_radius_um
            ),
            ("sans-serif", 16),
        )
        .map_err(|x| e(x.to_string()))?;
        let areas = body.split_evenly((rows, cols));
        for s in &r.spot_points {
            let i = fields.iter().position(|f| *f == s.field_deg).unwrap_or(0);
            let j = waves
                .iter()
                .position(|w| *w == s.wavelength_nm)
                .unwrap_or(0);
            let half = s.points_um.iter().fold(r.summary.airy_radius_um, |m, p| {
                m.max(p[0].abs()).max(p[1].abs())
            }) * 1.1;
            let mut ch = ChartBuilder::on(&areas[i * cols + j])
                .caption(
                    format!("{}°, {} nm", s.field_deg, s.wavelength_nm),
                    ("sans-serif", 13),
                )
                .margin(6)
                .x_label_area_size(22)
                .y_label_area_size(34)
                .build_cartesian_2d(-half..half, -half..half)
                .map_err(|x| e(x.to_string()))?;
            ch.configure_mesh()
                .disable_mesh()
                .x_labels(3)
                .y_labels(3)
                .label_style(("sans-serif", 10))
                .x_desc("x (µm)")
                .draw()
                .map_err(|x| e(x.to_string()))?;
            let col = wavelength_colour(s.wavelength_nm);
            ch.draw_series(
                s.points_um
                    .iter()
                    .map(|p| Circle::new((p[0], p[1]), 1, col.filled())),
            )
            .map_err(|x| e(x.to_string()))?;
            let a = r.summary.airy_radius_um;
            let ring = (0..=96).map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 96.0;
                (a * t.cos(), a * t.sin())
            });
            ch.draw_series(LineSeries::new(ring, BLACK.stroke_width(1)))
                .map_err(|x| e(x.to_string()))?;
        }
        root.present().map_err(|x| e(x.to_string()))?;
    }
    Ok(svg)
}

fn dedup(it: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for x in it {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

/// Tangential (εy against py) and sagittal (εx against px) fans per field at
/// the primary wavelength.
///
/// # Errors
/// The drawing backend's message.
pub fn fans_svg(r: &LensResult) -> ReportResult<String> {
    let mut series = Vec::new();
    for f in &r.fans {
        series.push(Series {
            label: format!("{}° tangential εy", f.field_deg),
            points: f.tangential_um.clone(),
            dashed: false,
        });
        series.push(Series {
            label: format!("{}° sagittal εx", f.field_deg),
            points: f.sagittal_um.clone(),
            dashed: true,
        });
    }
    let chart = Chart {
        title: format!(
            "Ray fans at {} nm (transverse aberration from the chief ray)",
            r.summary.primary_wavelength_nm
        ),
        x_label: "normalised pupil coordinate".into(),
        y_label: "transverse aberration (µm)".into(),
        series,
        markers: Vec::new(),
        log_y: false,
        y_range: None,
    };
    line_chart_svg(&chart, 720, 440)
}

/// The lens in the meridional section: each surface's sag profile over the
/// height its rays reach, and the traced rays coloured by field.
///
/// # Errors
/// The drawing backend's message.
pub fn layout_svg(r: &LensResult, lens: &Lens) -> ReportResult<String> {
    ensure_font();
    let title = "layout";
    let e = plot_error(title);
    let mut vertex = Vec::with_capacity(lens.surfaces.len());
    let mut z = 0.0;
    for s in &lens.surfaces {
        vertex.push(z);
        z += s.thickness_mm;
    }
    let (mut zmin, mut zmax, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0_f64);
    for (_, pts) in &r.layout_rays {
        for p in pts {
            zmin = zmin.min(p[0]);
            zmax = zmax.max(p[0]);
            ymax = ymax.max(p[1].abs());
        }
    }
    let ymax = ymax * 1.15 + 1e-9;
    let pad = 0.03 * (zmax - zmin);
    let width = 900u32;
    let height =
        ((width as f64) * (2.0 * ymax / (zmax - zmin + 2.0 * pad))).clamp(240.0, 700.0) as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let mut ch = ChartBuilder::on(&root)
            .caption(
                "Lens layout with traced meridional rays",
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d((zmin - pad)..(zmax + pad), -ymax..ymax)
            .map_err(|x| e(x.to_string()))?;
        ch.configure_mesh()
            .disable_mesh()
            .x_desc("z (mm)")
            .y_desc("y (mm)")
            .draw()
            .map_err(|x| e(x.to_string()))?;
        let fields = dedup(r.layout_rays.iter().map(|(f, _)| *f));
        for (f, pts) in &r.layout_rays {
            let k = fields.iter().position(|x| x == f).unwrap_or(0);
            let col = COLOURS[k % COLOURS.len()];
            ch.draw_series(LineSeries::new(
                pts.iter().map(|p| (p[0], p[1])),
                col.stroke_width(1),
            ))
            .map_err(|x| e(x.to_string()))?;
        }
        for (j, s) in lens.surfaces.iter().enumerate() {
            let h = r
                .layout_rays
                .iter()
                .filter_map(|(_, p)| p.get(j + 1))
                .fold(0.0_f64, |m, p| m.max(p[1].abs()))
                * 1.08;
            let (c, k1) = (s.curvature_per_mm, 1.0 + s.conic);
            let profile = (0..=60).filter_map(|q| {
                let y = -h + 2.0 * h * q as f64 / 60.0;
                let root = 1.0 - k1 * c * c * y * y;
                (root >= 0.0).then(|| (vertex[j] + c * y * y / (1.0 + root.sqrt()), y))
            });
            let colour = if j == lens.stop { RED } else { BLACK };
            ch.draw_series(LineSeries::new(profile, colour.stroke_width(2)))
                .map_err(|x| e(x.to_string()))?;
        }
        let zi = z;
        ch.draw_series(LineSeries::new(
            [(zi, -ymax), (zi, ymax)],
            BLACK.stroke_width(1),
        ))
        .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    Ok(svg)
}

/// Best-focus RMS spot against f-number, one curve per scale, with the Airy
/// radius (dashed), log–log; the caption gives the fitted exponent against
/// Lohmann's 1/3.
///
/// # Errors
/// The drawing backend's message.
pub fn lens_scale_svg(r: &LensScaleResult) -> ReportResult<String> {
    let scales = dedup(r.rows.iter().map(|x| x.scale));
    let mut series: Vec<Series> = scales
        .iter()
        .map(|&s| Series {
            label: format!("RMS spot, scale {s}"),
            points: r
                .rows
                .iter()
                .filter(|x| x.scale == s)
                .map(|x| (x.f_number, x.rms_best_um))
                .collect(),
            dashed: false,
        })
        .collect();
    series.push(Series {
        label: "Airy radius 1.22 λN".into(),
        points: r
            .rows
            .iter()
            .filter(|x| x.scale == scales[0])
            .map(|x| (x.f_number, x.airy_radius_um))
            .collect(),
        dashed: true,
    });
    let fit = r
        .exponent
        .map_or("no fit".to_string(), |p| format!("N* ∝ s^{p:.3}"));
    let chart = Chart {
        title: format!("Lens scale: {fit} (Lohmann 1/3)"),
        x_label: "f-number N".into(),
        y_label: "radius (µm)".into(),
        series,
        markers: Vec::new(),
        log_y: true,
        y_range: None,
    };
    line_chart_log_x_svg(&chart, 720, 460)
}
