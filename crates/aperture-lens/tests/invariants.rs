//! Invariants: scale law, third-order laws, OPD against Seidel and Maréchal.

mod common;

use aperture_lens::opd::{marechal_strehl, opd_map};
use aperture_lens::paraxial::first_order;
use aperture_lens::scale::{crossover_f_number, fit_exponent, scale_point, ScalePoint};
use aperture_lens::seidel::{seidel, wavefront_coefficients};

const LAM: f64 = 587.5618;

#[test]
fn best_focus_rms_is_proportional_to_scale() {
    let lens = common::cooke();
    let base = scale_point(&lens, 1.0, 5.0, 14.0, 48, 16).unwrap();
    for s in [0.1, 3.0, 25.0] {
        let p = scale_point(&lens, s, 5.0, 14.0, 48, 16).unwrap();
        assert!(
            (p.rms_best_um / (s * base.rms_best_um) - 1.0).abs() < 1e-6,
            "{s}"
        );
        assert_eq!(p.airy_radius_um, base.airy_radius_um);
    }
}

#[test]
fn spherical_limited_rms_falls_as_n_cubed() {
    let lens = common::singlet(LAM);
    let ns = [16.0, 22.0, 32.0, 45.0, 64.0];
    let rms: Vec<f64> = ns
        .iter()
        .map(|&n| scale_point(&lens, 1.0, n, 0.0, 64, 8).unwrap().rms_best_um)
        .collect();
    let p = fit_exponent(&ns, &rms).unwrap();
    assert!((p + 3.0).abs() < 0.02, "{p}");
}

#[test]
fn crossover_exponent_is_one_quarter() {
    let lens = common::singlet(LAM);
    let scales = [1.0, 4.0, 16.0, 64.0];
    let fnums: Vec<f64> = (0..16).map(|i| 4.0 * 1.2f64.powi(i)).collect();
    let mut stars = Vec::new();
    for &s in &scales {
        let pts: Vec<ScalePoint> = fnums
            .iter()
            .map(|&n| scale_point(&lens, s, n, 0.0, 64, 8).unwrap())
            .collect();
        stars.push(crossover_f_number(&pts).unwrap());
    }
    let p = fit_exponent(&scales, &stars).unwrap();
    println!("N* = {stars:?}, p = {p}");
    assert!((p - 0.25).abs() < 0.03, "{p}");
}

/// At the paraxial focus, on axis, the OPD of a slow singlet is W040·ρ⁴
/// (plus small higher orders): fit a + bρ² + cρ⁴ and compare c with S-I/8λ.
#[test]
fn on_axis_opd_is_the_seidel_spherical_term() {
    let lens = common::singlet(LAM);
    let efl = first_order(&lens, LAM).unwrap().efl_mm;
    let slow = lens.with_entrance_pupil(efl / 20.0);
    let fo = first_order(&slow, LAM).unwrap();
    let w040 = wavefront_coefficients(&seidel(&slow, &fo).total, LAM).w040;
    let image_shift = fo.image_distance_mm - slow.surfaces[1].thickness_mm;
    let map = opd_map(&slow, &fo, 0.0, LAM, 64, image_shift).unwrap();
    let (a, b, c) = fit_even_quartic(&map.waves, &map.mask, map.n);
    assert!(b.abs() < 0.02 * c.abs(), "defocus {b} vs {c}");
    assert!((c / w040 - 1.0).abs() < 0.02, "{c} vs {w040}");
    assert!(a.is_finite());
}

fn fit_even_quartic(w: &[f64], mask: &[bool], n: usize) -> (f64, f64, f64) {
    // normal equations of w ≈ a + b r² + c r⁴
    let mut m = [[0.0; 3]; 3];
    let mut v = [0.0; 3];
    for k in 0..n * n {
        if !mask[k] {
            continue;
        }
        let x = (2.0 * (k % n) as f64 - (n as f64 - 1.0)) / n as f64;
        let y = (2.0 * (k / n) as f64 - (n as f64 - 1.0)) / n as f64;
        let r2 = x * x + y * y;
        let f = [1.0, r2, r2 * r2];
        for i in 0..3 {
            v[i] += f[i] * w[k];
            for j in 0..3 {
                m[i][j] += f[i] * f[j];
            }
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    let solve = |col: usize| {
        let mut mm = m;
        for i in 0..3 {
            mm[i][col] = v[i];
        }
        det(&mm) / d
    };
    (solve(0), solve(1), solve(2))
}

#[test]
fn strehl_from_the_opd_agrees_with_marechal_for_small_aberrations() {
    let lens = common::singlet(LAM);
    for n in [8.0, 10.0, 14.0] {
        let p = scale_point(&lens, 1.0, n, 0.0, 64, 64).unwrap();
        let efl = first_order(&lens, LAM).unwrap().efl_mm;
        let stopped = lens.with_entrance_pupil(efl / n);
        let fo = first_order(&stopped, LAM).unwrap();
        let b = aperture_lens::spot::Bundle::trace(
            &stopped,
            0.0,
            LAM,
            aperture_lens::sampling::Sampling::Uniform(64),
        )
        .unwrap();
        let map = opd_map(&stopped, &fo, 0.0, LAM, 64, b.spot().best_focus_shift_mm).unwrap();
        let m = marechal_strehl(map.rms_waves);
        println!(
            "N {n}: rms {} waves, strehl {} marechal {m}",
            map.rms_waves, p.strehl
        );
        assert!((p.strehl - map.strehl()).abs() < 1e-12);
        assert!(map.rms_waves < 0.06);
        // Maréchal's exp(−(2πσ)²) is exact to second order in σ; for a
        // ρ⁴-shaped wavefront with σ < 0.06 wave the rest is below 0.5 %
        assert!(
            (p.strehl / m - 1.0).abs() < 0.005,
            "N {n}: {} vs {m}",
            p.strehl
        );
    }
}
