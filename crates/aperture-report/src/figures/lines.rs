//! A panel of curves: an SVG line chart (the report's own, [`crate::plots`])
//! and the CSV of its data in long form (`series,x,y`).

use super::Rendered;
use crate::error::ReportResult;
use crate::plots::{line_chart_svg, Chart, Series};
use aperture_figures::LinePanel;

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
    let svg = line_chart_svg(&chart, SIZE.0, SIZE.1)?;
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
