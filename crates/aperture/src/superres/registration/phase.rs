//! Phase-correlation registration: the settings, and the correlator that
//! plans its FFTs and holds the reference spectrum once for every frame
//! (the method is described in the parent module's docs).

use super::refine::peak_statistics;
use super::{featureless_reference, is_flat, Issue, Registration, PEAK_EXCLUSION_PX};
use crate::error::{check_array, Error, Result};
use crate::propagation::fft2::{fft_rows, transpose_into};
use ndarray::Array2;
use num_complex::Complex64;
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::PI;
use std::sync::Arc;

/// Settings of phase-correlation registration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseCorrelation {
    /// Refinement factor: the shift is found on a grid of `1/upsample` px
    /// (1 = integer shifts only). Default 100.
    pub upsample: usize,
    /// Multiply both (mean-removed) frames by a separable Hann window
    /// before transforming, so that the frame edges do not correlate.
    /// Default true.
    pub hann_window: bool,
    /// Normalise the cross-power spectrum to unit magnitude (phase
    /// correlation proper); otherwise plain cross-correlation. Default true.
    pub phase_normalise: bool,
    /// Radial band limit of the cross-power spectrum as a fraction of the
    /// Nyquist frequency (elliptical for non-square frames): bins with
    /// `(f_x/(cols/2))² + (f_y/(rows/2))² > band_limit²` are dropped.
    /// 1 keeps the full band. Frames of a detector that aliases
    /// (box pixels, optics passing more than the pixel Nyquist: the very
    /// frames superresolution starts from) carry spectral components near
    /// Nyquist that do not move with the shift (their phase is off by
    /// `2πk·s` for an alias of order `k`); they pull fractional shifts
    /// towards whole pixels. Default 0.6: on 4×4 box-decimated natural
    /// images at 40 dB it brings the 95th-percentile error from 0.078 px
    /// (full band) to 0.014 px, while on alias-free (Fourier-shifted) frames
    /// it costs 0.011 → 0.015 px (`tests/registration.rs`).
    pub band_limit: f64,
    /// Smallest accepted ratio of the integer correlation peak to the RMS of
    /// the surface away from it. Default 12. Two independent noise frames
    /// give, through the Hann window, a median of 5.6 and at most 8.4 over
    /// 150 pairs of 128² (7.7–8.0 at 256²); textured frames at 40 dB give
    /// well over 20 (`tests/registration.rs` prints both).
    pub min_peak_to_noise: f64,
    /// Largest accepted ratio of a second, separate peak to the main one.
    /// Default 0.7.
    pub max_second_peak_ratio: f64,
}

impl Default for PhaseCorrelation {
    fn default() -> Self {
        PhaseCorrelation {
            upsample: 100,
            hann_window: true,
            phase_normalise: true,
            band_limit: 0.6,
            min_peak_to_noise: 12.0,
            max_second_peak_ratio: 0.7,
        }
    }
}

impl PhaseCorrelation {
    fn validate(&self) -> Result<()> {
        if self.upsample == 0 || self.upsample > 1_000_000 {
            return Err(Error::invalid(
                "upsample",
                self.upsample,
                "must be between 1 (integer shifts) and 10^6; 100 gives 0.01 px",
            ));
        }
        if !(self.band_limit > 0.0 && self.band_limit <= 1.0) {
            return Err(Error::invalid(
                "band_limit",
                self.band_limit,
                "must be in (0, 1] (a fraction of the Nyquist frequency; 1 = full band)",
            ));
        }
        if !(self.min_peak_to_noise.is_finite() && self.min_peak_to_noise >= 0.0) {
            return Err(Error::invalid(
                "min_peak_to_noise",
                self.min_peak_to_noise,
                "must be a finite number >= 0 (default 12)",
            ));
        }
        if !(self.max_second_peak_ratio.is_finite() && self.max_second_peak_ratio > 0.0) {
            return Err(Error::invalid(
                "max_second_peak_ratio",
                self.max_second_peak_ratio,
                "must be a positive finite number, at most 1 to be a test (default 0.7)",
            ));
        }
        Ok(())
    }
}

/// Phase-correlation registration against one reference frame: the FFT
/// plans, the window and the reference spectrum are made once and reused
/// for every frame (see the module docs for the method).
pub struct PhaseCorrelator {
    pub(super) rows: usize,
    pub(super) cols: usize,
    opts: PhaseCorrelation,
    win_y: Vec<f64>,
    win_x: Vec<f64>,
    fwd_rows: Arc<dyn Fft<f64>>,
    fwd_cols: Arc<dyn Fft<f64>>,
    inv_rows: Arc<dyn Fft<f64>>,
    inv_cols: Arc<dyn Fft<f64>>,
    /// Conjugate reference spectrum, transposed: `[u_x][u_y]`.
    ref_conj_t: Vec<Complex64>,
    /// ‖windowed, mean-removed reference‖₂.
    ref_norm: f64,
    /// Whether each cross-power bin (`[u_x][u_y]`) is used: inside the band
    /// limit and not on the Nyquist row or column of an even size.
    keep_t: Vec<bool>,
    /// Per `u_x` row of `keep_t`: every kept `u_y` index lies in `0..a` or
    /// `b..rows`, so the refinement sums skip the band-limited zeros.
    pub(super) kept_span_t: Vec<(usize, usize)>,
    /// Number of kept bins (the peak of a pure shift).
    kept: usize,
    /// Signed frequency index of each DFT bin along y and x (numpy's
    /// `fftfreq·n`: `0, 1, …, −1`, the Nyquist bin of an even size negative).
    pub(super) freq_y: Vec<f64>,
    pub(super) freq_x: Vec<f64>,
}

/// Per-thread buffers of a [`PhaseCorrelator`].
struct Work {
    a: Vec<Complex64>,
    b: Vec<Complex64>,
    /// The integer correlation surface.
    surface: Vec<Complex64>,
    /// Its squared magnitude.
    power: Vec<f64>,
}

fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|j| (PI * (j as f64 + 0.5) / n as f64).sin().powi(2))
        .collect()
}

pub(super) fn signed_freqs(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            if k < n.div_ceil(2) {
                k as f64
            } else {
                k as f64 - n as f64
            }
        })
        .collect()
}

impl PhaseCorrelator {
    /// Prepares registration against `reference` with settings `opts`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a reference smaller than 8×8, with
    /// non-finite samples, or constant (featureless), and for invalid
    /// settings.
    pub fn new(reference: &Array2<f64>, opts: PhaseCorrelation) -> Result<Self> {
        opts.validate()?;
        check_array("reference", reference)?;
        let (rows, cols) = reference.dim();
        if rows < 8 || cols < 8 {
            return Err(Error::invalid(
                "reference",
                format!("shape {:?}", reference.dim()),
                "phase correlation needs frames of at least 8×8 pixels",
            ));
        }
        let mut planner = FftPlanner::new();
        let (win_y, win_x) = if opts.hann_window {
            (hann(rows), hann(cols))
        } else {
            (vec![1.0; rows], vec![1.0; cols])
        };
        let mut me = PhaseCorrelator {
            rows,
            cols,
            opts,
            win_y,
            win_x,
            fwd_rows: planner.plan_fft_forward(rows),
            fwd_cols: planner.plan_fft_forward(cols),
            inv_rows: planner.plan_fft_inverse(rows),
            inv_cols: planner.plan_fft_inverse(cols),
            ref_conj_t: Vec::new(),
            ref_norm: 0.0,
            keep_t: Vec::new(),
            kept_span_t: Vec::new(),
            kept: 0,
            freq_y: signed_freqs(rows),
            freq_x: signed_freqs(cols),
        };
        let mut work = me.work();
        let norm = me
            .spectrum_t(reference, &mut work)
            .ok_or_else(featureless_reference)?;
        me.ref_norm = norm;
        let (fy, fx) = (signed_freqs(rows), signed_freqs(cols));
        let (hy, hx) = (rows as f64 / 2.0, cols as f64 / 2.0);
        let b2 = opts.band_limit * opts.band_limit * (1.0 + 1e-12);
        me.keep_t = fx
            .iter()
            .flat_map(|&u| {
                fy.iter().map(move |&v| {
                    // The Nyquist bin of an even size holds a real cosine whose
                    // phase cannot follow a fractional shift, and the mean
                    // (DC) carries no shift at all: neither is used.
                    let nyquist = (cols.is_multiple_of(2) && u == -hx)
                        || (rows.is_multiple_of(2) && v == -hy);
                    let dc = u == 0.0 && v == 0.0;
                    !nyquist && !dc && (u / hx).powi(2) + (v / hy).powi(2) <= b2
                })
            })
            .collect();
        me.kept = me.keep_t.iter().filter(|&&k| k).count();
        let low = rows / 2 + 1;
        me.kept_span_t = me
            .keep_t
            .chunks_exact(rows)
            .map(|row| {
                let a = row[..low].iter().rposition(|&k| k).map_or(0, |j| j + 1);
                let b = row[low..].iter().position(|&k| k).map_or(rows, |j| low + j);
                (a, b)
            })
            .collect();
        me.ref_conj_t = work.b.iter().map(|c| c.conj()).collect();
        Ok(me)
    }

    /// The settings in use.
    pub fn options(&self) -> &PhaseCorrelation {
        &self.opts
    }

    fn work(&self) -> Work {
        let n = self.rows * self.cols;
        Work {
            a: vec![Complex64::default(); n],
            b: vec![Complex64::default(); n],
            surface: vec![Complex64::default(); n],
            power: vec![0.0; n],
        }
    }

    /// Mean-removed, windowed spectrum of `image`, transposed (`[u_x][u_y]`)
    /// into `work.b`; returns the windowed image's 2-norm, or `None` for a
    /// constant image.
    fn spectrum_t(&self, image: &Array2<f64>, work: &mut Work) -> Option<f64> {
        if is_flat(image) {
            return None;
        }
        let (rows, cols) = (self.rows, self.cols);
        let mean = image.iter().sum::<f64>() / (rows * cols) as f64;
        let mut norm2 = 0.0;
        for ((row, out), &wy) in image
            .rows()
            .into_iter()
            .zip(work.a.chunks_mut(cols))
            .zip(&self.win_y)
        {
            for ((o, &v), &wx) in out.iter_mut().zip(row.iter()).zip(&self.win_x) {
                let w = (v - mean) * wy * wx;
                norm2 += w * w;
                *o = Complex64::new(w, 0.0);
            }
        }
        if norm2 <= 0.0 {
            return None;
        }
        fft_rows(&mut work.a, cols, &self.fwd_cols, false);
        transpose_into(&work.a, rows, cols, &mut work.b, rows, 0, false);
        fft_rows(&mut work.b, rows, &self.fwd_rows, false);
        Some(norm2.sqrt())
    }

    /// Registers one frame (same shape as the reference).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when `moved` has another shape than the
    /// reference or a non-finite sample. A featureless frame is not an
    /// error: it is reported with `reliable = false`.
    pub fn register(&self, moved: &Array2<f64>) -> Result<Registration> {
        let mut work = self.work();
        self.register_with(moved, &mut work, "moved")
    }

    /// Registers every frame against the reference, in parallel across
    /// frames (rayon; honours `RAYON_NUM_THREADS`).
    ///
    /// # Errors
    /// As [`PhaseCorrelator::register`], naming the frame (`frames[i]`).
    pub fn register_all(&self, frames: &[Array2<f64>]) -> Result<Vec<Registration>> {
        frames
            .par_iter()
            .enumerate()
            .map_init(
                || self.work(),
                |work, (i, f)| self.register_with(f, work, &format!("frames[{i}]")),
            )
            .collect()
    }

    fn register_with(
        &self,
        moved: &Array2<f64>,
        work: &mut Work,
        field: &str,
    ) -> Result<Registration> {
        check_array(field, moved)?;
        if moved.dim() != (self.rows, self.cols) {
            return Err(Error::invalid(
                field,
                format!("shape {:?}", moved.dim()),
                format!(
                    "every frame must have the reference's shape {:?}; crop or pad the frames to one size",
                    (self.rows, self.cols)
                ),
            ));
        }
        let Some(norm_m) = self.spectrum_t(moved, work) else {
            return Ok(Registration::featureless());
        };
        let (rows, cols) = (self.rows, self.cols);
        let n = (rows * cols) as f64;
        // Cross-power spectrum P = F_m·F_r*, kept in work.b ([u_x][u_y]).
        for ((p, r), &keep) in work.b.iter_mut().zip(&self.ref_conj_t).zip(&self.keep_t) {
            let v = *p * *r;
            *p = if !keep {
                Complex64::default()
            } else if self.opts.phase_normalise {
                let m = v.norm();
                if m > 0.0 {
                    v / m
                } else {
                    Complex64::default()
                }
            } else {
                v
            };
        }
        let scale = if self.opts.phase_normalise {
            1.0 / self.kept as f64
        } else {
            1.0 / (n * norm_m * self.ref_norm)
        };
        // Integer correlation surface c(x) = Σ P·exp(+i2πu·x/n) into work.a.
        work.a.copy_from_slice(&work.b);
        fft_rows(&mut work.a, rows, &self.inv_rows, false);
        transpose_into(&work.a, cols, rows, &mut work.surface, cols, 0, false);
        fft_rows(&mut work.surface, cols, &self.inv_cols, false);

        // squared magnitudes: the peak and the statistics need no square root per sample
        for (p, c) in work.power.iter_mut().zip(&work.surface) {
            *p = c.norm_sqr();
        }
        let (imax, m0) =
            work.power
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |best, (i, &v)| {
                    // the last of equal maxima, as `max_by` picks
                    if v >= best.1 {
                        (i, v)
                    } else {
                        best
                    }
                });
        let m0 = m0.max(0.0).sqrt();
        let (r0, c0) = (imax / cols, imax % cols);
        let exclusion = (PEAK_EXCLUSION_PX as f64 / self.opts.band_limit).ceil() as usize;
        let (pnr, second) = peak_statistics(&work.power, rows, cols, r0, c0, m0, exclusion);
        let signed = |k: usize, len: usize| {
            if k > len / 2 {
                k as f64 - len as f64
            } else {
                k as f64
            }
        };
        let (mut sy, mut sx) = (signed(r0, rows), signed(c0, cols));
        let mut height = m0;

        // Refinement by the matrix-multiply DFT, in two stages.
        let up = self.opts.upsample;
        if up > 1 {
            let first = ((up as f64).sqrt().ceil() as usize).min(up);
            let half1 = (0.75 * first as f64).ceil() as usize;
            (sy, sx, height) = self.refine(&work.b, sy, sx, first as f64, half1);
            if first < up {
                let half2 = (0.75 * up as f64 / first as f64).ceil() as usize;
                (sy, sx, height) = self.refine(&work.b, sy, sx, up as f64, half2);
            }
        }
        let peak = (height * scale).min(1.0);
        let issue = if pnr < self.opts.min_peak_to_noise {
            Some(Issue::LowPeak)
        } else if second > self.opts.max_second_peak_ratio {
            Some(Issue::Ambiguous)
        } else {
            None
        };
        Ok(Registration {
            shift_x_px: sx,
            shift_y_px: sy,
            peak,
            peak_to_noise: pnr,
            second_peak_ratio: second,
            reliable: issue.is_none(),
            issue,
        })
    }
}

/// Phase-correlation shift of `moved` against `reference` (a one-off
/// [`PhaseCorrelator`]).
///
/// # Errors
/// As [`PhaseCorrelator::new`] and [`PhaseCorrelator::register`].
///
/// # Example
/// ```
/// use aperture::superres::registration::{fourier_shift, phase_correlation, PhaseCorrelation};
/// use ndarray::Array2;
/// let scene = Array2::from_shape_fn((64, 64), |(i, j)| {
///     ((i * 7 + j * 13) % 17) as f64 + ((i * j) % 5) as f64
/// });
/// let moved = fourier_shift(&scene, 1.25, -2.5).unwrap();
/// let opts = PhaseCorrelation { hann_window: false, ..Default::default() };
/// let r = phase_correlation(&scene, &moved, opts).unwrap();
/// assert!((r.shift_x_px - 1.25).abs() < 1e-9 && (r.shift_y_px + 2.5).abs() < 1e-9);
/// assert!(r.reliable);
/// ```
pub fn phase_correlation(
    reference: &Array2<f64>,
    moved: &Array2<f64>,
    opts: PhaseCorrelation,
) -> Result<Registration> {
    PhaseCorrelator::new(reference, opts)?.register(moved)
}
