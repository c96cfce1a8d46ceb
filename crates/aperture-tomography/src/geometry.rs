//! Projection angles, the reconstruction disc and the checks every entry
//! point runs on user data.

use aperture::{Error, Result};
use ndarray::{s, Array2, ArrayView2};

/// Largest number of projection angles accepted.
pub const MAX_ANGLES: usize = 100_000;

/// Largest image side (and detector count) accepted.
pub const MAX_SIDE: usize = 16_384;

/// Projection angles in degrees, in acquisition order.
#[derive(Debug, Clone, PartialEq)]
pub struct Angles {
    deg: Vec<f64>,
}

impl Angles {
    /// `count` angles from `start_deg` up to, but excluding, `stop_deg`:
    /// `θ_k = start + k·(stop − start)/count`, `k = 0…count−1` (numpy's
    /// `linspace(start, stop, count, endpoint=False)`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `angles-deg` for a count of 0 or above
    /// [`MAX_ANGLES`], non-finite ends or `stop <= start`.
    pub fn grid(start_deg: f64, stop_deg: f64, count: usize) -> Result<Self> {
        let text = format!("{start_deg}:{stop_deg}:{count}");
        if !(start_deg.is_finite() && stop_deg.is_finite()) || stop_deg <= start_deg {
            return Err(Error::invalid(
                "angles-deg",
                text,
                "write START:STOP:COUNT with finite START < STOP, e.g. 0:180:180",
            ));
        }
        if count == 0 || count > MAX_ANGLES {
            return Err(Error::invalid(
                "angles-deg",
                text,
                format!("COUNT must be in 1..={MAX_ANGLES}"),
            ));
        }
        let step = (stop_deg - start_deg) / count as f64;
        Self::list((0..count).map(|k| start_deg + k as f64 * step).collect())
    }

    /// An explicit list of angles in degrees.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `angles-deg` for an empty or too long
    /// list, non-finite values or repeated angles.
    pub fn list(deg: Vec<f64>) -> Result<Self> {
        if deg.is_empty() || deg.len() > MAX_ANGLES {
            return Err(Error::invalid(
                "angles-deg",
                format!("{} angles", deg.len()),
                format!("give 1 to {MAX_ANGLES} projection angles"),
            ));
        }
        if let Some(bad) = deg.iter().find(|a| !a.is_finite()) {
            return Err(Error::invalid(
                "angles-deg",
                bad,
                "angles must be finite degrees",
            ));
        }
        let mut sorted = deg.clone();
        sorted.sort_by(f64::total_cmp);
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::invalid(
                "angles-deg",
                w[0],
                "every projection angle must appear once",
            ));
        }
        Ok(Angles { deg })
    }

    /// The angles in degrees.
    pub fn deg(&self) -> &[f64] {
        &self.deg
    }

    /// Number of angles.
    pub fn len(&self) -> usize {
        self.deg.len()
    }

    /// Always false (an angle set has at least one angle).
    pub fn is_empty(&self) -> bool {
        self.deg.is_empty()
    }

    /// `(cos θ, sin θ)` of every angle.
    pub fn cos_sin(&self) -> Vec<(f64, f64)> {
        self.deg
            .iter()
            .map(|a| {
                let r = a.to_radians();
                (r.cos(), r.sin())
            })
            .collect()
    }
}

/// The reconstruction disc of an `n×n` image: pixel `(i, j)` is inside when
/// `(i − n/2)² + (j − n/2)² ≤ (n/2)²` (integer `n/2`, as scikit-image's
/// `iradon` masks its output).
pub fn disc_mask(n: usize) -> Vec<bool> {
    let c = (n / 2) as i64;
    let r2 = c * c;
    (0..n * n)
        .map(|k| {
            let (i, j) = ((k / n) as i64 - c, (k % n) as i64 - c);
            i * i + j * j <= r2
        })
        .collect()
}

/// Checks an image (finite, non-empty, not too large) and returns its
/// central square (scikit-image crops a non-square image the same way:
/// rows or columns `ceil(excess/2)` to `ceil(excess/2) + side`).
///
/// # Errors
/// [`Error::InvalidInput`] naming `field`.
pub fn central_square<'a>(field: &str, image: &'a Array2<f64>) -> Result<ArrayView2<'a, f64>> {
    let (rows, cols) = image.dim();
    let side = rows.min(cols);
    if side < 2 || rows.max(cols) > MAX_SIDE {
        return Err(Error::invalid(
            field,
            format!("{rows}×{cols}"),
            format!("the image needs 2 to {MAX_SIDE} pixels on each side"),
        ));
    }
    check_finite(field, image)?;
    let r0 = (rows - side).div_ceil(2);
    let c0 = (cols - side).div_ceil(2);
    Ok(image.slice(s![r0..r0 + side, c0..c0 + side]))
}

/// Checks a sinogram against its angles: `(detectors, angles)` with
/// `detectors ≥ 2` and one column per angle, finite values.
///
/// # Errors
/// [`Error::InvalidInput`] naming `sinogram` or `angles-deg`.
pub fn check_sinogram(sinogram: &Array2<f64>, angles: &Angles) -> Result<()> {
    let (detectors, columns) = sinogram.dim();
    if !(2..=MAX_SIDE).contains(&detectors) || columns == 0 {
        return Err(Error::invalid(
            "sinogram",
            format!("{detectors}×{columns}"),
            format!("a sinogram is (detectors, angles) with 2 to {MAX_SIDE} detectors and at least one angle"),
        ));
    }
    if columns != angles.len() {
        return Err(Error::invalid(
            "angles-deg",
            format!("{} angles", angles.len()),
            format!(
                "the sinogram has {columns} columns (one per angle, shape (detectors, angles) = ({detectors}, {columns})); give {columns} angles"
            ),
        ));
    }
    check_finite("sinogram", sinogram)
}

/// Checks that every value is finite.
///
/// # Errors
/// [`Error::InvalidInput`] naming `field` and the first bad entry.
pub fn check_finite(field: &str, a: &Array2<f64>) -> Result<()> {
    if let Some(((i, j), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(Error::invalid(
            field,
            format!("{v} at (row {i}, column {j})"),
            "every value must be finite",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_excludes_the_end_point_and_checks_its_input() {
        let a = Angles::grid(0.0, 180.0, 4).unwrap();
        assert_eq!(a.deg(), &[0.0, 45.0, 90.0, 135.0]);
        assert!(Angles::grid(0.0, 180.0, 0).is_err());
        assert!(Angles::grid(10.0, 10.0, 3).is_err());
        assert!(Angles::grid(f64::NAN, 10.0, 3).is_err());
        assert!(Angles::list(vec![1.0, 2.0, 1.0]).is_err());
        assert!(Angles::list(vec![]).is_err());
    }

    #[test]
    fn disc_and_crop_follow_the_centre_convention() {
        let m = disc_mask(5);
        // centre 2, radius 2: the corners are out, the edge midpoints in
        assert!(!m[0] && m[2] && m[2 * 5] && m[12] && !m[24]);
        let img = Array2::from_shape_fn((3, 6), |(i, j)| (i * 10 + j) as f64);
        let sq = central_square("image", &img).unwrap();
        assert_eq!(sq.dim(), (3, 3));
        assert_eq!(sq[[0, 0]], 2.0);
        let mut bad = Array2::zeros((4, 4));
        bad[[1, 2]] = f64::INFINITY;
        let e = central_square("image", &bad).unwrap_err().to_string();
        assert!(e.contains("row 1, column 2"), "{e}");
    }

    #[test]
    fn sinogram_width_must_match_the_angles() {
        let s = Array2::zeros((8, 5));
        let e = check_sinogram(&s, &Angles::grid(0.0, 180.0, 4).unwrap())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("angles-deg") && e.contains("give 5 angles"),
            "{e}"
        );
        assert!(check_sinogram(&s, &Angles::grid(0.0, 180.0, 5).unwrap()).is_ok());
    }
}
