//! Depth from the light field by matching the views.
//!
//! ## Method (a plane sweep in inverse range, refined)
//! Candidate inverse ranges `w_d = 1/z_d` are spaced evenly between
//! `1/far` and `1/near`, so that the disparity of the longest baseline
//! steps by at most [`DepthSearch::step_px`]. For each candidate every view
//! is shifted back by its shift at `w_d` (the refocusing of
//! [`crate::refocus`], sub-pixel by the Fourier shift theorem), and the
//! matching cost of a pixel is the variance across the `K` aligned views,
//! `c_d = (1/K)·Σ_k (a_k − ā)²` (the photo-consistency of a plane sweep;
//! Collins 1996, Okutomi & Kanade 1993 for the multi-baseline sum),
//! averaged over a `(2r+1)²` window (cost aggregation). The depth is the
//! candidate of least aggregated cost, refined below the candidate step by
//! the vertex of the parabola through the cost at `d − 1, d, d + 1` (Brady
//! §10.4: the baseline trades against the range; the refinement is the
//! usual sub-disparity fit of stereo matching). With disparity linear in
//! `w`, the vertex is taken in `w` and `z = 1/w`.
//!
//! ## Aliasing
//! The sub-images of a TOMBO array are aliased (their optics pass more than
//! the pixel Nyquist frequency; that is what superresolution uses). An
//! aliased component of true frequency `f` appears at `f − 1` cycles per
//! pixel, so shifting it back by `s` leaves the phase error `e^{−i2π·s}`:
//! the aliased energy aligns where the shifts of all views are integers,
//! which pulls the minimum towards those ranges. A Gaussian low-pass of
//! `σ = 0.5` px on the views before matching attenuates the baseband
//! frequencies where the strongest aliases land (`|f| > 0.3`) and removes
//! that bias (measured on three fronto-parallel planes: from 2.6 % to
//! below 0.1 %) at little cost in precision.
//!
//! ## Confidence and unknown pixels
//! The confidence is `1 − c_min / c̄` with `c̄` the mean aggregated cost over
//! the candidates: near 1 where one depth aligns the views much better than
//! the others, near 0 where every candidate fits as well (no texture, or a
//! periodic pattern along the baselines). Pixels below
//! [`DepthSearch::min_confidence`], and pixels whose best candidate is the
//! first or last of the sweep (the true depth may lie outside the range
//! searched), get `+inf`: unknown, not guessed.

use crate::filters::{box_mean, parabola_vertex};
use crate::geometry::{inverse_range, LensletArray};
use crate::refocus::refocus_operator;
use aperture::{Error, Result};
use ndarray::Array2;
use num_complex::Complex64;
use rayon::prelude::*;

/// The search of [`estimate_depth`].
#[derive(Debug, Clone, PartialEq)]
pub struct DepthSearch {
    /// Nearest range searched (m, > 0).
    pub near_m: f64,
    /// Farthest range searched (m, > near; `+inf` allowed).
    pub far_m: f64,
    /// Largest disparity step between candidates on the longest baseline
    /// (px).
    pub step_px: f64,
    /// Window radius `r` of the cost aggregation (`(2r+1)²` pixels).
    pub window_radius: usize,
    /// Pixels of lower confidence are flagged unknown (`+inf`).
    pub min_confidence: f64,
    /// Refine below the candidate step by the parabola fit (`false`: the
    /// plain plane sweep, the depth of the best candidate).
    pub refine: bool,
    /// Standard deviation `σ` (px) of the Gaussian low-pass applied to the
    /// views before matching (0: none); see the module doc on aliasing.
    pub prefilter_sigma_px: f64,
}

impl DepthSearch {
    /// The defaults: steps of a quarter pixel, a 5×5 window, confidence
    /// 0.5, the parabola refinement, a 0.5 px prefilter, between `near_m`
    /// and `far_m`.
    pub fn between(near_m: f64, far_m: f64) -> Self {
        DepthSearch {
            near_m,
            far_m,
            step_px: 0.25,
            window_radius: 2,
            min_confidence: 0.5,
            refine: true,
            prefilter_sigma_px: 0.5,
        }
    }

    /// The candidate inverse ranges (m⁻¹), ascending (far to near).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for ranges that are not distances, `near ≥
    /// far`, a step that is not positive, or more than 4096 candidates.
    pub fn candidates_per_m(&self, array: &LensletArray) -> Result<Vec<f64>> {
        let w_near = inverse_range("near_m", self.near_m)?;
        let w_far = inverse_range("far_m", self.far_m)?;
        if self.near_m.is_infinite() || w_near <= w_far {
            return Err(Error::invalid(
                "near_m",
                self.near_m,
                format!(
                    "the nearest depth must be finite and below the farthest ({})",
                    self.far_m
                ),
            ));
        }
        aperture::error::require_positive("step_px", self.step_px)?;
        let n = array.views_per_axis as f64;
        let longest = (n - 1.0).max(1.0) * std::f64::consts::SQRT_2 * array.px_per_diopter();
        let span_px = (w_near - w_far) * longest;
        let count = (span_px / self.step_px).ceil() as usize + 1;
        if count > 4096 {
            return Err(Error::invalid(
                "depths",
                format!("{count} candidates"),
                "the range spans too many disparity steps: narrow it or raise the step",
            ));
        }
        let count = count.max(3);
        Ok((0..count)
            .map(|d| w_far + (w_near - w_far) * d as f64 / (count - 1) as f64)
            .collect())
    }
}

/// A depth map from the views.
#[derive(Debug, Clone)]
pub struct DepthEstimate {
    /// Range per pixel of view 0 (m), `+inf` where unknown.
    pub depth_m: Array2<f64>,
    /// Confidence per pixel in `[0, 1]`.
    pub confidence: Array2<f64>,
    /// The candidate inverse ranges (m⁻¹), ascending.
    pub candidates_per_m: Vec<f64>,
    /// Pixels flagged unknown.
    pub unknown: usize,
}

impl DepthEstimate {
    /// Step between candidate inverse ranges (m⁻¹): the depth step at `z`
    /// is `z²·Δw`.
    pub fn step_per_m(&self) -> f64 {
        let c = &self.candidates_per_m;
        (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64
    }
}

/// The aggregated matching cost `[candidate]` of the views.
fn cost_volume(
    array: &LensletArray,
    views: &[Array2<f64>],
    w: &[f64],
    search: &DepthSearch,
) -> Result<Vec<Array2<f64>>> {
    let r = search.window_radius;
    let dim = views[0].dim();
    let depths: Vec<f64> = w
        .iter()
        .map(|&w| if w > 0.0 { 1.0 / w } else { f64::INFINITY })
        .collect();
    let op = refocus_operator(array, dim, &depths)?;
    let mut specs = op.spectra(views);
    let sigma = search.prefilter_sigma_px;
    if sigma > 0.0 {
        let (rows, cols) = dim;
        let g = |k: usize, n: usize| {
            let f = if k <= n / 2 {
                k as f64
            } else {
                k as f64 - n as f64
            } / n as f64;
            (-2.0 * std::f64::consts::PI.powi(2) * sigma * sigma * f * f).exp()
        };
        let gy: Vec<f64> = (0..rows).map(|k| g(k, rows)).collect();
        for s in specs.iter_mut() {
            for (i, v) in s.iter_mut().enumerate() {
                *v *= g(i / rows, cols) * gy[i % rows];
            }
        }
    }
    let k = views.len() as f64;
    Ok((0..w.len())
        .into_par_iter()
        .map(|p| {
            let aligned: Vec<Vec<Complex64>> = specs
                .iter()
                .enumerate()
                .map(|(v, s)| {
                    let mut acc = vec![Complex64::default(); s.len()];
                    op.accumulate(&mut acc, s, op.shifts()[p][v], true);
                    acc
                })
                .collect();
            let imgs = op.images(aligned);
            let mut sum = Array2::<f64>::zeros(dim);
            let mut sq = Array2::<f64>::zeros(dim);
            for a in &imgs {
                sum += a;
                sq += &a.mapv(|v| v * v);
            }
            let var = (sq - sum.mapv(|s| s * s / k)) / k;
            box_mean(&var.mapv(|v| v.max(0.0)), r)
        })
        .collect())
}

/// Depth by matching the views (module doc). `views` in row-major lens
/// order, all of one size; the map is on view 0's grid.
///
/// # Errors
/// [`Error::InvalidInput`] for a frame count other than `n²`, frames of
/// different sizes or non-finite samples, or a bad search.
pub fn estimate_depth(
    array: &LensletArray,
    views: &[Array2<f64>],
    search: &DepthSearch,
) -> Result<DepthEstimate> {
    crate::refocus::check_views(array, views)?;
    if !(0.0..1.0).contains(&search.min_confidence) {
        return Err(Error::invalid(
            "min_confidence",
            search.min_confidence,
            "must be in [0, 1)",
        ));
    }
    let w = search.candidates_per_m(array)?;
    if !(search.prefilter_sigma_px >= 0.0 && search.prefilter_sigma_px <= 16.0) {
        return Err(Error::invalid(
            "prefilter_sigma_px",
            search.prefilter_sigma_px,
            "must be in [0, 16] px",
        ));
    }
    let cost = cost_volume(array, views, &w, search)?;
    let dim = views[0].dim();
    let (mut depth_m, mut confidence) = (Array2::zeros(dim), Array2::zeros(dim));
    let mut unknown = 0;
    let last = w.len() - 1;
    for i in 0..dim.0 {
        for j in 0..dim.1 {
            let (mut best, mut cmin, mut mean) = (0, f64::INFINITY, 0.0);
            for (d, c) in cost.iter().enumerate() {
                let v = c[[i, j]];
                mean += v / w.len() as f64;
                if v < cmin {
                    cmin = v;
                    best = d;
                }
            }
            let conf = if mean > 0.0 { 1.0 - cmin / mean } else { 0.0 };
            confidence[[i, j]] = conf;
            let z = if conf < search.min_confidence || best == 0 || best == last {
                f64::INFINITY
            } else {
                let c = |d: usize| cost[d][[i, j]];
                let delta = if search.refine {
                    parabola_vertex(c(best - 1), c(best), c(best + 1))
                } else {
                    0.0
                };
                let wz = w[best] + delta * (w[1] - w[0]);
                if wz > 0.0 {
                    1.0 / wz
                } else {
                    f64::INFINITY
                }
            };
            if z.is_infinite() {
                unknown += 1;
            }
            depth_m[[i, j]] = z;
        }
    }
    Ok(DepthEstimate {
        depth_m,
        confidence,
        candidates_per_m: w,
        unknown,
    })
}
