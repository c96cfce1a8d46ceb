//! Focal cross sections of Airy, Gaussian and Bessel beams, and the Hankel
//! propagator against the 2D FFT PSF (release mode).

use aperture::analytic::{bessel_j, J1_FIRST_ZERO};
use aperture::beams::{
    airy_depth_of_focus_m, airy_f_number, airy_xz, beam_radius_m, bessel_depth_of_focus_m,
    bessel_ring, bessel_xz, depth_of_focus_m, gaussian_xz, radius_depth_m, sinc2_half_width_waves,
    J0_FIRST_ZERO,
};
use aperture::dof::{gaussian_depth_of_focus_m, gaussian_rayleigh_range_m};
use aperture::propagation::hankel::{
    axial_offset_m, radial_focal_field, w20_waves, xz_cross_section, RadialFocus,
};
use aperture::psf::system_psf;
use aperture::pupil::{PhaseTerm, Pupil};
use aperture::system::System;
use aperture::through_focus::linspace;
use ndarray::Array2;
use num_complex::Complex64;
use std::f64::consts::PI;

const LAMBDA: f64 = 500e-9;
const SPOTS: [f64; 4] = [2.0, 4.0, 8.0, 16.0];

fn column(a: &Array2<f64>, j: usize) -> Vec<f64> {
    a.column(j).to_vec()
}

/// First local minimum of a sampled profile, refined by a parabola.
fn first_minimum(v: &[f64], x: &[f64]) -> f64 {
    let mut k = 1;
    while k + 1 < v.len() && !(v[k] <= v[k - 1] && v[k] <= v[k + 1]) {
        k += 1;
    }
    let (a, b, c) = (v[k - 1], v[k], v[k + 1]);
    x[k] + 0.5 * (a - c) / (a - 2.0 * b + c) * (x[k + 1] - x[k])
}

#[test]
fn airy_depth_of_focus_grows_as_dx_squared() {
    let w80 = sinc2_half_width_waves(0.8).unwrap();
    let mut depths = Vec::new();
    for s in SPOTS {
        let dx = s * LAMBDA;
        // ±4 Δx²/λ holds the 80 % run (≈ 2.77 Δx²/λ wide) with margin
        let z = linspace(-4.0 * dx * dx / LAMBDA, 4.0 * dx * dx / LAMBDA, 801);
        let xz = airy_xz(dx, LAMBDA, &[0.0], &z).unwrap();
        let d = depth_of_focus_m(&column(&xz, 0), &z, 0.8).unwrap();
        let closed = airy_depth_of_focus_m(dx, LAMBDA, 0.8).unwrap();
        let n_f = airy_f_number(dx, LAMBDA).unwrap();
        eprintln!(
            "Airy Δx = {s:>2}λ: N = {n_f:.4}, DOF80 = {:.3} λ = {:.5} Δx²/λ (closed form {:.5} Δx²/λ, rel. diff {:.1e})",
            d / LAMBDA,
            d * LAMBDA / (dx * dx),
            closed * LAMBDA / (dx * dx),
            d / closed - 1.0
        );
        assert!((d / closed - 1.0).abs() < 1e-3);
        depths.push(d);
    }
    for w in depths.windows(2) {
        let ratio = w[1] / w[0];
        eprintln!("Airy DOF ratio between consecutive Δx: {ratio:.5}");
        assert!((ratio / 4.0 - 1.0).abs() < 0.02);
    }
    // constant: 16·W80/(j11/π)² Δx²/λ, W80 the exact root of sinc²(W) = 0.8
    let c = 16.0 * w80 / (J1_FIRST_ZERO / PI).powi(2);
    eprintln!("W80 = {w80:.6} waves; DOF80 = {c:.5}·Δx²/λ");
    assert!((depths[0] * LAMBDA / (4.0 * LAMBDA * LAMBDA) / c - 1.0).abs() < 1e-3);
}

#[test]
fn airy_in_focus_first_zero_is_dx() {
    for s in SPOTS {
        let dx = s * LAMBDA;
        let r = linspace(0.0, 1.5 * dx, 301);
        let xz = airy_xz(dx, LAMBDA, &r, &[0.0]).unwrap();
        let row = xz.row(0).to_vec();
        assert!((row[0] - 1.0).abs() < 1e-13);
        let r0 = first_minimum(&row, &r);
        assert!(
            (r0 / dx - 1.0).abs() < 1e-4,
            "Δx = {s}λ: zero at {}",
            r0 / dx
        );
    }
}

#[test]
fn gaussian_depth_of_focus_from_cross_section() {
    let mut worst = 0.0_f64;
    for s in SPOTS {
        let w0 = s * LAMBDA;
        let zr = gaussian_rayleigh_range_m(w0, LAMBDA);
        for g in [1.05, 2.0_f64.sqrt(), 2.0] {
            // w ≤ w0·√(1 + 2.25 g²) < 3 g·w0 on |z| ≤ 1.5 g·z_R
            let r = linspace(0.0, 3.0 * g * w0, 1201);
            let z = linspace(-1.5 * g * zr, 1.5 * g * zr, 801);
            let xz = gaussian_xz(w0, LAMBDA, &r, &z).unwrap();
            let radii: Vec<f64> = xz
                .rows()
                .into_iter()
                .map(|row| beam_radius_m(row.as_slice().unwrap_or(&[]), &r, (-2.0_f64).exp()))
                .collect::<Result<_, _>>()
                .unwrap();
            let measured = radius_depth_m(&radii, &z, g * w0).unwrap();
            let closed = gaussian_depth_of_focus_m(w0, LAMBDA, g);
            let rel = (measured / closed - 1.0).abs();
            worst = worst.max(rel);
            eprintln!(
                "Gaussian w0 = {s:>2}λ, g = {g:.4}: DOF = {:.3} λ, 2 z_R √(g²−1) = {:.3} λ, rel. diff {rel:.2e}",
                measured / LAMBDA,
                closed / LAMBDA
            );
            assert!(rel < 0.01);
            // on axis (w0/w)² ≥ 1/g² is the same interval
            let on_axis = depth_of_focus_m(&column(&xz, 0), &z, 1.0 / (g * g)).unwrap();
            assert!((on_axis / closed - 1.0).abs() < 0.01);
        }
    }
    eprintln!("Gaussian: worst relative DOF difference {worst:.2e}");
}

#[test]
fn bessel_beam_is_j0_and_much_deeper_than_airy() {
    let width = 0.05;
    for s in SPOTS {
        let dx = s * LAMBDA;
        let ring = bessel_ring(dx, LAMBDA, width).unwrap();
        // transverse: first zero at Δx, core close to J0²(j01·r/Δx)
        let r = linspace(0.0, 2.0 * dx, 401);
        let focal = bessel_xz(dx, LAMBDA, width, &r, &[0.0]).unwrap();
        let row = focal.row(0).to_vec();
        let r0 = first_minimum(&row, &r);
        let core = r
            .iter()
            .zip(&row)
            .map(|(x, i)| (i - bessel_j(0, J0_FIRST_ZERO * x / dx).powi(2)).abs())
            .fold(0.0, f64::max);
        // axial: 80 % depth and first on-axis zero
        let zh = ring.zone_half_length_m;
        let z = linspace(-1.5 * zh, 1.5 * zh, 1201);
        let axis = column(&bessel_xz(dx, LAMBDA, width, &[0.0], &z).unwrap(), 0);
        let d_bessel = depth_of_focus_m(&axis, &z, 0.8).unwrap();
        let half = z.len() / 2;
        let zero = first_minimum(&axis[half..], &z[half..]);
        let za = linspace(-4.0 * dx * dx / LAMBDA, 4.0 * dx * dx / LAMBDA, 801);
        let axis_a = column(&airy_xz(dx, LAMBDA, &[0.0], &za).unwrap(), 0);
        let d_airy = depth_of_focus_m(&axis_a, &za, 0.8).unwrap();
        let ratio = d_bessel / d_airy;
        let closed_ratio = bessel_depth_of_focus_m(dx, LAMBDA, width, 0.8).unwrap()
            / airy_depth_of_focus_m(dx, LAMBDA, 0.8).unwrap();
        eprintln!(
            "Bessel Δx = {s:>2}λ (ring {width}): N = {:.4}, θ = {:.4} rad, first zero {:.6} Δx, \
             max |I − J0²| (r ≤ 2Δx) {core:.2e}; DOF80 = {:.1} λ vs Airy {:.2} λ: ratio {ratio:.3} \
             (closed form {closed_ratio:.3}); first axial zero {:.6} of R/tanθ",
            ring.f_number,
            ring.cone_half_angle_rad,
            r0 / dx,
            d_bessel / LAMBDA,
            d_airy / LAMBDA,
            zero / zh
        );
        assert!((r0 / dx - 1.0).abs() < 1e-4);
        assert!(core < 0.02);
        assert!((ratio / closed_ratio - 1.0).abs() < 2e-3);
        assert!(ratio > 20.0);
        assert!((zero / zh - 1.0).abs() < 2e-3);
    }
}

/// Radial profile along +x of the project's FFT PSF with defocus `w20` (and
/// optional extra terms), normalised to the in-focus on-axis value of the
/// clear pupil, with the radii of its samples.
fn fft_profile(extra: &[PhaseTerm], w20: f64, n_f: f64, n: usize, q: f64) -> (Vec<f64>, Vec<f64>) {
    let sys0 = System::new(LAMBDA, 0.05, n_f, Pupil::circle(), n, q);
    let peak = system_psf(&sys0, 0.0).unwrap().centre_value();
    let mut pupil = Pupil::circle().with(PhaseTerm::Defocus { w20_waves: w20 });
    for t in extra {
        pupil = pupil.with(t.clone());
    }
    let psf = system_psf(&System::new(LAMBDA, 0.05, n_f, pupil, n, q), 0.0).unwrap();
    let c = psf.grid.rows / 2;
    let (r, v): (Vec<f64>, Vec<f64>) = (c..psf.grid.cols)
        .map(|j| (psf.grid.x(j), psf.data[[c, j]] / peak))
        .unzip();
    (r, v)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn hankel_matches_fft_psf_with_defocus() {
    let n_f = 4.0;
    let (f, a) = (0.05, 0.05 / (2.0 * n_f));
    let clear = |_: f64| Complex64::new(1.0, 0.0);
    for w20 in [0.0, 0.5, 1.0] {
        let (r, fft) = fft_profile(&[], w20, n_f, 256, 4.0);
        let z = axial_offset_m(w20, LAMBDA, n_f);
        let u = radial_focal_field(&clear, LAMBDA, f, a, &r, z, 0).unwrap();
        let hankel: Vec<f64> = u.iter().map(|u| u.norm_sqr()).collect();
        let d = max_diff(&hankel, &fft);
        eprintln!(
            "W20 = {w20}: z = {:.3} µm, max |Hankel − FFT| over {} radii to {:.0} λN = {d:.2e} (peak {:.4})",
            z * 1e6,
            r.len(),
            r[r.len() - 1] / (LAMBDA * n_f),
            hankel[0]
        );
        assert!(d < 1e-3);
    }
}

#[test]
fn defocus_sign_matches_fft_path() {
    // Spherical aberration (Noll 11, 0.1 wave rms) makes the focal volume
    // asymmetric in z: only one sign of z reproduces the FFT with +W20.
    let n_f = 4.0;
    let (f, a) = (0.05, 0.05 / (2.0 * n_f));
    let rms = 0.1;
    let sph = move |rho: f64| {
        let r2 = rho * rho;
        let z11 = 5.0_f64.sqrt() * (6.0 * r2 * r2 - 6.0 * r2 + 1.0);
        Complex64::from_polar(1.0, 2.0 * PI * rms * z11)
    };
    let extra = [PhaseTerm::Zernike {
        noll: 11,
        rms_waves: rms,
    }];
    for w20 in [0.5, -0.5, 1.0] {
        let (r, fft) = fft_profile(&extra, w20, n_f, 256, 4.0);
        let z = axial_offset_m(w20, LAMBDA, n_f);
        assert!((w20_waves(z, LAMBDA, n_f) - w20).abs() < 1e-12);
        let right: Vec<f64> = radial_focal_field(&sph, LAMBDA, f, a, &r, z, 0)
            .unwrap()
            .iter()
            .map(|u| u.norm_sqr())
            .collect();
        let wrong: Vec<f64> = radial_focal_field(&sph, LAMBDA, f, a, &r, -z, 0)
            .unwrap()
            .iter()
            .map(|u| u.norm_sqr())
            .collect();
        let (dr, dw) = (max_diff(&right, &fft), max_diff(&wrong, &fft));
        eprintln!(
            "sign: W20 = {w20:+} (z = {:+.3} µm): max diff {dr:.2e}; with z reversed {dw:.2e}",
            z * 1e6
        );
        assert!(dr < 1e-3);
        assert!(dw > 2e-2);
    }
}

#[test]
fn cross_section_rows_are_the_radial_fields() {
    let (f, a) = (0.1, 0.01);
    let prof =
        |rho: f64| Complex64::from_polar(1.0 - 0.3 * rho * rho, 2.0 * PI * 0.4 * rho.powi(3));
    let r = linspace(0.0, 20e-6, 41);
    let z = linspace(-200e-6, 200e-6, 9);
    let xz = xz_cross_section(&prof, LAMBDA, f, a, &r, &z, 0).unwrap();
    assert_eq!(xz.dim(), (9, 41));
    for (i, zi) in z.iter().enumerate() {
        let u = radial_focal_field(&prof, LAMBDA, f, a, &r, *zi, 0).unwrap();
        for (j, uj) in u.iter().enumerate() {
            assert!((xz[[i, j]] - uj.norm_sqr()).abs() < 1e-13);
        }
    }
}

#[test]
fn very_wide_aperture_needs_few_nodes_and_conserves_energy() {
    // a = 2·10⁴ λ, N = 5, 100 waves of defocus: a 2D FFT would need ≥ 800
    // pupil samples across and a window of several thousand; here ~4k nodes.
    // The cost is counted in quadrature nodes (each radius costs one Bessel
    // sum over them), not in wall-clock time, which a shared machine cannot
    // assert.
    let lambda = 1e-6;
    let a = 2e4 * lambda;
    let n_f = 5.0;
    let f = 2.0 * n_f * a;
    let w20 = 100.0;
    let z = axial_offset_m(w20, lambda, n_f);
    let blur = 4.0 * n_f * lambda * w20; // geometric blur radius 2N·λ·dW/dρ
    let clear = |_: f64| Complex64::new(1.0, 0.0);
    let r = linspace(0.0, 1.25 * blur, 200);
    let focus = RadialFocus::new(lambda, f, a).unwrap();
    let nodes = focus.node_count(&clear, &r, &[z]).unwrap();
    let u = radial_focal_field(&clear, lambda, f, a, &r, z, 0).unwrap();
    assert_eq!(u.len(), 200);
    // energy check on a fine grid: ∫|U|² 2πr dr over the in-focus total 4λ²N²/π
    let rf = linspace(0.0, 1.25 * blur, 2001);
    let uf = radial_focal_field(&clear, lambda, f, a, &rf, z, 0).unwrap();
    let h = rf[1] - rf[0];
    let energy: f64 = rf
        .iter()
        .zip(&uf)
        .map(|(r, u)| u.norm_sqr() * 2.0 * PI * r * h)
        .sum::<f64>()
        / (4.0 * lambda * lambda * n_f * n_f / PI);
    eprintln!(
        "a = 2e4 λ, N = 5, W20 = 100 waves: {nodes} nodes; \
         energy within 1.25 × geometric blur radius = {energy:.5}"
    );
    // The defocus phase 2π·W20·ρ² alone runs through 100 cycles over the
    // pupil, so no rule can use fewer than 2 nodes per cycle; measured 3632
    // nodes, guarded at 4000 (the ~4k above), against 800² = 640 000 pupil
    // samples for the FFT.
    assert!((200..=4000).contains(&nodes), "{nodes} nodes");
    assert!(energy > 0.99 && energy < 1.0 + 1e-3);
}
