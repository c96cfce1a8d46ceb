//! Synthetic cubes with measured spectra, and the spectral rank.
//!
//! - Band model: band `k` has centre `λ_k` and the common width `w` of the
//!   band spacing; its value is the box average over `[λ_k − w/2, λ_k + w/2]`
//!   (see [`crate::spectra`]) of the radiance `R(λ)·D65(λ)`, the product taken
//!   at the tables' 5 nm samples and interpolated linearly between them.
//!   For 28 bands on 450–650 nm the centres are `450 + k·200/27` nm and the
//!   boxes 7.41 nm wide.
//! - [`colorchecker_chart`]: the 24 patches (Ohta's reflectances × D65) in
//!   4 rows × 6 columns. The image is cut into 4 × 6 equal cells; each holds
//!   its patch centred, `round(54·rows/256)` rows by `round(34·cols/256)`
//!   columns (54 × 34 px at 256², in cells of 64 × 42.7 px); the frame
//!   between and around the patches has half the black patch's radiance.
//! - [`scene_from_srgb`]: every pixel's sRGB colour is decoded to linear sRGB
//!   `c` and written as a non-negative mix `w` of the 24 patches' linear-sRGB
//!   colours `A` (3 × 24, under D65, see
//!   [`crate::colour::colorchecker_linear_srgb`]), `w = argmin_{w≥0}
//!   ‖Aw − c‖² + ρ‖w‖²` with the ridge `ρ =` [`SCENE_RIDGE`]; its spectrum is
//!   `Σ_p w_p·R_p(λ)·D65(λ)`.
//! - Both cubes are scaled to a global maximum of 1.
//! - [`spectral_rank`]: the number of singular values of the
//!   (pixels × bands) matrix above a fraction of the first.

use crate::colour::{colorchecker_linear_srgb, srgb_decode};
use crate::cube::{check_bands, linspace_bands};
use crate::nnls::{nnls_normal, symmetric_eigenvalues};
use crate::spectra::{box_average, colorchecker_ohta, d65, PATCHES};
use crate::{Cube, Error, Result};
use ndarray::{Array3, ArrayView3, Axis};
use rayon::prelude::*;

/// Ridge weight `ρ` of the scene's non-negative least squares.
pub const SCENE_RIDGE: f64 = 1e-3;

/// Index of the black patch (24, "black 2") in chart order.
pub const BLACK_PATCH: usize = 23;

/// `count` band centres from `start_nm` to `stop_nm`, both included.
///
/// # Panics
/// Never for `count ≥ 1` and `stop > start`; invalid ranges give an empty list.
pub fn reference_bands_nm(start_nm: f64, stop_nm: f64, count: usize) -> Vec<f64> {
    linspace_bands(start_nm, stop_nm, count).unwrap_or_default()
}

/// The common band width: the mean spacing of the centres (10 nm for one band).
pub fn band_width_nm(bands_nm: &[f64]) -> f64 {
    if bands_nm.len() < 2 {
        return 10.0;
    }
    (bands_nm[bands_nm.len() - 1] - bands_nm[0]) / (bands_nm.len() - 1) as f64
}

/// Radiance `R_p·D65` of the 24 patches, band-averaged: `[patch][band]`.
///
/// # Errors
/// [`Error::InvalidInput`] for bad band centres or bands outside 380–780 nm.
pub fn patch_radiances(bands_nm: &[f64]) -> Result<Vec<Vec<f64>>> {
    check_bands(bands_nm)?;
    let (cc, ill) = (colorchecker_ohta(), d65());
    let width = band_width_nm(bands_nm);
    cc.columns
        .iter()
        .map(|r| {
            let radiance: Vec<f64> = r.iter().zip(&ill.columns[0]).map(|(a, b)| a * b).collect();
            bands_nm
                .iter()
                .map(|b| box_average(&cc.wavelengths_nm, &radiance, *b, width))
                .collect()
        })
        .collect()
}

fn scale_to_unit_max(mut data: Array3<f64>, bands_nm: &[f64]) -> Result<Cube> {
    let peak = data.iter().cloned().fold(0.0f64, f64::max);
    if peak > 0.0 {
        data.mapv_inplace(|v| v / peak);
    }
    Cube::new(data, bands_nm.to_vec())
}

/// The ColorChecker chart cube (see the module doc).
///
/// # Errors
/// [`Error::InvalidInput`] for fewer than 8 rows or 12 columns, or bad bands.
pub fn colorchecker_chart(rows: usize, cols: usize, bands_nm: &[f64]) -> Result<Cube> {
    if rows < 8 || cols < 12 {
        return Err(Error::invalid(
            "chart size",
            format!("{rows}×{cols}"),
            "the chart needs at least 8 rows and 12 columns",
        ));
    }
    let spectra = patch_radiances(bands_nm)?;
    let l = bands_nm.len();
    let prow = ((54 * rows) as f64 / 256.0).round().max(1.0) as usize;
    let pcol = ((34 * cols) as f64 / 256.0).round().max(1.0) as usize;
    let frame: Vec<f64> = spectra[BLACK_PATCH].iter().map(|v| 0.5 * v).collect();
    let mut data = Array3::<f64>::zeros((rows, cols, l));
    for i in 0..rows {
        for j in 0..cols {
            // cell (ci, cj) of the 4 × 6 grid, its patch centred in it
            let (ci, cj) = (i * 4 / rows, j * 6 / cols);
            let r0 = (ci * rows) as f64 / 4.0 + (rows as f64 / 4.0 - prow as f64) / 2.0;
            let c0 = (cj * cols) as f64 / 6.0 + (cols as f64 / 6.0 - pcol as f64) / 2.0;
            let (r0, c0) = (r0.round() as usize, c0.round() as usize);
            let inside = (r0..r0 + prow).contains(&i) && (c0..c0 + pcol).contains(&j);
            let s = if inside {
                &spectra[ci * 6 + cj]
            } else {
                &frame
            };
            for k in 0..l {
                data[[i, j, k]] = s[k];
            }
        }
    }
    scale_to_unit_max(data, bands_nm)
}

/// The centre `rows × cols` crop of an `(rows, cols, channels)` image.
///
/// # Errors
/// [`Error::InvalidInput`] when the image is smaller than the crop.
pub fn centre_crop(image: ArrayView3<'_, f64>, rows: usize, cols: usize) -> Result<Array3<f64>> {
    let (r, c, _) = image.dim();
    if rows > r || cols > c || rows == 0 || cols == 0 {
        return Err(Error::invalid(
            "scene size",
            format!("{r}×{c}"),
            format!("the scene must be at least {rows}×{cols} for a {rows}×{cols} crop"),
        ));
    }
    let (r0, c0) = ((r - rows) / 2, (c - cols) / 2);
    Ok(image
        .slice(ndarray::s![r0..r0 + rows, c0..c0 + cols, ..])
        .to_owned())
}

/// A scene cube from an sRGB-encoded image `(rows, cols, 3)` in `[0, 1]`
/// (see the module doc).
///
/// # Errors
/// [`Error::InvalidInput`] for an image without 3 channels, a sample outside
/// `[0, 1]` or bad bands.
pub fn scene_from_srgb(rgb: ArrayView3<'_, f64>, bands_nm: &[f64]) -> Result<Cube> {
    let (rows, cols, ch) = rgb.dim();
    if ch != 3 || rows == 0 || cols == 0 {
        return Err(Error::invalid(
            "scene",
            format!("{:?}", rgb.dim()),
            "the scene must be an RGB image (rows, columns, 3)",
        ));
    }
    if let Some(v) = rgb
        .iter()
        .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
    {
        return Err(Error::invalid(
            "scene",
            v,
            "sRGB samples must lie in [0, 1]",
        ));
    }
    let spectra = patch_radiances(bands_nm)?;
    let a = colorchecker_linear_srgb();
    let n = PATCHES;
    let mut q_mat = vec![0.0; n * n];
    for p in 0..n {
        for r in 0..n {
            q_mat[p * n + r] = (0..3).map(|c| a[p][c] * a[r][c]).sum::<f64>();
        }
        q_mat[p * n + p] += SCENE_RIDGE;
    }
    let l = bands_nm.len();
    let mut data = Array3::<f64>::zeros((rows, cols, l));
    data.axis_iter_mut(Axis(0))
        .into_par_iter()
        .enumerate()
        .for_each(|(i, mut row)| {
            for j in 0..cols {
                let c = [0, 1, 2].map(|k| srgb_decode(rgb[[i, j, k]]));
                let q: Vec<f64> = (0..n)
                    .map(|p| (0..3).map(|k| a[p][k] * c[k]).sum())
                    .collect();
                let w = nnls_normal(&q_mat, &q);
                for k in 0..l {
                    row[[j, k]] = (0..n).map(|p| w[p] * spectra[p][k]).sum();
                }
            }
        });
    scale_to_unit_max(data, bands_nm)
}

/// Singular values of the cube as a (pixels × bands) matrix, descending
/// (square roots of the eigenvalues of the bands × bands Gram matrix).
pub fn spectral_singular_values(cube: &Cube) -> Vec<f64> {
    let l = cube.bands();
    let mut gram = vec![0.0; l * l];
    for px in cube.data.lanes(Axis(2)) {
        for a in 0..l {
            for b in 0..l {
                gram[a * l + b] += px[a] * px[b];
            }
        }
    }
    symmetric_eigenvalues(&gram, l)
        .into_iter()
        .map(|e| e.max(0.0).sqrt())
        .collect()
}

/// Spectral rank: singular values above `fraction` (e.g. 0.01) of the first.
pub fn spectral_rank(cube: &Cube, fraction: f64) -> usize {
    let s = spectral_singular_values(cube);
    let first = s.first().copied().unwrap_or(0.0);
    s.iter().filter(|v| **v > fraction * first).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chart_layout_and_scale() {
        let bands = reference_bands_nm(450.0, 650.0, 28);
        let cube = colorchecker_chart(256, 256, &bands).unwrap();
        assert!((cube.max() - 1.0).abs() < 1e-15);
        let sp = patch_radiances(&bands).unwrap();
        let scale = cube.data[[32, 21, 5]] / sp[0][5];
        // the frame is half the black patch
        assert!((cube.data[[0, 0, 9]] - 0.5 * sp[BLACK_PATCH][9] * scale).abs() < 1e-12);
        // a patch spans 54 rows × 34 columns: patch 1 (dark skin) in cell (0, 0)
        let rows_in: usize = (0..64)
            .filter(|i| (cube.data[[*i, 21, 5]] - sp[0][5] * scale).abs() < 1e-12)
            .count();
        let cols_in: usize = (0..43)
            .filter(|j| (cube.data[[32, *j, 5]] - sp[0][5] * scale).abs() < 1e-12)
            .count();
        assert_eq!((rows_in, cols_in), (54, 34));
        // patch 24 (black) sits in the last cell, framed on both sides
        assert!((cube.data[[224, 235, 3]] - sp[BLACK_PATCH][3] * scale).abs() < 1e-12);
        assert!((cube.data[[224, 254, 3]] - 0.5 * sp[BLACK_PATCH][3] * scale).abs() < 1e-12);
    }
}
