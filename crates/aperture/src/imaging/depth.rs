//! The depth map of a scene: one object distance per scene pixel, with one
//! rule for infinity shared by every workflow that takes depth (the EDOF
//! study scored layer by layer, the multiaperture capture with parallax).
//!
//! ## Rule
//! A distance is an object range in metres along the optical axis, measured
//! from the entrance pupil. It must be `> 0` and not NaN; `+∞` is allowed
//! and means a point at infinity (the sky): no defocus relative to a lens
//! focused at infinity, `W20 = −(D²/8)/s` for a lens focused at `s`, and no
//! parallax between lenslets. `−∞`, zero, negative values and NaN are errors
//! that name the pixel.

use crate::error::{Error, Result};
use ndarray::Array2;

/// A checked depth map: object distances in metres, `[row][column]`, each
/// `> 0` or `+∞` (see the module rule).
#[derive(Debug, Clone, PartialEq)]
pub struct DepthMap {
    z_m: Array2<f64>,
}

impl DepthMap {
    /// Checks `z_m` against the rule and wraps it.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `field` and the first offending pixel
    /// (row, column) for an empty map or a distance that is NaN, `≤ 0` or
    /// `−∞`.
    pub fn new(field: &str, z_m: Array2<f64>) -> Result<Self> {
        if z_m.is_empty() {
            return Err(Error::invalid(
                field,
                format!("{:?}", z_m.dim()),
                "a depth map needs at least one pixel",
            ));
        }
        if let Some(((i, j), v)) = z_m.indexed_iter().find(|(_, v)| !Self::is_valid(**v)) {
            return Err(Error::invalid(
                format!("{field} pixel (row {i}, column {j})"),
                v,
                "depths are object distances in metres, positive (> 0); use inf for the sky (a point at infinity)",
            ));
        }
        Ok(DepthMap { z_m })
    }

    /// True for a distance the rule accepts: `> 0`, finite or `+∞`.
    pub fn is_valid(z_m: f64) -> bool {
        z_m > 0.0 // false for NaN, 0, negatives and −∞; true for +∞
    }

    /// The distances (m).
    pub fn distances_m(&self) -> &Array2<f64> {
        &self.z_m
    }

    /// Consumes the map, giving the distances (m).
    pub fn into_distances_m(self) -> Array2<f64> {
        self.z_m
    }

    /// Shape `(rows, columns)`.
    pub fn dim(&self) -> (usize, usize) {
        self.z_m.dim()
    }

    /// Nearest distance (m).
    pub fn near_m(&self) -> f64 {
        self.z_m.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Farthest distance (m); `+∞` when the map holds the sky.
    pub fn far_m(&self) -> f64 {
        self.z_m.iter().copied().fold(0.0, f64::max)
    }

    /// True when some pixel is at infinity.
    pub fn has_infinity(&self) -> bool {
        self.z_m.iter().any(|z| z.is_infinite())
    }

    /// Mean inverse distance `mean(1/z)` (diopters, 1/m); pixels at infinity
    /// contribute 0. Defocus and parallax are linear in `1/z`, so this is the
    /// distance `1/mean(1/z)` that minimises their mean squared error over
    /// the map when one value must stand for all.
    pub fn mean_inverse_distance_per_m(&self) -> f64 {
        self.z_m.iter().map(|z| 1.0 / z).sum::<f64>() / self.z_m.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn accepts_positive_and_infinity() {
        let d = DepthMap::new("depth", array![[1.0, 2.0], [f64::INFINITY, 4.0]]).unwrap();
        assert_eq!(d.near_m(), 1.0);
        assert!(d.far_m().is_infinite() && d.has_infinity());
        // (1 + 1/2 + 0 + 1/4)/4
        assert!((d.mean_inverse_distance_per_m() - 1.75 / 4.0).abs() < 1e-15);
    }

    #[test]
    fn refuses_nan_zero_negative_and_minus_infinity_naming_the_pixel() {
        for bad in [f64::NAN, 0.0, -1.0, f64::NEG_INFINITY] {
            let e = DepthMap::new("--depth", array![[1.0, 1.0], [1.0, bad]]).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains("--depth pixel (row 1, column 1)"), "{msg}");
            assert!(msg.contains("inf for the sky"), "{msg}");
        }
        assert!(DepthMap::new("z", Array2::zeros((0, 3))).is_err());
    }
}
