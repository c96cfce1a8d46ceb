//! "Through focus": the Strehl ratio of every design against defocus W20
//! (waves at the pupil edge) and each design's MTF along x at its
//! frequencies against defocus. Its entry of `report.json` is
//! `w20_planes_waves`, the planes.

use crate::html::{Block, Section};
use crate::plots::{line_chart_svg, Chart, Series};
use crate::results::DesignResult;
use crate::section::ReportSection;
use crate::ReportResult;

/// The section.
///
/// # Errors
/// Drawing a chart.
pub fn section(results: &[DesignResult]) -> ReportResult<ReportSection> {
    let mut files = Vec::new();
    let mut tf_blocks = Vec::new();
    let strehl_chart = Chart {
        title: "Strehl ratio through focus".into(),
        x_label: "defocus W20 (waves at the pupil edge)".into(),
        y_label: "Strehl ratio".into(),
        series: results
            .iter()
            .map(|r| Series {
                label: r.design.name.clone(),
                points: r
                    .focus
                    .tf
                    .w20_waves
                    .iter()
                    .copied()
                    .zip(r.focus.tf.strehl.iter().copied())
                    .collect(),
                dashed: false,
            })
            .collect(),
        markers: vec![],
        log_y: false,
        y_range: Some((0.0, 1.05)),
    };
    let mut strehl_csv = String::from("w20_waves");
    for r in results {
        strehl_csv.push_str(&format!(",strehl_{}", r.file_name));
    }
    strehl_csv.push('\n');
    for (k, w) in results[0].focus.tf.w20_waves.iter().enumerate() {
        strehl_csv.push_str(&format!("{w:.6}"));
        for r in results {
            strehl_csv.push_str(&format!(
                ",{:.8e}",
                r.focus.tf.strehl.get(k).copied().unwrap_or(f64::NAN)
            ));
        }
        strehl_csv.push('\n');
    }
    files.push(("strehl_through_focus.csv".into(), strehl_csv.into_bytes()));
    tf_blocks.push(Block::Figure { svg: line_chart_svg(&strehl_chart, 520, 340)?, caption: "Strehl ratio (intensity at the chief-ray point over the aberration-free peak) against defocus.".into(), data_file: Some("strehl_through_focus.csv".into()) });
    for r in results {
        let series = r
            .focus
            .tf
            .frequencies_cyc_per_m
            .iter()
            .enumerate()
            .map(|(k, f)| Series {
                label: format!("{:.0} cycles/mm", f * 1e-3),
                points: r
                    .focus
                    .tf
                    .w20_waves
                    .iter()
                    .zip(&r.focus.tf.mtf_x)
                    .map(|(w, m)| (*w, m[k]))
                    .collect(),
                dashed: false,
            })
            .collect();
        let chart = Chart {
            title: format!("{}: MTF through focus", r.design.name),
            x_label: "defocus W20 (waves)".into(),
            y_label: "MTF along x".into(),
            series,
            markers: vec![],
            log_y: false,
            y_range: Some((0.0, 1.05)),
        };
        let file = format!("through_focus_{}.csv", r.file_name);
        files.push((file.clone(), r.focus.csv().into_bytes()));
        tf_blocks.push(Block::Figure {
            svg: line_chart_svg(&chart, 520, 340)?,
            caption: format!(
                "{}: MTF along x at the design's frequencies against defocus.",
                r.design.name
            ),
            data_file: Some(file),
        });
    }
    let section = Section {
        id: "through-focus".into(),
        title: "Through focus".into(),
        blocks: vec![Block::Row(tf_blocks)],
    };

    ReportSection::with_json(
        section,
        files,
        "w20_planes_waves",
        &results[0].focus.tf.w20_waves,
    )
}
