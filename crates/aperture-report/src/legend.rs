//! Where a chart's legend goes: the corner of the plot area that hides the
//! least of the data. The legend box is estimated from its entries (one
//! line of 12-px text per curve, marker and point mark) and each corner
//! scored by the samples of curves and vertical markers and the point marks
//! that fall inside it (marks
//! count eight times: a hidden mark is a lost design). Ties keep the order
//! upper right, upper left, lower right, lower left.

use crate::plots::{Chart, PointMark};
use plotters::chart::SeriesLabelPosition;

/// The plot's axes and pixel size, as the chart is drawn.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    /// x range.
    pub x: (f64, f64),
    /// y range.
    pub y: (f64, f64),
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Plot area in pixels (width, height), axes' label areas excluded.
    pub plot_px: (f64, f64),
}

impl Frame {
    /// The frame of a chart drawn on `root_px` (width, height) pixels with
    /// axes `(x0, x1, y0, y1)`: the plot area is the root less the label
    /// areas (60 px left, 42 px below), the margins (12 px a side) and the
    /// caption (about 22 px), as `plots::draw` lays them out.
    pub fn of_chart(
        root_px: (u32, u32),
        (x0, x1, y0, y1): (f64, f64, f64, f64),
        log_x: bool,
        log_y: bool,
    ) -> Self {
        Frame {
            x: (x0, x1),
            y: (y0, y1),
            log_x,
            log_y,
            plot_px: (
                (root_px.0 as f64 - 60.0 - 24.0).max(1.0),
                (root_px.1 as f64 - 42.0 - 24.0 - 22.0).max(1.0),
            ),
        }
    }

    /// `(x, y)` as fractions of the plot area, `(0, 0)` at the lower left;
    /// `None` for a point the chart does not draw.
    fn unit(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        let along = |v: f64, (a, b): (f64, f64), log: bool| {
            if log {
                (v > 0.0 && a > 0.0).then(|| (v.ln() - a.ln()) / (b.ln() - a.ln()))
            } else {
                Some((v - a) / (b - a))
            }
        };
        let (u, w) = (along(x, self.x, self.log_x)?, along(y, self.y, self.log_y)?);
        (u.is_finite() && w.is_finite()).then_some((u, w))
    }
}

/// Samples per curve segment when scoring a corner.
const SAMPLES_PER_SEGMENT: usize = 8;
/// Weight of one point mark against one curve sample.
const MARK_WEIGHT: usize = 8;

/// The corner for the legend of `chart` with `marks`, drawn in `frame`.
pub fn corner(chart: &Chart, marks: &[PointMark], frame: &Frame) -> SeriesLabelPosition {
    let labels = chart
        .series
        .iter()
        .map(|s| s.label.chars().count())
        .chain(chart.markers.iter().map(|m| m.label.chars().count()))
        .chain(marks.iter().map(|m| m.label.chars().count()));
    let (entries, longest) = labels.fold((0usize, 0usize), |(n, l), c| (n + 1, l.max(c)));
    // plotters' legend: a 20-px sample, 12-px text (about 6.5 px a character), margins
    let w = ((longest as f64 * 6.5 + 40.0) / frame.plot_px.0).min(1.0);
    let h = ((entries as f64 * 16.0 + 14.0) / frame.plot_px.1).min(1.0);
    let mut samples: Vec<(f64, f64)> = Vec::new();
    for s in &chart.series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter_map(|(x, y)| frame.unit(*x, *y))
            .collect();
        for pair in pts.windows(2) {
            let ((u0, v0), (u1, v1)) = (pair[0], pair[1]);
            for k in 0..SAMPLES_PER_SEGMENT {
                let t = k as f64 / SAMPLES_PER_SEGMENT as f64;
                samples.push((u0 + t * (u1 - u0), v0 + t * (v1 - v0)));
            }
        }
        if let Some(last) = pts.last() {
            samples.push(*last);
        }
    }
    // vertical markers (a Nyquist frequency, a nominal value) run top to bottom
    for m in &chart.markers {
        if let Some((u, _)) = frame.unit(m.x, frame.y.0.max(f64::MIN_POSITIVE)) {
            samples.extend(
                (0..=4 * SAMPLES_PER_SEGMENT)
                    .map(|k| (u, k as f64 / (4 * SAMPLES_PER_SEGMENT) as f64)),
            );
        }
    }
    let mark_points: Vec<(f64, f64)> = marks.iter().filter_map(|m| frame.unit(m.x, m.y)).collect();
    let candidates = [
        (
            SeriesLabelPosition::UpperRight,
            (1.0 - w, 1.0),
            (1.0 - h, 1.0),
        ),
        (SeriesLabelPosition::UpperLeft, (0.0, w), (1.0 - h, 1.0)),
        (SeriesLabelPosition::LowerRight, (1.0 - w, 1.0), (0.0, h)),
        (SeriesLabelPosition::LowerLeft, (0.0, w), (0.0, h)),
    ];
    let inside = |(u, v): &(f64, f64), (u0, u1): (f64, f64), (v0, v1): (f64, f64)| {
        *u >= u0 && *u <= u1 && *v >= v0 && *v <= v1
    };
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, us, vs) in candidates {
        let hidden = samples.iter().filter(|p| inside(p, us, vs)).count()
            + MARK_WEIGHT * mark_points.iter().filter(|p| inside(p, us, vs)).count();
        if hidden < best.0 {
            best = (hidden, pos);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plots::Series;

    fn chart(points: Vec<(f64, f64)>) -> Chart {
        Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series {
                label: "rising".into(),
                points,
                dashed: false,
            }],
            markers: Vec::new(),
            log_y: false,
            y_range: None,
        }
    }

    fn frame() -> Frame {
        Frame {
            x: (0.0, 1.0),
            y: (0.0, 1.0),
            log_x: false,
            log_y: false,
            plot_px: (560.0, 300.0),
        }
    }

    fn name(p: SeriesLabelPosition) -> String {
        format!("{p:?}")
    }

    #[test]
    fn the_legend_avoids_the_curve() {
        // a curve rising to the upper right leaves the upper left free
        let rising = chart(
            (0..=20)
                .map(|k| (k as f64 / 20.0, k as f64 / 20.0))
                .collect(),
        );
        assert_eq!(name(corner(&rising, &[], &frame())), "UpperLeft");
        // a curve high on the left and falling leaves the upper right free
        let falling = chart(
            (0..=20)
                .map(|k| (k as f64 / 20.0, 1.0 - k as f64 / 20.0))
                .collect(),
        );
        assert_eq!(name(corner(&falling, &[], &frame())), "UpperRight");
        // a flat curve along the top: one of the lower corners
        let top = chart((0..=20).map(|k| (k as f64 / 20.0, 0.97)).collect());
        assert_eq!(name(corner(&top, &[], &frame())), "LowerRight");
    }
}
