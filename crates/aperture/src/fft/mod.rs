//! The one home of the FFT code: one process-wide planner per precision
//! ([`plan`], [`plan_in`]), the complex 2D building blocks of focusing
//! ([`complex2`]) and the fused real 2D pipelines of convolution and
//! restoration ([`real2`]).
//!
//! Convention everywhere: forward kernel `exp(−i2π k·j/M)`, unnormalised;
//! inverses divide by the number of samples where they say so.
//!
//! Precision: the wave core (PSF, MTF, through focus) can run its FFTs in
//! `f32` ([`Precision::F32`], rustfft's single-precision path, twice the
//! SIMD width) or `f64` (the default). Inputs (pupil fields) and outputs
//! (intensities, MTFs) stay `f64`; only the transform buffers are narrowed,
//! and every sum (unit-sum normalisation, Strehl, MTF DC) is taken in `f64`.

pub mod complex2;
pub(crate) mod pages;
pub(crate) mod pool;
pub mod real2;

use rustfft::num_traits::Float;
use rustfft::{Fft, FftNum, FftPlanner};
use std::sync::{Arc, Mutex, OnceLock};

/// Floating-point width of the FFT buffers of the wave core.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// Double precision (the default; every golden result is in it).
    #[default]
    F64,
    /// Single precision transforms, `f64` inputs, outputs and sums.
    F32,
}

impl Precision {
    /// Parses `"f64"` or `"f32"` (the design-file and CLI spelling).
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim() {
            "f64" => Some(Precision::F64),
            "f32" => Some(Precision::F32),
            _ => None,
        }
    }

    /// The spelling [`Precision::parse`] reads.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
}

impl std::fmt::Display for Precision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A float the FFT buffers can hold: `f64` or `f32`, with conversions to
/// and from the `f64` the rest of the crate works in.
pub trait Real: FftNum + Float + Default {
    /// The process-wide planner of this precision.
    fn planner() -> &'static Mutex<FftPlanner<Self>>;
    /// `v` rounded to this precision.
    fn narrow(v: f64) -> Self;
    /// `self` as `f64` (exact).
    fn widen(self) -> f64;
}

impl Real for f64 {
    fn planner() -> &'static Mutex<FftPlanner<f64>> {
        static PLANNER: OnceLock<Mutex<FftPlanner<f64>>> = OnceLock::new();
        PLANNER.get_or_init(|| Mutex::new(FftPlanner::new()))
    }
    #[inline(always)]
    fn narrow(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn widen(self) -> f64 {
        self
    }
}

impl Real for f32 {
    fn planner() -> &'static Mutex<FftPlanner<f32>> {
        static PLANNER: OnceLock<Mutex<FftPlanner<f32>>> = OnceLock::new();
        PLANNER.get_or_init(|| Mutex::new(FftPlanner::new()))
    }
    #[inline(always)]
    fn narrow(v: f64) -> f32 {
        v as f32
    }
    #[inline(always)]
    fn widen(self) -> f64 {
        f64::from(self)
    }
}

/// A planned FFT of length `len` in precision `T` from the process-wide
/// planner of that precision (which caches its plans).
pub fn plan_in<T: Real>(len: usize, inverse: bool) -> Arc<dyn Fft<T>> {
    let mut planner = T::planner().lock().unwrap_or_else(|e| e.into_inner());
    if inverse {
        planner.plan_fft_inverse(len)
    } else {
        planner.plan_fft_forward(len)
    }
}

/// A planned `f64` FFT of length `len` (see [`plan_in`]).
pub fn plan(len: usize, inverse: bool) -> Arc<dyn Fft<f64>> {
    plan_in::<f64>(len, inverse)
}
