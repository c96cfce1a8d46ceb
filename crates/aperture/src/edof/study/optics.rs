//! The optics of one design on the camera's grid: its PSF at an object
//! distance, by FFT when the grid allows it, else by matrix Fourier
//! transform, folded into the scene's period (see the study's module doc).

use super::*;
use crate::dof;
use crate::error::{require_positive, Error, Result};
use crate::grid::{Grid, Plane};
use crate::psf::mono_psf_on_grid;
use crate::pupil::{Pupil, SampledPupil};
use ndarray::{Array2, ArrayView2};

/// A design evaluated on the camera's sample grid.
pub(super) struct Design<'a> {
    pub(super) camera: &'a StudyCamera,
    pub(super) pupil: SampledPupil,
    pub(super) f_number: f64,
    /// PSF samples per pixel (1 for point pixels).
    pub(super) oversample: usize,
    /// Fine samples per `λ·N` at the design's f-number: `s·Q·N/N0`.
    pub(super) fine_padding: f64,
    /// Side of the PSF window in fine samples (even).
    pub(super) window: usize,
    /// The FFT plan when the FFT image grid (`M = n·Q` samples of `λN/Q`,
    /// `Q` the fine padding) is exactly the fine sample grid: an even
    /// integer `n·Q`. The whole FFT period is then folded into the scene,
    /// which keeps all the energy and is much faster than the matrix
    /// Fourier transform used otherwise.
    pub(super) fft_plan: Option<crate::propagation::FocusPlan>,
}

impl<'a> Design<'a> {
    pub(super) fn new(
        camera: &'a StudyCamera,
        pupil: &Pupil,
        f_number: f64,
        scene_dim: (usize, usize),
    ) -> Result<Self> {
        camera.validate()?;
        pupil.validate()?;
        require_positive("f_number", f_number)?;
        let lens = &camera.lens;
        let q = camera.padding * f_number / lens.f_number;
        let s_min = camera.oversampling(f_number);
        let (n, oversample) = fft_friendly_sampling(camera, q, s_min);
        let sampled = pupil.sample(n, lens.focal_length_m / f_number);
        if sampled.energy() <= 0.0 {
            return Err(Error::invalid(
                "pupil",
                "no transmission",
                "the pupil transmits nothing: check the mask or the obscuration",
            ));
        }
        let fine_padding = oversample as f64 * q;
        // replica period n·λ·N in fine samples of λ·N0/(s·Q)
        let period = n as f64 * fine_padding;
        let cap = 4 * oversample * scene_dim.0.max(scene_dim.1);
        let mut window = (period.floor() as usize).min(cap).max(2);
        window -= window % 2;
        let m_int = period.round();
        let fft_plan = if (period - m_int).abs() <= 1e-9 * period
            && (m_int as usize).is_multiple_of(2)
            && m_int as usize <= MAX_FFT_GRID
        {
            Some(crate::propagation::FocusPlan::with_precision(
                n,
                m_int as usize,
                camera.precision,
            )?)
        } else {
            None
        };
        Ok(Design {
            camera,
            pupil: sampled,
            f_number,
            oversample,
            fine_padding,
            window,
            fft_plan,
        })
    }

    pub(super) fn w20(&self, z: f64) -> f64 {
        let l = &self.camera.lens;
        dof::w20_waves(
            l.focal_length_m,
            self.f_number,
            l.focus_m,
            z,
            l.wavelength_m,
        )
    }

    /// The FFT engine of the design, when its FFT grid is the fine grid;
    /// made once per bank, so that the base pupil field is computed once.
    pub(super) fn engine(&self) -> Option<crate::psf::PsfEngine<'_>> {
        self.fft_plan.as_ref().map(|plan| {
            crate::psf::PsfEngine::with_plan(
                &self.pupil,
                plan.clone(),
                self.fine_padding,
                self.camera.lens.wavelength_m,
                self.f_number,
            )
        })
    }

    /// The PSF at distance `z` on the scene's pixels, folded into a `dim`
    /// period, unit sum; `engine` is [`Design::engine`].
    pub(super) fn folded_psf(
        &self,
        engine: Option<&crate::psf::PsfEngine<'_>>,
        z: f64,
        dim: (usize, usize),
    ) -> Result<Array2<f64>> {
        let s = self.oversample;
        let fine_dim = (s * dim.0, s * dim.1);
        let centre = (s * (dim.0 / 2), s * (dim.1 / 2));
        let mut folded = match engine {
            Some(engine) => {
                let m = engine.plan().m();
                engine
                    .with_psf(self.w20(z), |psf| {
                        ArrayView2::from_shape((m, m), psf).map(|p| fold(p, fine_dim, centre))
                    })?
                    .0
                    .map_err(|_| Error::invalid("psf", m, "the FFT PSF is not M×M"))?
            }
            None => {
                let grid =
                    Grid::centred(self.window, self.camera.sample_m() / s as f64, Plane::Image);
                let optical = mono_psf_on_grid(
                    &self.pupil,
                    1.0,
                    self.w20(z),
                    self.camera.lens.wavelength_m,
                    self.f_number,
                    &grid,
                )?;
                fold(optical.view(), fine_dim, centre)
            }
        };
        if let DetectorPixel::Box { fill_factor } = self.camera.pixel {
            folded = crate::edof::pixel::integrate_box(&folded, s, fill_factor);
        }
        let total = folded.sum();
        if total > 0.0 {
            folded /= total;
        }
        Ok(folded)
    }
}

/// Pupil samples searched above the camera's for an FFT-exact grid.
pub(super) const FFT_SEARCH_SAMPLES: usize = 64;

/// The pupil samples `n` (from the camera's up to [`FFT_SEARCH_SAMPLES`]
/// more) and PSF samples per pixel `s` (from `s_min` up to 2 more, box
/// pixels only) that make the FFT grid `n·s·q` an even integer no larger
/// than [`MAX_FFT_GRID`], so that the fast FFT path applies (`q` pixels per
/// `λ·N` of the design). The smallest grid wins; `(camera's n, s_min)` when
/// none does (the matrix Fourier transform is used then). More pupil
/// samples only sample the same pupil finer, and more PSF samples per pixel
/// only refine the alias-free grid, so the physics is unchanged.
pub(super) fn fft_friendly_sampling(camera: &StudyCamera, q: f64, s_min: usize) -> (usize, usize) {
    let n0 = camera.pupil_samples;
    let s_max = match camera.pixel {
        DetectorPixel::Point => s_min,
        DetectorPixel::Box { .. } => s_min + 2,
    };
    let mut best: Option<(f64, usize, usize)> = None;
    for s in s_min..=s_max {
        for n in n0..=n0 + FFT_SEARCH_SAMPLES {
            let m = n as f64 * s as f64 * q;
            let mi = m.round();
            let exact = (m - mi).abs() <= 1e-9 * m && (mi as usize).is_multiple_of(2);
            if exact && mi as usize <= MAX_FFT_GRID && best.is_none_or(|b| mi < b.0) {
                best = Some((mi, n, s));
                break;
            }
        }
    }
    best.map_or((n0, s_min), |(_, n, s)| (n, s))
}

/// Wraps `psf` (centre at `m/2`) into a `dim` period with its centre at
/// `centre`.
pub(super) fn fold(
    psf: ArrayView2<f64>,
    dim: (usize, usize),
    centre: (usize, usize),
) -> Array2<f64> {
    let (r, c) = dim;
    let (pr, pc) = psf.dim();
    let wrap = |k: usize, from: usize, to: usize, n: usize| {
        (k as isize - from as isize + to as isize).rem_euclid(n as isize) as usize
    };
    let cols: Vec<usize> = (0..pc).map(|j| wrap(j, pc / 2, centre.1, c)).collect();
    let mut out = Array2::<f64>::zeros(dim);
    for (i, row) in psf.outer_iter().enumerate() {
        let mut dst = out.row_mut(wrap(i, pr / 2, centre.0, r));
        for (v, x) in row.iter().zip(&cols) {
            dst[*x] += v;
        }
    }
    out
}
