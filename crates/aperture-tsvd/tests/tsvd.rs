//! Truncated SVD of a characterised forward matrix (Hansen, BIT 27, 1987): the SVD
//! against identities and analytic singular values, TSVD against the
//! pseudo-inverse on a noisy point-scan system, the reduced model against a
//! static bias, and the reporting of ill-conditioning.
//!
//! Run: `cargo test --release -p aperture-tsvd --test tsvd -- --nocapture`

use aperture_tsvd::array_model::{Boundary, ShiftBoxArray};
use aperture_tsvd::{characterise, Truncation, Tsvd};
use ndarray::{Array1, Array2};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;

fn point_scan(model: &ShiftBoxArray) -> Array2<f64> {
    characterise(model.object_shape(), model.n_out(), |o| model.apply(o)).unwrap()
}

fn frobenius(a: &Array2<f64>) -> f64 {
    a.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

fn rel_error(est: &[f64], truth: &[f64]) -> f64 {
    let d: Vec<f64> = est.iter().zip(truth).map(|(a, b)| a - b).collect();
    norm(&d) / norm(truth)
}

/// Error of the mean-removed estimate against the mean-removed truth,
/// relative to the mean-removed truth.
fn ac_error(est: &[f64], truth: &[f64]) -> f64 {
    let me = est.iter().sum::<f64>() / est.len() as f64;
    let mt = truth.iter().sum::<f64>() / truth.len() as f64;
    let d: Vec<f64> = est
        .iter()
        .zip(truth)
        .map(|(a, b)| (a - me) - (b - mt))
        .collect();
    let t: Vec<f64> = truth.iter().map(|b| b - mt).collect();
    norm(&d) / norm(&t)
}

/// A deterministic test object: smooth shading, two gratings and a bright
/// disc, values in about [0.1, 1].
fn scene(n: usize) -> Array2<f64> {
    Array2::from_shape_fn((n, n), |(i, j)| {
        let (y, x) = (i as f64 / n as f64, j as f64 / n as f64);
        let disc = if (x - 0.62).powi(2) + (y - 0.35).powi(2) < 0.02 {
            0.3
        } else {
            0.0
        };
        0.45 + 0.15 * (2.0 * PI * 1.5 * x).sin() * (2.0 * PI * y).cos()
            + 0.1 * (2.0 * PI * 7.0 * (x + 0.5 * y)).sin()
            + disc
    })
}

fn flatten(a: &Array2<f64>) -> Vec<f64> {
    a.iter().copied().collect()
}

// ------------------------------------------------------------ the SVD itself

#[test]
fn svd_reconstructs_the_point_scan_matrix() {
    let model = ShiftBoxArray::three_by_three(20, 6, 1.0, Boundary::Zero).unwrap();
    let h = point_scan(&model);
    assert_eq!(h.dim(), (324, 400));
    let t = Tsvd::new(&h).unwrap();
    let (u, v, s) = (t.u(), t.v(), t.singular_values());
    assert_eq!((u.dim(), v.dim(), s.len()), ((324, 324), (400, 324), 324));
    let us = Array2::from_shape_fn(u.dim(), |(i, j)| u[[i, j]] * s[j]);
    let rebuilt = us.dot(&v.t());
    let rel = frobenius(&(&rebuilt - &h)) / frobenius(&h);
    eprintln!("‖UΣVᵀ − H‖/‖H‖ = {rel:.2e}");
    assert!(rel < 1e-10, "{rel}");
    // orthonormal columns, non-increasing non-negative singular values
    let eye = |k: usize| Array2::from_shape_fn((k, k), |(i, j)| (i == j) as u8 as f64);
    assert!(frobenius(&(u.t().dot(&u) - eye(324))) < 1e-10);
    assert!(frobenius(&(v.t().dot(&v) - eye(324))) < 1e-10);
    assert!(s.windows(2).all(|w| w[0] >= w[1]) && s[323] >= 0.0);
    // Hᵀ·y against the adjoint of the model written out here: back-project
    // each box (1/f² per covered object pixel), then the blur, whose matrix
    // with zero boundary is symmetric (an even kernel, w[i − j])
    let mut rng = StdRng::seed_from_u64(18);
    let y: Vec<f64> = (0..324)
        .map(|_| Normal::new(0.0, 1.0).unwrap().sample(&mut rng))
        .collect();
    let hty = h.t().dot(&Array1::from(y.clone()));
    let expected = flatten(&blur_zero(&back_project(&y, 20, 6), 1.0));
    let err = hty
        .iter()
        .zip(&expected)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err < 1e-12, "Hᵀy vs the adjoint: {err}");
}

/// Adjoint of the 3×3 array's sampling: sub-imager k at offset (k/3, k%3)
/// spreads each sample over its 3×3 box with weight 1/9.
fn back_project(y: &[f64], object_n: usize, sub_n: usize) -> Array2<f64> {
    let mut x = Array2::zeros((object_n, object_n));
    for (k, sub) in y.chunks(sub_n * sub_n).enumerate() {
        let (dy, dx) = (k / 3, k % 3);
        for (p, v) in sub.iter().enumerate() {
            let (i, j) = (p / sub_n, p % sub_n);
            for a in 0..3 {
                for b in 0..3 {
                    x[[3 * i + dy + a, 3 * j + dx + b]] += v / 9.0;
                }
            }
        }
    }
    x
}

/// Separable Gaussian blur of standard deviation `sigma`, truncated at 3σ,
/// unit sum, zero outside the grid.
fn blur_zero(x: &Array2<f64>, sigma: f64) -> Array2<f64> {
    let r = (3.0 * sigma).ceil() as isize;
    let w: Vec<f64> = (-r..=r)
        .map(|t| (-(t * t) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let total: f64 = w.iter().sum();
    let (rows, cols) = x.dim();
    let mut out = Array2::zeros((rows, cols));
    for i in 0..rows as isize {
        for j in 0..cols as isize {
            let mut s = 0.0;
            for (a, wa) in (-r..=r).zip(&w) {
                for (b, wb) in (-r..=r).zip(&w) {
                    let (p, q) = (i + a, j + b);
                    if p >= 0 && q >= 0 && p < rows as isize && q < cols as isize {
                        s += wa * wb * x[[p as usize, q as usize]];
                    }
                }
            }
            out[[i as usize, j as usize]] = s / (total * total);
        }
    }
    out
}

/// Naive DFT magnitudes `|Σ_t k_t·exp(−i2π f·t/n)|` of a 2D kernel laid on an
/// `n × n` periodic grid (the independent reference).
fn dft_magnitudes(kernel: &[(isize, isize, f64)], n: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(n * n);
    for fy in 0..n {
        for fx in 0..n {
            let (mut re, mut im) = (0.0, 0.0);
            for &(dy, dx, w) in kernel {
                let ph = -2.0 * PI * (fy as f64 * dy as f64 + fx as f64 * dx as f64) / n as f64;
                re += w * ph.cos();
                im += w * ph.sin();
            }
            out.push(re.hypot(im));
        }
    }
    out.sort_by(|a, b| b.total_cmp(a));
    out
}

#[test]
fn singular_values_of_circulant_matrices_are_dft_magnitudes() {
    // 1D: C[i][j] = k[(i − j) mod n], a periodic convolution; its singular
    // values are |DFT(k)| (a circulant is diagonalised by the DFT).
    let n = 64;
    let taps = [
        (0isize, 0isize, 0.5),
        (0, 1, 0.3),
        (0, -1, -0.15),
        (0, 3, 0.08),
        (0, -5, 0.02),
    ];
    let c = Array2::from_shape_fn((n, n), |(i, j)| {
        let d = (i as isize - j as isize).rem_euclid(n as isize);
        taps.iter()
            .filter(|t| t.1.rem_euclid(n as isize) == d)
            .map(|t| t.2)
            .sum()
    });
    let s = Tsvd::new(&c).unwrap();
    // the 1D reference: a 1 × n grid is the n-point DFT
    let mut reference: Vec<f64> = (0..n)
        .map(|f| {
            let (mut re, mut im) = (0.0, 0.0);
            for &(_, dx, w) in &taps {
                let ph = -2.0 * PI * f as f64 * dx as f64 / n as f64;
                re += w * ph.cos();
                im += w * ph.sin();
            }
            re.hypot(im)
        })
        .collect();
    reference.sort_by(|a, b| b.total_cmp(a));
    let err = s
        .singular_values()
        .iter()
        .zip(&reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err < 1e-10 * reference[0], "1D: {err}");

    // 2D: periodic convolution on 12 × 12 with a 3 × 3 kernel (block
    // circulant with circulant blocks): |2D DFT of the kernel|.
    let m = 12;
    let kernel = [
        (-1isize, -1isize, 0.05),
        (-1, 0, 0.1),
        (-1, 1, 0.02),
        (0, -1, 0.12),
        (0, 0, 0.4),
        (0, 1, 0.11),
        (1, -1, 0.03),
        (1, 0, 0.09),
        (1, 1, 0.08),
    ];
    let h = characterise((m, m), m * m, |o| {
        let mut out = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                let mut acc = 0.0;
                for &(dy, dx, w) in &kernel {
                    let si = (i as isize - dy).rem_euclid(m as isize) as usize;
                    let sj = (j as isize - dx).rem_euclid(m as isize) as usize;
                    acc += w * o[[si, sj]];
                }
                out[i * m + j] = acc;
            }
        }
        out
    })
    .unwrap();
    let s = Tsvd::new(&h).unwrap();
    let reference = dft_magnitudes(&kernel, m);
    let err = s
        .singular_values()
        .iter()
        .zip(&reference)
        .fold(0.0f64, |acc, (a, b)| acc.max((a - b).abs()));
    eprintln!(
        "2D block-circulant: max |σ − |DFT|| = {err:.2e} (σ_max {:.3})",
        reference[0]
    );
    assert!(err < 1e-10 * reference[0], "2D: {err}");
}

// ------------------------------------------------------------ TSVD vs pseudo-inverse

#[test]
fn tsvd_beats_the_pseudo_inverse_on_a_noisy_point_scan() {
    // 3×3 array, 30×30 object, 9×9 sub-images of 3-pixel boxes, blur σ = 1 px:
    // H is 729 × 900, characterised by a point-source scan.
    let model = ShiftBoxArray::three_by_three(30, 9, 1.0, Boundary::Zero).unwrap();
    let h = point_scan(&model);
    let t = Tsvd::new(&h).unwrap();
    let report = t.report();
    eprintln!("{report}");
    let x = flatten(&scene(30));
    let clean = model.apply(&scene(30));
    let mean = clean.iter().sum::<f64>() / clean.len() as f64;
    let std = (clean.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / clean.len() as f64).sqrt();
    let sigma = 0.01 * std; // 40 dB
    let mut rng = StdRng::seed_from_u64(2008);
    let normal = Normal::new(0.0, sigma).unwrap();
    let y: Vec<f64> = clean.iter().map(|v| v + normal.sample(&mut rng)).collect();

    let rank = t.numerical_rank();
    let pinv = t.solve(&y, rank).unwrap();
    let tsvd = t
        .solve_with(
            &y,
            Truncation::Discrepancy {
                noise_sigma: sigma,
                safety: 1.0,
            },
            0,
        )
        .unwrap();
    let (e_pinv, e_tsvd) = (rel_error(&pinv.x, &x), rel_error(&tsvd.x, &x));
    // the best k in hindsight, for the report only (it peeks at the truth)
    let best = (1..=rank)
        .step_by(8)
        .map(|k| (k, rel_error(&t.solve(&y, k).unwrap().x, &x)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    eprintln!(
        "40 dB: pseudo-inverse (k = {rank}, noise gain {:.3e}) rel. error {e_pinv:.4}; \
         TSVD by discrepancy k = {} (noise gain {:.2}) rel. error {e_tsvd:.4}; best k in hindsight ≈ {} ({:.4})",
        pinv.noise_gain, tsvd.terms, tsvd.noise_gain, best.0, best.1
    );
    assert!(
        e_tsvd < 0.5 * e_pinv,
        "TSVD {e_tsvd} vs pseudo-inverse {e_pinv}"
    );
    assert!(e_tsvd < 0.15, "{e_tsvd}");
    assert!(
        e_tsvd < 1.5 * best.1,
        "discrepancy {e_tsvd} vs best {}",
        best.1
    );
    // the discrepancy principle's k is the first to reach the noise level
    let target = sigma * (y.len() as f64).sqrt();
    assert!(tsvd.residual_norm <= target * (1.0 + 1e-9));
    assert!(t.solve(&y, tsvd.terms - 1).unwrap().residual_norm > target);
    // and the relative threshold rule bounds the noise gain as documented
    let thr = t
        .solve_with(&y, Truncation::RelativeThreshold(0.05), 0)
        .unwrap();
    assert!(thr.noise_gain <= 1.0 / (0.05 * report.sigma_max) * (1.0 + 1e-12));
    assert!(thr.condition_number <= 20.0 * (1.0 + 1e-12));
    assert!(t.singular_values()[thr.terms] < 0.05 * report.sigma_max);
}

// ------------------------------------------------------------ reduced model

#[test]
fn reduced_model_identities() {
    // solve_reduced(y, k, d) = solve(y, k) − Σ_{i<d} v_i·(u_iᵀy)/σ_i, and it
    // ignores any data component along the dropped u_i.
    let model = ShiftBoxArray::three_by_three(20, 6, 1.0, Boundary::Zero).unwrap();
    let t = Tsvd::new(&point_scan(&model)).unwrap();
    let y = model.apply(&scene(20));
    let (k, d) = (150, 3);
    let full = t.solve(&y, k).unwrap().x;
    let reduced = t.solve_reduced(&y, k, d).unwrap();
    let (u, v, s) = (t.u(), t.v(), t.singular_values());
    let mut expected = full.clone();
    for (i, si) in s.iter().enumerate().take(d) {
        let c = u.column(i).dot(&Array1::from(y.clone())) / si;
        for (e, vi) in expected.iter_mut().zip(v.column(i)) {
            *e -= c * vi;
        }
    }
    let err = reduced
        .x
        .iter()
        .zip(&expected)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err < 1e-10, "{err}");
    assert_eq!((reduced.terms, reduced.dropped), (k, d));
    assert!((reduced.condition_number - s[d] / s[k - 1]).abs() < 1e-12 * reduced.condition_number);
    let mut biased = y.clone();
    for i in 0..d {
        for (b, ui) in biased.iter_mut().zip(u.column(i)) {
            *b += (5.0 + i as f64) * ui;
        }
    }
    let again = t.solve_reduced(&biased, k, d).unwrap().x;
    let err = again
        .iter()
        .zip(&reduced.x)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err < 1e-10, "{err}");
}

#[test]
fn reduced_model_removes_a_static_shading_bias() {
    // Periodic 30×30 object, 3×3 array of 10×10 sub-images (900 × 900 H).
    // Every sub-image carries the same static shading the calibration did
    // not see (a pedestal with one cosine period across each sub-image, as
    // a housing or vignetting background would): y = H·x + b + noise.
    // The shading is smooth, so it lies almost wholly in the span of the
    // five leading left singular vectors (DC and the four lowest
    // harmonics); dropping them removes it whatever its size, at the price
    // of the object's own lowest harmonics.
    let model = ShiftBoxArray::three_by_three(30, 10, 1.0, Boundary::Circular).unwrap();
    let h = point_scan(&model);
    let t = Tsvd::new(&h).unwrap();
    let object = scene(30);
    let x = flatten(&object);
    let clean = model.apply(&object);
    let mean = clean.iter().sum::<f64>() / clean.len() as f64;
    let sigma = 0.002 * mean;
    let mut rng = StdRng::seed_from_u64(47);
    let normal = Normal::new(0.0, sigma).unwrap();
    let y0: Vec<f64> = clean.iter().map(|v| v + normal.sample(&mut rng)).collect();
    let k = t
        .choose_k(
            &y0,
            Truncation::Discrepancy {
                noise_sigma: sigma,
                safety: 1.0,
            },
        )
        .unwrap();
    let unbiased = ac_error(&t.solve(&y0, k).unwrap().x, &x);
    let mut reduced_errors = Vec::new();
    for amplitude in [0.3, 1.0] {
        let shading: Vec<f64> = (0..100)
            .map(|p| {
                let (i, j) = ((p / 10) as f64, (p % 10) as f64);
                amplitude
                    * mean
                    * (1.0 + 0.5 * (2.0 * PI * i / 10.0).cos() + 0.5 * (2.0 * PI * j / 10.0).cos())
            })
            .collect();
        let y: Vec<f64> = clean
            .iter()
            .enumerate()
            .map(|(p, v)| v + shading[p % 100] + normal.sample(&mut rng))
            .collect();
        let plain = ac_error(&t.solve(&y, k).unwrap().x, &x);
        let reduced: Vec<f64> = [1, 3, 5, 9]
            .iter()
            .map(|&d| ac_error(&t.solve_reduced(&y, k, d).unwrap().x, &x))
            .collect();
        eprintln!(
            "shading {amplitude}× the mean signal, k = {k}: mean-removed rel. error without bias {unbiased:.4}, \
             plain TSVD {plain:.4}, reduced drop 1/3/5/9: {:.4}/{:.4}/{:.4}/{:.4}",
            reduced[0], reduced[1], reduced[2], reduced[3]
        );
        assert!(
            reduced[2] < 0.6 * plain,
            "drop 5: {} vs plain {plain}",
            reduced[2]
        );
        reduced_errors.push(reduced[2]);
    }
    // the reduced estimate no longer depends on the size of the bias
    assert!(
        (reduced_errors[0] - reduced_errors[1]).abs() < 0.01,
        "{reduced_errors:?}"
    );
    // and what it costs without a bias is bounded (the lowest harmonics)
    assert!(
        reduced_errors[0] < unbiased + 0.15,
        "{reduced_errors:?} vs {unbiased}"
    );
}

// ------------------------------------------------------------ conditioning and bad input

#[test]
fn ill_conditioning_is_reported_not_hidden() {
    // two identical columns: rank deficient by one
    let mut rng = StdRng::seed_from_u64(5);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let mut h = Array2::from_shape_fn((40, 30), |_| normal.sample(&mut rng));
    for i in 0..40 {
        h[[i, 7]] = h[[i, 3]];
    }
    let t = Tsvd::new(&h).unwrap();
    let report = t.report();
    eprintln!("{report}");
    assert_eq!(report.numerical_rank, 29);
    assert!(report.condition_number > 1e13, "{report}");
    assert!(report.to_string().contains("rank 29 of 30"));
    let y: Vec<f64> = (0..40).map(|i| (i as f64).sin()).collect();
    let e = t.solve(&y, 30).unwrap_err().to_string();
    assert!(
        e.contains("numerically zero") && e.contains("rank 29"),
        "{e}"
    );
    assert!(t.solve(&y, 29).is_ok());
    // the threshold rule never keeps a numerically zero term
    assert_eq!(
        t.choose_k(&y, Truncation::RelativeThreshold(1e-300))
            .unwrap(),
        29
    );

    // a matrix that measures nothing, or holds a NaN
    let e = Tsvd::new(&Array2::zeros((5, 4))).unwrap_err().to_string();
    assert!(e.contains("all singular values are 0"), "{e}");
    let mut bad = h.clone();
    bad[[2, 2]] = f64::NAN;
    assert!(Tsvd::new(&bad).unwrap_err().to_string().contains("H"));

    // bad requests
    let e = t.solve(&y[..39], 5).unwrap_err().to_string();
    assert!(e.contains("one sample per row of H (40)"), "{e}");
    assert!(t.solve(&y, 0).is_err() && t.solve(&y, 31).is_err());
    assert!(t
        .solve_reduced(&y, 5, 5)
        .unwrap_err()
        .to_string()
        .contains("drop_low"));
    assert!(t.choose_k(&y, Truncation::RelativeThreshold(0.0)).is_err());
    // an overdetermined system leaves a residual the noise cannot explain
    // when the noise is underestimated: the discrepancy principle says so
    let e = t
        .choose_k(
            &y,
            Truncation::Discrepancy {
                noise_sigma: 1e-6,
                safety: 1.0,
            },
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("never falls"), "{e}");
}

#[test]
fn characterise_rejects_inconsistent_operators() {
    let e = characterise((3, 3), 4, |o| {
        vec![o.sum(); if o[[1, 2]] > 0.0 { 3 } else { 4 }]
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("(row 1, column 2)") && e.contains("n_out = 4"),
        "{e}"
    );
    let e = characterise((2, 2), 1, |o| {
        vec![if o[[0, 0]] > 0.0 { f64::NAN } else { 0.0 }]
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("(row 0, column 0)") && e.contains("finite"),
        "{e}"
    );
    assert!(characterise((0, 3), 4, |_| vec![0.0; 4]).is_err());
    assert!(ShiftBoxArray::three_by_three(20, 7, 0.0, Boundary::Zero).is_err()); // 3·7 + 2 > 20
    assert!(ShiftBoxArray::three_by_three(20, 6, 0.0, Boundary::Circular).is_ok()); // 3·6 <= 20
    assert!(ShiftBoxArray::three_by_three(20, 7, 0.0, Boundary::Circular).is_err());
    // 3·7 > 20
}
