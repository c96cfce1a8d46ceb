//! Cube quality against a truth cube.
//!
//! - PSNR per band `10·log10(1/MSE_k)` (peak 1), and its mean over bands.
//! - SSIM per band (Wang, Bovik, Sheikh & Simoncelli, IEEE TIP 13, 600
//!   (2004), eq. 13) with a 7 × 7 uniform window, `C1 = (0.01)²`,
//!   `C2 = (0.03)²` (data range 1) and unbiased local (co)variances
//!   (`·49/48`), averaged over the window centres whose window lies inside
//!   the band — scikit-image's `structural_similarity` defaults, so that the
//!   numbers compare with numpy/scikit-image references; then the mean over
//!   bands. (The core's [`aperture::restore::metrics::ssim`] is the paper's
//!   Gaussian-window variant.)
//! - SAM, the spectral angle `arccos(⟨a, b⟩/(‖a‖‖b‖))` in degrees per pixel
//!   (Kruse et al., Remote Sens. Environ. 44, 145 (1993)), averaged over the
//!   pixels where both spectra are non-zero.

use crate::{Error, Planes, Result};
use rayon::prelude::*;

/// SSIM window side.
pub const SSIM_WIN: usize = 7;

/// Scores of one cube against the truth.
#[derive(Debug, Clone, PartialEq)]
pub struct CubeScores {
    /// Mean over bands of the per-band PSNR, dB.
    pub psnr_db: f64,
    /// PSNR of each band, dB.
    pub psnr_per_band_db: Vec<f64>,
    /// Mean over bands of the per-band SSIM.
    pub ssim: f64,
    /// Mean spectral angle, degrees.
    pub sam_deg: f64,
}

fn check(x: &Planes, truth: &Planes) -> Result<()> {
    if (x.planes, x.rows, x.cols) != (truth.planes, truth.rows, truth.cols) {
        return Err(Error::invalid(
            "truth",
            format!("{}×{}×{}", truth.rows, truth.cols, truth.planes),
            format!(
                "the truth cube must match the reconstruction's {}×{}×{}",
                x.rows, x.cols, x.planes
            ),
        ));
    }
    Ok(())
}

/// PSNR of every band (peak 1), dB; `+∞` for an exact band.
///
/// # Errors
/// [`Error::InvalidInput`] for cubes of different shapes.
pub fn psnr_per_band(x: &Planes, truth: &Planes) -> Result<Vec<f64>> {
    check(x, truth)?;
    let n = x.plane_len();
    Ok(x.data
        .par_chunks(n)
        .zip(truth.data.par_chunks(n))
        .map(|(a, b)| {
            let mse = a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>() / n as f64;
            if mse == 0.0 {
                f64::INFINITY
            } else {
                -10.0 * mse.log10()
            }
        })
        .collect())
}

/// Mean over bands of [`psnr_per_band`].
///
/// # Errors
/// As [`psnr_per_band`].
pub fn psnr_db(x: &Planes, truth: &Planes) -> Result<f64> {
    let p = psnr_per_band(x, truth)?;
    Ok(p.iter().sum::<f64>() / p.len() as f64)
}

/// Summed-area table with a zero first row and column.
fn integral(a: &[f64], rows: usize, cols: usize) -> Vec<f64> {
    let w = cols + 1;
    let mut s = vec![0.0; (rows + 1) * w];
    for i in 0..rows {
        let mut run = 0.0;
        for j in 0..cols {
            run += a[i * cols + j];
            s[(i + 1) * w + j + 1] = s[i * w + j + 1] + run;
        }
    }
    s
}

fn box_sum(s: &[f64], cols: usize, i: usize, j: usize, h: usize) -> f64 {
    let w = cols + 1;
    s[(i + h) * w + j + h] - s[i * w + j + h] - s[(i + h) * w + j] + s[i * w + j]
}

/// SSIM of one band (see the module doc); `None` for bands under 7 × 7.
pub fn ssim_band(a: &[f64], b: &[f64], rows: usize, cols: usize) -> Option<f64> {
    let h = SSIM_WIN;
    if rows < h || cols < h {
        return None;
    }
    let (c1, c2) = (0.01f64.powi(2), 0.03f64.powi(2));
    let np = (h * h) as f64;
    let cov = np / (np - 1.0);
    let prod = |f: &dyn Fn(f64, f64) -> f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| f(*x, *y)).collect()
    };
    let sa = integral(a, rows, cols);
    let sb = integral(b, rows, cols);
    let saa = integral(&prod(&|x, _| x * x), rows, cols);
    let sbb = integral(&prod(&|_, y| y * y), rows, cols);
    let sab = integral(&prod(&|x, y| x * y), rows, cols);
    let mut total = 0.0;
    for i in 0..=rows - h {
        for j in 0..=cols - h {
            let ux = box_sum(&sa, cols, i, j, h) / np;
            let uy = box_sum(&sb, cols, i, j, h) / np;
            let vx = cov * (box_sum(&saa, cols, i, j, h) / np - ux * ux);
            let vy = cov * (box_sum(&sbb, cols, i, j, h) / np - uy * uy);
            let vxy = cov * (box_sum(&sab, cols, i, j, h) / np - ux * uy);
            total += ((2.0 * ux * uy + c1) * (2.0 * vxy + c2))
                / ((ux * ux + uy * uy + c1) * (vx + vy + c2));
        }
    }
    Some(total / ((rows - h + 1) * (cols - h + 1)) as f64)
}

/// Mean over bands of [`ssim_band`].
///
/// # Errors
/// As [`psnr_per_band`], and for bands smaller than 7 × 7.
pub fn ssim(x: &Planes, truth: &Planes) -> Result<f64> {
    check(x, truth)?;
    let n = x.plane_len();
    let v: Option<Vec<f64>> = x
        .data
        .par_chunks(n)
        .zip(truth.data.par_chunks(n))
        .map(|(a, b)| ssim_band(a, b, x.rows, x.cols))
        .collect();
    let v = v.ok_or_else(|| {
        Error::invalid(
            "cube",
            format!("{}×{}", x.rows, x.cols),
            "SSIM needs bands of at least 7×7",
        )
    })?;
    Ok(v.iter().sum::<f64>() / v.len() as f64)
}

/// Mean spectral angle in degrees (see the module doc); 0 when no pixel has
/// two non-zero spectra.
///
/// # Errors
/// As [`psnr_per_band`].
pub fn sam_deg(x: &Planes, truth: &Planes) -> Result<f64> {
    check(x, truth)?;
    let n = x.plane_len();
    let (sum, count) = (0..n)
        .into_par_iter()
        .map(|p| {
            let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
            for k in 0..x.planes {
                let (a, b) = (x.data[k * n + p], truth.data[k * n + p]);
                ab += a * b;
                aa += a * a;
                bb += b * b;
            }
            if aa > 0.0 && bb > 0.0 {
                (
                    (ab / (aa.sqrt() * bb.sqrt()))
                        .clamp(-1.0, 1.0)
                        .acos()
                        .to_degrees(),
                    1usize,
                )
            } else {
                (0.0, 0)
            }
        })
        .reduce(|| (0.0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    Ok(if count > 0 { sum / count as f64 } else { 0.0 })
}

/// PSNR, per-band PSNR, SSIM and SAM together.
///
/// # Errors
/// As [`ssim`].
pub fn score(x: &Planes, truth: &Planes) -> Result<CubeScores> {
    let per = psnr_per_band(x, truth)?;
    Ok(CubeScores {
        psnr_db: per.iter().sum::<f64>() / per.len() as f64,
        psnr_per_band_db: per,
        ssim: ssim(x, truth)?,
        sam_deg: sam_deg(x, truth)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms() {
        let t = Planes {
            planes: 2,
            rows: 8,
            cols: 8,
            data: (0..128).map(|i| (i % 7) as f64 / 7.0).collect(),
        };
        let mut x = t.clone();
        x.data.iter_mut().take(64).for_each(|v| *v += 0.1);
        let p = psnr_per_band(&x, &t).unwrap();
        assert!((p[0] - 20.0).abs() < 1e-9 && p[1].is_infinite());
        // SSIM of an image with itself is 1
        assert!((ssim(&t, &t).unwrap() - 1.0).abs() < 1e-12);
        // SAM: scaling a spectrum keeps the angle 0; swapping (1,0) ↔ (0,1) gives 90°
        let mut s = t.clone();
        s.data.iter_mut().for_each(|v| *v *= 3.0);
        assert!(sam_deg(&s, &t).unwrap() < 1e-6);
        let a = Planes {
            planes: 2,
            rows: 1,
            cols: 1,
            data: vec![1.0, 0.0],
        };
        let b = Planes {
            planes: 2,
            rows: 1,
            cols: 1,
            data: vec![0.0, 1.0],
        };
        assert!((sam_deg(&a, &b).unwrap() - 90.0).abs() < 1e-12);
    }
}
