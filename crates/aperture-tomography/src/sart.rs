//! SART as scikit-image's `iradon_sart` runs it (Andersen & Kak 1984;
//! Kak & Slaney ch. 7.4), so that its reconstructions match sample for
//! sample.
//!
//! ## One projection
//! For the angle `θ` and each detector `d` of the `N`-detector projection
//! (offset `t = d − N/2`), the ray crosses the disc of radius
//! `ρ = N/2 − 1` over the half length `s₀ = √(ρ² − t²)` (0 when `|t| > ρ`).
//! It is sampled at `N_s + 1` points, `N_s = 2·⌈2·s₀⌉`, step
//! `Δs = 2·s₀/N_s`, from the entry point
//! `(row, col) = (m + s₀·cosθ − t·sinθ, m + s₀·sinθ + t·cosθ)` (`m = N/2`)
//! in steps `(−Δs·cosθ, −Δs·sinθ)`. At each sample the bilinear weights of
//! the four neighbouring pixels, times `Δs`, give the ray's weights `w`;
//! a neighbour takes part only when its row and column are both ≥ 1 for
//! the upper-left one, ≤ N − 2 where the index is incremented (the
//! reference's bounds). The correction of the ray is
//!
//! `δ = (p_θ(d) − Σ w·x) / Σ w²`
//!
//! (0 when `Σ w² = 0`), spread back as `Δx += δ·w·h_k`, with the
//! equiripple Hamming taper `h_k = (1 − β) − β·cos(2πk/(N_s − 1))`,
//! `β = 0.46164`, over the samples `k = 0…N_s`. All rays of the projection
//! use the same estimate `x`; then `x ← x + λ·Δx` (λ = 0.15 by default) and,
//! with the non-negativity option, `x ← max(x, 0)`.
//!
//! ## Order of the projections
//! Köhler's golden-section access scheme, in scikit-image's form: start at
//! the smallest angle; step the angle by `180°/φ²` (`φ` the golden ratio)
//! modulo 180° and take the remaining projection nearest to it, comparing
//! the distances as `min(Δ mod 180, Δ mod −180)` with Python's floored
//! modulo (so the comparison of two distances `Δ ∈ (0°, 180°)` is the
//! comparison of `Δ − 180°`).

use crate::geometry::{check_sinogram, Angles};
use crate::sart_rays::{correct_all, new_groups, spread, Ray};
use aperture::{Error, Result};
use ndarray::Array2;

/// The relaxation factor of scikit-image's `iradon_sart`.
pub const DEFAULT_RELAXATION: f64 = 0.15;

/// Python's floored modulo `a % b`.
fn py_mod(a: f64, b: f64) -> f64 {
    let r = a % b;
    if r != 0.0 && (r < 0.0) != (b < 0.0) {
        r + b
    } else {
        r
    }
}

/// The golden-section order of the projections (indices into `angles_deg`).
pub fn golden_order(angles_deg: &[f64]) -> Vec<usize> {
    let interval = 180.0;
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let step = interval / (phi * phi);
    let mut remaining: Vec<usize> = (0..angles_deg.len()).collect();
    remaining.sort_by(|&a, &b| angles_deg[a].total_cmp(&angles_deg[b]));
    let mut order = Vec::with_capacity(angles_deg.len());
    let mut angle = angles_deg[remaining[0]];
    order.push(remaining.remove(0));
    let distance = |d: f64| py_mod(d, interval).min(py_mod(d, -interval));
    while !remaining.is_empty() {
        angle = py_mod(angle + step, interval);
        let len = remaining.len();
        let above = remaining.partition_point(|&i| angles_deg[i] < angle);
        // Python's index −1 is the last element
        let below = if above == 0 { len - 1 } else { above - 1 };
        let above = above % len;
        let d_below = distance((angle - angles_deg[remaining[below]]).abs());
        let d_above = distance((angle - angles_deg[remaining[above]]).abs());
        let pick = if d_below < d_above { below } else { above };
        order.push(remaining.remove(pick));
    }
    order
}

/// SART settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sart {
    /// Sweeps over all projections (≥ 1).
    pub iterations: usize,
    /// Relaxation `λ` in (0, 2).
    pub relaxation: f64,
    /// Clip the estimate at zero after every projection.
    pub non_negative: bool,
}

impl Default for Sart {
    fn default() -> Self {
        Sart {
            iterations: 1,
            relaxation: DEFAULT_RELAXATION,
            non_negative: false,
        }
    }
}

impl Sart {
    /// Runs SART from `start` (zeros when `None`) on an `(N, K)` sinogram and
    /// returns the `N×N` estimate.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a sinogram not matching the angles,
    /// non-finite values, a relaxation outside (0, 2), no iterations or a
    /// starting image of another shape.
    pub fn run(
        &self,
        sinogram: &Array2<f64>,
        angles: &Angles,
        start: Option<&Array2<f64>>,
    ) -> Result<Array2<f64>> {
        check_sinogram(sinogram, angles)?;
        if !(self.relaxation > 0.0 && self.relaxation < 2.0) {
            return Err(Error::invalid(
                "relaxation",
                self.relaxation,
                "SART's relaxation must be in (0, 2); 0.15 is the usual value",
            ));
        }
        if self.iterations == 0 {
            return Err(Error::invalid(
                "iterations",
                0,
                "give at least one iteration",
            ));
        }
        let n = sinogram.nrows();
        let mut x = match start {
            Some(s) if s.dim() == (n, n) => s.iter().copied().collect(),
            Some(s) => {
                return Err(Error::invalid(
                    "start",
                    format!("{:?}", s.dim()),
                    format!("the starting image must be {n}×{n}"),
                ))
            }
            None => vec![0.0; n * n],
        };
        let proj = crate::radon::from_sinogram(sinogram.view());
        let cs = angles.cos_sin();
        let order = golden_order(angles.deg());
        let rays: Vec<Ray> = (0..n).map(|d| Ray::new(n, d)).collect();
        let mut groups = new_groups();
        for _ in 0..self.iterations {
            for &a in &order {
                let p = &proj[a * n..(a + 1) * n];
                correct_all(&rays, n, cs[a], p, &x, &mut groups);
                spread(&groups, n, self.relaxation, &mut x);
                if self.non_negative {
                    x.iter_mut().for_each(|v| *v = v.max(0.0));
                }
            }
        }
        Ok(Array2::from_shape_vec((n, n), x).expect("n×n image"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn python_modulo_and_golden_order() {
        assert_eq!(py_mod(10.0, -180.0), -170.0);
        assert_eq!(py_mod(-10.0, 180.0), 170.0);
        assert_eq!(py_mod(0.0, -180.0), 0.0);
        // scikit-image 0.26: list(order_angles_golden_ratio(np.linspace(0, 180, 8, endpoint=False)))
        let angles: Vec<f64> = (0..8).map(|k| k as f64 * 22.5).collect();
        let order = golden_order(&angles);
        assert_eq!(order, vec![0, 3, 6, 1, 4, 7, 2, 5]);
        let mut sorted = order.clone();
        sorted.sort();
        assert_eq!(sorted, (0..8).collect::<Vec<_>>());
    }
}
