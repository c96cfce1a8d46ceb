//! The W2/W3 stack workload and its row-FFT floor, shared by the criterion
//! bench (`optics`) and the interleaved floor ratio (`floor_ratio`).

use aperture::fft::Precision;
use aperture::propagation::fft2::fft_rows;
use aperture::propagation::FocusPlan;
use aperture::psf::PsfEngine;
use aperture::pupil::sampling::padded_size;
use aperture::pupil::Pupil;
use aperture::through_focus::{linspace, plane_psf_mtf};
use num_complex::Complex64;
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};
use std::hint::black_box;
use std::sync::Arc;

/// Wavelength and f/# of every optics bench (they only set the grid's units).
pub const LAMBDA: f64 = 550e-9;
pub const FNUM: f64 = 10.0;
/// Planes, pupil samples across and padding of W2/W3.
const PLANES: usize = 41;
const N: usize = 256;
const Q: f64 = 2.0;

/// Jobs per call: a few per thread, one workspace each (as `through_focus`).
fn min_len() -> usize {
    PLANES.div_ceil(2 * rayon::current_num_threads())
}

/// W2/W3: 41 planes W20 ∈ [−2, 2], 256 across, Q = 2, PSF + 2D MTF per
/// plane, into stacks allocated once.
pub struct Stack {
    pupil: Pupil,
    plan: FocusPlan,
    w20: Vec<f64>,
    psfs: Vec<f64>,
    mtfs: Vec<f64>,
}

impl Stack {
    pub fn new(pupil: Pupil, precision: Precision) -> Self {
        let plan = FocusPlan::with_precision(N, padded_size(N, Q), precision).unwrap();
        let mm = plan.m() * plan.m();
        Stack {
            pupil,
            plan,
            w20: linspace(-2.0, 2.0, PLANES),
            psfs: vec![0.0; PLANES * mm],
            mtfs: vec![0.0; PLANES * mm],
        }
    }

    /// The timed body: pupil sampling, engine, every plane's PSF and MTF.
    pub fn run(&mut self) {
        let m = self.plan.m();
        let sampled = self.pupil.sample(N, 0.01);
        let engine = PsfEngine::with_plan(&sampled, self.plan.clone(), Q, LAMBDA, FNUM);
        let plan = &self.plan;
        self.psfs
            .par_chunks_mut(m * m)
            .zip(self.mtfs.par_chunks_mut(m * m))
            .zip(self.w20.par_iter())
            .with_min_len(min_len())
            .for_each_init(
                || plan.workspace(),
                |work, ((p, t), w)| {
                    black_box(plane_psf_mtf(&engine, *w, work, p, t, false).unwrap());
                },
            );
    }
}

/// The row FFTs W2 needs, alone (no transposes, no pupil, no |·|²): per plane
/// 256 + 512 rows for the pruned PSF transform of the 256² pupil, and
/// 256 packed + 257 rows for the real-input MTF transform of the 512² PSF.
pub struct Floor {
    fft: Arc<dyn Fft<f64>>,
}

impl Default for Floor {
    fn default() -> Self {
        Floor {
            fft: FftPlanner::new().plan_fft_forward(Self::M),
        }
    }
}

impl Floor {
    const M: usize = 512;
    const ROWS: [usize; 4] = [256, 512, 256, 257];

    /// The timed body: one buffer per job and a few jobs per thread, as the stacks.
    pub fn run(&self) {
        let m = Self::M;
        let most_rows = Self::ROWS.into_iter().max().unwrap_or(m);
        (0..PLANES)
            .into_par_iter()
            .with_min_len(min_len())
            .for_each_init(
                || vec![Complex64::new(1.0, 0.5); most_rows * m],
                |buf, _| {
                    for r in Self::ROWS {
                        fft_rows(&mut buf[..r * m], m, &self.fft, false);
                    }
                    black_box(&buf[0]);
                },
            );
    }
}
