//! Reconstruction of a cube from CASSI measurements: GAP-TV (plain and
//! accelerated), ADMM-TV and TwIST-TV, the baseline `Φᵀ(y/diag(ΦΦᵀ))`, with
//! a pluggable denoiser.
//!
//! ## Defaults (not tuned on any truth cube)
//! - 100 iterations; the denoiser weight falls geometrically from 0.3 to
//!   0.01, `w_k = 0.3·(0.01/0.3)^(k/(N − 1))` (the schedule of the
//!   numpy/scikit-image reference the acceptance figures come from): strong
//!   smoothing while the iterate is far from the data, light smoothing at the
//!   end. TwIST: from 0.1 to 0.001 and `ξ₁ = 10⁻³` (see [`twist`]; its
//!   two-step update takes `β = 3.76` times the denoised point; with GAP's
//!   schedule it ends about 2 dB lower on the chart, 23.06 against 25.18 dB). Cubes are expected on a scale of about 1 (the synthetic cubes have
//!   a maximum of 1); the weights are in the cube's units.
//! - The denoiser is band-by-band 2D TV, 5 passes of Chambolle's algorithm
//!   ([`crate::tv`]) for a dispersion of 2 or more pixels per band and 10
//!   for 1 pixel per band ([`default_tv_steps`]), in f64
//!   (`tv_precision = F32` runs it in f32).
//! - Stopping rule: stop when `‖v_k − v_{k−1}‖ ≤ tolerance·‖v_{k−1}‖` for the
//!   successive denoised iterates `v` (default tolerance 10⁻⁶), or after the
//!   iteration count.
//! - The returned cube is projected on `x ≥ 0` (radiance is non-negative;
//!   `nonnegative = false` keeps the last iterate as it is).
//! - Objective trace: `½‖y − Φv_k‖² + w_k·TV(v_k)` at every iterate (the
//!   weight changes along the schedule, so the trace need not fall
//!   monotonically), and the relative residual `‖y − Φv_k‖/‖y‖`.
//!
//! The solvers are in [`gap`], [`admm`] and [`twist`]; [`reconstruct`]
//! dispatches on [`Method`].

pub mod admm;
pub mod gap;
pub mod twist;

use crate::operator::CassiOperator;
use crate::tv::{denoise_planes, tv_norm, TvPrecision, TvWorkspace, DEFAULT_TV_TOLERANCE};
use crate::{metrics, Error, Planes, Result};
use std::time::Instant;

/// The default Chambolle passes per denoise for a dispersion of `d` pixels
/// per band: 5 (the reference's count) for `d ≥ 2`, 10 for `d = 1`.
///
/// At `d = 1` adjacent bands reach the detector one pixel apart, so the data
/// step leaves each band with the nearly identical, one-pixel-shifted
/// pattern of its neighbours; the 5-pass prox is too far from the TV
/// minimiser to remove it, and `d = 1` loses 1.0–1.6 dB against `d = 2`
/// (chart, mask seeds 1, 3, 4, 5). Ten passes cut that to 0.3–0.6 dB at 1.6×
/// the time per iteration. A rule on the operator, fixed for every cube; it
/// was found on the ColorChecker chart.
pub fn default_tv_steps(d: usize) -> usize {
    if d <= 1 {
        10
    } else {
        5
    }
}

/// Largest iteration count accepted.
pub const MAX_ITERATIONS: usize = 100_000;

/// The reconstruction algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Generalized alternating projection with a denoiser (Yuan, ICIP 2016).
    GapTv,
    /// ADMM with a denoiser (plug-and-play ADMM, Yuan's GAP paper §2).
    AdmmTv,
    /// Two-step iterative shrinkage/thresholding (Bioucas-Dias & Figueiredo 2007).
    Twist,
}

/// Reconstruction settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The algorithm.
    pub method: Method,
    /// Iterations at most (1 to [`MAX_ITERATIONS`]).
    pub iterations: usize,
    /// Denoiser weight of the first iteration.
    pub weight_start: f64,
    /// Denoiser weight of the last iteration.
    pub weight_stop: f64,
    /// Chambolle passes per TV denoise; `None` (the default): the operator's
    /// [`default_tv_steps`].
    pub tv_steps: Option<usize>,
    /// GAP only: the accelerated update `y_k = y_{k−1} + (y − Φv_{k−1})`.
    pub accelerated: bool,
    /// ADMM only: the penalty `γ` of `(ΦᵀΦ + γI)⁻¹` (default 0.01).
    pub admm_gamma: f64,
    /// TwIST only: the eigenvalue `ξ₁` that sets the two-step parameters
    /// `α`, `β` (see [`twist`]; `ξ_m = 1`), default 10⁻³.
    pub twist_lambda1: f64,
    /// Stopping tolerance on the relative change of the iterate (0: never).
    pub tolerance: f64,
    /// Record the objective at every iterate (a TV evaluation per iteration).
    pub trace: bool,
    /// Project the returned cube on `x ≥ 0` (radiance is non-negative).
    pub nonnegative: bool,
    /// The sample type of the TV denoiser (f64 by default; f32 is about
    /// twice as fast and changes the PSNR by under 0.01 dB, tested).
    pub tv_precision: TvPrecision,
}

impl Settings {
    /// The default settings of `method` (see the module doc).
    pub fn new(method: Method) -> Self {
        let twist = method == Method::Twist;
        Settings {
            method,
            iterations: 100,
            weight_start: if twist { 0.1 } else { 0.3 },
            weight_stop: if twist { 0.001 } else { 0.01 },
            tv_steps: None,
            accelerated: true,
            admm_gamma: 0.01,
            twist_lambda1: 1e-3,
            tolerance: 1e-6,
            trace: true,
            nonnegative: true,
            tv_precision: TvPrecision::F64,
        }
    }

    /// The same settings with `iterations` iterations.
    pub fn iterations(mut self, n: usize) -> Self {
        self.iterations = n;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_ITERATIONS).contains(&self.iterations) {
            return Err(Error::invalid(
                "iterations",
                self.iterations,
                format!("must be in 1..={MAX_ITERATIONS}"),
            ));
        }
        for (name, v) in [
            ("weight_start", self.weight_start),
            ("weight_stop", self.weight_stop),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    name,
                    v,
                    "denoiser weights must be positive (defaults 0.3 → 0.01)",
                ));
            }
        }
        if let Some(n) = self.tv_steps.filter(|n| !(1..=1000).contains(n)) {
            return Err(Error::invalid(
                "tv_steps",
                n,
                "must be in 1..=1000 (default: 10 for a dispersion of 1 px per band, 5 otherwise)",
            ));
        }
        if !(self.admm_gamma.is_finite() && self.admm_gamma >= 0.0) {
            return Err(Error::invalid(
                "admm_gamma",
                self.admm_gamma,
                "must be >= 0 (default 0.01)",
            ));
        }
        if !(self.twist_lambda1 > 0.0 && self.twist_lambda1 < 1.0) {
            return Err(Error::invalid(
                "twist_lambda1",
                self.twist_lambda1,
                "must be in (0, 1) (default 1e-3)",
            ));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::invalid("tolerance", self.tolerance, "must be >= 0"));
        }
        Ok(())
    }

    /// The Chambolle passes used on `op`: `tv_steps`, or [`default_tv_steps`].
    pub fn tv_steps_for(&self, op: &CassiOperator) -> usize {
        self.tv_steps
            .unwrap_or_else(|| default_tv_steps(op.dispersion_px()))
    }

    /// The weight of iteration `k` (geometric from start to stop).
    pub fn weight(&self, k: usize) -> f64 {
        if self.iterations <= 1 {
            return self.weight_start;
        }
        let t = k as f64 / (self.iterations - 1) as f64;
        self.weight_start * (self.weight_stop / self.weight_start).powf(t)
    }
}

/// What a reconstruction did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Iterations run.
    pub iterations: usize,
    /// Whether the stopping rule ended the run before the iteration count.
    pub stopped_early: bool,
    /// `½‖y − Φv‖² + w·TV(v)` per iterate (empty without `trace`).
    pub objective: Vec<f64>,
    /// `‖y − Φv‖/‖y‖` per iterate (empty without `trace`).
    pub residual: Vec<f64>,
    /// PSNR of each iterate against the truth, when one was given.
    pub psnr_trace_db: Vec<f64>,
    /// Wall time in seconds.
    pub seconds: f64,
}

/// A denoiser used inside the iterations: `out ≈ D(input; weight)`.
pub trait Denoiser {
    /// Denoises `input` into `out` (same shape) with strength `weight` at
    /// iteration `iteration`.
    ///
    /// # Errors
    /// Whatever the denoiser reports (e.g. a failing user callback).
    fn denoise(
        &mut self,
        input: &Planes,
        out: &mut Planes,
        weight: f64,
        iteration: usize,
    ) -> Result<()>;
}

/// Band-by-band TV (see [`crate::tv`]).
#[derive(Debug, Clone, Default)]
pub struct TvDenoiser {
    /// Chambolle passes.
    pub steps: usize,
    /// Early-stop tolerance of each band.
    pub tolerance: f64,
    workspace: TvWorkspace,
}

impl TvDenoiser {
    /// `steps` passes and the default tolerance.
    pub fn new(steps: usize) -> Self {
        TvDenoiser {
            steps,
            tolerance: DEFAULT_TV_TOLERANCE,
            workspace: TvWorkspace::default(),
        }
    }

    /// The denoiser of `settings` on `op`: its passes
    /// ([`Settings::tv_steps_for`]) and sample type.
    pub fn for_settings(settings: &Settings, op: &CassiOperator) -> Self {
        TvDenoiser {
            workspace: TvWorkspace::with_precision(settings.tv_precision),
            ..TvDenoiser::new(settings.tv_steps_for(op))
        }
    }
}

impl Denoiser for TvDenoiser {
    fn denoise(
        &mut self,
        input: &Planes,
        out: &mut Planes,
        weight: f64,
        _iteration: usize,
    ) -> Result<()> {
        denoise_planes(
            input,
            out,
            weight,
            self.steps,
            self.tolerance,
            &mut self.workspace,
        );
        Ok(())
    }
}

/// Bookkeeping shared by the solvers: traces, truth, stopping.
pub(crate) struct Tracker<'a> {
    settings: &'a Settings,
    truth: Option<&'a Planes>,
    y_norm: f64,
    report: Report,
    start: Instant,
}

impl<'a> Tracker<'a> {
    pub(crate) fn new(settings: &'a Settings, y: &Planes, truth: Option<&'a Planes>) -> Self {
        Tracker {
            settings,
            truth,
            y_norm: y.norm(),
            report: Report::default(),
            start: Instant::now(),
        }
    }

    /// Records iterate `v` with residual `r = y − Φv`; true to stop.
    pub(crate) fn record(
        &mut self,
        k: usize,
        v: &Planes,
        r: Option<&Planes>,
        prev: Option<&Planes>,
    ) -> Result<bool> {
        let trace = match (self.settings.trace, r) {
            (true, Some(r)) => {
                let rn = r.norm();
                Some((0.5 * rn * rn + self.settings.weight(k) * tv_norm(v), rn))
            }
            _ => None,
        };
        self.record_objective(k, v, trace, prev)
    }

    /// As [`Tracker::record`] with the solver's own objective and residual
    /// norm `‖y − Φv‖` (`None`: nothing traced).
    pub(crate) fn record_objective(
        &mut self,
        k: usize,
        v: &Planes,
        trace: Option<(f64, f64)>,
        prev: Option<&Planes>,
    ) -> Result<bool> {
        self.report.iterations = k + 1;
        if let (true, Some((objective, rn))) = (self.settings.trace, trace) {
            self.report.objective.push(objective);
            self.report.residual.push(if self.y_norm > 0.0 {
                rn / self.y_norm
            } else {
                rn
            });
        }
        if let Some(t) = self.truth {
            self.report.psnr_trace_db.push(metrics::psnr_db(v, t)?);
        }
        if let (Some(p), true) = (prev, self.settings.tolerance > 0.0) {
            let diff: f64 = v
                .data
                .iter()
                .zip(&p.data)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            if diff <= self.settings.tolerance * p.norm() && k + 1 < self.settings.iterations {
                self.report.stopped_early = true;
                return Ok(true);
            }
        }
        Ok(false)
    }

    pub(crate) fn finish(mut self) -> Report {
        self.report.seconds = self.start.elapsed().as_secs_f64();
        self.report
    }
}

/// `r = y − Φv` into `r`.
pub(crate) fn residual_into(op: &CassiOperator, y: &Planes, v: &Planes, r: &mut Planes) {
    op.forward_into(v, r);
    r.data
        .iter_mut()
        .zip(&y.data)
        .for_each(|(a, b)| *a = b - *a);
}

fn check_inputs(
    op: &CassiOperator,
    y: &Planes,
    settings: &Settings,
    truth: Option<&Planes>,
) -> Result<()> {
    settings.validate()?;
    op.validate_measurement(y)?;
    if let Some(t) = truth {
        let (r, c, l) = op.cube_shape();
        if (t.planes, t.rows, t.cols) != (l, r, c) {
            return Err(Error::invalid(
                "truth",
                format!("{}×{}×{}", t.rows, t.cols, t.planes),
                format!("the truth cube must be {r}×{c}×{l} like the reconstruction"),
            ));
        }
    }
    Ok(())
}

/// Reconstructs with the settings' method and band-wise TV.
///
/// # Errors
/// [`Error::InvalidInput`] for bad settings, a measurement of the wrong shape
/// or with non-finite pixels, or a truth cube of the wrong shape.
pub fn reconstruct(
    op: &CassiOperator,
    y: &Planes,
    settings: &Settings,
    truth: Option<&Planes>,
) -> Result<(Planes, Report)> {
    let mut tv = TvDenoiser::for_settings(settings, op);
    reconstruct_with(op, y, settings, &mut tv, truth)
}

/// Reconstructs with the settings' method and any denoiser.
///
/// # Errors
/// As [`reconstruct`], and the denoiser's errors.
pub fn reconstruct_with(
    op: &CassiOperator,
    y: &Planes,
    settings: &Settings,
    denoiser: &mut dyn Denoiser,
    truth: Option<&Planes>,
) -> Result<(Planes, Report)> {
    check_inputs(op, y, settings, truth)?;
    let (mut x, report) = match settings.method {
        Method::GapTv => gap::run(op, y, settings, denoiser, truth)?,
        Method::AdmmTv => admm::run(op, y, settings, denoiser, truth)?,
        Method::Twist => twist::run(op, y, settings, denoiser, truth)?,
    };
    if settings.nonnegative {
        x.data.iter_mut().for_each(|v| *v = v.max(0.0));
    }
    Ok((x, report))
}
