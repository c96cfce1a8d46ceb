//! A [`Wiener`] filter prepared once and applied to many measurements:
//! the PSF's transfer function and the signal prior sampled on the half
//! spectrum are kept, so one restoration costs the two transforms and one
//! division per frequency ([`Wiener::prepare`]). For the prior fitted from
//! the measured image ([`SignalPrior::FitPowerLaw`]) the fit itself (a
//! Hann-windowed periodogram, one more forward transform, and the ring
//! averages of the periodogram and `|H|²`) can also be made once per scene
//! ([`Wiener::prepare_for_scene`]) and reused for every frame of it; the
//! result on the reference frame is bit for bit that of [`Wiener::restore`].

use super::{fit_from_measured, NoiseLevel, PowerLaw, SignalPrior, Wiener};
use crate::error::{Error, Result};
use crate::fft::real2::Pooled;
use crate::restore::{Fft2, Otf, Precision, Problem, RestoreReport};
use ndarray::Array2;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// A [`Wiener`] filter made once for one PSF and one image shape and
/// applied to many measurements: the digital-EDOF premise, one filter for
/// every depth. It keeps the PSF's transfer function and the signal prior
/// evaluated on the spectrum grid, so a call costs the two transforms, the
/// noise level (a detector model takes it from the measured mean) and one
/// division per frequency. Results are those of [`Wiener::restore`] to
/// rounding. A prior fitted to each measurement
/// ([`SignalPrior::FitPowerLaw`]) is refitted at every call.
#[derive(Clone)]
pub struct PreparedWiener {
    wiener: Wiener,
    psf: Array2<f64>,
    shape: (usize, usize),
    otf: SharedOtf,
    /// Signal density at every half-spectrum sample (`kx·rows + ky`), for
    /// the spectrum and power-law priors.
    signal: Option<Vec<f64>>,
    /// The power law fitted once per scene ([`Wiener::prepare_for_scene`]).
    fitted: Option<PowerLaw>,
}

/// The stored transfer function, in the filter's precision.
#[derive(Clone)]
enum SharedOtf {
    F64(Arc<Otf<f64>>),
    F32(Arc<Otf<f32>>),
}

impl Wiener {
    /// This filter prepared for `psf` and measurements of `shape`.
    ///
    /// # Errors
    /// As [`Wiener::restore`] for the settings, the PSF and the shape.
    pub fn prepare(&self, psf: &Array2<f64>, shape: (usize, usize)) -> Result<PreparedWiener> {
        self.validate()?;
        let probe = Array2::<f64>::zeros(shape);
        match self.precision {
            Precision::F64 => self.prepare_in::<f64>(psf, &probe, false, SharedOtf::F64),
            Precision::F32 => self.prepare_in::<f32>(psf, &probe, false, SharedOtf::F32),
        }
    }

    /// This filter prepared for `psf` and the frames of one scene, with a
    /// fitted prior ([`SignalPrior::FitPowerLaw`]) fitted once, from
    /// `reference`, at the noise level of `reference`, instead of at every
    /// call. The prepared filter restores every frame of the shape of
    /// `reference` with that power law (its prior is
    /// [`SignalPrior::PowerLaw`] of the fit, see [`PreparedWiener::filter`]);
    /// on `reference` itself the result is bit for bit that of
    /// [`Wiener::restore`]. Other priors do not depend on the measurement:
    /// this is then [`Wiener::prepare`] for the shape of `reference`.
    ///
    /// # Errors
    /// As [`Wiener::restore`] on `reference` (bad settings, PSF or image,
    /// or too few rings above the noise to fit).
    pub fn prepare_for_scene(
        &self,
        psf: &Array2<f64>,
        reference: &Array2<f64>,
    ) -> Result<PreparedWiener> {
        if !matches!(self.prior, SignalPrior::FitPowerLaw) {
            return self.prepare(psf, reference.dim());
        }
        self.validate()?;
        match self.precision {
            Precision::F64 => self.prepare_in::<f64>(psf, reference, true, SharedOtf::F64),
            Precision::F32 => self.prepare_in::<f32>(psf, reference, true, SharedOtf::F32),
        }
    }

    /// The prepared filter on a working grid of precision `T`; with `fit`,
    /// the prior is fitted from `image` (else `image` only gives the shape).
    fn prepare_in<T: Pooled>(
        &self,
        psf: &Array2<f64>,
        image: &Array2<f64>,
        fit: bool,
        wrap: fn(Arc<Otf<T>>) -> SharedOtf,
    ) -> Result<PreparedWiener> {
        let mut problem = Problem::<T>::build(image, psf, self.boundary, 2, true, true, None)?;
        let (wiener, fitted) = if fit {
            let law = fit_from_measured(&mut problem, self.noise_variance(image))?;
            let w = Wiener {
                prior: SignalPrior::PowerLaw(law),
                ..self.clone()
            };
            (w, Some(law))
        } else {
            (self.clone(), None)
        };
        let signal = match &wiener.prior {
            SignalPrior::Spectrum(_) | SignalPrior::PowerLaw(_) => {
                Some(wiener.signal_grid(&problem.fft))
            }
            _ => None,
        };
        Ok(PreparedWiener {
            wiener,
            psf: psf.clone(),
            shape: image.dim(),
            otf: wrap(problem.otf),
            signal,
            fitted,
        })
    }

    /// The prior's signal density at every half-spectrum sample of `fft`
    /// (`kx·rows + ky`), at the radial frequency `√(fx² + fy²)` of
    /// [`Fft2::freq`] (the frequency the unprepared gain evaluates).
    fn signal_grid<T: Pooled>(&self, fft: &Fft2<T>) -> Vec<f64> {
        let rows = fft.rows();
        let mut grid = vec![0.0; rows * fft.half()];
        grid.par_chunks_mut(rows).enumerate().for_each(|(kx, col)| {
            for (ky, v) in col.iter_mut().enumerate() {
                let (fx, fy) = fft.freq(kx, ky);
                *v = self.signal_at(None, (fx * fx + fy * fy).sqrt());
            }
        });
        grid
    }
}

impl PreparedWiener {
    /// The filter as prepared: for [`Wiener::prepare_for_scene`] with a
    /// fitted prior, its prior is the fitted [`SignalPrior::PowerLaw`].
    pub fn filter(&self) -> &Wiener {
        &self.wiener
    }

    /// The fitted power law of [`Wiener::prepare_for_scene`] (`None` for a
    /// filter whose prior was not fitted once per scene).
    pub fn fitted(&self) -> Option<PowerLaw> {
        self.fitted
    }

    /// The same prepared filter (transfer function and prior grid, which do
    /// not depend on the noise) with another noise level: what a sweep over
    /// noise regimes needs without preparing the filter again.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an invalid noise level.
    pub fn with_noise(&self, noise: NoiseLevel) -> Result<PreparedWiener> {
        let wiener = Wiener {
            noise,
            ..self.wiener.clone()
        };
        wiener.validate()?;
        Ok(PreparedWiener {
            wiener,
            ..self.clone()
        })
    }

    /// Restores `measured` (of the prepared shape) with the prepared filter.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for another shape or a non-finite image.
    pub fn restore(&self, measured: &Array2<f64>) -> Result<(Array2<f64>, RestoreReport)> {
        let start = Instant::now();
        if measured.dim() != self.shape {
            return Err(Error::invalid(
                "measured",
                format!("{:?}", measured.dim()),
                format!("the filter was prepared for {:?} images", self.shape),
            ));
        }
        let w = &self.wiener;
        let fit = matches!(w.prior, SignalPrior::FitPowerLaw);
        let (psf, b, signal) = (&self.psf, w.boundary, self.signal.as_deref());
        match &self.otf {
            SharedOtf::F64(otf) => {
                let shared = Some(otf.clone());
                let problem = Problem::<f64>::build(measured, psf, b, 2, true, fit, shared)?;
                w.restore_problem(problem, measured, signal, start)
            }
            SharedOtf::F32(otf) => {
                let shared = Some(otf.clone());
                let problem = Problem::<f32>::build(measured, psf, b, 2, true, fit, shared)?;
                w.restore_problem(problem, measured, signal, start)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::NoiseModel;
    use crate::restore::{convolve_periodic, Boundary, Deconvolver, NoiseLevel};

    /// A textured scene (sines, a checkerboard and pseudo-random speckle),
    /// blurred by a Gaussian PSF, with seeded white noise of variance ~1e-6.
    fn frame(seed: u64, shape: (usize, usize)) -> (Array2<f64>, Array2<f64>) {
        let mut s = seed;
        let mut rnd = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let scene = Array2::from_shape_fn(shape, |(i, j)| {
            let (y, x) = (i as f64, j as f64);
            let check = if (i / 8 + j / 8) % 2 == 0 { 0.15 } else { 0.0 };
            0.4 + 0.2 * (y / 5.0).sin() * (x / 7.0).cos() + check + 0.05 * rnd()
        });
        let psf = Array2::from_shape_fn((9, 9), |(a, b)| {
            let r2 = (a as f64 - 4.0).powi(2) + (b as f64 - 4.0).powi(2);
            (-r2 / 3.0).exp()
        });
        let mut blurred = convolve_periodic(&scene, &psf).unwrap();
        blurred.mapv_inplace(|v| v + 3.5e-3 * rnd());
        (blurred, psf)
    }

    fn bits(a: &Array2<f64>) -> Vec<u64> {
        a.iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn scene_prior_cached_once_equals_the_fit_at_every_call_bit_for_bit() {
        let shape = (72, 80);
        let (reference, psf) = frame(7, shape);
        let (other, _) = frame(99, shape);
        let noises = [
            NoiseLevel::Variance(1e-6),
            NoiseLevel::Model(NoiseModel {
                full_well_e: 1e5,
                read_noise_e: 5.0,
                bits: 12,
                seed: 1,
            }),
        ];
        let boundaries = [
            Boundary::Periodic,
            Boundary::Mirror,
            Boundary::Taper { width_px: 4 },
        ];
        for noise in noises {
            for boundary in boundaries {
                let w = Wiener::new(SignalPrior::FitPowerLaw, noise).boundary(boundary);
                let (direct, rep) = w.restore(&reference, &psf).unwrap();
                let cached = w.prepare_for_scene(&psf, &reference).unwrap();
                let law = cached.fitted().expect("fitted once");
                assert!(law.beta > 0.0 && law.beta <= 6.0, "{law:?}");
                assert_eq!(cached.filter().prior, SignalPrior::PowerLaw(law));
                let (again, rep2) = cached.restore(&reference).unwrap();
                assert_eq!(bits(&direct), bits(&again), "{noise:?} {boundary:?}");
                assert_eq!(rep.residual.to_bits(), rep2.residual.to_bits());
                // another frame of the scene: the cached law, not a refit, is
                // the one applied (the given-law filter is the reference)
                let (c, _) = cached.restore(&other).unwrap();
                let fixed = Wiener::new(SignalPrior::PowerLaw(law), noise).boundary(boundary);
                let (f, _) = fixed.restore(&other, &psf).unwrap();
                assert_eq!(bits(&c), bits(&f), "{noise:?} {boundary:?}");
                let (refit, _) = w.restore(&other, &psf).unwrap();
                assert_ne!(
                    bits(&c),
                    bits(&refit),
                    "the other frame refits to another law"
                );
            }
        }
        // other priors: the same as prepare for the reference's shape
        let flat = Wiener::flat(1e-3);
        let (a, _) = flat.restore(&reference, &psf).unwrap();
        let prepared = flat.prepare_for_scene(&psf, &reference).unwrap();
        assert!(prepared.fitted().is_none());
        let (b, _) = prepared.restore(&reference).unwrap();
        let err = (&a - &b).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-12, "{err}");
        // a reference with nothing to fit is a named error
        let constant = Array2::from_elem(shape, 0.5);
        let fit = Wiener::new(SignalPrior::FitPowerLaw, NoiseLevel::Variance(1e-6));
        let err = match fit.prepare_for_scene(&psf, &constant) {
            Ok(_) => panic!("a constant reference has no spectrum to fit"),
            Err(e) => e,
        };
        assert!(err.to_string().contains("wiener.prior"), "{err}");
    }
}
