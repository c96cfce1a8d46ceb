//! Refocusing after capture (Ng et al. 2005, the synthetic photograph by
//! shift-and-add): every view is shifted back by its shift at the chosen
//! range and the views are averaged,
//!
//! `E_z = (1/K)·Σ_k S(−s_k(z))·y_k`,
//!
//! which is `(1/K)·Aᵀ` of [`crate::operator`] on one plane without blur
//! (sub-pixel shifts by the Fourier shift theorem). Objects at `z` line up
//! and stay sharp; the others are spread over the disparity difference.
//! A focal stack is one refocused image per range; the all-in-focus image
//! takes each pixel from the plane of the stack where the local energy of
//! the Laplacian (the focus measure of Nayar & Nakagawa 1994, summed over a
//! window) is largest.

use crate::filters::{box_mean, laplacian, parabola_vertex};
use crate::geometry::{inverse_range, LensletArray};
use crate::operator::{LightFieldOperator, PlaneOptics};
use aperture::{Error, Result};
use ndarray::Array2;

/// A focal stack: one refocused image per range.
#[derive(Debug, Clone)]
pub struct FocalStack {
    /// The ranges (m, `+inf` allowed), in the order given.
    pub depths_m: Vec<f64>,
    /// The refocused images, one per range.
    pub planes: Vec<Array2<f64>>,
}

/// The refocusing operator of `array` for `depths_m` (the operator with one
/// plane per range and no blur).
///
/// # Errors
/// As [`LensletArray::shift_table`] and [`LightFieldOperator::new`].
pub fn refocus_operator(
    array: &LensletArray,
    dim: (usize, usize),
    depths_m: &[f64],
) -> Result<LightFieldOperator> {
    if depths_m.is_empty() {
        return Err(Error::invalid(
            "depths_m",
            "empty",
            "give at least one depth",
        ));
    }
    let table = array.shift_table(depths_m)?;
    LightFieldOperator::new(dim, table, &vec![PlaneOptics::None; depths_m.len()])
}

pub(crate) fn check_views(array: &LensletArray, views: &[Array2<f64>]) -> Result<(usize, usize)> {
    if views.len() != array.view_count() {
        return Err(Error::invalid(
            "views",
            format!("{} frames", views.len()),
            format!(
                "a {0}×{0} array needs {1} frames, in row-major lens order",
                array.views_per_axis,
                array.view_count()
            ),
        ));
    }
    let dim = views[0].dim();
    if let Some(k) = views.iter().position(|v| v.dim() != dim) {
        return Err(Error::invalid(
            format!("views[{k}]"),
            format!("{}×{}", views[k].nrows(), views[k].ncols()),
            format!(
                "all frames must have one size ({}×{}, that of frame 0)",
                dim.0, dim.1
            ),
        ));
    }
    Ok(dim)
}

/// The focal stack of `views` at `depths_m`: `E_z = Aᵀy/K` per range.
///
/// # Errors
/// [`Error::InvalidInput`] for a frame count other than `n²`, frames of
/// different sizes or non-finite samples, or a range `≤ 0`.
pub fn focal_stack(
    array: &LensletArray,
    views: &[Array2<f64>],
    depths_m: &[f64],
) -> Result<FocalStack> {
    let dim = check_views(array, views)?;
    let op = refocus_operator(array, dim, depths_m)?;
    let k = array.view_count() as f64;
    let planes = op.adjoint(views)?.into_iter().map(|p| p / k).collect();
    Ok(FocalStack {
        depths_m: depths_m.to_vec(),
        planes,
    })
}

/// The refocused image at one range.
///
/// # Errors
/// As [`focal_stack`].
pub fn refocus(array: &LensletArray, views: &[Array2<f64>], depth_m: f64) -> Result<Array2<f64>> {
    Ok(focal_stack(array, views, &[depth_m])?.planes.remove(0))
}

/// The focus measure of each plane: the window mean (radius `r`) of the
/// squared Laplacian.
pub fn focus_measure(stack: &FocalStack, r: usize) -> Vec<Array2<f64>> {
    stack
        .planes
        .iter()
        .map(|p| box_mean(&laplacian(p).mapv(|v| v * v), r))
        .collect()
}

/// All-in-focus image and depth from focus.
#[derive(Debug, Clone)]
pub struct AllInFocus {
    /// Each pixel from its sharpest plane.
    pub image: Array2<f64>,
    /// Depth from focus (m): the range of the sharpest plane, refined by a
    /// parabola through the focus measures of its neighbours in `1/z`;
    /// `+inf` where the measure is flat (no texture).
    pub depth_m: Array2<f64>,
    /// `1 − min/max` of the focus measure over the stack (0 flat, 1 sharp).
    pub confidence: Array2<f64>,
}

/// All-in-focus composite and depth from focus of a stack (ranges sorted
/// either way, finite or `+inf`), focus window radius `r`; pixels whose
/// confidence is below `min_confidence` get `+inf`.
///
/// # Errors
/// [`Error::InvalidInput`] for an empty stack.
pub fn all_in_focus(stack: &FocalStack, r: usize, min_confidence: f64) -> Result<AllInFocus> {
    if stack.planes.is_empty() {
        return Err(Error::invalid(
            "stack",
            "empty",
            "refocus at least one depth",
        ));
    }
    let w: Vec<f64> = stack
        .depths_m
        .iter()
        .enumerate()
        .map(|(i, &z)| inverse_range(&format!("depths_m[{i}]"), z))
        .collect::<Result<_>>()?;
    let fm = focus_measure(stack, r);
    let dim = stack.planes[0].dim();
    let mut out = AllInFocus {
        image: Array2::zeros(dim),
        depth_m: Array2::zeros(dim),
        confidence: Array2::zeros(dim),
    };
    for ((i, j), px) in out.image.indexed_iter_mut() {
        let (mut best, mut lo, mut hi) = (0usize, f64::INFINITY, f64::NEG_INFINITY);
        for (p, m) in fm.iter().enumerate() {
            let v = m[[i, j]];
            lo = lo.min(v);
            if v > hi {
                hi = v;
                best = p;
            }
        }
        *px = stack.planes[best][[i, j]];
        let conf = if hi > 0.0 { 1.0 - lo / hi } else { 0.0 };
        out.confidence[[i, j]] = conf;
        out.depth_m[[i, j]] = if conf < min_confidence || fm.len() < 2 {
            f64::INFINITY
        } else {
            let (a, b) = (best.saturating_sub(1), (best + 1).min(fm.len() - 1));
            let d = if a < best && b > best {
                // maximum of the measure = minimum of its negative
                parabola_vertex(-fm[a][[i, j]], -fm[best][[i, j]], -fm[b][[i, j]])
            } else {
                0.0
            };
            let step = if d >= 0.0 {
                w[b] - w[best]
            } else {
                w[best] - w[a]
            };
            let wz = w[best] + d * step;
            if wz > 0.0 {
                1.0 / wz
            } else {
                f64::INFINITY
            }
        };
    }
    Ok(out)
}
