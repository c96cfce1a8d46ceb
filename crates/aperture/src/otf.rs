//! OTF, MTF and PTF of a sampled PSF, and their 1D slices.
//!
//! `OTF(f) = F{PSF}(f) / F{PSF}(0)`: the MTF is its modulus, normalised to 1 at
//! zero frequency; the PTF its phase, relative to the grid centre (the chief
//! ray), in radians. The frequency sample is `1/(M·dx)` cycles/metre; frequency
//! axes are also given normalised to the incoherent cutoff `1/(λ_ref·N)`.
//! Arrays are centred, DC at `[M/2, M/2]`.

use crate::fft::complex2::{fft_rows, transpose_into};
use crate::fft::Precision;
use crate::grid::{Grid, Plane};
use crate::propagation::FocusPlan;
use crate::psf::Psf;
use ndarray::Array2;
use num_complex::Complex64;

/// A 2D MTF on a frequency grid.
#[derive(Debug, Clone)]
pub struct Mtf {
    /// `|OTF|`, 1 at `[M/2, M/2]`.
    pub data: Array2<f64>,
    /// Frequency grid (cycles per metre).
    pub grid: Grid,
    /// Incoherent cutoff `1/(λ_ref·N)` in cycles per metre.
    pub cutoff_cyc_per_m: f64,
}

/// 1D cuts through an MTF from zero frequency outwards.
#[derive(Debug, Clone, PartialEq)]
pub struct MtfSlices {
    /// Frequencies in cycles per metre.
    pub freq_cyc_per_m: Vec<f64>,
    /// Frequencies normalised to the cutoff.
    pub freq_norm: Vec<f64>,
    /// Along +x (row through DC).
    pub x: Vec<f64>,
    /// Along +y (column through DC).
    pub y: Vec<f64>,
    /// Azimuthal average over rings of width one frequency sample.
    pub radial: Vec<f64>,
}

/// MTF of a PSF (square grid), using a real-input FFT in `f64`.
pub fn mtf_of_psf(psf: &Psf) -> Mtf {
    mtf_of_psf_in(psf, Precision::F64)
}

/// As [`mtf_of_psf`], the FFT in `precision` (input, output and the DC
/// normalisation stay `f64`).
pub fn mtf_of_psf_in(psf: &Psf, precision: Precision) -> Mtf {
    let m = psf.grid.cols;
    let mut out = vec![0.0; m * m];
    if let Ok(plan) = FocusPlan::with_precision(m, m, precision) {
        let mut work = plan.workspace();
        let img = psf.data.as_standard_layout();
        // |FFT| divided by its DC in one pass (as normalise_dc after it, to the bit)
        plan.mtf_real(img.as_slice().unwrap_or(&[]), &mut work, &mut out, true);
    }
    Mtf {
        data: Array2::from_shape_vec((m, m), out).unwrap_or_else(|_| Array2::zeros((m, m))),
        grid: frequency_grid(&psf.grid),
        cutoff_cyc_per_m: 1.0 / (psf.reference_wavelength_m * psf.f_number),
    }
}

/// Divides a centred `m×m` spectrum by its DC value.
pub fn normalise_dc(out: &mut [f64], m: usize) {
    let dc = out[(m / 2) * m + m / 2];
    if dc > 0.0 {
        let inv = 1.0 / dc;
        out.iter_mut().for_each(|v| *v *= inv);
    }
}

/// The frequency grid of the spectrum of an image grid: `df = 1/(M·dx)`.
pub fn frequency_grid(image: &Grid) -> Grid {
    Grid::centred(
        image.cols,
        1.0 / (image.cols as f64 * image.dx),
        Plane::Frequency,
    )
}

/// Complex OTF of a PSF, centred, phase relative to the grid centre.
pub fn otf_of_psf(psf: &Psf) -> Array2<Complex64> {
    let m = psf.grid.cols;
    let half = m / 2;
    // ifftshift: put the grid centre at index 0 so the phase is relative to it
    let mut a: Vec<Complex64> = (0..m * m)
        .map(|k| {
            let (i, j) = (k / m, k % m);
            Complex64::new(psf.data[[(i + half) % m, (j + half) % m]], 0.0)
        })
        .collect();
    let fft = crate::fft::plan(m, false);
    let mut b = vec![Complex64::default(); m * m];
    fft_rows(&mut a, m, &fft, true);
    transpose_into(&a, m, m, &mut b, m, 0, true);
    fft_rows(&mut b, m, &fft, true);
    let dc = b[0];
    Array2::from_shape_fn((m, m), |(y, x)| {
        let (ky, kx) = ((y + m - half) % m, (x + m - half) % m);
        if dc.norm() > 0.0 {
            b[kx * m + ky] / dc
        } else {
            Complex64::default()
        }
    })
}

impl Mtf {
    /// Slices from DC up to the grid's Nyquist frequency.
    pub fn slices(&self) -> MtfSlices {
        let m = self.grid.cols;
        let c = m / 2;
        let df = self.grid.dx;
        let count = m - c; // DC .. last sample on the + side
        let mut ring_sum = vec![0.0; count];
        let mut ring_n = vec![0usize; count];
        for ((i, j), v) in self.data.indexed_iter() {
            let r = ((i as f64 - c as f64).powi(2) + (j as f64 - c as f64).powi(2)).sqrt();
            let k = r.round() as usize;
            if k < count {
                ring_sum[k] += v;
                ring_n[k] += 1;
            }
        }
        let freq: Vec<f64> = (0..count).map(|k| k as f64 * df).collect();
        MtfSlices {
            freq_norm: freq.iter().map(|f| f / self.cutoff_cyc_per_m).collect(),
            x: (0..count).map(|k| self.data[[c, c + k]]).collect(),
            y: (0..count).map(|k| self.data[[c + k, c]]).collect(),
            radial: ring_sum
                .iter()
                .zip(&ring_n)
                .map(|(s, n)| if *n > 0 { s / *n as f64 } else { 0.0 })
                .collect(),
            freq_cyc_per_m: freq,
        }
    }
}

/// Linear interpolation of `values` sampled at `freqs` (ascending); 0 beyond the last sample.
pub fn interpolate(freqs: &[f64], values: &[f64], f: f64) -> f64 {
    if freqs.is_empty() || f < freqs[0] {
        return values.first().copied().unwrap_or(0.0);
    }
    for k in 1..freqs.len() {
        if f <= freqs[k] {
            let t = (f - freqs[k - 1]) / (freqs[k] - freqs[k - 1]);
            return values[k - 1] + t * (values[k] - values[k - 1]);
        }
    }
    0.0
}
