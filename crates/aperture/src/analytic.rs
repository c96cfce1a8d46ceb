//! Closed-form references used by tests and reports.
//!
//! Radii `v` are in the optical unit `v = π·r/(λN)`; frequencies `ν` are
//! normalised to the incoherent cutoff `1/(λN)`.

use std::f64::consts::PI;

/// First zero of J₁: the Airy dark ring sits at `r = 3.8317…/π·λN ≈ 1.2197·λN`.
pub const J1_FIRST_ZERO: f64 = 3.831_705_970_207_512_3;

/// Bessel function of the first kind `J_n(x)` from Bessel's integral
/// `J_n(x) = (1/2π)∫₀^{2π} cos(nτ − x·sinτ) dτ`, by the trapezoid rule, which
/// converges geometrically for this periodic integrand once the node count
/// exceeds `|x| + n` by a margin (here `2·(|x| + n) + 64`).
pub fn bessel_j(n: u32, x: f64) -> f64 {
    let k = (2.0 * (x.abs() + n as f64)) as usize + 64;
    let h = 2.0 * PI / k as f64;
    let s: f64 = (0..k)
        .map(|i| {
            let t = i as f64 * h;
            (n as f64 * t - x * t.sin()).cos()
        })
        .sum();
    s / k as f64
}

/// Diameter of the Airy disc to its first dark ring, `2·(j₁,₁/π)·λN ≈
/// 2.44·λN` (Born & Wolf §8.5.2), m, for wavelength `wavelength_m` and
/// f-number `f_number` (N = F/D).
pub fn airy_diameter_m(wavelength_m: f64, f_number: f64) -> f64 {
    2.0 * J1_FIRST_ZERO / std::f64::consts::PI * wavelength_m * f_number
}

/// Normalised Airy pattern `[2J₁(v)/v]²` (1 at v = 0).
pub fn airy_intensity(v: f64) -> f64 {
    if v.abs() < 1e-8 {
        1.0
    } else {
        let a = 2.0 * bessel_j(1, v) / v;
        a * a
    }
}

/// Airy encircled energy `1 − J₀²(v) − J₁²(v)` (Born & Wolf §8.5.2).
pub fn airy_encircled_energy(v: f64) -> f64 {
    let (j0, j1) = (bessel_j(0, v), bessel_j(1, v));
    1.0 - j0 * j0 - j1 * j1
}

/// Diffraction-limited MTF of a clear circular pupil,
/// `(2/π)(acos ν − ν√(1−ν²))` for ν ≤ 1, 0 beyond (Goodman eq. 6-32).
pub fn circular_mtf(nu: f64) -> f64 {
    let nu = nu.abs();
    if nu >= 1.0 {
        0.0
    } else {
        2.0 / PI * (nu.acos() - nu * (1.0 - nu * nu).sqrt())
    }
}

/// Diffraction-limited MTF of a square pupil along a side: `1 − |ν|` (triangle).
pub fn square_mtf(nu: f64) -> f64 {
    (1.0 - nu.abs()).max(0.0)
}

/// Strehl ratio of pure defocus on a clear circular pupil,
/// `[sin(πW20)/(πW20)]²` (W20 in waves at the edge; exact for this pupil).
pub fn defocus_strehl(w20_waves: f64) -> f64 {
    let s = crate::detector::sinc(w20_waves);
    s * s
}

/// Gaussian beam 1/e² intensity radius `w(z) = w₀√(1 + (z/z_R)²)`, `z_R = πw₀²/λ`.
pub fn gaussian_beam_radius(w0_m: f64, wavelength_m: f64, z_m: f64) -> f64 {
    let zr = PI * w0_m * w0_m / wavelength_m;
    w0_m * (1.0 + (z_m / zr).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_known_values() {
        // A&S table 9.1; J0(40) from scipy.special.j0
        assert!((bessel_j(0, 1.0) - 0.765_197_686_557_966_6).abs() < 1e-14);
        assert!((bessel_j(1, 1.0) - 0.440_050_585_744_933_5).abs() < 1e-14);
        assert!(bessel_j(1, J1_FIRST_ZERO).abs() < 1e-14);
        assert!((bessel_j(0, 40.0) - 0.007_366_890_584_237_292).abs() < 1e-13);
    }

    #[test]
    fn airy_and_mtf_limits() {
        assert!((airy_encircled_energy(J1_FIRST_ZERO) - 0.8378).abs() < 1e-4);
        assert!((circular_mtf(0.0) - 1.0).abs() < 1e-15);
        assert!((circular_mtf(0.5) - 0.391_002_218).abs() < 1e-8);
    }
}
