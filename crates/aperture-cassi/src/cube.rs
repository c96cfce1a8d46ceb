//! The spectral data cube and its band-major working layout.
//!
//! A [`Cube`] is `(rows, columns, bands)` float64 with one centre wavelength
//! per band (nm, strictly increasing). The solvers use [`Planes`], the same
//! numbers stored band by band (`(bands, rows, columns)`, row-major), so that
//! every band is one contiguous image; [`Cube::to_planes`] and
//! [`Planes::to_cube`] convert.

use crate::{Error, Result};
use ndarray::{Array2, Array3, ArrayView2};

/// A spectral cube: `(rows, columns, bands)` radiance and the band centres.
#[derive(Debug, Clone, PartialEq)]
pub struct Cube {
    /// Samples, `(rows, columns, bands)`.
    pub data: Array3<f64>,
    /// Band centres in nm, one per band, strictly increasing.
    pub bands_nm: Vec<f64>,
}

/// A stack of same-sized images stored plane after plane: the bands of a
/// cube, or the shots of a measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct Planes {
    /// Number of planes.
    pub planes: usize,
    /// Rows per plane.
    pub rows: usize,
    /// Columns per plane.
    pub cols: usize,
    /// `planes·rows·cols` samples, plane-major then row-major.
    pub data: Vec<f64>,
}

impl Planes {
    /// All-zero planes.
    pub fn zeros(planes: usize, rows: usize, cols: usize) -> Self {
        Planes {
            planes,
            rows,
            cols,
            data: vec![0.0; planes * rows * cols],
        }
    }

    /// Samples of one plane.
    pub fn plane_len(&self) -> usize {
        self.rows * self.cols
    }

    /// One plane as a slice.
    pub fn plane(&self, k: usize) -> &[f64] {
        let n = self.plane_len();
        &self.data[k * n..(k + 1) * n]
    }

    /// One plane as a 2D array (copied).
    pub fn plane_array(&self, k: usize) -> Array2<f64> {
        Array2::from_shape_vec((self.rows, self.cols), self.plane(k).to_vec())
            .expect("plane length matches its shape")
    }

    /// Builds planes from 2D arrays of one shape.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `field` for an empty list or unequal shapes.
    pub fn from_arrays(field: &str, arrays: &[Array2<f64>]) -> Result<Self> {
        let first = arrays
            .first()
            .ok_or_else(|| Error::invalid(field, "[]", "give at least one plane"))?;
        let (rows, cols) = first.dim();
        let mut data = Vec::with_capacity(arrays.len() * rows * cols);
        for (k, a) in arrays.iter().enumerate() {
            if a.dim() != (rows, cols) {
                return Err(Error::invalid(
                    format!("{field}[{k}]"),
                    format!("{:?}", a.dim()),
                    format!(
                        "every plane must have the first plane's shape {:?}",
                        (rows, cols)
                    ),
                ));
            }
            data.extend(a.iter());
        }
        Ok(Planes {
            planes: arrays.len(),
            rows,
            cols,
            data,
        })
    }

    /// Converts band planes back to a cube with the given band centres.
    ///
    /// # Errors
    /// As [`Cube::new`].
    pub fn to_cube(&self, bands_nm: &[f64]) -> Result<Cube> {
        let (r, c, l) = (self.rows, self.cols, self.planes);
        let n = r * c;
        let data = Array3::from_shape_fn((r, c, l), |(i, j, k)| self.data[k * n + i * c + j]);
        Cube::new(data, bands_nm.to_vec())
    }

    /// Euclidean norm of all samples.
    pub fn norm(&self) -> f64 {
        self.data.iter().map(|v| v * v).sum::<f64>().sqrt()
    }
}

impl Cube {
    /// A checked cube.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an empty cube, a band count that differs
    /// from `bands_nm.len()`, band centres that are not finite, positive and
    /// strictly increasing, or a non-finite sample (named by its index).
    pub fn new(data: Array3<f64>, bands_nm: Vec<f64>) -> Result<Self> {
        let (r, c, l) = data.dim();
        if r == 0 || c == 0 || l == 0 {
            return Err(Error::invalid(
                "cube",
                format!("{:?}", data.dim()),
                "the cube must have at least one row, column and band",
            ));
        }
        if bands_nm.len() != l {
            return Err(Error::invalid(
                "bands_nm",
                format!("{} centres", bands_nm.len()),
                format!("the cube has {l} bands: give one centre wavelength per band"),
            ));
        }
        check_bands(&bands_nm)?;
        if let Some(((i, j, k), v)) = data.indexed_iter().find(|(_, v)| !v.is_finite()) {
            return Err(Error::invalid(
                format!("cube[{i}, {j}, {k}]"),
                v,
                "every sample must be finite (replace NaN/inf pixels first)",
            ));
        }
        Ok(Cube { data, bands_nm })
    }

    /// `(rows, columns, bands)`.
    pub fn dim(&self) -> (usize, usize, usize) {
        self.data.dim()
    }

    /// Number of bands.
    pub fn bands(&self) -> usize {
        self.bands_nm.len()
    }

    /// One band as a view.
    pub fn band(&self, k: usize) -> ArrayView2<'_, f64> {
        self.data.index_axis(ndarray::Axis(2), k)
    }

    /// The band-major copy.
    pub fn to_planes(&self) -> Planes {
        let (r, c, l) = self.dim();
        let mut p = Planes::zeros(l, r, c);
        let n = r * c;
        for ((i, j, k), v) in self.data.indexed_iter() {
            p.data[k * n + i * c + j] = *v;
        }
        p
    }

    /// Largest sample.
    pub fn max(&self) -> f64 {
        self.data.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
    }

    /// The spectrum at one pixel.
    pub fn spectrum(&self, row: usize, col: usize) -> Vec<f64> {
        (0..self.bands())
            .map(|k| self.data[[row, col, k]])
            .collect()
    }
}

/// Checks band centres: finite, positive, strictly increasing.
///
/// # Errors
/// [`Error::InvalidInput`] naming `bands_nm[k]`.
pub fn check_bands(bands_nm: &[f64]) -> Result<()> {
    if bands_nm.is_empty() {
        return Err(Error::invalid(
            "bands_nm",
            "[]",
            "give at least one band centre",
        ));
    }
    for (k, w) in bands_nm.iter().enumerate() {
        if !(w.is_finite() && *w > 0.0) {
            return Err(Error::invalid(
                format!("bands_nm[{k}]"),
                w,
                "band centres must be positive finite wavelengths in nm",
            ));
        }
        if k > 0 && *w <= bands_nm[k - 1] {
            return Err(Error::invalid(
                format!("bands_nm[{k}]"),
                w,
                format!(
                    "band centres must increase strictly (previous {})",
                    bands_nm[k - 1]
                ),
            ));
        }
    }
    Ok(())
}

/// `count` centres from `start_nm` to `stop_nm`, both included
/// (`start + k·(stop − start)/(count − 1)`; one band sits at `start`).
///
/// # Errors
/// [`Error::InvalidInput`] for `count = 0`, non-finite ends or `stop ≤ start`
/// with more than one band.
pub fn linspace_bands(start_nm: f64, stop_nm: f64, count: usize) -> Result<Vec<f64>> {
    if count == 0 {
        return Err(Error::invalid(
            "bands_nm.count",
            0,
            "give at least one band",
        ));
    }
    if count == 1 {
        let b = vec![start_nm];
        check_bands(&b)?;
        return Ok(b);
    }
    if stop_nm.partial_cmp(&start_nm) != Some(std::cmp::Ordering::Greater) {
        return Err(Error::invalid(
            "bands_nm.stop",
            stop_nm,
            format!("must exceed start = {start_nm}"),
        ));
    }
    let step = (stop_nm - start_nm) / (count - 1) as f64;
    let b: Vec<f64> = (0..count).map(|k| start_nm + k as f64 * step).collect();
    check_bands(&b)?;
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planes_round_trip_and_checks() {
        let data =
            Array3::from_shape_fn((3, 4, 2), |(i, j, k)| (i * 10 + j) as f64 + 0.5 * k as f64);
        let cube = Cube::new(data.clone(), vec![500.0, 510.0]).unwrap();
        let p = cube.to_planes();
        assert_eq!(p.plane(1)[5], data[[1, 1, 1]]);
        assert_eq!(p.to_cube(&cube.bands_nm).unwrap(), cube);
        assert!(Cube::new(data.clone(), vec![500.0]).is_err());
        assert!(Cube::new(data.clone(), vec![510.0, 500.0]).is_err());
        let mut bad = data;
        bad[[2, 3, 1]] = f64::NAN;
        let e = Cube::new(bad, vec![500.0, 510.0]).unwrap_err().to_string();
        assert!(e.contains("cube[2, 3, 1]"), "{e}");
        let b = linspace_bands(450.0, 650.0, 28).unwrap();
        assert!((b[27] - 650.0).abs() < 1e-12 && (b[1] - 450.0 - 200.0 / 27.0).abs() < 1e-12);
    }
}
