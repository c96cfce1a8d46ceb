//! Centre-of-mass registration (Brady §10.4): the difference of the
//! intensity centroids of two frames after an optional background
//! subtraction.

use super::{featureless_reference, is_flat, same_shape, Issue, Registration, MIN_MASS_RATIO};
use crate::error::{check_array, Error, Result};
use ndarray::Array2;

/// How the background level is removed before the centroid is taken.
/// After subtraction negative values are set to zero, so that noise in the
/// dark surround does not pull the centroid (a common choice in centroiding).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Background {
    /// Use the intensities as they are.
    #[default]
    None,
    /// Subtract a known level (same units as the frames).
    Constant(f64),
    /// Subtract each frame's minimum.
    Minimum,
    /// Subtract each frame's median (suits a small object on a wide,
    /// roughly uniform background).
    Median,
}

/// Intensity centroid `(x̄, ȳ)` of `image` in pixels (column, row) and the
/// total weight `Σw`, with `w = max(I − b, 0)` and `b` the background level:
/// `x̄ = Σ w·j / Σ w`, `ȳ = Σ w·i / Σ w`.
///
/// # Errors
/// [`Error::InvalidInput`] when `image` is empty or holds a non-finite
/// sample, when the constant background is not finite, or when no light is
/// left above the background.
pub fn centroid_px(image: &Array2<f64>, background: Background) -> Result<(f64, f64, f64)> {
    check_array("image", image)?;
    let level = background_level(image, background)?;
    let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for ((i, j), &v) in image.indexed_iter() {
        let w = (v - level).max(0.0);
        sw += w;
        sx += w * j as f64;
        sy += w * i as f64;
    }
    if sw <= 0.0 {
        return Err(Error::invalid(
            "image",
            format!("total intensity above the background ({level}) = 0"),
            "the frame holds no light above the background level; \
             use a lower background (Background::None or Constant) or check the frame",
        ));
    }
    Ok((sx / sw, sy / sw, sw))
}

fn background_level(image: &Array2<f64>, background: Background) -> Result<f64> {
    Ok(match background {
        Background::None => 0.0,
        Background::Constant(b) => crate::error::require_finite("background", b)?,
        Background::Minimum => image.iter().copied().fold(f64::INFINITY, f64::min),
        Background::Median => {
            let mut v: Vec<f64> = image.iter().copied().collect();
            let mid = v.len() / 2;
            let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
            *m
        }
    })
}

/// Shift of `moved` against `reference` by centre of mass:
/// `s = c(moved) − c(reference)` with `c` the [`centroid_px`] of each frame
/// (Brady §10.4). [`Registration::peak`] is the ratio of the two frames'
/// light above the background (smaller over larger); below
/// [`MIN_MASS_RATIO`] the estimate is flagged [`Issue::MassMismatch`]. A
/// constant `moved` frame is reported [`Issue::Featureless`].
///
/// # Errors
/// [`Error::InvalidInput`] for frames of different shapes, non-finite
/// samples, a constant reference, or no light above the background.
///
/// # Example
/// ```
/// use aperture::superres::registration::{centre_of_mass, Background};
/// use ndarray::Array2;
/// let spot = |x0: f64, y0: f64| {
///     Array2::from_shape_fn((32, 32), |(i, j)| {
///         (-((j as f64 - x0).powi(2) + (i as f64 - y0).powi(2)) / 8.0).exp()
///     })
/// };
/// let r = centre_of_mass(&spot(14.0, 15.0), &spot(16.5, 14.25), Background::None).unwrap();
/// assert!((r.shift_x_px - 2.5).abs() < 1e-9 && (r.shift_y_px + 0.75).abs() < 1e-9);
/// ```
pub fn centre_of_mass(
    reference: &Array2<f64>,
    moved: &Array2<f64>,
    background: Background,
) -> Result<Registration> {
    check_array("reference", reference)?;
    check_array("moved", moved)?;
    same_shape("moved", reference, moved)?;
    if is_flat(reference) {
        return Err(featureless_reference());
    }
    if is_flat(moved) {
        return Ok(Registration::featureless());
    }
    let (xr, yr, mr) = centroid_px(reference, background)?;
    let (xm, ym, mm) = centroid_px(moved, background)?;
    let ratio = mr.min(mm) / mr.max(mm);
    let reliable = ratio >= MIN_MASS_RATIO;
    Ok(Registration {
        shift_x_px: xm - xr,
        shift_y_px: ym - yr,
        peak: ratio,
        peak_to_noise: 0.0,
        second_peak_ratio: 0.0,
        reliable,
        issue: (!reliable).then_some(Issue::MassMismatch),
    })
}
