//! Zernike circle polynomials on the unit pupil, indexed by Noll's single index.
//!
//! This module owns the mapping from the Noll index `j` to the pair of
//! orders `(n, m)`, the radial polynomials `R_n^|m|(ρ)` and the
//! RMS-normalised Zernike functions `Z_j(ρ, θ)`.
//!
//! Conventions (all from Noll, R. J., "Zernike polynomials and atmospheric
//! turbulence", J. Opt. Soc. Am. 66(3), 207–211, 1976):
//!
//! * `j` starts at 1 (piston). `j = 0` is not a valid index.
//! * `n` is the radial order and `m` the signed azimuthal frequency, with
//!   `n − |m|` even and `|m| ≤ n`. `m > 0` selects the cosine term and
//!   `m < 0` the sine term. Within a radial order, indices are sorted by
//!   increasing `|m|`; for `m ≠ 0` an even `j` is the cosine member and an
//!   odd `j` the sine member of the pair.
//! * Pupil coordinates are normalised: `ρ ∈ [0, 1]` is the radius divided by
//!   the pupil radius, and `θ` is measured from `+x` towards `+y`
//!   (counter-clockwise), so that `x = ρ cos θ` and `y = ρ sin θ`.
//! * Normalisation is RMS (Noll): the mean of `Z_j²` over the unit disk is 1
//!   and distinct `Z_j` are orthogonal, so a Zernike coefficient is directly
//!   the RMS wavefront contribution of that mode.

/// Converts a Noll index `j ≥ 1` into `(n, m)`: the radial order `n` and the
/// signed azimuthal frequency `m` (`m > 0` cosine, `m < 0` sine).
///
/// Construction (Noll 1976): the radial order `n` is the unique integer with
/// `n(n+1)/2 < j ≤ (n+1)(n+2)/2`. Writing `k = j − 1 − n(n+1)/2`
/// (`0 ≤ k ≤ n`) for the position inside that order, the magnitude `|m|` runs
/// through `0, 2, 2, 4, 4, …` for even `n` and `1, 1, 3, 3, …` for odd `n`.
/// For `m ≠ 0` the sign follows the parity of `j`: even `j` gives the cosine
/// term (`m > 0`), odd `j` the sine term (`m < 0`).
///
/// Returns `None` for `j = 0`. Every `j` representable as a `u32` is handled
/// (no search loop over lower orders; `n` is found from an integer-corrected
/// square root).
///
/// ```text
/// j : 1      2      3       4      5       6      7       11     22     37
/// nm: (0,0)  (1,1)  (1,-1)  (2,0)  (2,-2)  (2,2)  (3,-1)  (4,0)  (6,0)  (8,0)
/// ```
pub fn noll_to_nm(j: u32) -> Option<(u32, i32)> {
    if j == 0 {
        return None;
    }
    let jm1 = u64::from(j) - 1;
    // Largest n with n(n+1)/2 ≤ j − 1, i.e. n = ⌊(√(8(j−1)+1) − 1)/2⌋.
    // The float estimate is corrected with exact integer comparisons.
    // (`as` from f64 to u64 saturates, so it can never panic.)
    let estimate = (((8 * jm1 + 1) as f64).sqrt() - 1.0) / 2.0;
    let mut n = estimate.max(0.0) as u64;
    while n > 0 && n * (n + 1) / 2 > jm1 {
        n -= 1;
    }
    while (n + 1) * (n + 2) / 2 <= jm1 {
        n += 1;
    }
    let k = jm1 - n * (n + 1) / 2;
    let m_abs = if n.is_multiple_of(2) {
        2 * k.div_ceil(2)
    } else {
        2 * (k / 2) + 1
    };
    let n_out = u32::try_from(n).ok()?;
    let m_mag = i32::try_from(m_abs).ok()?;
    let m = if m_abs == 0 || j.is_multiple_of(2) {
        m_mag
    } else {
        -m_mag
    };
    Some((n_out, m))
}

/// Zernike radial polynomial `R_n^|m|(ρ)`.
///
/// Explicit sum (Noll 1976; also Born & Wolf, *Principles of Optics*):
///
/// ```text
///              (n−|m|)/2        (−1)^k (n − k)!
/// R_n^|m|(ρ) =    Σ      ─────────────────────────────────── ρ^(n−2k)
///                k = 0   k! ((n+|m|)/2 − k)! ((n−|m|)/2 − k)!
/// ```
///
/// The factorials are never formed: the leading coefficient is the binomial
/// `C(n, (n−|m|)/2)` built as a running product, and each following
/// coefficient comes from the exact ratio
/// `c_{k+1}/c_k = −(a−k)(b−k)/((k+1)(n−k))` with `a = (n+|m|)/2`,
/// `b = (n−|m|)/2`. The polynomial is then evaluated as
/// `ρ^|m| · P(ρ²)` with Horner's scheme. Against the exact integer sum it
/// stays within `1e-11` absolute on `ρ ∈ [0, 1]` up to `n = 17` and within
/// `1e-10` up to `n = 20` (worst 9.1e-11, at `ρ = 1`): the rounding grows
/// with `Σ|c_k|`, about 8.1e6 at `n = 20`.
///
/// Returns `0.0` when `|m| > n` or `n − |m|` is odd (the polynomial is
/// identically zero there). `R_n^|m|(1) = 1` for every valid pair. Values of
/// `ρ` outside `[0, 1]` are evaluated from the same polynomial without
/// complaint, but only the unit disk is meaningful.
pub fn radial(n: u32, m_abs: u32, rho: f64) -> f64 {
    if m_abs > n || !(n - m_abs).is_multiple_of(2) {
        return 0.0;
    }
    let b = (n - m_abs) / 2;
    let a = m_abs + b; // = (n + |m|)/2, written so that it cannot overflow

    // c_0 = n! / (a! b!) = C(n, b) = Π_{i=1..b} (a + i)/i.
    let mut c = 1.0_f64;
    for i in 1..=b {
        c *= f64::from(a + i) / f64::from(i);
    }

    // Horner in x = ρ²: P(x) = c_0 x^b + c_1 x^(b−1) + … + c_b.
    let x = rho * rho;
    let mut acc = c;
    for k in 0..b {
        c = -c * f64::from(a - k) * f64::from(b - k) / (f64::from(k + 1) * f64::from(n - k));
        acc = acc * x + c;
    }

    let rho_pow_m = match i32::try_from(m_abs) {
        Ok(p) => rho.powi(p),
        Err(_) => rho.powf(f64::from(m_abs)),
    };
    acc * rho_pow_m
}

/// RMS-normalised Zernike polynomial `Z_j(ρ, θ)` for the Noll index `j`.
///
/// With `(n, m) = noll_to_nm(j)` (Noll 1976):
///
/// ```text
/// m = 0 :  Z_j = √(n+1)      R_n^0(ρ)
/// m > 0 :  Z_j = √(2(n+1))   R_n^m(ρ)   cos(m θ)
/// m < 0 :  Z_j = √(2(n+1))   R_n^|m|(ρ) sin(|m| θ)
/// ```
///
/// so that `(1/π) ∬_{ρ≤1} Z_i Z_k ρ dρ dθ = δ_ik`. `θ` is measured
/// counter-clockwise from `+x` (`x = ρ cos θ`, `y = ρ sin θ`); for example
/// `Z_2 = 2ρ cos θ = 2x` (tilt about y) and `Z_4 = √3 (2ρ² − 1)` (defocus).
///
/// An invalid index (`j = 0`) yields `0.0` rather than an error; callers are
/// expected to validate `j` with [`noll_to_nm`] before evaluating.
pub fn zernike_noll(j: u32, rho: f64, theta: f64) -> f64 {
    let Some((n, m)) = noll_to_nm(j) else {
        return 0.0;
    };
    let m_abs = m.unsigned_abs();
    let r = radial(n, m_abs, rho);
    let n1 = f64::from(n) + 1.0;
    match m {
        0 => n1.sqrt() * r,
        m if m > 0 => (2.0 * n1).sqrt() * r * (f64::from(m_abs) * theta).cos(),
        _ => (2.0 * n1).sqrt() * r * (f64::from(m_abs) * theta).sin(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noll_table_matches_published_values() {
        let table: [(u32, (u32, i32)); 13] = [
            (1, (0, 0)),
            (2, (1, 1)),
            (3, (1, -1)),
            (4, (2, 0)),
            (5, (2, -2)),
            (6, (2, 2)),
            (7, (3, -1)),
            (8, (3, 1)),
            (9, (3, -3)),
            (10, (3, 3)),
            (11, (4, 0)),
            (22, (6, 0)),
            (37, (8, 0)),
        ];
        for (j, nm) in table {
            assert_eq!(noll_to_nm(j), Some(nm), "j = {j}");
        }
        assert_eq!(noll_to_nm(0), None);
    }

    #[test]
    fn noll_mapping_is_consistent_and_one_to_one_up_to_1000() {
        let mut seen = std::collections::HashSet::new();
        for j in 1..=1000_u32 {
            let (n, m) = noll_to_nm(j).unwrap_or_else(|| panic!("j = {j} rejected"));
            let (n64, j64) = (u64::from(n), u64::from(j));
            assert!(n64 * (n64 + 1) / 2 < j64 && j64 <= (n64 + 1) * (n64 + 2) / 2);
            let m_abs = m.unsigned_abs();
            assert!(m_abs <= n && (n - m_abs) % 2 == 0, "j = {j}: ({n}, {m})");
            if m != 0 {
                assert_eq!(m > 0, j % 2 == 0, "parity rule broken at j = {j}");
            }
            assert!(seen.insert((n, m)), "duplicate ({n}, {m}) at j = {j}");
        }
        // Each radial order n holds n + 1 modes and the m = 0 term of even n
        // sits at j = n(n+1)/2 + 1.
        for n in (0..40_u32).step_by(2) {
            assert_eq!(noll_to_nm(n * (n + 1) / 2 + 1), Some((n, 0)));
        }
    }

    #[test]
    fn noll_extreme_index_does_not_panic() {
        let (n, m) = noll_to_nm(u32::MAX).unwrap_or((0, 0));
        assert!(n > 90_000);
        assert!(m.unsigned_abs() <= n);
    }

    #[test]
    fn radial_known_polynomials() {
        for i in 0..=100 {
            let r = f64::from(i) / 100.0;
            let r2 = r * r;
            assert!((radial(0, 0, r) - 1.0).abs() < 1e-14);
            assert!((radial(1, 1, r) - r).abs() < 1e-14);
            assert!((radial(2, 0, r) - (2.0 * r2 - 1.0)).abs() < 1e-14);
            assert!((radial(3, 1, r) - (3.0 * r2 * r - 2.0 * r)).abs() < 1e-14);
            let r40 = 6.0 * r2 * r2 - 6.0 * r2 + 1.0;
            assert!((radial(4, 0, r) - r40).abs() < 1e-13);
            let r42 = 4.0 * r2 * r2 - 3.0 * r2;
            assert!((radial(4, 2, r) - r42).abs() < 1e-13);
        }
        assert_eq!(radial(3, 0, 0.5), 0.0);
        assert_eq!(radial(2, 4, 0.5), 0.0);
    }

    /// `R_n^m(p/q)` from the explicit sum (Noll 1976, Eq. 2; Born & Wolf,
    /// *Principles of Optics*, §9.2.1), evaluated exactly in integers and
    /// rounded once:
    /// `q^n R_n^m(p/q) = Σ_k (−1)^k (n−k)! / (k! ((n+m)/2−k)! ((n−m)/2−k)!) p^(n−2k) q^(2k)`.
    /// For `n ≤ 20` the coefficient magnitudes sum to less than `2^23`, and
    /// with `0 ≤ p ≤ q ≤ 32` every term is below `2^123`, so the `i128` sum
    /// is exact; the two conversions and the division cost a few ulp.
    fn radial_exact(n: u32, m: u32, p: i128, q: i128) -> f64 {
        assert!(n <= 20 && (1..=32).contains(&q) && (0..=q).contains(&p));
        let fact = |k: u32| (1..=i128::from(k)).product::<i128>();
        let mut num = 0_i128;
        for k in 0..=(n - m) / 2 {
            let c = fact(n - k) / (fact(k) * fact((n + m) / 2 - k) * fact((n - m) / 2 - k));
            let term = c * p.pow(n - 2 * k) * q.pow(2 * k);
            num += if k % 2 == 0 { term } else { -term };
        }
        num as f64 / q.pow(n) as f64
    }

    /// Accuracy `radial` is held to (see its documentation). Measured worst
    /// absolute errors on the grids below: 8.8e-12 at n = 17, 2.2e-11 at
    /// n = 18, 3.3e-11 at n = 19, 9.1e-11 at n = 20 (all at ρ = 1, where
    /// Horner's rounding grows with Σ|c_k| ≈ 8.1e6 at n = 20); below
    /// n = 10 the error is under 1e-14.
    fn radial_tolerance(n: u32) -> f64 {
        if n <= 17 {
            1e-11
        } else {
            1e-10
        }
    }

    /// Radii `p/q` for three denominators, so the grid is not only dyadic;
    /// every grid includes both ends, ρ = 0 and ρ = 1.
    fn exact_radii() -> impl Iterator<Item = (i128, i128)> {
        [32_i128, 27, 25]
            .into_iter()
            .flat_map(|q| (0..=q).map(move |p| (p, q)))
    }

    #[test]
    fn radial_matches_exact_integer_sums_on_a_grid_up_to_order_20() {
        for n in 0..=20_u32 {
            for m in (n % 2..=n).step_by(2) {
                for (p, q) in exact_radii() {
                    let rho = p as f64 / q as f64;
                    let (got, want) = (radial(n, m, rho), radial_exact(n, m, p, q));
                    assert!(
                        (got - want).abs() <= radial_tolerance(n),
                        "R_{n}^{m}({p}/{q}) = {got}, exact sum {want}"
                    );
                }
                // R_n^m(1) = 1 (Born & Wolf §9.2.1): checks the reference too.
                assert_eq!(radial_exact(n, m, 1, 1), 1.0);
            }
        }
    }

    #[test]
    fn zernike_matches_exact_radial_sums_and_de_moivre_harmonics_up_to_order_20() {
        // Z_j = √(n+1) R (m = 0), √(2(n+1)) R cos(mθ) (m > 0) and
        // √(2(n+1)) R sin(|m|θ) (m < 0) (Noll 1976, Eq. 3), with cos/sin(|m|θ)
        // taken from (cos θ + i sin θ)^|m| by repeated multiplication.
        for j in 1..=231_u32 {
            let (n, m) = noll_to_nm(j).unwrap_or_else(|| panic!("j = {j}"));
            let m_abs = m.unsigned_abs();
            let norm = if m == 0 {
                f64::from(n + 1).sqrt()
            } else {
                f64::from(2 * (n + 1)).sqrt()
            };
            for theta in [0.0, 0.7, 2.0, -1.3, std::f64::consts::FRAC_PI_2, 3.0] {
                let (c1, s1) = (f64::cos(theta), f64::sin(theta));
                let (mut cm, mut sm) = (1.0_f64, 0.0_f64);
                for _ in 0..m_abs {
                    (cm, sm) = (cm * c1 - sm * s1, cm * s1 + sm * c1);
                }
                let harmonic = match m {
                    0 => 1.0,
                    m if m > 0 => cm,
                    _ => sm,
                };
                for (p, q) in exact_radii() {
                    let want = norm * radial_exact(n, m_abs, p, q) * harmonic;
                    let got = zernike_noll(j, p as f64 / q as f64, theta);
                    let tol = norm * radial_tolerance(n) + 1e-13;
                    assert!(
                        (got - want).abs() <= tol,
                        "Z_{j}({p}/{q}, {theta}) = {got}, want {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn defocus_and_primary_spherical_closed_forms() {
        for i in 0..=50 {
            let rho = f64::from(i) / 50.0;
            for theta in [0.0, 0.7, 2.0, -1.3] {
                let r2 = rho * rho;
                let z4 = 3.0_f64.sqrt() * (2.0 * r2 - 1.0);
                let z11 = 5.0_f64.sqrt() * (6.0 * r2 * r2 - 6.0 * r2 + 1.0);
                assert!((zernike_noll(4, rho, theta) - z4).abs() < 1e-13);
                assert!((zernike_noll(11, rho, theta) - z11).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn angular_convention_is_counter_clockwise_from_x() {
        // Z_2 = 2x, Z_3 = 2y.
        let (x, y) = (0.3_f64, -0.4_f64);
        let (rho, theta) = (x.hypot(y), y.atan2(x));
        assert!((zernike_noll(2, rho, theta) - 2.0 * x).abs() < 1e-14);
        assert!((zernike_noll(3, rho, theta) - 2.0 * y).abs() < 1e-14);
        // Z_5 = √6 ρ² sin 2θ = 2√6 x y, Z_6 = √6 (x² − y²).
        let s6 = 6.0_f64.sqrt();
        assert!((zernike_noll(5, rho, theta) - 2.0 * s6 * x * y).abs() < 1e-14);
        assert!((zernike_noll(6, rho, theta) - s6 * (x * x - y * y)).abs() < 1e-14);
    }

    #[test]
    fn invalid_index_evaluates_to_zero() {
        assert_eq!(zernike_noll(0, 0.5, 0.3), 0.0);
    }

    /// Largest deviation of the discrete Gram matrix from the identity for
    /// `Z_1 … Z_jmax` on an `n × n` pixel-centred grid over `[-1, 1]²`,
    /// keeping the pixels with `ρ ≤ 1` and dividing by their count.
    fn gram_max_error(n: usize, jmax: u32) -> f64 {
        let jn = jmax as usize;
        let mut gram = vec![0.0_f64; jn * jn];
        let mut z = vec![0.0_f64; jn];
        let mut count = 0_usize;
        let half = (n as f64 - 1.0) / 2.0;
        let step = 2.0 / n as f64;
        for iy in 0..n {
            let y = (iy as f64 - half) * step;
            for ix in 0..n {
                let x = (ix as f64 - half) * step;
                let rho = x.hypot(y);
                if rho > 1.0 {
                    continue;
                }
                let theta = y.atan2(x);
                count += 1;
                for (j, zj) in (1..=jmax).zip(z.iter_mut()) {
                    *zj = zernike_noll(j, rho, theta);
                }
                for a in 0..jn {
                    let za = z[a];
                    let row = &mut gram[a * jn..(a + 1) * jn];
                    for (g, zb) in row[a..].iter_mut().zip(&z[a..]) {
                        *g += za * zb;
                    }
                }
            }
        }
        let mut worst = 0.0_f64;
        for a in 0..jn {
            for b in a..jn {
                let mean = gram[a * jn + b] / count as f64;
                let target = if a == b { 1.0 } else { 0.0 };
                worst = worst.max((mean - target).abs());
            }
        }
        worst
    }

    // Acceptance criterion: discrete mean of Z_i·Z_k equal to δ_ik within
    // 1e-3 for all i, k ≤ 37 on a pixel-centred grid with a hard ρ ≤ 1 edge.
    //
    // The residual is dominated by how the square lattice cuts the disk edge,
    // so it falls off irregularly with N (not monotonically). Measured worst
    // deviations for j ≤ 37: N = 512 → 1.505e-3 (pair Z_24·Z_28; the
    // criterion first fails when j = 26 is included), 768 → 1.094e-3,
    // 832 → 7.5e-4, 1024 → 7.47e-4, 1536 → 3.1e-4, 2048 → 2.2e-4. Every
    // multiple of 64 from 832 to 1536 passes. A 512 grid is therefore not
    // enough for the highest orders: the full check uses N = 1024, and the
    // 512 grid is checked for the orders it does resolve (j ≤ 22, n ≤ 6).

    #[test]
    fn orthonormal_on_1024_pixel_grid_up_to_j37() {
        let worst = gram_max_error(1024, 37);
        eprintln!("1024x1024 grid, j <= 37: max |<Z_i Z_k> - delta_ik| = {worst:.3e}");
        assert!(worst < 1e-3, "worst Gram deviation {worst:e}");
    }

    #[test]
    fn orthonormal_on_512_pixel_grid_up_to_j22() {
        let worst = gram_max_error(512, 22);
        eprintln!("512x512 grid, j <= 22: max |<Z_i Z_k> - delta_ik| = {worst:.3e}");
        assert!(worst < 1e-3, "worst Gram deviation {worst:e}");
    }
}
