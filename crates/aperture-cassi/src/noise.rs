//! Measurement noise: a signal-to-noise ratio in dB, or the core's detector
//! chain.
//!
//! - SNR: white Gaussian noise of standard deviation
//!   `σ = std(y)·10^(−SNR/20)`, `std(y)` the standard deviation of all
//!   detector samples of the noise-free measurement; seeded `StdRng`.
//! - Detector: the measurement is scaled so that its largest sample is
//!   `full_scale` of the full well, passed through
//!   [`aperture::noise::NoiseModel`] (shot, read, clipping, ADC), and scaled
//!   back, shot by shot (seed `seed + shot`).

use crate::{Error, Planes, Result};
use aperture::noise::NoiseModel;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Standard deviation of all samples.
pub fn std_dev(y: &Planes) -> f64 {
    let n = y.data.len() as f64;
    let mean = y.data.iter().sum::<f64>() / n;
    (y.data.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt()
}

/// Adds Gaussian noise at `snr_db` (see the module doc); returns `σ`.
///
/// # Errors
/// [`Error::InvalidInput`] naming `noise.snr_db` when it is not finite.
pub fn add_snr_noise(y: &mut Planes, snr_db: f64, seed: u64) -> Result<f64> {
    if !snr_db.is_finite() {
        return Err(Error::invalid(
            "noise.snr_db",
            snr_db,
            "must be a finite ratio in dB (e.g. 30)",
        ));
    }
    let sigma = std_dev(y) * 10f64.powf(-snr_db / 20.0);
    let mut rng = StdRng::seed_from_u64(seed);
    for v in y.data.iter_mut() {
        let z: f64 = StandardNormal.sample(&mut rng);
        *v += sigma * z;
    }
    Ok(sigma)
}

/// Passes each shot through the detector chain with its peak at
/// `full_scale` of the full well (see the module doc).
///
/// # Errors
/// [`Error::InvalidInput`] for `full_scale` outside `(0, 1]`, a bad model or
/// a negative sample.
pub fn apply_detector(y: &mut Planes, model: &NoiseModel, full_scale: f64) -> Result<()> {
    if !(full_scale.is_finite() && full_scale > 0.0 && full_scale <= 1.0) {
        return Err(Error::invalid(
            "noise.full_scale",
            full_scale,
            "must be in (0, 1] of the full well",
        ));
    }
    let peak = y.data.iter().cloned().fold(0.0f64, f64::max);
    if peak <= 0.0 {
        return Ok(());
    }
    let k = full_scale / peak;
    for s in 0..y.planes {
        let plane = y.plane_array(s).mapv(|v| v * k);
        let m = model.with_seed(model.seed.wrapping_add(s as u64));
        let noisy = m.apply(&plane)?;
        let n = y.plane_len();
        for (o, v) in y.data[s * n..(s + 1) * n].iter_mut().zip(noisy.iter()) {
            *o = v / k;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snr_sets_the_noise_level() {
        let clean = Planes {
            planes: 1,
            rows: 200,
            cols: 200,
            data: (0..40000).map(|i| (i % 13) as f64).collect(),
        };
        let mut y = clean.clone();
        let sigma = add_snr_noise(&mut y, 20.0, 3).unwrap();
        assert!((sigma - std_dev(&clean) / 10.0).abs() < 1e-12);
        let measured = (y
            .data
            .iter()
            .zip(&clean.data)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / 40000.0)
            .sqrt();
        // 40 000 draws: the sample σ is within 2 % of σ
        assert!((measured / sigma - 1.0).abs() < 0.02, "{measured} {sigma}");
    }
}
