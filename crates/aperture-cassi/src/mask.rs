//! Coded-aperture masks.
//!
//! [`bernoulli`] draws each pixel open (1) with probability `fill`, from a
//! seeded `StdRng` (the pattern depends on the seed only; `StdRng`'s
//! algorithm is pinned by the lock file, not across `rand` releases).
//! A user mask is any array of transmissions in `[0, 1]`, checked by
//! [`check_mask`].

use crate::{Error, Result};
use ndarray::Array2;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A random binary mask, open with probability `fill` per pixel.
///
/// # Errors
/// [`Error::InvalidInput`] naming `mask.fill` outside `(0, 1]` or an empty shape.
pub fn bernoulli(rows: usize, cols: usize, fill: f64, seed: u64) -> Result<Array2<f64>> {
    if !(fill.is_finite() && fill > 0.0 && fill <= 1.0) {
        return Err(Error::invalid(
            "mask.fill",
            fill,
            "must be in (0, 1] (fraction of open pixels)",
        ));
    }
    if rows == 0 || cols == 0 {
        return Err(Error::invalid(
            "mask",
            format!("{rows}×{cols}"),
            "the mask must not be empty",
        ));
    }
    let mut rng = StdRng::seed_from_u64(seed);
    Ok(Array2::from_shape_fn((rows, cols), |_| {
        if rng.random::<f64>() < fill {
            1.0
        } else {
            0.0
        }
    }))
}

/// Checks a user mask: the expected shape, transmissions in `[0, 1]`, not all zero.
///
/// # Errors
/// [`Error::InvalidInput`] naming `mask.file`.
pub fn check_mask(mask: &Array2<f64>, rows: usize, cols: usize) -> Result<()> {
    if mask.dim() != (rows, cols) {
        return Err(Error::invalid(
            "mask.file",
            format!("{:?}", mask.dim()),
            format!("the mask must be {rows}×{cols} for this cube and architecture"),
        ));
    }
    if let Some(v) = mask
        .iter()
        .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
    {
        return Err(Error::invalid(
            "mask.file",
            v,
            "transmissions must lie in [0, 1]",
        ));
    }
    if mask.iter().all(|v| *v == 0.0) {
        return Err(Error::invalid(
            "mask.file",
            "all zeros",
            "the mask blocks every pixel (ΦΦᵀ would be 0 everywhere)",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_fraction_and_seed() {
        let m = bernoulli(200, 200, 0.3, 4).unwrap();
        let f = m.sum() / 40000.0;
        // binomial standard deviation √(0.3·0.7/40000) = 0.0023
        assert!((f - 0.3).abs() < 0.01, "{f}");
        assert_eq!(m, bernoulli(200, 200, 0.3, 4).unwrap());
        assert_ne!(m, bernoulli(200, 200, 0.3, 5).unwrap());
        assert!(bernoulli(4, 4, 0.0, 1).is_err());
        assert!(check_mask(&Array2::zeros((4, 4)), 4, 4).is_err());
        assert!(check_mask(&Array2::ones((4, 5)), 4, 4).is_err());
    }
}
