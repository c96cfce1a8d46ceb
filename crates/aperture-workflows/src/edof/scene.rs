//! The study's scene when no image is given: a synthetic target drawn on
//! the study's pixel grid; and the check every scene passes.

use crate::{WorkflowError, WorkflowResult};
use aperture::imaging::targets::{point_grid, siemens_star, slanted_edge, usaf_bars, PointShape};
use ndarray::Array2;
use serde::Serialize;

/// A synthetic target (`edof.target`, `--target`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "snake_case")
)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// A 32-spoke Siemens star of radius 0.45 of the side.
    #[default]
    SiemensStar,
    /// An edge slanted by 5°, from 0.2 to 0.8 of the full well.
    SlantedEdge,
    /// The USAF-1951 element whose bar width is four samples.
    Bars,
    /// A grid of single-pixel points every 16 samples.
    Points,
}

impl Target {
    /// Every target.
    pub const ALL: [Target; 4] = [
        Target::SiemensStar,
        Target::SlantedEdge,
        Target::Bars,
        Target::Points,
    ];

    /// The name in `edof.target`.
    pub fn as_str(self) -> &'static str {
        match self {
            Target::SiemensStar => "siemens_star",
            Target::SlantedEdge => "slanted_edge",
            Target::Bars => "bars",
            Target::Points => "points",
        }
    }

    /// The target on an `n × n` grid of pitch `sample_m`, clipped to
    /// `[0, 1]` (full-well fractions).
    ///
    /// # Errors
    /// The core's errors for a grid the target cannot be drawn on.
    pub fn render(self, n: usize, sample_m: f64) -> WorkflowResult<Array2<f64>> {
        let t = match self {
            Target::SiemensStar => {
                siemens_star(n, sample_m, 32, 0.45 * n as f64 * sample_m, 4)?.data
            }
            Target::SlantedEdge => slanted_edge(n, sample_m, 5.0, 0.2, 0.8)?.data,
            Target::Bars => {
                // the USAF element whose bar width is 4 samples
                let lp_per_mm = 1.0 / (8.0 * sample_m) * 1e-3;
                let g = (lp_per_mm.log2()).floor() as i32;
                let e = (((lp_per_mm.log2() - g as f64) * 6.0).floor() as u32 + 1).min(6);
                usaf_bars(g, e, sample_m, n)?.data
            }
            Target::Points => point_grid(n, sample_m, 16, PointShape::Pixel)?.data,
        };
        Ok(t.mapv(|v| v.clamp(0.0, 1.0)))
    }
}

impl std::str::FromStr for Target {
    type Err = WorkflowError;

    fn from_str(s: &str) -> WorkflowResult<Self> {
        Target::ALL
            .into_iter()
            .find(|t| t.as_str() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Target::ALL.iter().map(|t| t.as_str()).collect();
                WorkflowError::invalid(
                    "edof.target",
                    s,
                    format!("not a target; use one of {names:?}"),
                )
            })
    }
}

/// Checks that a scene is finite and in `[0, 1]` (full-well fractions);
/// `what` names it in the error.
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] naming the first bad pixel.
pub fn check_scene(a: &Array2<f64>, what: &str) -> WorkflowResult<()> {
    if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(WorkflowError::invalid(
            format!("scene {what} pixel ({i}, {j})"),
            v,
            "the scene must be finite",
        ));
    }
    if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !(0.0..=1.0).contains(*v)) {
        return Err(WorkflowError::invalid(
            format!("scene {what} pixel ({i}, {j})"),
            v,
            "outside [0, 1]; scale the scene to full-well fractions",
        ));
    }
    Ok(())
}
