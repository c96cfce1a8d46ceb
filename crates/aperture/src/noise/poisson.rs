//! An exact Poisson sampler with a cheap set-up: the same draws, bit for
//! bit, as `rand_distr::Poisson` (release 0.5.1, pinned by the lock file)
//! from the same generator state, without building the distribution for
//! every pixel.
//!
//! ## The algorithm (as the crate's)
//! - `λ < 12`: Knuth's multiplication method, multiply uniforms until the
//!   product falls to `e^−λ` or below (Knuth, TAOCP vol. 2, §3.4.1).
//! - `λ ≥ 12`: the PD method of Ahrens & Dieter, "Computer generation of
//!   Poisson deviates from modified normal distributions", ACM TOMS 8,
//!   163–179 (1982): a normal deviate `G = λ + √λ·z`, accepted at once
//!   when `⌊G⌋ ≥ L = ⌊λ − 1.1484⌋` (step I), by a squeeze (step S), or by
//!   the ratio test of step F against the correction polynomial of the
//!   paper's Table 1; otherwise double-exponential proposals (steps E, H).
//!
//! ## What differs from building `rand_distr::Poisson` per pixel
//! Only when work is done: the crate computes the step-F constants
//! (`c0…c3`, `ω`, `c`: three divisions and a square root) for every `λ`;
//! here they are computed only for the minority of draws that reach step
//! F, and `⌊·⌋` of the non-negative values of the method is taken by an
//! integer conversion (exact below `2^52`, where every larger double is
//! already an integer). Every arithmetic expression is the crate's, in
//! its order, so the draws are identical (tested against the crate over
//! many `λ` and seeds).

use rand::rngs::StdRng;
use rand::Rng;
use rand_distr::{Distribution, Exp1, StandardNormal};
use std::f64::consts::PI;

/// Largest mean the crate accepts (`rand_distr::Poisson::MAX_LAMBDA`).
pub const MAX_LAMBDA: f64 = rand_distr::Poisson::<f64>::MAX_LAMBDA;

/// Below this mean the crate (and this sampler) uses Knuth's method.
const KNUTH_BELOW: f64 = 12.0;

/// `2^52`: every double at or above it is an integer.
const INTEGRAL_FROM: f64 = 4_503_599_627_370_496.0;

/// `⌊x⌋` for `x ≥ 0` (finite): an integer conversion below `2^52`, `x`
/// itself above. Equal to `f64::floor` on that domain.
#[inline]
pub(crate) fn floor_nonneg(x: f64) -> f64 {
    if x < INTEGRAL_FROM {
        (x as u64) as f64
    } else {
        x
    }
}

/// `x.round()` (half away from zero) for `x ≥ 0` (finite): the truncation
/// plus one when the exact fractional part `x − ⌊x⌋` is at least 0.5.
#[inline]
pub(crate) fn round_nonneg(x: f64) -> f64 {
    let t = floor_nonneg(x);
    if x - t >= 0.5 {
        t + 1.0
    } else {
        t
    }
}

/// One draw of `Poisson(λ)` for a finite `0 < λ ≤ MAX_LAMBDA`, identical
/// to `rand_distr::Poisson::new(λ).unwrap().sample(rng)`.
#[inline]
pub fn sample(lambda: f64, rng: &mut StdRng) -> f64 {
    if lambda < KNUTH_BELOW {
        knuth(lambda, rng)
    } else {
        ahrens_dieter(lambda, rng)
    }
}

/// Knuth's method: the count of uniforms whose running product stays
/// above `e^−λ`.
#[inline]
fn knuth(lambda: f64, rng: &mut StdRng) -> f64 {
    let exp_lambda = (-lambda).exp();
    let mut result = 1.0;
    let mut p = rng.random::<f64>();
    while p > exp_lambda {
        p *= rng.random::<f64>();
        result += 1.0;
    }
    result - 1.0
}

/// The constants of steps F and H of the PD method for one `λ`.
struct StepF {
    lambda: f64,
    s: f64,
    c: f64,
    c0: f64,
    c1: f64,
    c2: f64,
    c3: f64,
    omega: f64,
}

impl StepF {
    fn new(lambda: f64, s: f64) -> Self {
        let b1 = (1.0 / 24.0) / lambda;
        let b2 = 0.3 * b1 * b1;
        let c3 = (1.0 / 7.0) * b1 * b2;
        let c2 = b2 - 15.0 * c3;
        let c1 = b1 - 6.0 * b2 + 45.0 * c3;
        let c0 = 1.0 - b1 + 3.0 * b2 - 15.0 * c3;
        StepF {
            lambda,
            s,
            c: 0.1069 / lambda,
            c0,
            c1,
            c2,
            c3,
            omega: 1.0 / (2.0 * PI).sqrt() / s,
        }
    }

    /// `(px, py, fx, fy)` of step F at the candidate `k`.
    fn at(&self, k: f64) -> (f64, f64, f64, f64) {
        const FACT: [f64; 10] = [
            1.0, 1.0, 2.0, 6.0, 24.0, 120.0, 720.0, 5040.0, 40320.0, 362880.0,
        ];
        // the coefficients of the paper's Table 1
        const A: [f64; 10] = [
            -0.5000000002,
            0.3333333343,
            -0.2499998565,
            0.1999997049,
            -0.1666848753,
            0.1428833286,
            -0.1241963125,
            0.1101687109,
            -0.1142650302,
            0.1055093006,
        ];
        let lambda = self.lambda;
        let (px, py) = if k < 10.0 {
            (-lambda, lambda.powf(k) / FACT[k as usize])
        } else {
            let delta = (12.0 * k).recip();
            let delta = delta - 4.8 * delta.powi(3);
            let v = (lambda - k) / k;
            let px = if v.abs() <= 0.25 {
                k * v.powi(2) * A.iter().rev().fold(0.0, |acc, &a| acc * v + a) - delta
            } else {
                k * (1.0 + v).ln() - (lambda - k) - delta
            };
            (px, 1.0 / (2.0 * PI).sqrt() / k.sqrt())
        };
        let x = (k - lambda + 0.5) / self.s;
        let fx = -0.5 * x * x;
        let fy = self.omega * (((self.c3 * x * x + self.c2) * x * x + self.c1) * x * x + self.c0);
        (px, py, fx, fy)
    }
}

/// The PD method of Ahrens & Dieter (module doc), steps N, I, S, F, E, H.
#[inline]
fn ahrens_dieter(lambda: f64, rng: &mut StdRng) -> f64 {
    let s = lambda.sqrt();
    // step N: a normal deviate of mean λ and deviation √λ
    let z: f64 = rng.sample(StandardNormal);
    let g = lambda + s * z;
    if g >= 0.0 {
        let k1 = floor_nonneg(g);
        // step I
        if k1 >= floor_nonneg(lambda - 1.1484) {
            return k1;
        }
        // step S
        let u: f64 = rng.random();
        if 6.0 * lambda.powi(2) * u >= (lambda - k1).powi(3) {
            return k1;
        }
        let f = StepF::new(lambda, s);
        let (px, py, fx, fy) = f.at(k1);
        if fy * (1.0 - u) <= py * (px - fx).exp() {
            return k1;
        }
        return exponential_steps(&f, rng);
    }
    exponential_steps(&StepF::new(lambda, s), rng)
}

/// Steps E and H: double-exponential proposals until one is accepted.
fn exponential_steps(f: &StepF, rng: &mut StdRng) -> f64 {
    loop {
        let e: f64 = Exp1.sample(rng);
        let u: f64 = rng.random::<f64>() * 2.0 - 1.0;
        let t = 1.8 + e * u.signum();
        if t > -0.6744 {
            let k2 = floor_nonneg(f.lambda + f.s * t);
            let (px, py, fx, fy) = f.at(k2);
            if f.c * u.abs() <= py * (px + e).exp() - fy * (fx + e).exp() {
                return k2;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::Poisson;

    /// The crate's draw for the same generator state.
    fn crate_draw(lambda: f64, rng: &mut StdRng) -> f64 {
        Poisson::new(lambda).unwrap().sample(rng)
    }

    #[test]
    fn draws_are_the_crates_bit_for_bit() {
        // both sides of the method switch, the step-F table edge (k < 10
        // only reachable just above 12), mid and large means, and the far
        // end where the integer floor hands over to x itself
        let mut lambdas = vec![1e-9, 0.3, 1.0, 5.5, 11.999_999, 12.0, 12.5, 14.0, 20.0];
        lambdas.extend([
            37.3, 100.0, 999.5, 4096.25, 2e4, 1e6, 3.3e9, 1e15, 5e15, 1e18,
        ]);
        // a dense sweep of fractional means, as a noise chain sees them
        lambdas.extend((0..400).map(|i| 0.05 + i as f64 * 0.173));
        let mut draws = 0usize;
        for seed in 0..25u64 {
            let mut ours = StdRng::seed_from_u64(seed);
            let mut theirs = StdRng::seed_from_u64(seed);
            for &lambda in &lambdas {
                for _ in 0..40 {
                    let a = sample(lambda, &mut ours);
                    let b = crate_draw(lambda, &mut theirs);
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "λ = {lambda}, seed {seed}: {a} vs {b}"
                    );
                    draws += 1;
                }
            }
            // the generators were advanced identically
            assert_eq!(ours.random::<u64>(), theirs.random::<u64>(), "seed {seed}");
        }
        assert_eq!(draws, 25 * (19 + 400) * 40);
    }

    #[test]
    fn integer_floor_and_round_are_the_std_ones() {
        let mut v = vec![
            0.0,
            0.25,
            0.5,
            0.499_999_999_999_999_94,
            1.5,
            2.5,
            2.499_999_999,
        ];
        v.extend([
            1e10 + 0.5,
            4_503_599_627_370_495.5,
            INTEGRAL_FROM,
            1e19,
            1.8e19,
        ]);
        v.extend((0..2000).map(|i| i as f64 * 0.37 + (i % 7) as f64 * 1e-3));
        for x in v {
            assert_eq!(floor_nonneg(x).to_bits(), x.floor().to_bits(), "floor {x}");
            assert_eq!(round_nonneg(x).to_bits(), x.round().to_bits(), "round {x}");
        }
    }

    #[test]
    fn mean_and_variance_are_lambda() {
        // an independent check of the law: for Poisson(λ) mean = var = λ
        let mut rng = StdRng::seed_from_u64(99);
        for lambda in [3.0, 40.0, 2500.0] {
            let n = 200_000;
            let xs: Vec<f64> = (0..n).map(|_| sample(lambda, &mut rng)).collect();
            let mean = xs.iter().sum::<f64>() / n as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            // five standard errors of the mean; the variance's relative
            // standard error is about √(2/n) ≈ 0.3 %
            assert!(
                (mean - lambda).abs() < 5.0 * (lambda / n as f64).sqrt(),
                "λ {lambda}: mean {mean}"
            );
            assert!((var / lambda - 1.0).abs() < 0.016, "λ {lambda}: var {var}");
        }
    }
}
