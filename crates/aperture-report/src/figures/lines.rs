//! A panel of curves: an SVG line chart (the report's own, [`crate::plots`])
//! and the CSV of its data in long form (`series,x,y`).

use super::Rendered;
use crate::error::ReportResult;
use crate::plots::{line_chart_svg, Chart, Series};
use aperture_figures::LinePanel;
use plotters::prelude::*;

/// Colours of the series of a scatter panel.
const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// A square chart with equal axes: dot series (spot diagrams) and curves
/// (dashed grey for references), with a legend.
fn scatter_svg(p: &LinePanel) -> ReportResult<String> {
    crate::plots::ensure_font();
    let e = |err: DrawingAreaErrorKind<std::io::Error>| crate::ReportError::Plot {
        chart: p.title.clone(),
        reason: err.to_string(),
    };
    let r = p
        .series
        .iter()
        .flat_map(|s| s.x.iter().chain(&s.y))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(1e-9)
        * 1.1;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (SIZE.0, SIZE.0)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let mut ctx = ChartBuilder::on(&root)
            .caption(&p.title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(56)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(e)?;
        ctx.configure_mesh()
            .x_desc(p.x.label())
            .y_desc(p.y.label())
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 13))
            .draw()
            .map_err(e)?;
        for (i, s) in p.series.iter().enumerate() {
            let pts = s.x.iter().copied().zip(s.y.iter().copied());
            if s.points {
                let c = COLOURS[i % COLOURS.len()];
                ctx.draw_series(pts.map(|q| Circle::new(q, 2, c.filled())))
                    .map_err(e)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
            } else {
                let c = if s.dashed {
                    BLACK.mix(0.6)
                } else {
                    COLOURS[i % COLOURS.len()].mix(1.0)
                };
                ctx.draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))
                    .map_err(e)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
        }
        ctx.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    Ok(svg)
}

/// Chart size in pixels.
const SIZE: (u32, u32) = (540, 420);

/// The CSV of a panel: one row per point, with the series label quoted.
pub fn csv(p: &LinePanel) -> String {
    let mut out = format!("series,{},{}\n", column(&p.x.label()), column(&p.y.label()));
    for s in &p.series {
        let label = s.label.replace('"', "'");
        for (x, y) in s.x.iter().zip(&s.y) {
            out.push_str(&format!("\"{label}\",{x:.9e},{y:.9e}\n"));
        }
    }
    out
}

fn column(label: &str) -> String {
    format!("\"{}\"", label.replace('"', "'"))
}

/// Renders the panel.
///
/// # Errors
/// The plotting backend's message.
pub(crate) fn render(p: &LinePanel) -> ReportResult<Rendered> {
    let chart = Chart {
        title: p.title.clone(),
        x_label: p.x.label(),
        y_label: p.y.label(),
        series: p
            .series
            .iter()
            .map(|s| Series {
                label: s.label.clone(),
                points: s.x.iter().copied().zip(s.y.iter().copied()).collect(),
                dashed: s.dashed,
            })
            .collect(),
        markers: vec![],
        log_y: p.log_y,
        y_range: None,
    };
    let svg = if p.series.iter().any(|s| s.points) {
        scatter_svg(p)?
    } else {
        line_chart_svg(&chart, SIZE.0, SIZE.1)?
    };
    let data_file = format!("{}.csv", p.stem);
    Ok(Rendered {
        files: vec![
            (format!("{}.svg", p.stem), svg.clone().into_bytes()),
            (data_file.clone(), csv(p).into_bytes()),
        ],
        svg,
        arrays: vec![],
        data_file,
    })
}
