//! Where each view sees each depth plane: the shift table of the operator.
//!
//! ## Perspective lenslet array (the camera of a multiaperture design)
//! View `k = a·n + b` (row `a`, column `b` of the `n × n` array, row-major,
//! the order of `aperture multiaperture simulate`) has its lens at the
//! baseline `b_k = (b·p, a·p)` from lens 0, `p` the lens pitch. A point at
//! range `z` is imaged by every lenslet at magnification `f/z` (`f` the
//! lenslet focal length) and displaced on view `k`'s detector by the
//! disparity
//!
//! `d_k(z) = −b_k·f/(z·Δ)` pixels (`Δ` the pixel pitch),
//!
//! by similar triangles through the two lens centres (Brady §10.4; stereo
//! geometry). The sign is that of [`aperture::superres::parallax_shifts_px`]:
//! in the upright image the content moves opposite to the baseline. The
//! total shift of view `k` is its designed sub-pixel offset `o_k` (the
//! TOMBO grid `(b/n, a/n)`, zero for an array without one) plus `d_k(z)`;
//! a positive shift moves content towards `+x` (columns) or `+y` (rows).
//! The disparity is linear in the inverse range `1/z`: one lens pitch gives
//! `p·f/Δ` pixels per dioptre (m⁻¹).
//!
//! ## Telecentric (parallel-beam) views
//! View `k` looks along the direction of slopes `(tx_k, ty_k)`; a plane at
//! height `h` (in units of the lateral pixel) is shifted by `h·(tx_k, ty_k)`
//! pixels. The shift is linear in `h`: limited-angle parallel-beam
//! tomography with half angle `atan(max |t|)` (for a lens array of aperture
//! `B` at range `z`, `atan(B/(2z))`).

use aperture::error::{require_finite, require_positive};
use aperture::{Error, Result};

/// One shift `(dx, dy)` in pixels (`+x` = columns, `+y` = rows; positive
/// moves content towards larger indices).
pub type ShiftPx = (f64, f64);

/// The shift table `[plane][view]` of the operator.
pub type ShiftTable = Vec<Vec<ShiftPx>>;

/// A square lenslet array seen in perspective.
#[derive(Debug, Clone, PartialEq)]
pub struct LensletArray {
    /// Views per axis `n` (`K = n²`).
    pub views_per_axis: usize,
    /// Centre-to-centre lens spacing `p` (m).
    pub lens_pitch_m: f64,
    /// Lenslet focal length `f` (m).
    pub focal_m: f64,
    /// Pixel pitch `Δ` (m).
    pub pixel_pitch_m: f64,
    /// Designed offset `o_k` of each view (px), one per view in view order.
    pub offsets_px: Vec<ShiftPx>,
}

impl LensletArray {
    /// An array with the TOMBO offset grid `o_k = (b/n, a/n)` of
    /// [`aperture::superres::TomboDesign::shifts`] (the frames of
    /// `multiaperture simulate`), or no offsets when `tombo_offsets` is false.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for `n = 0` or a non-positive length.
    pub fn new(
        views_per_axis: usize,
        lens_pitch_m: f64,
        focal_m: f64,
        pixel_pitch_m: f64,
        tombo_offsets: bool,
    ) -> Result<Self> {
        if views_per_axis == 0 || views_per_axis > 64 {
            return Err(Error::invalid(
                "views_per_axis",
                views_per_axis,
                "must be from 1 to 64",
            ));
        }
        require_positive("lens_pitch_m", lens_pitch_m)?;
        require_positive("focal_m", focal_m)?;
        require_positive("pixel_pitch_m", pixel_pitch_m)?;
        let n = views_per_axis;
        let offsets_px = (0..n * n)
            .map(|k| {
                if tombo_offsets {
                    ((k % n) as f64 / n as f64, (k / n) as f64 / n as f64)
                } else {
                    (0.0, 0.0)
                }
            })
            .collect();
        Ok(LensletArray {
            views_per_axis,
            lens_pitch_m,
            focal_m,
            pixel_pitch_m,
            offsets_px,
        })
    }

    /// Number of views `K = n²`.
    pub fn view_count(&self) -> usize {
        self.views_per_axis * self.views_per_axis
    }

    /// Baseline `b_k = (b·p, a·p)` of view `k` from lens 0 (m).
    pub fn baseline_m(&self, k: usize) -> (f64, f64) {
        let n = self.views_per_axis;
        (
            (k % n) as f64 * self.lens_pitch_m,
            (k / n) as f64 * self.lens_pitch_m,
        )
    }

    /// `p·f/Δ`: disparity of one lens pitch per dioptre of inverse range
    /// (px·m).
    pub fn px_per_diopter(&self) -> f64 {
        self.lens_pitch_m * self.focal_m / self.pixel_pitch_m
    }

    /// Disparity `d_k(z) = −b_k·f/(z·Δ)` (px) of view `k` for the inverse
    /// range `w = 1/z` (m⁻¹; `0` is infinity).
    pub fn disparity_px(&self, k: usize, inverse_range_per_m: f64) -> ShiftPx {
        let (bx, by) = self.baseline_m(k);
        let s = self.focal_m / self.pixel_pitch_m * inverse_range_per_m;
        (-bx * s, -by * s)
    }

    /// Total shift `o_k + d_k(z)` of view `k` at the inverse range `w` (m⁻¹).
    pub fn shift_px(&self, k: usize, inverse_range_per_m: f64) -> ShiftPx {
        let (dx, dy) = self.disparity_px(k, inverse_range_per_m);
        let (ox, oy) = self.offsets_px[k];
        (ox + dx, oy + dy)
    }

    /// The shifts of every view for each range of `ranges_m` (`> 0`, `+inf`
    /// allowed).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `depths_m[i]` for a range `≤ 0` or NaN.
    pub fn shift_table(&self, ranges_m: &[f64]) -> Result<ShiftTable> {
        ranges_m
            .iter()
            .enumerate()
            .map(|(i, &z)| {
                let w = inverse_range(&format!("depths_m[{i}]"), z)?;
                Ok((0..self.view_count())
                    .map(|k| self.shift_px(k, w))
                    .collect())
            })
            .collect()
    }

    /// Lateral size of one pixel on the object plane at range `z`: `z·Δ/f`
    /// (the inverse of the magnification `f/z`, times the pitch).
    pub fn object_pixel_m(&self, range_m: f64) -> f64 {
        range_m * self.pixel_pitch_m / self.focal_m
    }
}

/// `1/z` of a range `z > 0` (`0` for `+inf`).
///
/// # Errors
/// [`Error::InvalidInput`] naming `field` for `z ≤ 0`, NaN or `−inf`.
pub fn inverse_range(field: &str, range_m: f64) -> Result<f64> {
    if range_m > 0.0 {
        Ok(if range_m.is_infinite() {
            0.0
        } else {
            1.0 / range_m
        })
    } else {
        Err(Error::invalid(
            field,
            range_m,
            "a depth must be a distance in metres > 0 (inf for infinity)",
        ))
    }
}

/// The shift table of telecentric views: plane `p` at height `heights_px[p]`
/// (lateral pixels) is shifted by `h·(tx_k, ty_k)` in view `k`.
///
/// # Errors
/// [`Error::InvalidInput`] for a non-finite height or slope.
pub fn telecentric_table(heights_px: &[f64], slopes: &[(f64, f64)]) -> Result<ShiftTable> {
    for (k, (tx, ty)) in slopes.iter().enumerate() {
        require_finite(&format!("slopes[{k}].x"), *tx)?;
        require_finite(&format!("slopes[{k}].y"), *ty)?;
    }
    heights_px
        .iter()
        .enumerate()
        .map(|(p, &h)| {
            require_finite(&format!("heights_px[{p}]"), h)?;
            Ok(slopes.iter().map(|(tx, ty)| (h * tx, h * ty)).collect())
        })
        .collect()
}

/// Slopes `tan θ_k` of `count` views with angles even over `[−α, α]` along
/// x (`α = half_angle_deg`), no tilt along y: the x–z slice geometry.
pub fn fan_slopes_x(count: usize, half_angle_deg: f64) -> Vec<(f64, f64)> {
    let a = half_angle_deg.to_radians();
    (0..count)
        .map(|k| {
            let t = if count == 1 {
                0.0
            } else {
                -a + 2.0 * a * k as f64 / (count - 1) as f64
            };
            (t.tan(), 0.0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disparity_matches_the_simulate_parallax() {
        let a = LensletArray::new(4, 2.5e-3, 5e-3, 1.65e-6, true).unwrap();
        let par = aperture::superres::Parallax::grid(4, 2.5e-3, 5e-3, 1.65e-6);
        let core =
            aperture::superres::parallax_shifts_px(&par.baselines_m, 5e-3, 3.0, 1.65e-6).unwrap();
        let design = aperture::superres::TomboDesign::acceptance((8, 8), 0).shifts();
        for k in 0..16 {
            let (dx, dy) = a.shift_px(k, 1.0 / 3.0);
            assert!((dx - core[k].dx_px - design[k].dx_px).abs() < 1e-12);
            assert!((dy - core[k].dy_px - design[k].dy_px).abs() < 1e-12);
        }
        // p·f/Δ = 2.5 mm · 5 mm / 1.65 µm
        assert!((a.px_per_diopter() - 2.5e-3 * 5e-3 / 1.65e-6).abs() < 1e-9);
    }

    #[test]
    fn ranges_must_be_positive() {
        let a = LensletArray::new(2, 1e-3, 5e-3, 2e-6, false).unwrap();
        let e = a.shift_table(&[1.0, 0.0]).unwrap_err().to_string();
        assert!(e.contains("depths_m[1]"), "{e}");
        assert!(a.shift_table(&[-2.0]).is_err());
        assert!(a.shift_table(&[f64::NAN]).is_err());
        assert_eq!(a.shift_table(&[f64::INFINITY]).unwrap()[0][3], (0.0, 0.0));
    }
}
