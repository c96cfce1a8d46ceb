//! Focal-region field of a radially symmetric pupil by the Hankel (J₀)
//! integral: a 1D quadrature in the pupil radius instead of a 2D FFT.
//!
//! This module owns the paraxial Fresnel propagation of a circularly
//! symmetric pupil to the neighbourhood of its focus (D. J. Brady, *Optical
//! Imaging and Spectroscopy*, §10.2.1, eq. 10.6; J. W. Goodman,
//! *Introduction to Fourier Optics*, Fresnel diffraction of circularly
//! symmetric fields), a fast Bessel function `J₀` for it, and the
//! Gauss–Legendre rule that evaluates it.
//!
//! # Model
//!
//! A pupil of radius `a` (metres) carries the complex profile `P(ρ)`,
//! `ρ = ρ_pupil/a ∈ [0, 1]`, and a thin lens of focal length `F`. With the
//! Fresnel kernel `exp(+ik|x − ξ|²/(2d))` (time factor `exp(−iωt)`, the
//! convention of [`crate::propagation::fresnel`]) and the converging-lens
//! phase `exp(−ik ρ_pupil²/(2F))`, the field at distance `d = F + z` from the
//! lens and radius `r` from the axis is
//!
//! ```text
//! U(r, z) ∝ ∫₀^a P exp(iπρ_p²(1/d − 1/F)/λ) J₀(2π ρ_p r/(λd)) ρ_p dρ_p
//! ```
//!
//! and, near focus (`|z| ≪ F`, so `1/d − 1/F ≈ −z/F²` and `d ≈ F` in the
//! Bessel argument),
//!
//! ```text
//! U(r, z) = 2 ∫₀¹ P(ρ) exp(−iπ a²ρ² z/(λF²)) J₀(2π aρ r/(λF)) ρ dρ.
//! ```
//!
//! The curvature factor `exp(iπr²/(λd))` and the constant phase in front of
//! the integral are dropped: intensities are exact within the model, phases
//! are relative to that factor. The model depends on `a` and `F` only
//! through the f-number `N = F/(2a)` and is paraxial: it is accurate for
//! `N ≳ 2` (numerical aperture below ~0.25) and `|z| ≪ F`.
//!
//! # Conventions
//!
//! * SI inside; names carry the unit (`_m`, `_waves`).
//! * `z` (`z_m`) is measured from the paraxial focus, **positive away from
//!   the lens** (beyond the focus); `r` (`r_m`) is the distance from the axis.
//! * Pupil phases enter as `P = A·exp(+i2πW)` with `W` in waves, as in
//!   [`crate::pupil`].
//! * **Defocus sign.** The defocus factor above is `exp(+i2π·W20·ρ²)` with
//!   `W20 = −z/(8N²λ)` waves ([`w20_waves`]). The project's
//!   `W20 = Δz/(8N²)` ([`crate::dof::w20_from_image_shift_m`]) is positive
//!   when the image lies behind the detector by `Δz`; a detector at `z < 0`
//!   (between the lens and the focus) has the focus behind it by `Δz = −z`,
//!   so the two definitions agree: **a positive project `W20` is a plane at
//!   negative `z`**, nearer the lens. `tests/beams.rs` checks this against
//!   the FFT path ([`crate::psf::system_psf`] with
//!   [`crate::pupil::PhaseTerm::Defocus`]) with spherical aberration added,
//!   which makes the focal volume asymmetric in `z` so the sign is visible.
//! * **Normalisation.** `U` carries the factor 2 above, so the in-focus
//!   on-axis intensity `|U(0, 0)|²` of the clear aperture (`P ≡ 1`) is 1;
//!   any other profile is on the same scale (its Strehl ratio is `|U(0,0)|²`
//!   for a real, non-negative amplitude).
//!
//! # Quadrature
//!
//! Composite 16-point Gauss–Legendre panels in ρ. The panel count follows
//! the fastest oscillation of the integrand, in cycles per unit ρ: the
//! defocus term (`2|W20|ρ`), the Bessel term (`aρ·r_max/(λF)`) and the
//! profile's own phase (probed at 4096 intervals), with at most two cycles
//! per panel; at that density the rule is accurate to ~1e−15 for smooth
//! profiles. The cost is (number of nodes) × (number of radii): it grows with
//! the defocus and the radial extent in units of `λN`, not with the aperture
//! size, so a pupil 2·10⁴ wavelengths in radius costs the same as any other.
//! A profile that is discontinuous inside its range (a ring) should be given
//! on the range where it is smooth: [`RadialFocus::with_inner_fraction`].
//!
//! # J₀
//!
//! [`bessel_j0`] uses the ascending series (Abramowitz & Stegun 9.1.10) for
//! `|x| < 12` and Hankel's asymptotic expansion (A&S 9.2.5 with P and Q of
//! 9.2.9–9.2.10, truncated at the smallest term) beyond; against
//! [`crate::analytic::bessel_j`] the absolute error on [0, 2000] is below
//! 1e−12 (largest, 8·10⁻¹³, at the switch x = 12; tested to 1e−10).

use crate::error::{require_finite, require_positive, Error, Result};
use ndarray::Array2;
use num_complex::Complex64;
use rayon::prelude::*;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// Below this argument [`bessel_j0`] sums the ascending series; at and above
/// it, the asymptotic expansion. At 12 both have an error near 1e−11.
const J0_SERIES_LIMIT: f64 = 12.0;

/// Points of each Gauss–Legendre panel.
const GL_ORDER: usize = 16;

/// Largest oscillation, in cycles, allowed across one panel.
const CYCLES_PER_PANEL: f64 = 2.0;

/// Intervals of the probe that measures the phase rate of the profile.
const PROFILE_PROBE: usize = 4096;

/// Largest quadrature node count accepted (about 50 MB of nodes).
const MAX_NODES: usize = 1 << 21;

/// Bessel function of the first kind of order zero, fast (constant cost for
/// large arguments), absolute error below 1e−10 for `|x| ≤ 2000` (and
/// falling as `x` grows).
///
/// * `|x| < 12`: `J₀(x) = Σₖ (−x²/4)ᵏ/(k!)²` (A&S 9.1.10), summed until the
///   terms fall below 1e−18.
/// * `|x| ≥ 12`: `J₀(x) = √(2/(πx))·[P cos χ − Q sin χ]`, `χ = x − π/4`
///   (A&S 9.2.5), with the asymptotic series of A&S 9.2.9–9.2.10 for `μ = 0`,
///   whose k-th term is `aₖ = aₖ₋₁·(−(2k−1)²)/(8kx)`; it is summed until a
///   term falls below 1e−17 or would grow.
pub fn bessel_j0(x: f64) -> f64 {
    let x = x.abs();
    if x < J0_SERIES_LIMIT {
        j0_series(x)
    } else {
        j0_asymptotic(x)
    }
}

/// Terms of the series kept in [`j0_series`] and [`j0_asymptotic`].
const J0_TERMS: usize = 64;

/// `1/k²` for the ascending series, `k = 1..J0_TERMS` (index `k − 1`).
const SERIES_COEFF: [f64; J0_TERMS] = {
    let mut c = [0.0; J0_TERMS];
    let mut k = 0;
    while k < J0_TERMS {
        let kf = (k + 1) as f64;
        c[k] = 1.0 / (kf * kf);
        k += 1;
    }
    c
};

/// `(2k − 1)²/(8k)` for the asymptotic series, `k = 1..J0_TERMS` (index `k − 1`):
/// `|aₖ| = |aₖ₋₁|·(2k − 1)²/(8k·x)`.
const ASYMPTOTIC_COEFF: [f64; J0_TERMS] = {
    let mut c = [0.0; J0_TERMS];
    let mut k = 0;
    while k < J0_TERMS {
        let m = (2 * k + 1) as f64;
        c[k] = m * m / (8.0 * (k + 1) as f64);
        k += 1;
    }
    c
};

fn j0_series(x: f64) -> f64 {
    let q = -0.25 * x * x;
    let (mut term, mut sum) = (1.0_f64, 1.0_f64);
    // The terms grow while k < x/2; stop once past that and negligible.
    let grow = (0.5 * x) as usize;
    for (k, c) in SERIES_COEFF.iter().enumerate() {
        term *= q * c;
        sum += term;
        if k >= grow && term.abs() < 1e-18 {
            break;
        }
    }
    sum
}

fn j0_asymptotic(x: f64) -> f64 {
    let inv_x = 1.0 / x;
    // With μ = 0 the terms alternate in sign: P = 1 − m₂ + m₄ − …,
    // Q = −m₁ + m₃ − …, mₖ = |aₖ|; summed in (odd, even) pairs.
    let (mut p, mut q) = (1.0_f64, 0.0_f64);
    let mut m = 1.0_f64;
    let mut sign = -1.0_f64;
    for pair in ASYMPTOTIC_COEFF.chunks_exact(2) {
        let m_odd = m * pair[0] * inv_x;
        if m_odd >= m {
            break;
        }
        q += sign * m_odd;
        let m_even = m_odd * pair[1] * inv_x;
        if m_even >= m_odd {
            break;
        }
        p += sign * m_even;
        m = m_even;
        sign = -sign;
        if m < 1e-17 {
            break;
        }
    }
    let (s, c) = x.sin_cos();
    // cos(x − π/4) = (cos x + sin x)/√2, sin(x − π/4) = (sin x − cos x)/√2
    let (cos_chi, sin_chi) = ((c + s) * FRAC_1_SQRT_2, (s - c) * FRAC_1_SQRT_2);
    (2.0 * inv_x / PI).sqrt() * (p * cos_chi - q * sin_chi)
}

/// Nodes and weights of the `n`-point Gauss–Legendre rule on [−1, 1]: roots
/// of `P_n` by Newton's method from the estimate `cos(π(i + 3/4)/(n + 1/2))`,
/// weights `2/((1 − t²)·P_n'(t)²)`.
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    // P_n(t) and P_n'(t) by the three-term recurrence.
    let legendre = |t: f64| {
        let (mut p0, mut p1) = (1.0_f64, t);
        for k in 2..=n {
            let kf = k as f64;
            let p2 = ((2.0 * kf - 1.0) * t * p1 - (kf - 1.0) * p0) / kf;
            p0 = p1;
            p1 = p2;
        }
        let d = n as f64 * (t * p1 - p0) / (t * t - 1.0);
        (p1, d)
    };
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        let mut t = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..50 {
            let (p, d) = legendre(t);
            let dt = p / d;
            t -= dt;
            if dt.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(t);
        let wi = 2.0 / ((1.0 - t * t) * d * d);
        x[i] = -t;
        x[n - 1 - i] = t;
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

/// Defocus in waves at the pupil edge, in the project's convention, of the
/// plane at axial offset `z_m` from the paraxial focus (positive away from
/// the lens): `W20 = −z/(8N²λ)`.
pub fn w20_waves(z_m: f64, wavelength_m: f64, f_number: f64) -> f64 {
    -z_m / (8.0 * f_number * f_number * wavelength_m)
}

/// Inverse of [`w20_waves`]: the axial offset `z = −8N²λ·W20` of the plane
/// whose defocus is `w20_waves` (positive `W20`: negative `z`, nearer the lens).
pub fn axial_offset_m(w20_waves: f64, wavelength_m: f64, f_number: f64) -> f64 {
    -8.0 * f_number * f_number * wavelength_m * w20_waves
}

/// Focusing geometry of the Hankel propagator, validated: wavelength, focal
/// length, pupil radius, the inner edge of the integration range and the
/// smallest number of quadrature nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadialFocus {
    wavelength_m: f64,
    focal_length_m: f64,
    aperture_radius_m: f64,
    inner_fraction: f64,
    min_nodes: usize,
}

/// Quadrature nodes with the profile folded in: `(ρᵢ, 2·wᵢ·ρᵢ·P(ρᵢ))`.
struct Nodes {
    rho: Vec<f64>,
    weight: Vec<Complex64>,
}

impl RadialFocus {
    /// A pupil of radius `aperture_radius_m` focused at `focal_length_m`,
    /// light of `wavelength_m`, integrated over the whole pupil `ρ ∈ [0, 1]`
    /// with an automatic node count.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a non-positive or non-finite length.
    pub fn new(wavelength_m: f64, focal_length_m: f64, aperture_radius_m: f64) -> Result<Self> {
        require_positive("wavelength_m", wavelength_m)?;
        require_positive("focal_length_m", focal_length_m)?;
        require_positive("aperture_radius_m", aperture_radius_m)?;
        Ok(RadialFocus {
            wavelength_m,
            focal_length_m,
            aperture_radius_m,
            inner_fraction: 0.0,
            min_nodes: 0,
        })
    }

    /// Integrates over `ρ ∈ [inner_fraction, 1]` only: the profile is taken
    /// as zero inside `inner_fraction` (an annular pupil or a ring). Giving
    /// the ring this way, rather than as a profile that jumps to zero, keeps
    /// the quadrature exact to rounding.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] unless `0 ≤ inner_fraction < 1`.
    pub fn with_inner_fraction(mut self, inner_fraction: f64) -> Result<Self> {
        if !(0.0..1.0).contains(&inner_fraction) {
            return Err(Error::invalid(
                "inner_fraction",
                inner_fraction,
                "must be in [0, 1) (inner radius of the ring / pupil radius)",
            ));
        }
        self.inner_fraction = inner_fraction;
        Ok(self)
    }

    /// Uses at least `nodes` quadrature nodes (0: the automatic count only).
    pub fn with_min_nodes(mut self, nodes: usize) -> Self {
        self.min_nodes = nodes;
        self
    }

    /// Working f-number `N = F/(2a)`.
    pub fn f_number(&self) -> f64 {
        self.focal_length_m / (2.0 * self.aperture_radius_m)
    }

    /// Defocus `W20 = −z/(8N²λ)` in waves of the plane at `z_m` ([`w20_waves`]).
    pub fn w20_waves(&self, z_m: f64) -> f64 {
        w20_waves(z_m, self.wavelength_m, self.f_number())
    }

    /// Radial wave number `2πa/(λF)` of the pupil edge, rad/m: the Bessel
    /// argument is this times `ρ·r`.
    pub fn edge_wavenumber_per_m(&self) -> f64 {
        2.0 * PI * self.aperture_radius_m / (self.wavelength_m * self.focal_length_m)
    }

    /// Number of quadrature nodes used for the radii `r_m` (largest |r|
    /// counts) and axial offsets `z_m` (largest |z| counts) with `profile`.
    ///
    /// # Errors
    /// As [`RadialFocus::field`].
    pub fn node_count(
        &self,
        profile: &dyn Fn(f64) -> Complex64,
        r_m: &[f64],
        z_m: &[f64],
    ) -> Result<usize> {
        Ok(self.nodes(profile, r_m, z_m)?.rho.len())
    }

    fn nodes(&self, profile: &dyn Fn(f64) -> Complex64, r_m: &[f64], z_m: &[f64]) -> Result<Nodes> {
        for r in r_m {
            require_finite("r_m", *r)?;
        }
        for z in z_m {
            require_finite("z_m", *z)?;
        }
        let (lo, hi) = (self.inner_fraction, 1.0);
        let r_max = r_m.iter().fold(0.0_f64, |m, r| m.max(r.abs()));
        let z_max = z_m.iter().fold(0.0_f64, |m, z| m.max(z.abs()));
        // Profile phase rate, cycles per unit ρ, from a fine probe.
        let h = (hi - lo) / PROFILE_PROBE as f64;
        let mut profile_rate = 0.0_f64;
        let mut prev = Complex64::new(0.0, 0.0);
        for k in 0..=PROFILE_PROBE {
            let rho = lo + h * k as f64;
            let p = profile(rho);
            if !(p.re.is_finite() && p.im.is_finite()) {
                return Err(Error::invalid(
                    "profile",
                    format!("{p} at ρ = {rho}"),
                    "the pupil profile must be finite on the pupil",
                ));
            }
            if p.norm_sqr() > 0.0 && prev.norm_sqr() > 0.0 {
                let step = (p * prev.conj()).arg().abs() / (2.0 * PI);
                profile_rate = profile_rate.max(step / h);
            }
            prev = p;
        }
        let w20 = self.w20_waves(z_max).abs();
        let bessel_rate = self.edge_wavenumber_per_m() * r_max / (2.0 * PI);
        let rate = 2.0 * w20 * hi + bessel_rate + profile_rate;
        let cycles = rate * (hi - lo);
        let auto_panels = (cycles / CYCLES_PER_PANEL).ceil() + 2.0;
        let wanted = (auto_panels * GL_ORDER as f64).max(self.min_nodes as f64);
        if wanted.is_nan() || wanted > MAX_NODES as f64 {
            return Err(Error::invalid(
                "z_m / r_m",
                format!("|z| ≤ {z_max:e} m, |r| ≤ {r_max:e} m"),
                format!(
                    "this needs about {wanted:.3e} quadrature nodes (defocus {w20:.3e} waves), \
                     more than the limit of {MAX_NODES}; reduce the axial or radial range"
                ),
            ));
        }
        let panels = (wanted as usize).div_ceil(GL_ORDER);
        let (t, w) = gauss_legendre(GL_ORDER);
        let width = (hi - lo) / panels as f64;
        let mut rho = Vec::with_capacity(panels * GL_ORDER);
        let mut weight = Vec::with_capacity(panels * GL_ORDER);
        for p in 0..panels {
            let centre = lo + width * (p as f64 + 0.5);
            for (ti, wi) in t.iter().zip(&w) {
                let r = centre + 0.5 * width * ti;
                let v = profile(r);
                if !(v.re.is_finite() && v.im.is_finite()) {
                    return Err(Error::invalid(
                        "profile",
                        format!("{v} at ρ = {r}"),
                        "the pupil profile must be finite on the pupil",
                    ));
                }
                rho.push(r);
                // factor 2 of the normalisation, 1/2 of the panel map
                weight.push(v * (width * wi * r));
            }
        }
        Ok(Nodes { rho, weight })
    }

    /// Field `U(r, z)` at the radii `r_m` in the plane at `z_m` (see the
    /// module doc for the model, signs and normalisation).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a non-finite radius, offset or profile
    /// value, or a defocus so large that the node count would exceed 2²¹.
    pub fn field(
        &self,
        profile: &dyn Fn(f64) -> Complex64,
        r_m: &[f64],
        z_m: f64,
    ) -> Result<Vec<Complex64>> {
        let nodes = self.nodes(profile, r_m, &[z_m])?;
        let c = self.defocused(&nodes, z_m);
        let k = self.edge_wavenumber_per_m();
        Ok(r_m
            .par_iter()
            .map(|r| sum_at(&nodes.rho, &c, k * r))
            .collect())
    }

    /// Intensity `|U|²` on the grid `z_m` (rows) × `r_m` (columns):
    /// element `[i][j]` is at `z = z_m[i]`, `r = r_m[j]`. The profile is
    /// evaluated once; rows run in parallel.
    ///
    /// # Errors
    /// As [`RadialFocus::field`].
    pub fn intensity_xz(
        &self,
        profile: &dyn Fn(f64) -> Complex64,
        r_m: &[f64],
        z_m: &[f64],
    ) -> Result<Array2<f64>> {
        let nodes = self.nodes(profile, r_m, z_m)?;
        let k = self.edge_wavenumber_per_m();
        let cols = r_m.len();
        let mut out = Array2::<f64>::zeros((z_m.len(), cols));
        if cols == 0 {
            return Ok(out);
        }
        if let Some(buf) = out.as_slice_mut() {
            buf.par_chunks_mut(cols)
                .zip(z_m.par_iter())
                .for_each(|(row, z)| {
                    let c = self.defocused(&nodes, *z);
                    for (o, r) in row.iter_mut().zip(r_m) {
                        *o = sum_at(&nodes.rho, &c, k * r).norm_sqr();
                    }
                });
        }
        Ok(out)
    }

    /// Node weights times the defocus factor `exp(+i2π·W20·ρ²)` of the plane `z_m`.
    fn defocused(&self, nodes: &Nodes, z_m: f64) -> Vec<Complex64> {
        let w = self.w20_waves(z_m);
        nodes
            .rho
            .iter()
            .zip(&nodes.weight)
            .map(|(r, c)| c * Complex64::from_polar(1.0, 2.0 * PI * w * r * r))
            .collect()
    }
}

/// `Σᵢ cᵢ·J₀(k·ρᵢ)`.
fn sum_at(rho: &[f64], c: &[Complex64], k: f64) -> Complex64 {
    if k == 0.0 {
        return c.iter().sum();
    }
    rho.iter().zip(c).map(|(r, ci)| ci * bessel_j0(k * r)).sum()
}

/// Focal-region field of a radially symmetric pupil (module doc: Brady eq.
/// 10.6), at radii `r_m` in the plane `z_m` from the paraxial focus
/// (positive away from the lens), for the pupil profile `profile(ρ)`,
/// `ρ ∈ [0, 1]`, of a pupil of radius `aperture_radius_m` focused at
/// `focal_length_m`. `nodes` is the smallest number of quadrature nodes (0:
/// automatic, from the defocus, the radial range and the profile's phase).
/// Normalised so that the clear aperture in focus gives `|U(0, 0)|² = 1`.
///
/// # Errors
/// [`Error::InvalidInput`] for a non-positive length, a non-finite radius,
/// offset or profile value, or a range needing more than 2²¹ nodes.
pub fn radial_focal_field(
    profile: &dyn Fn(f64) -> Complex64,
    wavelength_m: f64,
    focal_length_m: f64,
    aperture_radius_m: f64,
    r_m: &[f64],
    z_m: f64,
    nodes: usize,
) -> Result<Vec<Complex64>> {
    RadialFocus::new(wavelength_m, focal_length_m, aperture_radius_m)?
        .with_min_nodes(nodes)
        .field(profile, r_m, z_m)
}

/// Focal irradiance cross section `|U(r, z)|²` of [`radial_focal_field`] on
/// the grid `z_m` (rows) × `r_m` (columns): element `[i][j]` is at
/// `z = z_m[i]` (from the paraxial focus, positive away from the lens) and
/// `r = r_m[j]`. Same normalisation (clear aperture in focus on axis: 1).
///
/// # Errors
/// As [`radial_focal_field`].
pub fn xz_cross_section(
    profile: &dyn Fn(f64) -> Complex64,
    wavelength_m: f64,
    focal_length_m: f64,
    aperture_radius_m: f64,
    r_m: &[f64],
    z_m: &[f64],
    nodes: usize,
) -> Result<Array2<f64>> {
    RadialFocus::new(wavelength_m, focal_length_m, aperture_radius_m)?
        .with_min_nodes(nodes)
        .intensity_xz(profile, r_m, z_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::bessel_j;

    fn clear(_: f64) -> Complex64 {
        Complex64::new(1.0, 0.0)
    }

    #[test]
    fn j0_matches_bessel_integral_to_1e_10() {
        let mut worst = (0.0_f64, 0.0_f64);
        let mut check = |x: f64| {
            let e = (bessel_j0(x) - bessel_j(0, x)).abs();
            if e > worst.0 {
                worst = (e, x);
            }
        };
        // dense near the switch, then every 0.0997 out to 2000
        for i in 0..=6000 {
            check(i as f64 * 0.005);
        }
        for i in 0..=20_060 {
            check(30.0 + i as f64 * 0.0997);
        }
        check(2000.0);
        eprintln!(
            "J0: max |fast − integral| = {:.3e} at x = {}",
            worst.0, worst.1
        );
        assert!(
            worst.0 < 1e-10,
            "max |ΔJ0| = {:e} at x = {}",
            worst.0,
            worst.1
        );
        assert_eq!(bessel_j0(0.0), 1.0);
        assert_eq!(bessel_j0(-7.3), bessel_j0(7.3));
    }

    #[test]
    fn gauss_legendre_is_exact_to_degree_31() {
        // An n-point Gauss–Legendre rule integrates every polynomial of
        // degree ≤ 2n − 1 exactly (Abramowitz & Stegun 25.4.29): each
        // monomial x^d on [−1, 1] gives 2/(d + 1) for even d, 0 for odd d.
        let (x, w) = gauss_legendre(GL_ORDER);
        assert_eq!(2 * GL_ORDER - 1, 31);
        for d in 0..=31_i32 {
            let m: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(d)).sum();
            let exact = if d % 2 == 0 {
                2.0 / f64::from(d + 1)
            } else {
                0.0
            };
            assert!((m - exact).abs() < 1e-14, "x^{d}: {m} vs {exact}");
        }
        // and not beyond: the error on x³² is 2³³(16!)⁴/(33·(32!)²) ≈ 7.2e-10
        let m32: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(32)).sum();
        assert!(
            (2.0 / 33.0 - m32 - 7.2e-10).abs() < 1e-11,
            "{:e}",
            2.0 / 33.0 - m32
        );
    }

    #[test]
    fn clear_pupil_in_focus_is_airy_and_defocus_on_axis_is_sinc() {
        let (lambda, f, a) = (550e-9, 0.05, 0.05 / 8.0); // N = 4
        let n_f = f / (2.0 * a);
        let r: Vec<f64> = (0..40).map(|j| j as f64 * 0.17 * lambda * n_f).collect();
        let u = radial_focal_field(&clear, lambda, f, a, &r, 0.0, 0).unwrap();
        for (rj, uj) in r.iter().zip(&u) {
            let v = PI * rj / (lambda * n_f);
            let e = (uj.norm_sqr() - crate::analytic::airy_intensity(v)).abs();
            assert!(e < 1e-13, "r = {rj}: error {e}");
        }
        for w20 in [-3.3, -1.0, 0.25, 0.5, 2.7] {
            let z = axial_offset_m(w20, lambda, n_f);
            let u0 = radial_focal_field(&clear, lambda, f, a, &[0.0], z, 0).unwrap();
            let e = (u0[0].norm_sqr() - crate::analytic::defocus_strehl(w20)).abs();
            assert!(e < 1e-14, "W20 = {w20}: error {e}");
        }
    }

    #[test]
    fn automatic_nodes_are_converged() {
        let (lambda, f, a) = (1e-6, 0.1, 0.01);
        let focus = RadialFocus::new(lambda, f, a).unwrap();
        let z = axial_offset_m(7.5, lambda, focus.f_number());
        let r: Vec<f64> = (0..50).map(|j| j as f64 * 2e-6).collect();
        let sph = |rho: f64| Complex64::from_polar(1.0, 2.0 * PI * 3.0 * rho.powi(4));
        let u1 = focus.field(&sph, &r, z).unwrap();
        let n1 = focus.node_count(&sph, &r, &[z]).unwrap();
        let u4 = focus.with_min_nodes(4 * n1).field(&sph, &r, z).unwrap();
        let worst = u1
            .iter()
            .zip(&u4)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-13, "auto vs 4× nodes: {worst:e} ({n1} nodes)");
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(RadialFocus::new(0.0, 1.0, 0.1).is_err());
        assert!(RadialFocus::new(1e-6, f64::NAN, 0.1).is_err());
        assert!(RadialFocus::new(1e-6, 1.0, -0.1).is_err());
        let f = RadialFocus::new(1e-6, 1.0, 0.1).unwrap();
        assert!(f.with_inner_fraction(1.0).is_err());
        assert!(f.field(&clear, &[f64::NAN], 0.0).is_err());
        assert!(f.field(&clear, &[0.0], f64::INFINITY).is_err());
        assert!(f
            .field(&|_| Complex64::new(f64::NAN, 0.0), &[0.0], 0.0)
            .is_err());
        assert!(f.field(&clear, &[0.0], 1e3).is_err()); // ~1e11 waves of defocus
        assert!(f.field(&clear, &[], 0.0).unwrap().is_empty());
    }
}
