//! The one home of the FFT code: one process-wide planner ([`plan`]), the
//! complex 2D building blocks of focusing ([`complex2`]) and the fused real
//! 2D pipelines of convolution and restoration ([`real2`]).
//!
//! Convention everywhere: forward kernel `exp(−i2π k·j/M)`, unnormalised;
//! inverses divide by the number of samples where they say so.

pub mod complex2;
pub mod real2;

use rustfft::{Fft, FftPlanner};
use std::sync::{Arc, Mutex, OnceLock};

/// A planned FFT of length `len` from the process-wide planner (which
/// caches its plans).
pub fn plan(len: usize, inverse: bool) -> Arc<dyn Fft<f64>> {
    static PLANNER: OnceLock<Mutex<FftPlanner<f64>>> = OnceLock::new();
    let mut planner = PLANNER
        .get_or_init(|| Mutex::new(FftPlanner::new()))
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if inverse {
        planner.plan_fft_inverse(len)
    } else {
        planner.plan_fft_forward(len)
    }
}
