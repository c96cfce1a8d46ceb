//! Richardson–Lucy deconvolution: the maximum-likelihood estimate of a
//! non-negative scene under Poisson noise, by the multiplicative update
//! `x ← x · ĥ ⊛ (y / (h ⊛ x))`, with `ĥ` the PSF flipped through its centre
//! (W. H. Richardson, JOSA 62, 55 (1972); L. B. Lucy, AJ 79, 745 (1974)).
//!
//! ## Properties and conventions
//! - Non-negative: the start is the flat image at the measured mean, and
//!   every factor is `≥ 0`. Negative measured samples (e.g. after a dark
//!   subtraction) are set to 0 first; the PSF must be non-negative.
//! - Flux-conserving: with the unit-sum PSF and periodic boundaries every
//!   iterate has the flux (sum) of the measured image, because
//!   `Σ x·(ĥ⊛r) = Σ (h⊛x)·r`. With [`Boundary::Mirror`] the flux of the
//!   extended image is kept, not that of its crop, and with
//!   [`Boundary::Taper`] the flux of the tapered image.
//! - Each iteration lowers the I-divergence `Σ y·ln(y/(h⊛x)) − y + h⊛x`
//!   (the negative Poisson log-likelihood up to a constant), which
//!   [`RestoreReport::objective`] records at every
//!   [`RichardsonLucy::objective_every`]-th iterate and at the last one
//!   (default every [`DEFAULT_OBJECTIVE_EVERY`]-th: the log per pixel costs
//!   about a fifth of an iteration). RL does not regularise, so after many
//!   iterations it amplifies noise: the iteration count is the regulariser.
//! - Stops after [`RichardsonLucy::iterations`] or, when
//!   [`RichardsonLucy::tolerance`] is set, once the relative change
//!   `Σ|x_{k+1} − x_k| / Σ x_k` falls below it.
//! - The FFT plans and all buffers are made once; an iteration costs four
//!   real 2D FFTs of the working grid.

use super::{
    apply_otf, copy_row, rows_of, Boundary, Deconvolver, Precision, Problem, RestoreReport,
};
use crate::error::{Error, Result};
use crate::fft::real2::Pooled;
use ndarray::Array2;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Largest iteration count accepted.
pub const MAX_RL_ITERATIONS: usize = 100_000;

/// Default stride of the recorded I-divergence (iterates 0, 10, 20, … and
/// the last).
pub const DEFAULT_OBJECTIVE_EVERY: usize = 10;

/// Richardson–Lucy settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RichardsonLucy {
    /// Iterations to run (1 to [`MAX_RL_ITERATIONS`]).
    pub iterations: usize,
    /// Optional early stop on the relative L1 change of the estimate.
    pub tolerance: Option<f64>,
    /// Edge handling.
    pub boundary: Boundary,
    /// The I-divergence is recorded at iterates `0, k, 2k, …` and at the
    /// last one, `k` = this stride (≥ 1; 1 records every iterate).
    pub objective_every: usize,
    /// Width of the transform buffers ([`Precision::F32`]: FFTs and spectrum
    /// products in `f32`; the estimate, the ratios and every sum in `f64`).
    pub precision: Precision,
}

impl RichardsonLucy {
    /// `iterations` iterations, no early stop, periodic boundaries.
    pub fn new(iterations: usize) -> Self {
        RichardsonLucy {
            iterations,
            tolerance: None,
            boundary: Boundary::Periodic,
            objective_every: DEFAULT_OBJECTIVE_EVERY,
            precision: Precision::F64,
        }
    }

    /// The same settings with transforms in another precision.
    pub fn precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// The same settings recording the I-divergence every `k`-th iterate
    /// (and at the last).
    pub fn objective_every(mut self, k: usize) -> Self {
        self.objective_every = k;
        self
    }

    /// The same settings with an early stop at relative change `tol`.
    pub fn tolerance(mut self, tol: f64) -> Self {
        self.tolerance = Some(tol);
        self
    }

    /// The same settings with another boundary treatment.
    pub fn boundary(mut self, boundary: Boundary) -> Self {
        self.boundary = boundary;
        self
    }

    fn validate(&self, psf: &Array2<f64>) -> Result<()> {
        if !(1..=MAX_RL_ITERATIONS).contains(&self.iterations) {
            return Err(Error::invalid(
                "richardson_lucy.iterations",
                self.iterations,
                format!("must be in 1..={MAX_RL_ITERATIONS}"),
            ));
        }
        if self.objective_every == 0 {
            return Err(Error::invalid(
                "richardson_lucy.objective_every",
                self.objective_every,
                "must be at least 1 (1 records the I-divergence at every iterate)",
            ));
        }
        if let Some(t) = self.tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::invalid(
                    "richardson_lucy.tolerance",
                    t,
                    "must be a positive finite relative change",
                ));
            }
        }
        if let Some(v) = psf.iter().find(|v| **v < 0.0) {
            return Err(Error::invalid(
                "psf",
                v,
                "Richardson–Lucy needs a non-negative PSF (clip rounding noise to 0)",
            ));
        }
        Ok(())
    }
}

/// One term `y·ln(y/m) − y + m` of the I-divergence (`m` clipped at 0).
fn divergence_term(y: f64, m: f64) -> f64 {
    let m = m.max(0.0);
    if y > 0.0 {
        if m > 0.0 {
            y * (y / m).ln() - y + m
        } else {
            f64::INFINITY
        }
    } else {
        m
    }
}

/// I-divergence `Σ y·ln(y/m) − y + m` of the model `m` from the data `y`,
/// the same bits on any thread count ([`crate::ordered`]).
fn divergence(y: &[f64], m: &[f64]) -> f64 {
    crate::ordered::sum_pairs(y, m, divergence_term)
}

impl Deconvolver for RichardsonLucy {
    fn name(&self) -> &str {
        "richardson-lucy"
    }

    fn restore(
        &self,
        measured: &Array2<f64>,
        psf: &Array2<f64>,
    ) -> Result<(Array2<f64>, RestoreReport)> {
        let start = Instant::now();
        self.validate(psf)?;
        let b = self.boundary;
        match self.precision {
            Precision::F64 => self.run(Problem::new(measured, psf, b, 4)?, start),
            Precision::F32 => self.run(
                Problem::<f32>::build(measured, psf, b, 4, true, true, None)?,
                start,
            ),
        }
    }
}

impl RichardsonLucy {
    /// The iterations on a built problem of precision `T`.
    fn run<T: Pooled>(
        &self,
        mut problem: Problem<T>,
        start: Instant,
    ) -> Result<(Array2<f64>, RestoreReport)> {
        problem.data.par_iter_mut().for_each(|v| *v = v.max(0.0));
        let n = problem.data.len();
        let (rows, cols) = (problem.fft.rows(), problem.fft.cols());
        // row sums, then their sum in order: the same flux (and so the same
        // estimate, to the bit) on every run, however rayon splits the work
        let row_flux: Vec<f64> = problem
            .data
            .par_chunks(cols)
            .map(|r| r.iter().sum())
            .collect();
        let flux: f64 = row_flux.iter().sum();
        let mut x = vec![flux / n as f64; n];
        let mut hx = vec![0.0; n];
        let mut spec = problem.fft.work_spectrum();
        let data = std::mem::take(&mut problem.data);
        // below this the model counts as zero (rounding of the FFT convolution)
        let floor = 1e-12 * data.iter().fold(0.0f64, |m, v| m.max(*v));
        let every = self.objective_every;
        let mut objective = Vec::with_capacity(self.iterations / every + 2);
        let mut objective_at = Vec::with_capacity(self.iterations / every + 2);
        let mut done = 0;
        // per-row I-divergence of the current model, written by the row
        // pass that also forms the ratio y/(h⊛x) (one pass for both)
        let row_div: Vec<AtomicU64> = (0..rows).map(|_| AtomicU64::new(0)).collect();
        if flux > 0.0 {
            let otf = &problem.otf;
            let fft = &mut problem.fft;
            // h ⊛ x of the flat start is the same flat image (unit-sum PSF,
            // periodic working grid), so it needs no transform
            hx.fill(flux / n as f64);
            while done < self.iterations {
                let record = done.is_multiple_of(every);
                let (data, hx_ref, row_div) = (&data, &hx, &row_div);
                let ratio_rows = move |y: usize, dst: &mut [f64]| {
                    let (ys, ms) = (
                        &data[y * cols..(y + 1) * cols],
                        &hx_ref[y * cols..(y + 1) * cols],
                    );
                    for ((r, y), m) in dst.iter_mut().zip(ys).zip(ms) {
                        *r = if *m > floor { y / m } else { 0.0 };
                    }
                    if record {
                        let div: f64 = ys
                            .iter()
                            .zip(ms)
                            .map(|(y, m)| divergence_term(*y, *m))
                            .sum();
                        row_div[y].store(div.to_bits(), Ordering::Relaxed);
                    }
                };
                // x ← x·max(ĥ ⊛ ratio, 0), with the L1 change and the old sum
                let update = |_: usize, xs: &mut [f64], back: &[f64]| {
                    let (mut change, mut total) = (0.0, 0.0);
                    for (v, c) in xs.iter_mut().zip(back) {
                        let new = *v * c.max(0.0);
                        change += (new - *v).abs();
                        total += *v;
                        *v = new;
                    }
                    (change, total)
                };
                let (_, (change, total), _) = fft.filter_with(
                    ratio_rows,
                    otf,
                    &mut spec,
                    &mut x,
                    |_, b, h| apply_otf(b, h, true),
                    update,
                );
                if record {
                    objective.push(
                        row_div
                            .iter()
                            .map(|d| f64::from_bits(d.load(Ordering::Relaxed)))
                            .sum(),
                    );
                    objective_at.push(done);
                }
                done += 1;
                fft.filter_with(
                    rows_of(&x, cols),
                    otf,
                    &mut spec,
                    &mut hx,
                    |_, b, h| apply_otf(b, h, false),
                    copy_row,
                );
                if let Some(tol) = self.tolerance {
                    if total > 0.0 && change / total < tol {
                        break;
                    }
                }
            }
            objective.push(divergence(&data, &hx));
            objective_at.push(done);
        } else {
            // zero data: the estimate stays zero
            hx.fill(0.0);
        }
        problem.data = data;
        let residual = problem.relative_residual(&hx);
        Ok((
            problem.crop(&x),
            RestoreReport {
                iterations: done,
                residual,
                seconds: start.elapsed().as_secs_f64(),
                objective,
                objective_at,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delta_psf_gives_the_data_and_errors_are_caught() {
        let img = Array2::from_shape_fn((9, 7), |(i, j)| 1.0 + ((i * 3 + j) % 5) as f64);
        let mut delta = Array2::zeros((3, 3));
        delta[[1, 1]] = 1.0;
        let (out, rep) = RichardsonLucy::new(1).restore(&img, &delta).unwrap();
        let err = (&out - &img).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-12, "{err}");
        assert_eq!(rep.iterations, 1);
        assert_eq!(rep.objective.len(), 2);
        assert_eq!(rep.objective_at, vec![0, 1]);
        assert!(RichardsonLucy::new(2)
            .objective_every(0)
            .restore(&img, &delta)
            .is_err());
        let zero = RichardsonLucy::new(3)
            .restore(&Array2::zeros((4, 4)), &delta)
            .unwrap();
        assert!(zero.0.iter().all(|v| *v == 0.0));
        assert!(RichardsonLucy::new(0).restore(&img, &delta).is_err());
        assert!(RichardsonLucy::new(2)
            .tolerance(0.0)
            .restore(&img, &delta)
            .is_err());
        let mut neg = delta.clone();
        neg[[0, 0]] = -0.1;
        assert!(RichardsonLucy::new(2).restore(&img, &neg).is_err());
        // early stop: a delta PSF converges at once
        let (_, rep) = RichardsonLucy::new(50)
            .tolerance(1e-6)
            .restore(&img, &delta)
            .unwrap();
        assert!(rep.iterations <= 2, "{}", rep.iterations);
    }
}
