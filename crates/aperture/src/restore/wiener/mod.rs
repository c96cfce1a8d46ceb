//! The Wiener filter with a signal-spectrum prior and a white-noise model.
//!
//! For a measured image `y = h ⊛ x + n` with signal power spectrum `S_f`
//! and noise power spectrum `S_n`, the linear estimate of least mean square
//! error is `X̂ = W·Y` with
//! `W = H*·S_f / (|H|²·S_f + S_n)` (Wiener 1949; Gonzalez & Woods, *Digital
//! Image Processing*, §5.8). The mean (zero frequency) is always restored
//! exactly, `W(0) = 1/H(0)`.
//!
//! ## Spectra and units
//! Power spectra here are per-pixel power spectral densities,
//! `P(f) = |DFT(image)|² / N` for an `N`-pixel image, so that white noise of
//! variance `σ²` has `P = σ²` at every frequency and the signal and noise
//! terms of `W` are on one scale. Frequencies are in cycles per pixel; a
//! radial frequency is `f = √(fx² + fy²)`.
//! - [`SignalPrior::Spectrum`]: a [`RadialSpectrum`] measured from an image
//!   ([`RadialSpectrum::measure`]: mean removed, Hann-windowed periodogram
//!   normalised by `Σw²`, averaged over rings of width `1/min(rows, cols)`),
//!   e.g. a sharp exemplar of the scene class, in the intensity units of the
//!   measured image.
//! - [`SignalPrior::PowerLaw`]: `S_f(f) = A·f^(−β)`; natural scenes have
//!   `β ≈ 2` (D. J. Field, JOSA A 4, 2379 (1987); van der Schaaf & van
//!   Hateren, Vision Res. 36, 2759 (1996)). [`RadialSpectrum::fit_power_law`]
//!   fits `A` and `β` by least squares in log–log coordinates.
//! - [`SignalPrior::FitPowerLaw`]: the power law is fitted at restore time
//!   from the measured image itself, `S_f ≈ (P_y − σ²)/⟨|H|²⟩` on the rings
//!   where the measured power is at least four times the noise and the
//!   ring-averaged `|H|²` at least 0.01, between 2 rings and 0.5 cycles per
//!   pixel; `β` is clamped to `[0, 6]`.
//! - [`SignalPrior::FlatK`]: `W = H*/(|H|² + K)` with a constant
//!   noise-to-signal ratio `K`. Offered only as an explicit choice: the
//!   power of natural scenes falls roughly as `f^(−2)` while white noise is
//!   flat, so the true noise-to-signal ratio grows by orders of magnitude
//!   across the band. A `K` small enough to restore the low frequencies
//!   amplifies noise at the high ones (by up to `1/(2√K)`), one large enough
//!   to hold the noise back blurs the rest: the flat filter is badly
//!   under-regularised for natural scenes.
//!
//! The noise is white ([`NoiseLevel`]): either a variance, or a
//! [`NoiseModel`] evaluated at the mean of the measured image,
//! `σ² = NoiseModel::noise_variance_normalised(mean)`, with the measured image
//! in the model's normalised units.
//!
//! Boundaries are periodic unless [`Wiener::boundary`] says otherwise (see
//! [`crate::restore`]).

mod prepared;

pub use prepared::PreparedWiener;

use super::{
    check_array, check_array_fast, Boundary, Deconvolver, Fft2, Precision, Problem, RestoreReport,
};
use crate::error::{require_finite, Error, Result};
use crate::fft::pages::zeros_huge;
use crate::fft::real2::{narrow_c, widen_c, Pooled};
use crate::noise::NoiseModel;
use ndarray::Array2;
use num_complex::Complex;
use num_complex::Complex64;
use rayon::prelude::*;
use std::time::Instant;

/// A radially averaged power spectral density (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct RadialSpectrum {
    /// Mean radial frequency of each ring, cycles per pixel, ascending, > 0.
    pub freq_cyc_per_px: Vec<f64>,
    /// Mean power spectral density on each ring (per pixel).
    pub psd: Vec<f64>,
}

/// A power-law spectrum `A·f^(−β)`, `f` in cycles per pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    /// `A`: the density at 1 cycle per pixel.
    pub amplitude: f64,
    /// `β`, the spectral slope (about 2 for natural scenes).
    pub beta: f64,
}

impl PowerLaw {
    /// `A·f^(−β)` (infinite at `f = 0`).
    pub fn psd(&self, f_cyc_per_px: f64) -> f64 {
        self.amplitude * f_cyc_per_px.powf(-self.beta)
    }

    fn validate(&self) -> Result<()> {
        if !(self.amplitude.is_finite() && self.amplitude > 0.0) {
            return Err(Error::invalid(
                "wiener.power_law.amplitude",
                self.amplitude,
                "must be a positive finite spectral density",
            ));
        }
        require_finite("wiener.power_law.beta", self.beta)?;
        Ok(())
    }
}

/// Columns of the half spectrum per block of [`ring_average`]'s sums.
const RING_BLOCK: usize = 16;

/// Ring averages of a function of the half spectrum on `fft`'s grid: rings
/// of width `1/min(rows, cols)` indexed by `round(f/df)`; returns
/// `(mean frequency, mean value, count)` per ring, counts including the
/// mirrored half.
fn ring_average<T: Pooled, F: Fn(usize, usize) -> f64 + Sync>(
    fft: &Fft2<T>,
    value: F,
) -> Vec<(f64, f64, f64)> {
    let df = 1.0 / fft.rows().min(fft.cols()) as f64;
    let rings = (0.5f64.sqrt() / df).ceil() as usize + 2;
    let rows = fft.rows();
    // ring sums per fixed block of columns, then the blocks added in order:
    // the same association for any thread count
    let half = fft.half();
    let per_block: Vec<Vec<(f64, f64, f64)>> = (0..half.div_ceil(RING_BLOCK))
        .into_par_iter()
        .map(|b| {
            let mut acc = vec![(0.0, 0.0, 0.0); rings];
            for kx in b * RING_BLOCK..((b + 1) * RING_BLOCK).min(half) {
                let w = fft.weight(kx);
                for ky in 0..rows {
                    let (fx, fy) = fft.freq(kx, ky);
                    let f = (fx * fx + fy * fy).sqrt();
                    let k = ((f / df).round() as usize).min(rings - 1);
                    acc[k].0 += w * f;
                    acc[k].1 += w * value(kx, ky);
                    acc[k].2 += w;
                }
            }
            acc
        })
        .collect();
    let mut total = vec![(0.0, 0.0, 0.0); rings];
    for col in per_block {
        for (x, y) in total.iter_mut().zip(col) {
            x.0 += y.0;
            x.1 += y.1;
            x.2 += y.2;
        }
    }
    total
        .into_iter()
        .map(|(f, v, n)| {
            if n > 0.0 {
                (f / n, v / n, n)
            } else {
                (0.0, 0.0, 0.0)
            }
        })
        .collect()
}

/// Hann-windowed, mean-removed periodogram `|DFT(w·(x − x̄))|²/Σw²` of a
/// row-major image on `fft`'s grid, ring-averaged.
fn windowed_rings<T: Pooled>(fft: &mut Fft2<T>, data: &[f64]) -> Vec<(f64, f64, f64)> {
    let (rows, cols) = (fft.rows(), fft.cols());
    let hann = |n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| {
                (std::f64::consts::PI * (i as f64 + 0.5) / n as f64)
                    .sin()
                    .powi(2)
            })
            .collect()
    };
    let (wy, wx) = (hann(rows), hann(cols));
    let mean = data.iter().sum::<f64>() / data.len() as f64;
    let sw2: f64 = wy.iter().map(|v| v * v).sum::<f64>() * wx.iter().map(|v| v * v).sum::<f64>();
    let windowed: Vec<f64> = data
        .par_chunks(cols)
        .enumerate()
        .flat_map_iter(|(i, row)| {
            let a = wy[i];
            row.iter().zip(&wx).map(move |(v, b)| (v - mean) * a * b)
        })
        .collect();
    let mut spec = fft.spectrum();
    fft.forward(&windowed, &mut spec);
    let inv = 1.0 / sw2;
    ring_average(fft, |kx, ky| widen_c(spec[kx * rows + ky]).norm_sqr() * inv)
}

impl RadialSpectrum {
    /// Measures the radially averaged power spectral density of `image`
    /// (mean removed, Hann window, rings of width `1/min(rows, cols)`; the
    /// zero-frequency ring is dropped).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an image smaller than 4×4 or not finite.
    pub fn measure(image: &Array2<f64>) -> Result<Self> {
        check_array("image", image)?;
        let (rows, cols) = image.dim();
        if rows < 4 || cols < 4 {
            return Err(Error::invalid(
                "image",
                format!("{rows}×{cols}"),
                "needs at least 4×4 pixels to measure a spectrum",
            ));
        }
        let data: Vec<f64> = image.iter().copied().collect();
        let mut fft = Fft2::new(rows, cols);
        Ok(Self::from_rings(&windowed_rings(&mut fft, &data)))
    }

    fn from_rings(rings: &[(f64, f64, f64)]) -> Self {
        let (freq, psd) = rings
            .iter()
            .skip(1)
            .filter(|r| r.2 > 0.0)
            .map(|r| (r.0, r.1))
            .unzip();
        RadialSpectrum {
            freq_cyc_per_px: freq,
            psd,
        }
    }

    /// The density at radial frequency `f`: interpolated linearly in log–log
    /// coordinates between rings (linearly where a value is 0), held constant
    /// beyond the first and last ring.
    pub fn psd_at(&self, f: f64) -> f64 {
        let (fs, ps) = (&self.freq_cyc_per_px, &self.psd);
        let n = fs.len().min(ps.len());
        if n == 0 {
            return 0.0;
        }
        if f <= fs[0] {
            return ps[0];
        }
        if f >= fs[n - 1] {
            return ps[n - 1];
        }
        let k = fs[..n].partition_point(|v| *v < f).clamp(1, n - 1);
        let (f0, f1, p0, p1) = (fs[k - 1], fs[k], ps[k - 1], ps[k]);
        if p0 > 0.0 && p1 > 0.0 && f0 > 0.0 {
            let t = (f / f0).ln() / (f1 / f0).ln();
            (p0.ln() + t * (p1 / p0).ln()).exp()
        } else {
            let t = (f - f0) / (f1 - f0);
            p0 + t * (p1 - p0)
        }
    }

    /// Least-squares fit of `ln P = ln A − β·ln f` over the rings with
    /// `f_min ≤ f ≤ f_max` and `P > 0`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a bad range or fewer than 3 rings in it.
    pub fn fit_power_law(&self, f_min: f64, f_max: f64) -> Result<PowerLaw> {
        if !(f_min.is_finite() && f_max.is_finite() && f_min > 0.0 && f_max > f_min) {
            return Err(Error::invalid(
                "fit range",
                format!("[{f_min}, {f_max}]"),
                "needs 0 < f_min < f_max (cycles per pixel)",
            ));
        }
        let points: Vec<(f64, f64)> = self
            .freq_cyc_per_px
            .iter()
            .zip(&self.psd)
            .filter(|(f, p)| **f >= f_min && **f <= f_max && **p > 0.0 && p.is_finite())
            .map(|(f, p)| (f.ln(), p.ln()))
            .collect();
        fit_log_log(&points).ok_or_else(|| {
            Error::invalid(
                "fit range",
                format!("[{f_min}, {f_max}] holds {} rings", points.len()),
                "needs at least 3 rings with positive power: widen the range",
            )
        })
    }

    fn validate(&self) -> Result<()> {
        let ok = !self.psd.is_empty()
            && self.psd.len() == self.freq_cyc_per_px.len()
            && self.psd.iter().all(|p| p.is_finite() && *p >= 0.0)
            && self.freq_cyc_per_px.iter().all(|f| f.is_finite())
            && self.freq_cyc_per_px.windows(2).all(|w| w[0] < w[1]);
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(
                "wiener.spectrum",
                format!("{} rings", self.psd.len()),
                "needs one finite density >= 0 per ring and ascending finite frequencies",
            ))
        }
    }
}

/// Least-squares line through `(ln f, ln P)`; `None` below 3 points.
fn fit_log_log(points: &[(f64, f64)]) -> Option<PowerLaw> {
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let (sxx, sxy) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (x - mx), b + (x - mx) * (y - my))
    });
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some(PowerLaw {
        amplitude: (my - slope * mx).exp(),
        beta: -slope,
    })
}

/// The signal prior of a [`Wiener`] filter (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub enum SignalPrior {
    /// A measured radially averaged spectrum.
    Spectrum(RadialSpectrum),
    /// A given power law `A·f^(−β)`.
    PowerLaw(PowerLaw),
    /// A power law fitted from the measured image at restore time.
    FitPowerLaw,
    /// A constant noise-to-signal ratio `K ≥ 0`, `W = H*/(|H|² + K)`; badly
    /// under-regularised for natural scenes (module doc). Ignores the noise level.
    FlatK(f64),
}

/// White noise of the measured image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoiseLevel {
    /// The variance from a detector model at the mean of the measured image.
    Model(NoiseModel),
    /// A given variance per pixel (in the squared units of the image).
    Variance(f64),
}

impl NoiseLevel {
    /// The noise variance for a measured image of mean `mean`.
    pub fn variance(&self, mean: f64) -> f64 {
        match self {
            NoiseLevel::Model(m) => m.noise_variance_normalised(mean),
            NoiseLevel::Variance(v) => *v,
        }
    }

    fn validate(&self) -> Result<()> {
        match self {
            NoiseLevel::Model(m) => m.validate(),
            NoiseLevel::Variance(v) if v.is_finite() && *v >= 0.0 => Ok(()),
            NoiseLevel::Variance(v) => Err(Error::invalid(
                "wiener.noise_variance",
                v,
                "must be a finite variance >= 0",
            )),
        }
    }
}

/// The Wiener deconvolution filter.
#[derive(Debug, Clone, PartialEq)]
pub struct Wiener {
    /// The signal spectrum.
    pub prior: SignalPrior,
    /// The noise spectrum (white).
    pub noise: NoiseLevel,
    /// Edge handling.
    pub boundary: Boundary,
    /// Width of the transform buffers: [`Precision::F32`] runs the FFTs and
    /// the spectrum products in `f32` (images in and out, the gain and the
    /// residual sums stay `f64`); restored PSNR within 0.01 dB of `f64` on
    /// the acceptance cases (tests/precision_f32.rs).
    pub precision: Precision,
}

impl Wiener {
    /// A filter with a signal prior and a noise level, periodic boundaries.
    pub fn new(prior: SignalPrior, noise: NoiseLevel) -> Self {
        Wiener {
            prior,
            noise,
            boundary: Boundary::Periodic,
            precision: Precision::F64,
        }
    }

    /// The flat noise-to-signal filter `H*/(|H|² + K)` (see [`SignalPrior::FlatK`]).
    pub fn flat(k: f64) -> Self {
        Self::new(SignalPrior::FlatK(k), NoiseLevel::Variance(0.0))
    }

    /// The same filter with another boundary treatment.
    pub fn boundary(mut self, boundary: Boundary) -> Self {
        self.boundary = boundary;
        self
    }

    /// The same filter with transforms in another precision.
    pub fn precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    fn validate(&self) -> Result<()> {
        self.noise.validate()?;
        match &self.prior {
            SignalPrior::Spectrum(s) => s.validate(),
            SignalPrior::PowerLaw(p) => p.validate(),
            SignalPrior::FitPowerLaw => Ok(()),
            SignalPrior::FlatK(k) if k.is_finite() && *k >= 0.0 => Ok(()),
            SignalPrior::FlatK(k) => Err(Error::invalid(
                "wiener.k",
                k,
                "must be a finite noise-to-signal ratio >= 0",
            )),
        }
    }
}

/// The power law fitted from the measured data of `problem` (module doc).
fn fit_from_measured<T: Pooled>(problem: &mut Problem<T>, noise_var: f64) -> Result<PowerLaw> {
    let data = std::mem::take(&mut problem.data);
    let measured = windowed_rings(&mut problem.fft, &data);
    problem.data = data;
    let rows = problem.fft.rows();
    let otf = problem.otf.stored();
    let mtf2 = ring_average(&problem.fft, |kx, ky| {
        widen_c(otf[kx * rows + ky]).norm_sqr()
    });
    let df = 1.0 / problem.fft.rows().min(problem.fft.cols()) as f64;
    let points: Vec<(f64, f64)> = measured
        .iter()
        .zip(&mtf2)
        .filter(|(m, h)| {
            m.2 > 0.0
                && m.0 >= 1.5 * df
                && m.0 <= 0.5
                && m.1 > 4.0 * noise_var
                && m.1 > 0.0
                && h.1 >= 0.01
        })
        .map(|(m, h)| (m.0.ln(), ((m.1 - noise_var) / h.1).ln()))
        .collect();
    let mut law = fit_log_log(&points).ok_or_else(|| {
        Error::invalid(
            "wiener.prior",
            format!("fit from the measured image: {} usable rings", points.len()),
            "fewer than 3 rings rise above the noise: give SignalPrior::Spectrum or PowerLaw",
        )
    })?;
    law.beta = law.beta.clamp(0.0, 6.0);
    Ok(law)
}

impl Deconvolver for Wiener {
    fn name(&self) -> &str {
        match self.prior {
            SignalPrior::FlatK(_) => "wiener-flat-k",
            _ => "wiener",
        }
    }

    fn restore(
        &self,
        measured: &Array2<f64>,
        psf: &Array2<f64>,
    ) -> Result<(Array2<f64>, RestoreReport)> {
        let start = Instant::now();
        self.validate()?;
        // the fitted prior needs the stored OTF; the other filters apply it
        // once, computing its columns on the fly
        let store = matches!(self.prior, SignalPrior::FitPowerLaw);
        let b = self.boundary;
        match self.precision {
            Precision::F64 => {
                let problem = Problem::with_otf(measured, psf, b, 2, store, store)?;
                self.restore_problem(problem, measured, None, start)
            }
            Precision::F32 => {
                let problem = Problem::<f32>::build(measured, psf, b, 2, store, store, None)?;
                self.restore_problem(problem, measured, None, start)
            }
        }
    }
}

impl Wiener {
    /// The noise variance for `measured` (its mean only matters to a
    /// detector noise model).
    fn noise_variance(&self, measured: &Array2<f64>) -> f64 {
        match self.noise {
            NoiseLevel::Model(_) => self.noise.variance(measured.mean().unwrap_or(0.0)),
            NoiseLevel::Variance(v) => v,
        }
    }

    /// Signal density at radial frequency `f` (cycles per pixel): the
    /// fitted law when given, else the prior's; 0 for the flat filter.
    fn signal_at(&self, fitted: Option<&PowerLaw>, f: f64) -> f64 {
        match (&self.prior, fitted) {
            (_, Some(law)) => law.psd(f),
            (SignalPrior::Spectrum(s), _) => s.psd_at(f),
            (SignalPrior::PowerLaw(law), _) => law.psd(f),
            _ => 0.0,
        }
    }

    /// The filter on a built problem; `signal_grid` holds the prior on the
    /// spectrum grid when prepared.
    fn restore_problem<T: Pooled>(
        &self,
        mut problem: Problem<T>,
        measured: &Array2<f64>,
        signal_grid: Option<&[f64]>,
        start: Instant,
    ) -> Result<(Array2<f64>, RestoreReport)> {
        let noise_var = self.noise_variance(measured);
        let fitted = match &self.prior {
            SignalPrior::FitPowerLaw => Some(fit_from_measured(&mut problem, noise_var)?),
            _ => None,
        };
        let (rows, cols) = (problem.fft.rows(), problem.fft.cols());
        let gains = Gains {
            wiener: self,
            noise_var,
            fitted,
            signal_grid,
            flat_k: match self.prior {
                SignalPrior::FlatK(k) => Some(k),
                _ => None,
            },
            rows,
            cols,
        };
        let mut spec = problem.fft.work_spectrum();
        let data = std::mem::take(&mut problem.data);
        let input = if data.is_empty() {
            measured.as_slice().expect("borrowed only when contiguous")
        } else {
            &data
        };
        // the returned image: huge pages, written once by the inverse pass
        let mut out = zeros_huge(rows * cols);
        // one fused pass: forward transform, W·Y and the residual sums per
        // block of spectrum columns, inverse transform
        let ((res_num, res_den), finite) = problem.fft.filter(
            input,
            &problem.otf,
            &mut spec,
            &mut out,
            |k0, block, hblock| gains.apply(k0, block, hblock),
        );
        problem.data = data;
        if !finite {
            // a borrowed input is checked by the transform's row pass
            check_array_fast("measured", measured)?;
        }
        let residual = if res_den > 0.0 {
            (res_num / res_den).sqrt()
        } else {
            res_num.sqrt()
        };
        Ok((
            problem.crop_owned(out),
            RestoreReport {
                iterations: 1,
                residual,
                seconds: start.elapsed().as_secs_f64(),
                objective: Vec::new(),
                objective_at: Vec::new(),
            },
        ))
    }
}

/// The Wiener gain `W = H*/(|H|² + R)` on the half spectrum of one
/// problem, with the regularisation `R = σ²/S(f)` (noise variance over the
/// signal density at the sample's radial frequency) or the flat `K`.
struct Gains<'a> {
    wiener: &'a Wiener,
    noise_var: f64,
    /// The power law fitted to this measurement, for [`SignalPrior::FitPowerLaw`].
    fitted: Option<PowerLaw>,
    /// The prior on the spectrum grid (`kx·rows + ky`), when prepared.
    signal_grid: Option<&'a [f64]>,
    flat_k: Option<f64>,
    rows: usize,
    cols: usize,
}

impl Gains<'_> {
    /// Multiplicity of column `kx` in the full spectrum, as `Fft2::weight`
    /// (the plan is borrowed by the pass).
    #[inline]
    fn weight(&self, kx: usize) -> f64 {
        if kx == 0 || (self.cols.is_multiple_of(2) && kx == self.cols / 2) {
            1.0
        } else {
            2.0
        }
    }

    /// Radial frequency (cycles per pixel) of sample `(kx, ky)`, as `Fft2::freq`.
    #[inline]
    fn radial(&self, kx: usize, ky: usize) -> f64 {
        let rows = self.rows;
        let fy = if 2 * ky <= rows {
            ky as f64
        } else {
            ky as f64 - rows as f64
        } / rows as f64;
        let fx = kx as f64 / self.cols as f64;
        (fx * fx + fy * fy).sqrt()
    }

    /// The regularisation `R` at sample `(kx, ky)`: the flat `K`, or
    /// `σ²/S(f)` (infinite where the signal density is 0).
    #[inline]
    fn regularisation(&self, kx: usize, ky: usize) -> f64 {
        if let Some(k) = self.flat_k {
            return k;
        }
        let s = match (self.signal_grid, &self.fitted) {
            (Some(g), None) => g[kx * self.rows + ky],
            _ => self
                .wiener
                .signal_at(self.fitted.as_ref(), self.radial(kx, ky)),
        };
        if s > 0.0 {
            self.noise_var / s
        } else {
            f64::INFINITY
        }
    }

    /// Gain `W` and residual factor `|1 − H·W|` at one sample (so that
    /// `|H·X − Y|² = miss²·|Y|²`): for `W = H*/(|H|² + R)` it is
    /// `R/(|H|² + R)`, with one division per sample; at zero frequency the
    /// mean is restored exactly.
    #[inline]
    fn gain(&self, h: Complex64, kx: usize, ky: usize) -> (Complex64, f64) {
        let h2 = h.norm_sqr();
        if kx == 0 && ky == 0 {
            return if h2 > 0.0 {
                (h.inv(), 0.0)
            } else {
                (Complex64::default(), 1.0)
            };
        }
        let reg = self.regularisation(kx, ky);
        let denom = h2 + reg;
        if denom > 1e-300 && denom.is_finite() {
            let inv = 1.0 / denom;
            (h.conj() * inv, reg * inv)
        } else {
            (Complex64::default(), 1.0)
        }
    }

    /// `Y ← W·Y` over a block of spectrum columns starting at `k0`, and the
    /// block's residual sums `(Σ w·miss²·|Y|², Σ w·|Y|²)`.
    fn apply<T: Pooled>(
        &self,
        k0: usize,
        block: &mut [Complex<T>],
        hblock: &[Complex<T>],
    ) -> (f64, f64) {
        match self.flat_k {
            Some(k) => self.apply_flat(k, k0, block, hblock),
            None => self.apply_each(k0, block, hblock),
        }
    }

    /// [`Gains::apply`] sample by sample through [`Gains::gain`] (any prior).
    fn apply_each<T: Pooled>(
        &self,
        k0: usize,
        block: &mut [Complex<T>],
        hblock: &[Complex<T>],
    ) -> (f64, f64) {
        let rows = self.rows;
        let (mut num, mut den) = (0.0, 0.0);
        for (dk, (col, hcol)) in block.chunks_mut(rows).zip(hblock.chunks(rows)).enumerate() {
            let kx = k0 + dk;
            let w = self.weight(kx);
            for (ky, (y, h)) in col.iter_mut().zip(hcol).enumerate() {
                // in f64 whatever the buffers' width (identities for f64)
                let yw = widen_c(*y);
                let y2 = yw.norm_sqr();
                let (gain, miss) = self.gain(widen_c(*h), kx, ky);
                *y = narrow_c(yw * gain);
                num += w * miss * miss * y2;
                den += w * y2;
            }
        }
        (num, den)
    }

    /// [`Gains::apply`] for the flat regularisation `R = k`, with the same
    /// operations in the same order (so the same bits), in two passes per
    /// column: the gains and the residual terms element by element, free
    /// of branches so that they vectorise, then the two sums in order.
    ///
    /// The element pass is compiled twice, for the baseline x86-64 and for
    /// AVX2 (taken when the CPU has it, as [`is_x86_feature_detected`]
    /// reports); both round every operation the same way (no FMA is enabled),
    /// so both give the same bits.
    fn apply_flat<T: Pooled>(
        &self,
        k: f64,
        k0: usize,
        block: &mut [Complex<T>],
        hblock: &[Complex<T>],
    ) -> (f64, f64) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked on the line above).
            return unsafe { self.apply_flat_avx2(k, k0, block, hblock) };
        }
        self.apply_flat_in(k, k0, block, hblock)
    }

    /// [`Gains::apply_flat`] compiled with AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn apply_flat_avx2<T: Pooled>(
        &self,
        k: f64,
        k0: usize,
        block: &mut [Complex<T>],
        hblock: &[Complex<T>],
    ) -> (f64, f64) {
        self.apply_flat_in(k, k0, block, hblock)
    }

    /// The body of [`Gains::apply_flat`], inlined into each of its builds.
    #[inline(always)]
    fn apply_flat_in<T: Pooled>(
        &self,
        k: f64,
        k0: usize,
        block: &mut [Complex<T>],
        hblock: &[Complex<T>],
    ) -> (f64, f64) {
        let rows = self.rows;
        let (mut num, mut den) = (0.0, 0.0);
        let (mut terms_num, mut terms_den) = (vec![0.0; rows], vec![0.0; rows]);
        for (dk, (col, hcol)) in block.chunks_mut(rows).zip(hblock.chunks(rows)).enumerate() {
            let kx = k0 + dk;
            let w = self.weight(kx);
            let dc = (kx == 0).then(|| (col[0], hcol[0]));
            let terms = col
                .iter_mut()
                .zip(hcol)
                .zip(terms_num.iter_mut().zip(&mut terms_den));
            for ((y, h), (tn, td)) in terms {
                let (yw, h) = (widen_c(*y), widen_c(*h));
                let y2 = yw.norm_sqr();
                let denom = h.norm_sqr() + k;
                let inv = 1.0 / denom;
                let ok = denom > 1e-300 && denom.is_finite();
                let gain = if ok {
                    h.conj() * inv
                } else {
                    Complex64::default()
                };
                let miss = if ok { k * inv } else { 1.0 };
                *y = narrow_c(yw * gain);
                *tn = w * miss * miss * y2;
                *td = w * y2;
            }
            if let Some((y, h)) = dc {
                // zero frequency: the mean restored exactly, as `Gains::gain`
                let yw = widen_c(y);
                let (gain, miss) = self.gain(widen_c(h), 0, 0);
                col[0] = narrow_c(yw * gain);
                terms_num[0] = w * miss * miss * yw.norm_sqr();
            }
            for (tn, td) in terms_num.iter().zip(&terms_den) {
                num += tn;
                den += td;
            }
        }
        (num, den)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectrum_of_white_noise_is_flat_and_fit_recovers_a_power_law() {
        // deterministic pseudo-random values, variance 1/12
        let mut s = 12345u64;
        let img = Array2::from_shape_fn((128, 128), |_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        });
        let sp = RadialSpectrum::measure(&img).unwrap();
        let mid: Vec<f64> = sp
            .freq_cyc_per_px
            .iter()
            .zip(&sp.psd)
            .filter(|(f, _)| **f > 0.05 && **f < 0.45)
            .map(|(_, p)| *p)
            .collect();
        let mean = mid.iter().sum::<f64>() / mid.len() as f64;
        assert!((mean * 12.0 - 1.0).abs() < 0.05, "{mean}");
        let law = RadialSpectrum {
            freq_cyc_per_px: (1..40).map(|k| k as f64 / 64.0).collect(),
            psd: (1..40)
                .map(|k| 3.0 * (k as f64 / 64.0).powf(-2.5))
                .collect(),
        }
        .fit_power_law(0.01, 1.0)
        .unwrap();
        assert!((law.beta - 2.5).abs() < 1e-9 && (law.amplitude - 3.0).abs() < 1e-9);
        assert!(sp.fit_power_law(0.3, 0.2).is_err());
        assert!(sp.fit_power_law(0.3, 0.301).is_err());
        let r = RadialSpectrum {
            freq_cyc_per_px: vec![0.1, 0.2],
            psd: vec![4.0, 1.0],
        };
        assert!((r.psd_at(0.05) - 4.0).abs() < 1e-12);
        assert!((r.psd_at(0.3) - 1.0).abs() < 1e-12);
        assert!((r.psd_at(0.2f64.sqrt() * 0.1f64.sqrt()) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let img = Array2::from_elem((8, 8), 0.5);
        let psf = Array2::from_elem((3, 3), 1.0);
        assert!(Wiener::flat(-1.0).restore(&img, &psf).is_err());
        assert!(
            Wiener::new(SignalPrior::FitPowerLaw, NoiseLevel::Variance(f64::NAN))
                .restore(&img, &psf)
                .is_err()
        );
        let bad = PowerLaw {
            amplitude: 0.0,
            beta: 2.0,
        };
        assert!(
            Wiener::new(SignalPrior::PowerLaw(bad), NoiseLevel::Variance(1e-4))
                .restore(&img, &psf)
                .is_err()
        );
        // a constant image has no spectrum to fit
        assert!(
            Wiener::new(SignalPrior::FitPowerLaw, NoiseLevel::Variance(1e-4))
                .restore(&img, &psf)
                .is_err()
        );
        // non-finite samples are caught, also on the borrowed (periodic) path
        let mut nan = img.clone();
        nan[[3, 4]] = f64::NAN;
        let err = Wiener::flat(1e-3).restore(&nan, &psf).unwrap_err();
        assert!(err.to_string().contains("measured"), "{err}");
        assert!(crate::restore::convolve_periodic(&nan, &psf).is_err());
        let mut inf = img.clone();
        inf[[0, 0]] = f64::INFINITY;
        assert!(Wiener::flat(1e-3).restore(&inf, &psf).is_err());
        // the flat filter keeps a constant image
        let (out, rep) = Wiener::flat(1e-3).restore(&img, &psf).unwrap();
        assert!(out.iter().all(|v| (v - 0.5).abs() < 1e-12));
        assert!(rep.residual < 1e-12 && rep.iterations == 1);
    }

    #[test]
    fn flat_filter_matches_a_naive_dft_reference() {
        use std::f64::consts::PI;
        let (r, c) = (6, 7);
        let img = Array2::from_shape_fn((r, c), |(i, j)| 0.3 + ((i * 5 + j * 3) % 7) as f64 * 0.1);
        let psf = Array2::from_shape_fn((3, 4), |(a, b)| 1.0 + (a * 4 + b) as f64);
        let k = 1e-2;
        let total = psf.sum();
        // the PSF wrapped with its centre (1, 2) at the origin, unit sum
        let mut h = Array2::<f64>::zeros((r, c));
        for ((a, b), v) in psf.indexed_iter() {
            h[[(a + r - 1) % r, (b + c - 2) % c]] += v / total;
        }
        let dft = |x: &Array2<f64>, ky: usize, kx: usize| -> Complex64 {
            x.indexed_iter()
                .map(|((y, xx), v)| {
                    let ph = -2.0 * PI * ((ky * y) as f64 / r as f64 + (kx * xx) as f64 / c as f64);
                    Complex64::from_polar(*v, ph)
                })
                .sum()
        };
        let spec = Array2::from_shape_fn((r, c), |(ky, kx)| {
            let (hh, yy) = (dft(&h, ky, kx), dft(&img, ky, kx));
            if ky == 0 && kx == 0 {
                yy / hh
            } else {
                hh.conj() / (hh.norm_sqr() + k) * yy
            }
        });
        let expected = Array2::from_shape_fn((r, c), |(y, x)| {
            spec.indexed_iter()
                .map(|((ky, kx), v)| {
                    let ph = 2.0 * PI * ((ky * y) as f64 / r as f64 + (kx * x) as f64 / c as f64);
                    (v * Complex64::from_polar(1.0, ph)).re
                })
                .sum::<f64>()
                / (r * c) as f64
        });
        let (out, _) = Wiener::flat(k).restore(&img, &psf).unwrap();
        let err = (&out - &expected)
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-12, "{err}");
    }

    #[test]
    fn the_flat_gain_pass_equals_the_sample_by_sample_pass_to_the_bit() {
        // a block of 5 columns at kx = 0 (with the DC sample) and one at
        // kx = 16, with transfer values that are zero, tiny (denominator
        // under 1e-300), huge (not finite when squared) and ordinary
        let (rows, cols) = (37, 40);
        let wiener = Wiener::flat(1e-3);
        let gains = |flat_k| Gains {
            wiener: &wiener,
            noise_var: 0.0,
            fitted: None,
            signal_grid: None,
            flat_k,
            rows,
            cols,
        };
        let mut s = 99u64;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (k0, nk) in [(0, 5), (16, 5)] {
            let h: Vec<Complex64> = (0..nk * rows)
                .map(|i| match i % 11 {
                    0 => Complex64::default(),
                    3 => Complex64::new(1e-160, 0.0),
                    7 => Complex64::new(1e200, -1e200),
                    _ => Complex64::new(next(), next()),
                })
                .collect();
            let y: Vec<Complex64> = (0..nk * rows)
                .map(|_| Complex64::new(next(), next()))
                .collect();
            for k in [1e-3, 0.0] {
                let g = gains(Some(k));
                let mut b = y.clone();
                let sb = g.apply_each(k0, &mut b, &h);
                // the dispatched pass (AVX2 where the CPU has it) and the baseline build
                let (mut a, mut p) = (y.clone(), y.clone());
                let sa = g.apply_flat(k, k0, &mut a, &h);
                let sp = g.apply_flat_in(k, k0, &mut p, &h);
                for (s, out) in [(sa, &a), (sp, &p)] {
                    assert_eq!(
                        (s.0.to_bits(), s.1.to_bits()),
                        (sb.0.to_bits(), sb.1.to_bits())
                    );
                    for (u, v) in out.iter().zip(&b) {
                        assert_eq!(
                            (u.re.to_bits(), u.im.to_bits()),
                            (v.re.to_bits(), v.im.to_bits())
                        );
                    }
                }
                // the same in f32 buffers (f64 arithmetic inside)
                let narrow = |v: &[Complex64]| -> Vec<Complex<f32>> {
                    v.iter().map(|z| narrow_c(*z)).collect()
                };
                let (y32, h32) = (narrow(&y), narrow(&h));
                let (mut a32, mut b32) = (y32.clone(), y32.clone());
                let sa32 = g.apply_flat(k, k0, &mut a32, &h32);
                let sb32 = g.apply_each(k0, &mut b32, &h32);
                assert_eq!(
                    (sa32.0.to_bits(), sa32.1.to_bits()),
                    (sb32.0.to_bits(), sb32.1.to_bits())
                );
                assert!(a32
                    .iter()
                    .zip(&b32)
                    .all(|(u, v)| u.re.to_bits() == v.re.to_bits()
                        && u.im.to_bits() == v.im.to_bits()));
            }
        }
    }
}
