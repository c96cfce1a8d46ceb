//! Sampling laws of the pupil and the FFT image plane, in one place.
//!
//! - Image-plane sample of an FFT PSF: `dx_psf = λ·f/(M·dx_pupil) = λ·N/Q`, with
//!   `M = round(n·Q)` the padded size and `Q` the padding factor. The intensity
//!   is Nyquist-sampled when `Q ≥ 2`.
//! - The FFT window is `M·dx_psf = n·λ·N` wide whatever `Q`.
//! - A phase is resolved when it changes by at most 0.5 wave (π) between
//!   neighbouring pupil samples. For the FFT this is also the condition for the
//!   geometric image of the pupil (ray intercepts `2·λN·∇W`) to stay inside the window.

use crate::error::{Error, Result};
use crate::pupil::SampledPupil;

/// Phase diagnostics of a sampled pupil in one pass: the largest phase step
/// between transmitting neighbours, and the energy fraction whose ray
/// intercept stays inside a window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseDiagnostics {
    /// Largest step (waves) between horizontal or vertical neighbours.
    pub max_step_waves: f64,
    /// Energy fraction with `|∇W| ≤ g_max` along both axes (central differences).
    pub geometric_fraction: f64,
}

/// `row_phase(i, out)` fills `out` with the total phase `scale·W + w20·ρ²` (waves) of row `i`.
fn row_phase_fn(
    p: &SampledPupil,
    scale: f64,
    extra_w20_waves: f64,
) -> impl Fn(usize, &mut Vec<f64>) + '_ {
    let n = p.n();
    let ph = p.phase_waves.as_slice().unwrap_or(&[]);
    let c2: Vec<f64> = p.coords.iter().map(|c| c * c).collect();
    move |i: usize, out: &mut Vec<f64>| {
        out.clear();
        out.extend((0..n).map(|j| {
            let base = if ph.is_empty() {
                0.0
            } else {
                scale * ph[i * n + j]
            };
            base + extra_w20_waves * (c2[i] + c2[j])
        }));
    }
}

/// Computes [`PhaseDiagnostics`] for the phase `scale·W + w20·ρ²`, with
/// `g_max` the largest gradient (waves per normalised unit) that lands inside.
pub fn phase_diagnostics(
    p: &SampledPupil,
    scale: f64,
    extra_w20_waves: f64,
    g_max: f64,
) -> PhaseDiagnostics {
    let n = p.n();
    let a = p.amplitude.as_slice().unwrap_or(&[]);
    // total phase of one row, recomputed as the scan moves down
    let row_phase = row_phase_fn(p, scale, extra_w20_waves);
    let (mut up, mut here, mut down) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    row_phase(0, &mut here);
    let inv_h = n as f64 / 2.0; // 1 / normalised sample spacing
    let (mut worst, mut inside, mut total): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for i in 0..n {
        if i + 1 < n {
            row_phase(i + 1, &mut down);
        }
        let arow = &a[i * n..(i + 1) * n];
        for j in 0..n {
            let e = arow[j] * arow[j];
            if e <= 0.0 {
                continue;
            }
            total += e;
            let wk = here[j];
            let (l, r) = (j > 0 && arow[j - 1] > 0.0, j + 1 < n && arow[j + 1] > 0.0);
            let (u, d) = (
                i > 0 && a[(i - 1) * n + j] > 0.0,
                i + 1 < n && a[(i + 1) * n + j] > 0.0,
            );
            let (wr, wd) = (
                if r { here[j + 1] } else { wk },
                if d { down[j] } else { wk },
            );
            worst = worst.max((wr - wk).abs()).max((wd - wk).abs());
            let gx = match (l, r) {
                (true, true) => (wr - here[j - 1]) / 2.0,
                (false, true) => wr - wk,
                (true, false) => wk - here[j - 1],
                (false, false) => 0.0,
            };
            let gy = match (u, d) {
                (true, true) => (wd - up[j]) / 2.0,
                (false, true) => wd - wk,
                (true, false) => wk - up[j],
                (false, false) => 0.0,
            };
            if (gx * inv_h).abs() <= g_max && (gy * inv_h).abs() <= g_max {
                inside += e;
            }
        }
        std::mem::swap(&mut up, &mut here);
        std::mem::swap(&mut here, &mut down);
    }
    PhaseDiagnostics {
        max_step_waves: worst,
        geometric_fraction: if total > 0.0 { inside / total } else { 1.0 },
    }
}

/// Largest phase step (waves) between horizontally or vertically neighbouring
/// pupil samples that both transmit, with `scale` and an extra defocus applied.
pub fn max_phase_step_waves(p: &SampledPupil, scale: f64, extra_w20_waves: f64) -> f64 {
    if p.phase_waves.is_empty() && extra_w20_waves == 0.0 {
        // no phase term and no defocus: the phase is 0 everywhere
        return 0.0;
    }
    let n = p.n();
    let a = p.amplitude.as_slice().unwrap_or(&[]);
    // total phase of one row, recomputed as the scan moves down
    let row_phase = row_phase_fn(p, scale, extra_w20_waves);
    let (mut here, mut down) = (Vec::with_capacity(n), Vec::with_capacity(n));
    row_phase(0, &mut here);
    let mut worst: f64 = 0.0;
    for i in 0..n {
        let last = i + 1 == n;
        if !last {
            row_phase(i + 1, &mut down);
        }
        let arow = &a[i * n..(i + 1) * n];
        if n > 1 {
            let across = pair_max(&arow[..n - 1], &arow[1..], &here[..n - 1], &here[1..]);
            worst = keep_larger(worst, across);
        }
        if !last {
            let below = &a[(i + 1) * n..(i + 2) * n];
            worst = keep_larger(worst, pair_max(arow, below, &here[..n], &down[..n]));
        }
        std::mem::swap(&mut here, &mut down);
    }
    worst
}

/// `v` when it exceeds `acc`, else `acc`: the running maximum of finite
/// steps (a NaN step never exceeds, so it is skipped as `f64::max` skips
/// it), in one `maxpd` lane.
#[inline(always)]
fn keep_larger(acc: f64, v: f64) -> f64 {
    if v > acc {
        v
    } else {
        acc
    }
}

/// `max(0, |p1[k] − p0[k]|)` over the pairs `k` where both `a0[k]` and
/// `a1[k]` transmit, in four interleaved running maxima (independent
/// chains; the maximum of a set does not depend on the order).
fn pair_max(a0: &[f64], a1: &[f64], p0: &[f64], p1: &[f64]) -> f64 {
    let step = |a: f64, b: f64, x: f64, y: f64| {
        if a > 0.0 && b > 0.0 {
            (y - x).abs()
        } else {
            0.0
        }
    };
    let mut acc = [0.0f64; 4];
    let (c0, c1, q0, q1) = (
        a0.chunks_exact(4),
        a1.chunks_exact(4),
        p0.chunks_exact(4),
        p1.chunks_exact(4),
    );
    let tail = (
        c0.remainder(),
        c1.remainder(),
        q0.remainder(),
        q1.remainder(),
    );
    for (((a, b), x), y) in c0.zip(c1).zip(q0).zip(q1) {
        for l in 0..4 {
            acc[l] = keep_larger(acc[l], step(a[l], b[l], x[l], y[l]));
        }
    }
    for k in 0..tail.0.len() {
        acc[0] = keep_larger(acc[0], step(tail.0[k], tail.1[k], tail.2[k], tail.3[k]));
    }
    keep_larger(keep_larger(acc[0], acc[1]), keep_larger(acc[2], acc[3]))
}

/// The [`Error::Undersampled`] for a step, with the sampling that would resolve it.
pub fn undersampled(n: usize, step: f64) -> Error {
    // the step scales as 1/n for smooth phases; 10% margin, rounded up to even
    let needed = ((n as f64 * step / 0.5 * 1.1).ceil() as usize).div_ceil(2) * 2;
    Error::Undersampled {
        max_step_waves: step,
        pupil_samples: n,
        needed_samples: needed,
    }
}

/// Checks that the phase is resolved; otherwise says which sampling would be.
///
/// # Errors
/// [`Error::Undersampled`] when the largest step exceeds 0.5 wave.
pub fn check_phase_sampling(p: &SampledPupil, scale: f64, extra_w20_waves: f64) -> Result<()> {
    let step = max_phase_step_waves(p, scale, extra_w20_waves);
    if step > 0.5 {
        return Err(undersampled(p.n(), step));
    }
    Ok(())
}

/// Padded FFT size: `n·Q` rounded to the nearest even integer, at least `n`.
/// The image sample is then `λN·n/M` (reported exactly, so a non-integer
/// `n·Q` costs only a slightly different sample).
pub fn padded_size(n: usize, q: f64) -> usize {
    let m = 2 * ((n as f64 * q / 2.0).round() as usize);
    if m >= n {
        m
    } else {
        n + n % 2
    }
}

/// Image-plane sample spacing of an FFT PSF in metres: `λ·N·n/M`.
pub fn fft_image_sample_m(wavelength_m: f64, f_number: f64, n: usize, m: usize) -> f64 {
    wavelength_m * f_number * n as f64 / m as f64
}

/// Fraction of the pupil energy whose geometric ray intercept
/// `ε = 2·λN·∇W` (W in waves, normalised coordinates) lands inside a square
/// image window of half-width `half_width_m`. The estimate of the energy a
/// PSF grid misses by truncation or wrap-around.
pub fn geometric_energy_in_window(
    p: &SampledPupil,
    scale: f64,
    extra_w20_waves: f64,
    wavelength_m: f64,
    f_number: f64,
    half_width_m: f64,
) -> f64 {
    let g_max = half_width_m / (2.0 * wavelength_m * f_number);
    phase_diagnostics(p, scale, extra_w20_waves, g_max).geometric_fraction
}

/// Fraction of the energy that edge diffraction sends beyond a square window
/// of half-width `half_width_lambda_n` (in units of λN), estimated from the
/// asymptotic Airy tail `1 − EE(r) ≈ 2λN/(π² r)` (from
/// `1 − J₀²(v) − J₁²(v) ≈ 2/(πv)`, `v = πr/(λN)`), scaled by the aperture's
/// perimeter-to-area ratio relative to a disk ([`SampledPupil::edge_factor`]).
pub fn diffraction_tail_fraction(p: &SampledPupil, half_width_lambda_n: f64) -> f64 {
    if half_width_lambda_n <= 0.0 {
        return 1.0;
    }
    (2.0 / (std::f64::consts::PI.powi(2) * half_width_lambda_n) * p.edge_factor).min(1.0)
}

/// `P·D/(4A)` of a sampled amplitude: edges between transmitting and opaque
/// neighbours (and the array border), times π/4 for the staircase over-count
/// of a smooth boundary, over the transmitting area.
pub fn counted_edge_factor(p: &SampledPupil) -> f64 {
    let n = p.n();
    let a = p.amplitude.as_slice().unwrap_or(&[]);
    let (mut edges, mut area) = (0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            let k = i * n + j;
            let here = a[k] > 0.0;
            if here {
                area += 1.0;
                if i == 0 || j == 0 {
                    edges += 1.0;
                }
                if i + 1 == n || j + 1 == n {
                    edges += 1.0;
                }
            }
            if j + 1 < n && here != (a[k + 1] > 0.0) {
                edges += 1.0;
            }
            if i + 1 < n && here != (a[k + n] > 0.0) {
                edges += 1.0;
            }
        }
    }
    if area == 0.0 {
        return 1.0;
    }
    edges * std::f64::consts::FRAC_PI_4 * n as f64 / (4.0 * area)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pupil::{PhaseTerm, Pupil};

    /// The step scan written plainly: every transmitting neighbour pair, one
    /// running maximum (the reference the lane scan must equal to the bit).
    fn plain_max_step(p: &SampledPupil, scale: f64, w20: f64) -> f64 {
        let n = p.n();
        let phase = |i: usize, j: usize| {
            let base = if p.phase_waves.is_empty() {
                0.0
            } else {
                scale * p.phase_waves[[i, j]]
            };
            base + w20 * (p.coords[i] * p.coords[i] + p.coords[j] * p.coords[j])
        };
        let on = |i: usize, j: usize| p.amplitude[[i, j]] > 0.0;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            for j in 0..n {
                if on(i, j) && j + 1 < n && on(i, j + 1) {
                    worst = worst.max((phase(i, j + 1) - phase(i, j)).abs());
                }
                if on(i, j) && i + 1 < n && on(i + 1, j) {
                    worst = worst.max((phase(i + 1, j) - phase(i, j)).abs());
                }
            }
        }
        worst
    }

    #[test]
    fn the_lane_scan_equals_the_plain_scan_to_the_bit() {
        let coma = Pupil::circle().with(PhaseTerm::Zernike {
            noll: 8,
            rms_waves: 0.2,
        });
        for n in [1, 2, 3, 5, 8, 33, 64] {
            let mut pupils = vec![Pupil::circle().sample(n, 0.01), coma.sample(n, 0.01)];
            // a scattered mask and a rough phase, so the worst pair sits anywhere
            let mut rough = coma.sample(n, 0.01);
            for ((i, j), a) in rough.amplitude.indexed_iter_mut() {
                *a = if (i * 7 + j * 13) % 5 == 0 { 0.0 } else { 1.0 };
            }
            rough.phase_waves = ndarray::Array2::from_shape_fn((n, n), |(i, j)| {
                ((i * 31 + j * 17) % 23) as f64 * 0.04
            });
            pupils.push(rough);
            for p in &pupils {
                for (scale, w20) in [(1.0, 0.0), (1.0, 1.7), (0.8, -2.3)] {
                    assert_eq!(
                        max_phase_step_waves(p, scale, w20).to_bits(),
                        plain_max_step(p, scale, w20).to_bits(),
                        "n={n} scale={scale} w20={w20}"
                    );
                }
            }
        }
    }
}
