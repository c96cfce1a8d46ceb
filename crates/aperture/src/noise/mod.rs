//! The detector's noise chain: photon shot noise, read noise, clipping at
//! full well and quantisation by the ADC, driven by an explicit seed.
//!
//! This module owns the conversion of a noiseless irradiance image (already
//! integrated over each pixel, e.g. an image convolved with the system PSF
//! and the pixel aperture) into digital numbers, and the matching noise
//! variance that the Wiener filter of [`crate::restore::wiener`] uses.
//!
//! ## The chain, per pixel
//! 1. Mean signal in photo-electrons `λ = s·FW` for an input `s` in units of
//!    the full well (`InputUnits::FullWellFraction`, the default), or `λ = s`
//!    for an input already in electrons.
//! 2. Shot noise: `n_e ~ Poisson(λ)`.
//! 3. Read noise: `n_e += σ_r·z`, `z ~ N(0, 1)` (electrons rms).
//! 4. Clipping of the charge to `[0, FW]` (a saturated well holds `FW`).
//! 5. ADC: gain `g = FW/(2^bits − 1)` electrons per DN, `DN = round(n_e/g)`,
//!    so `0 ≤ DN ≤ 2^bits − 1` and a full well reads the top code.
//! 6. Normalised output `DN/(2^bits − 1)` in `[0, 1]`.
//!
//! ## Variance model
//! In normalised units (fraction of full well), away from the clipping
//! limits, `σ²(s) = (s·FW + σ_r²)/FW² + Δ²/12` with `Δ = 1/(2^bits − 1)` the
//! quantisation step; `Δ²/12` is the variance of a uniform rounding error
//! (Widrow's additive quantisation-noise model, accurate once the analogue
//! noise exceeds about half a step). The clipping lowers the variance near
//! 0 and near full well; the model does not include that.
//!
//! ## Reproducibility
//! Every row draws from its own `rand::rngs::StdRng`, seeded from the model's
//! `seed` and the row index by a SplitMix64 mix (Steele, Lea & Flood,
//! OOPSLA 2014), so the output depends on the seed only, not on the number of
//! threads. `StdRng`'s algorithm is fixed for a given `rand` release (pinned by
//! the lock file), not across releases. The seed is copied into
//! [`NoisyFrame::seed`].

use crate::error::{require_finite, require_positive, Error, Result};
use ndarray::Array2;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use rayon::prelude::*;

mod poisson;

/// Largest full-well capacity accepted, in electrons.
pub const MAX_FULL_WELL_E: f64 = 1e12;

/// Largest ADC bit depth accepted (codes fit a `u32`).
pub const MAX_BITS: u32 = 32;

/// Units of the noiseless input image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InputUnits {
    /// Mean signal as a fraction of the full well (1 fills the well).
    #[default]
    FullWellFraction,
    /// Mean signal in photo-electrons.
    Electrons,
}

/// Detector noise parameters and the seed of the random draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    /// Full-well capacity in electrons (also the clipping level).
    pub full_well_e: f64,
    /// Read noise in electrons rms (0 for none).
    pub read_noise_e: f64,
    /// ADC bit depth, 1 to [`MAX_BITS`].
    pub bits: u32,
    /// Seed of the random draws; equal seeds give equal frames.
    pub seed: u64,
}

/// A simulated frame and the settings that produced it.
#[derive(Debug, Clone, PartialEq)]
pub struct NoisyFrame {
    /// Digital numbers, `0 ..= 2^bits − 1`.
    pub dn: Array2<u32>,
    /// `dn / (2^bits − 1)`, in `[0, 1]`.
    pub normalised: Array2<f64>,
    /// The seed used.
    pub seed: u64,
    /// ADC gain in electrons per DN, `FW/(2^bits − 1)`.
    pub gain_e_per_dn: f64,
    /// The top code `2^bits − 1`.
    pub max_dn: u32,
    /// Number of pixels clipped at full well.
    pub saturated_pixels: usize,
}

/// SplitMix64 finaliser: a bijective mix of a 64-bit word.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One Poisson draw of mean `lambda ≥ 0` (0 for 0; the mean itself beyond
/// the sampler's range, where the relative noise is below 1e-9): the draw
/// of `rand_distr::Poisson` bit for bit, with a cheap set-up
/// ([`poisson`]).
fn poisson_draw(lambda: f64, rng: &mut StdRng) -> f64 {
    if lambda <= 0.0 {
        return 0.0;
    }
    if lambda >= poisson::MAX_LAMBDA || !lambda.is_finite() {
        return lambda;
    }
    poisson::sample(lambda, rng)
}

impl NoiseModel {
    /// A checked model.
    ///
    /// # Errors
    /// As [`NoiseModel::validate`].
    pub fn new(full_well_e: f64, read_noise_e: f64, bits: u32, seed: u64) -> Result<Self> {
        let m = NoiseModel {
            full_well_e,
            read_noise_e,
            bits,
            seed,
        };
        m.validate()?;
        Ok(m)
    }

    /// The same model with another seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a full well outside `(0, MAX_FULL_WELL_E]`,
    /// a negative or non-finite read noise, or a bit depth outside `1..=32`.
    pub fn validate(&self) -> Result<()> {
        require_positive("noise.full_well_e", self.full_well_e)?;
        if self.full_well_e > MAX_FULL_WELL_E {
            return Err(Error::invalid(
                "noise.full_well_e",
                self.full_well_e,
                format!("must be at most {MAX_FULL_WELL_E:e} electrons"),
            ));
        }
        require_finite("noise.read_noise_e", self.read_noise_e)?;
        if self.read_noise_e < 0.0 {
            return Err(Error::invalid(
                "noise.read_noise_e",
                self.read_noise_e,
                "must be >= 0 electrons rms",
            ));
        }
        if !(1..=MAX_BITS).contains(&self.bits) {
            return Err(Error::invalid(
                "noise.bits",
                self.bits,
                format!("must be in 1..={MAX_BITS}"),
            ));
        }
        Ok(())
    }

    /// The top ADC code `2^bits − 1`.
    pub fn max_dn(&self) -> u32 {
        // bits ≤ 32 once validated; the shift is done in u64 so 32 does not overflow
        ((1u64 << self.bits.clamp(1, MAX_BITS)) - 1) as u32
    }

    /// ADC gain `FW/(2^bits − 1)` in electrons per DN.
    pub fn gain_e_per_dn(&self) -> f64 {
        self.full_well_e / self.max_dn() as f64
    }

    /// Quantisation step in normalised units, `1/(2^bits − 1)`.
    pub fn step_normalised(&self) -> f64 {
        1.0 / self.max_dn() as f64
    }

    /// Variance of the normalised output at a mean level `signal_level`
    /// (fraction of full well, negative values count as 0):
    /// `(s·FW + σ_r²)/FW² + Δ²/12` (see the module doc; clipping ignored).
    pub fn noise_variance_normalised(&self, signal_level: f64) -> f64 {
        let fw = self.full_well_e;
        let s = if signal_level.is_finite() {
            signal_level.max(0.0)
        } else {
            0.0
        };
        let step = self.step_normalised();
        (s * fw + self.read_noise_e * self.read_noise_e) / (fw * fw) + step * step / 12.0
    }

    /// Applies the chain to an image in units of the full well and returns the
    /// normalised frame in `[0, 1]` (see [`NoiseModel::simulate`]).
    ///
    /// # Errors
    /// As [`NoiseModel::simulate`].
    pub fn apply(&self, image: &Array2<f64>) -> Result<Array2<f64>> {
        Ok(self
            .simulate(image, InputUnits::FullWellFraction)?
            .normalised)
    }

    /// Applies the chain to `image` (mean signal per pixel in `units`) and
    /// returns the frame in DN and normalised units with its metadata.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for invalid parameters, an empty image, or a
    /// negative or non-finite sample.
    pub fn simulate(&self, image: &Array2<f64>, units: InputUnits) -> Result<NoisyFrame> {
        self.validate()?;
        if image.is_empty() {
            return Err(Error::invalid(
                "image",
                format!("{:?}", image.dim()),
                "the image must hold at least one pixel",
            ));
        }
        if let Some(v) = image.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(Error::invalid(
                "image",
                v,
                "every pixel must be a finite mean signal >= 0",
            ));
        }
        let (rows, cols) = image.dim();
        let scale = match units {
            InputUnits::FullWellFraction => self.full_well_e,
            InputUnits::Electrons => 1.0,
        };
        let fw = self.full_well_e;
        let sigma_r = self.read_noise_e;
        let max_dn = self.max_dn();
        let inv_gain = 1.0 / self.gain_e_per_dn();
        let input = image.as_standard_layout();
        let src = input.as_slice().unwrap_or(&[]);
        let mut dn = vec![0u32; rows * cols];
        let saturated: usize = dn
            .par_chunks_mut(cols)
            .zip(src.par_chunks(cols))
            .enumerate()
            .map(|(row, (out, inp))| {
                let mut rng = StdRng::seed_from_u64(splitmix64(self.seed ^ splitmix64(row as u64)));
                let mut clipped = 0usize;
                for (o, s) in out.iter_mut().zip(inp) {
                    let mut e = poisson_draw(s * scale, &mut rng);
                    if sigma_r > 0.0 {
                        let z: f64 = rng.sample(StandardNormal);
                        e += sigma_r * z;
                    }
                    if e >= fw {
                        clipped += 1;
                        e = fw;
                    }
                    let code = poisson::round_nonneg(e.max(0.0) * inv_gain);
                    *o = code.min(max_dn as f64) as u32;
                }
                clipped
            })
            .sum();
        let inv_max = 1.0 / max_dn as f64;
        let normalised: Vec<f64> = dn.iter().map(|d| *d as f64 * inv_max).collect();
        let shape_err = |_| Error::invalid("image", format!("{rows}×{cols}"), "inconsistent shape");
        Ok(NoisyFrame {
            dn: Array2::from_shape_vec((rows, cols), dn).map_err(shape_err)?,
            normalised: Array2::from_shape_vec((rows, cols), normalised).map_err(shape_err)?,
            seed: self.seed,
            gain_e_per_dn: self.gain_e_per_dn(),
            max_dn,
            saturated_pixels: saturated,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(a: &Array2<f64>) -> (f64, f64) {
        let n = a.len() as f64;
        let mean = a.sum() / n;
        let var = a.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var)
    }

    #[test]
    fn mean_and_variance_match_the_model() {
        // (full well, read noise, bits, level): shot-, read- and quantisation-heavy cases
        for (fw, rn, bits, s) in [
            (10_000.0, 10.0, 12, 0.3),
            (1_000.0, 5.0, 14, 0.2),
            (40_000.0, 2.0, 8, 0.3),
        ] {
            let m = NoiseModel::new(fw, rn, bits, 7).unwrap();
            let img = Array2::from_elem((512, 512), s);
            let out = m.apply(&img).unwrap();
            let (mean, var) = stats(&out);
            let model = m.noise_variance_normalised(s);
            // four standard errors of the mean
            let tol = 4.0 * (model / img.len() as f64).sqrt();
            assert!(
                (mean - s).abs() < tol,
                "{fw} {rn} {bits}: mean {mean} ± {tol}"
            );
            let rel = var / model - 1.0;
            assert!(
                rel.abs() < 0.03,
                "{fw} {rn} {bits}: var {var} vs {model} ({rel:+.4})"
            );
            eprintln!("noise {fw} e, {rn} e, {bits} bits, s = {s}: mean {mean:.6}, var {var:.4e} vs model {model:.4e} ({rel:+.4})");
        }
    }

    #[test]
    fn seed_fixes_the_frame() {
        let m = NoiseModel::new(5_000.0, 3.0, 10, 42).unwrap();
        let img = Array2::from_shape_fn((37, 53), |(i, j)| ((i * 3 + j) % 17) as f64 / 16.0);
        let a = m.simulate(&img, InputUnits::FullWellFraction).unwrap();
        let b = m.simulate(&img, InputUnits::FullWellFraction).unwrap();
        let c = m
            .with_seed(43)
            .simulate(&img, InputUnits::FullWellFraction)
            .unwrap();
        assert_eq!(a, b);
        assert_eq!(a.seed, 42);
        assert_eq!(c.seed, 43);
        let differ = a.dn.iter().zip(c.dn.iter()).filter(|(x, y)| x != y).count();
        assert!(differ > img.len() / 2, "{differ}");
    }

    #[test]
    fn clipping_quantisation_and_errors() {
        let m = NoiseModel::new(1_000.0, 0.0, 8, 1).unwrap();
        assert_eq!(m.max_dn(), 255);
        let img = Array2::from_elem((4, 4), 3.0);
        let f = m.simulate(&img, InputUnits::FullWellFraction).unwrap();
        assert!(f.dn.iter().all(|d| *d == 255));
        assert_eq!(f.saturated_pixels, 16);
        assert!(f.normalised.iter().all(|v| *v == 1.0));
        let e = m
            .simulate(&Array2::from_elem((4, 4), 500.0), InputUnits::Electrons)
            .unwrap();
        let mean = e.normalised.sum() / 16.0;
        assert!((mean - 0.5).abs() < 0.05, "{mean}");
        let zero = m.apply(&Array2::zeros((3, 3))).unwrap();
        assert!(zero.iter().all(|v| *v == 0.0));
        assert_eq!(NoiseModel::new(1e3, 0.0, 32, 0).unwrap().max_dn(), u32::MAX);
        assert!(NoiseModel::new(0.0, 1.0, 8, 0).is_err());
        assert!(NoiseModel::new(1e3, -1.0, 8, 0).is_err());
        assert!(NoiseModel::new(1e3, 1.0, 0, 0).is_err());
        assert!(NoiseModel::new(1e3, 1.0, 33, 0).is_err());
        assert!(m.apply(&Array2::from_elem((2, 2), -0.1)).is_err());
        assert!(m.apply(&Array2::from_elem((2, 2), f64::NAN)).is_err());
        assert!(m.apply(&Array2::zeros((0, 2))).is_err());
    }
}
