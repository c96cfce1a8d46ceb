//! Digital-EDOF study: a clear f/2 lens, a square cubic mask and the lens
//! stopped down, over a range reaching ±2 waves of defocus, each restored
//! with one Wiener filter built at mid-range.

use aperture::dof;
use aperture::edof::study::{
    harmonic_focus_m, optimise_cubic_alpha, range_above, restored_quality, restored_quality_with,
    square_cubic_pupil, stopped_down_f_number, stopped_down_quality, worst_case, QualityRow,
    StudyCamera, StudyPrior,
};
use aperture::imaging::formation::FocusedLens;
use aperture::imaging::targets::siemens_star;
use aperture::noise::NoiseModel;
use aperture::pupil::Pupil;
use aperture::{Error, ErrorKind};
use ndarray::Array2;
use num_complex::Complex64;
use rand::{rngs::StdRng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rustfft::FftPlanner;

const F_M: f64 = 0.05;
const N0: f64 = 2.0;
const LAMBDA_M: f64 = 550e-9;
const FOCUS_M: f64 = 2.0;
const SIDE: usize = 128;

fn camera(pupil_samples: usize) -> StudyCamera {
    let noise = NoiseModel::new(20_000.0, 3.0, 12, 7).unwrap();
    StudyCamera::new(
        FocusedLens::new(F_M, N0, FOCUS_M, LAMBDA_M),
        pupil_samples,
        2.0,
        noise,
    )
}

/// Nine distances with W20 from +2 to −2 waves at f/2 (focus in the middle).
fn distances() -> Vec<f64> {
    (0..9)
        .map(|k| {
            let w20_waves = 2.0 - 0.5 * k as f64;
            dof::object_distance_for_w20_m(F_M, N0, FOCUS_M, w20_waves * LAMBDA_M).unwrap()
        })
        .collect()
}

/// A random texture with a 1/f amplitude spectrum (power ∝ f⁻², like
/// natural images), mapped linearly to [0.05, 0.95].
fn pink_texture(n: usize, seed: u64) -> Array2<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut data: Vec<Complex64> = (0..n * n)
        .map(|_| Complex64::new(StandardNormal.sample(&mut rng), 0.0))
        .collect();
    let mut planner = FftPlanner::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(n);
    let fft2 = |d: &mut Vec<Complex64>, plan: &std::sync::Arc<dyn rustfft::Fft<f64>>| {
        for row in d.chunks_mut(n) {
            plan.process(row);
        }
        let mut col = vec![Complex64::default(); n];
        for j in 0..n {
            for i in 0..n {
                col[i] = d[i * n + j];
            }
            plan.process(&mut col);
            for i in 0..n {
                d[i * n + j] = col[i];
            }
        }
    };
    fft2(&mut data, &fwd);
    for i in 0..n {
        for j in 0..n {
            let fy = (if i <= n / 2 { i } else { n - i }) as f64;
            let fx = (if j <= n / 2 { j } else { n - j }) as f64;
            let f = (fx * fx + fy * fy).sqrt();
            data[i * n + j] *= if f > 0.0 { 1.0 / f } else { 0.0 };
        }
    }
    fft2(&mut data, &inv);
    let re: Vec<f64> = data.iter().map(|c| c.re).collect();
    let lo = re.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = re.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    Array2::from_shape_vec(
        (n, n),
        re.iter()
            .map(|v| 0.05 + 0.9 * (v - lo) / (hi - lo))
            .collect(),
    )
    .unwrap()
}

fn print_rows(name: &str, rows: &[QualityRow]) {
    for r in rows {
        println!(
            "{name:>12} z = {:.4} m  W20 = {:+.3} waves  PSNR = {:6.2} dB  SSIM = {:.4}",
            r.distance_m, r.w20_waves, r.psnr_db, r.ssim
        );
    }
}

#[test]
fn digital_edof_study_on_a_one_over_f_texture() {
    let scene = pink_texture(SIDE, 11);
    let cam = camera(160);
    let zs = distances();
    let mid = FOCUS_M;

    // (1) clear lens with one mid-range filter
    let clear = restored_quality(&cam, &Pupil::circle(), &scene, &zs, mid).unwrap();
    print_rows("clear f/2", &clear);
    let centre = clear[4].psnr_db;
    let (clear_worst, clear_worst_ssim) = worst_case(&clear).unwrap();
    println!(
        "clear: centre {centre:.2} dB, worst {clear_worst:.2} dB / SSIM {clear_worst_ssim:.4}"
    );
    assert!((clear[4].w20_waves).abs() < 1e-9);
    assert!((clear[0].w20_waves - 2.0).abs() < 1e-9);
    assert!((clear[8].w20_waves + 2.0).abs() < 1e-9);
    assert!(centre > 25.0, "clear lens in focus: {centre} dB");
    assert!(
        centre - clear[0].psnr_db > 8.0 && centre - clear[8].psnr_db > 8.0,
        "the clear lens must fall sharply at the ends"
    );
    let clear_range = range_above(&clear, mid, centre - 3.0).unwrap();
    println!("clear: PSNR within 3 dB of the centre over {clear_range:?} m");
    assert!(clear_range.0 > zs[0] && clear_range.1 < zs[8]);

    // (2) square cubic mask, α by grid search
    let candidates = [3.0, 5.0, 8.0, 12.0];
    let (alpha, cubic_worst) = optimise_cubic_alpha(&cam, &scene, &zs, mid, &candidates).unwrap();
    let cubic = restored_quality(&cam, &square_cubic_pupil(alpha), &scene, &zs, mid).unwrap();
    print_rows(&format!("cubic α={alpha}"), &cubic);
    let (w, cubic_worst_ssim) = worst_case(&cubic).unwrap();
    assert_eq!(w, cubic_worst);
    let margin = cubic_worst - clear_worst;
    println!(
        "cubic: best α = {alpha} waves, worst {cubic_worst:.2} dB / SSIM {cubic_worst_ssim:.4}; margin over clear {margin:+.2} dB"
    );
    assert!(
        margin > 0.0,
        "cubic worst case must beat the clear lens: {margin}"
    );
    assert!(cubic_worst_ssim > clear_worst_ssim);
    // Regression guards (scene, noise and filters seeded: the study is
    // deterministic). Measured: α = 12 waves, worst 21.77 dB / SSIM 0.3642
    // against the clear lens's 19.48 dB / 0.1280, a margin of +2.28 dB.
    assert_eq!(alpha, 12.0, "best α");
    assert!(margin >= 2.0, "margin {margin} dB regressed from +2.28 dB");
    assert!(
        cubic_worst_ssim >= 0.33,
        "SSIM {cubic_worst_ssim} regressed from 0.3642"
    );

    // (3) the lens stopped down until its geometric DOF covers the range
    let (near, far) = (zs[0], zs[8]);
    assert!((harmonic_focus_m(near, far) - FOCUS_M).abs() < 1e-9);
    let coc_m = 8.0 * cam.sample_m();
    let n_geo = stopped_down_f_number(&cam, near, far, coc_m).unwrap();
    let lim = dof::dof_limits(F_M, n_geo, coc_m, harmonic_focus_m(near, far));
    assert!((lim.near_m - near).abs() < 1e-9 * near);
    assert!((lim.far_m.unwrap() - far).abs() < 1e-9 * far);
    // diffraction-balanced: coc equal to the Airy diameter 2.44·λ·N
    // N·coc is fixed, so N² = N·(2.44·λ·N)/(2.44·λ): N = sqrt(N at coc = 2.44·λ)
    let n_bal = stopped_down_f_number(&cam, near, far, 2.44 * LAMBDA_M)
        .unwrap()
        .sqrt();
    let airy = 2.44 * LAMBDA_M * n_bal;
    assert!((stopped_down_f_number(&cam, near, far, airy).unwrap() - n_bal).abs() < 1e-9);
    let mut stopped = Vec::new();
    for (label, n) in [("coc = 8 px", n_geo), ("Airy-balanced", n_bal)] {
        let rows = stopped_down_quality(&cam, &Pupil::circle(), n, &scene, &zs, mid).unwrap();
        print_rows(&format!("f/{n:.2}"), &rows);
        let (p, s) = worst_case(&rows).unwrap();
        println!(
            "stopped down ({label}): f/{n:.3}, light (N0/N)² = {:.4}, worst {p:.2} dB / SSIM {s:.4}; cubic − stopped = {:+.2} dB",
            (N0 / n).powi(2),
            cubic_worst - p
        );
        stopped.push((p, s));
    }
    // What the study reports (measured): the geometric rule stops down to
    // f/8.205 (5.9 % of the light), worst 22.16 dB / SSIM 0.3405; the
    // Airy-balanced f/5.187 (14.9 %) does better, 23.01 dB / 0.4572. With
    // this much light (full well 20 000 e⁻ at f/2) both beat the clear lens
    // by 2.68 / 3.53 dB and edge out the cubic mask in worst-case PSNR
    // (cubic − stopped = −0.39 / −1.24 dB); in SSIM the cubic mask beats
    // the geometric rule (0.3642 vs 0.3405) but not the balanced stop.
    let [(p_geo, s_geo), (p_bal, s_bal)] = stopped[..] else {
        unreachable!("two stopped-down lenses")
    };
    assert!(n_bal < n_geo, "f/{n_bal} vs f/{n_geo}");
    assert!(
        p_bal > p_geo && s_bal > s_geo,
        "balanced {p_bal}/{s_bal} vs geometric {p_geo}/{s_geo}"
    );
    assert!(
        p_geo > cubic_worst && p_bal > cubic_worst,
        "{p_geo} {p_bal} vs cubic {cubic_worst}"
    );
    assert!(s_bal > cubic_worst_ssim && cubic_worst_ssim > s_geo);
    // regression guards a little below the measured margins
    assert!(
        p_geo - clear_worst >= 2.3,
        "geometric over clear {}",
        p_geo - clear_worst
    );
    assert!(
        p_bal - clear_worst >= 3.1,
        "balanced over clear {}",
        p_bal - clear_worst
    );
    assert!(
        p_bal - p_geo >= 0.6,
        "balanced over geometric {}",
        p_bal - p_geo
    );
}

#[test]
fn cubic_beats_clear_on_a_siemens_star() {
    let cam = camera(160);
    let star = siemens_star(
        SIDE,
        cam.sample_m(),
        24,
        0.45 * SIDE as f64 * cam.sample_m(),
        4,
    )
    .unwrap()
    .data;
    let zs = distances();
    let clear = restored_quality(&cam, &Pupil::circle(), &star, &zs, FOCUS_M).unwrap();
    let (alpha, cubic_worst) =
        optimise_cubic_alpha(&cam, &star, &zs, FOCUS_M, &[3.0, 5.0, 8.0]).unwrap();
    let (clear_worst, _) = worst_case(&clear).unwrap();
    println!(
        "siemens star: clear worst {clear_worst:.2} dB (centre {:.2}), cubic α={alpha} worst {cubic_worst:.2} dB, margin {:+.2} dB",
        clear[4].psnr_db,
        cubic_worst - clear_worst
    );
    assert!(cubic_worst > clear_worst);
    // regression guard: measured α = 8 waves, clear worst 8.35 dB, cubic
    // worst 12.64 dB, a margin of +4.29 dB
    assert!(
        cubic_worst - clear_worst >= 3.8,
        "margin {} dB regressed from +4.29 dB",
        cubic_worst - clear_worst
    );
}

#[test]
fn undersampled_cubic_is_refused_with_the_samples_needed() {
    let cam = camera(64);
    let scene = pink_texture(32, 1);
    let zs = distances();
    let err = restored_quality(&cam, &square_cubic_pupil(12.0), &scene, &zs, FOCUS_M).unwrap_err();
    match err {
        Error::Undersampled { needed_samples, .. } => assert!(needed_samples >= 144),
        other => panic!("expected Undersampled, got {other:?}"),
    }
}

#[test]
fn bad_inputs_are_invalid_input() {
    let cam = camera(64);
    let scene = pink_texture(32, 2);
    let zs = distances();
    let p = Pupil::circle();
    let bad = |r: aperture::Result<Vec<QualityRow>>| {
        assert_eq!(r.unwrap_err().kind(), ErrorKind::BadInput);
    };
    bad(restored_quality(&cam, &p, &scene, &[], FOCUS_M));
    bad(restored_quality(&cam, &p, &scene, &[0.01], FOCUS_M));
    bad(restored_quality(&cam, &p, &scene, &zs, f64::NAN));
    bad(restored_quality(
        &cam,
        &p,
        &Array2::from_elem((32, 32), 1.5),
        &zs,
        FOCUS_M,
    ));
    bad(restored_quality(
        &cam,
        &p,
        &Array2::zeros((8, 8)),
        &zs,
        FOCUS_M,
    ));
    let mut c = cam;
    c.padding = 0.0;
    bad(restored_quality(&c, &p, &scene, &zs, FOCUS_M));
    bad(stopped_down_quality(&cam, &p, 1.0, &scene, &zs, FOCUS_M));
    assert!(stopped_down_f_number(&cam, 2.0, 1.9, 5e-6).is_err());
    assert!(stopped_down_f_number(&cam, 2.0, 3.0, 0.0).is_err());
    assert!(optimise_cubic_alpha(&cam, &scene, &zs, FOCUS_M, &[]).is_err());
    assert!(optimise_cubic_alpha(&cam, &scene, &zs, FOCUS_M, &[f64::NAN]).is_err());
}

#[test]
fn stopped_down_f_number_matches_the_dof_limits_and_infinity() {
    let cam = camera(64);
    let coc = 20e-6;
    let n = stopped_down_f_number(&cam, 3.0, f64::INFINITY, coc).unwrap();
    let lim = dof::dof_limits(F_M, n, coc, 6.0);
    assert!((lim.near_m - 3.0).abs() < 1e-9);
    assert!(lim.far_m.is_none() || lim.far_m.unwrap() > 1e6);
    // hyperfocal focus at 2·near: H − F = 2·near·(…) consistent with dof
    let h = dof::hyperfocal_m(F_M, n, coc);
    assert!(((h - F_M) * 6.0 / (h + 6.0 - 2.0 * F_M) - 3.0).abs() < 1e-9);
}

#[test]
fn range_and_worst_case_helpers() {
    let row = |d: f64, p: f64| QualityRow {
        distance_m: d,
        w20_waves: 0.0,
        psnr_db: p,
        ssim: p / 100.0,
    };
    let rows = vec![
        row(3.0, 20.0),
        row(1.0, 10.0),
        row(2.0, 35.0),
        row(2.5, 31.0),
        row(1.5, 30.0),
    ];
    assert_eq!(range_above(&rows, 2.0, 30.0), Some((1.5, 2.5)));
    assert_eq!(range_above(&rows, 2.1, 36.0), None);
    assert_eq!(range_above(&rows, 2.0, 5.0), Some((1.0, 3.0)));
    assert_eq!(range_above(&[], 2.0, 5.0), None);
    assert_eq!(worst_case(&rows), Some((10.0, 0.1)));
    assert_eq!(worst_case(&[]), None);
}

#[test]
fn fitted_prior_runs_on_the_clear_lens() {
    let scene = pink_texture(SIDE, 11);
    let cam = camera(160);
    let zs = distances();
    let fit = StudyPrior::FitPowerLaw;
    let clear = restored_quality_with(&cam, &Pupil::circle(), &scene, &zs, FOCUS_M, fit).unwrap();
    let (c, _) = worst_case(&clear).unwrap();
    println!(
        "fitted prior, clear: centre {:.2} dB, worst {c:.2} dB",
        clear[4].psnr_db
    );
    assert!(clear[4].psnr_db > 25.0);
    assert!(clear[4].psnr_db > clear[0].psnr_db + 5.0);
    // a strong cubic filter leaves too few rings with MTF >= 0.1 to fit: a
    // documented InvalidInput, never a panic. The scene and noise are
    // seeded, so this is the outcome every run (2 usable rings of the 3
    // needed, measured).
    let e = restored_quality_with(&cam, &square_cubic_pupil(8.0), &scene, &zs, FOCUS_M, fit)
        .expect_err("α = 8 leaves too few rings to fit a power law");
    println!("fitted prior, cubic α=8: {e}");
    assert_eq!(e.kind(), ErrorKind::BadInput);
    assert!(e.to_string().contains("fewer than 3 rings"), "{e}");
}

/// The centred DFT `Σ psf·exp(−i2π(kx·(x − C/2)/C))` of a bank PSF along
/// `fy = 0` at `kx` (real for a symmetric PSF).
fn otf_along_x(psf: &Array2<f64>, kx: usize) -> Complex64 {
    let (r, c) = psf.dim();
    let tau = 2.0 * std::f64::consts::PI;
    let mut sum = Complex64::default();
    for i in 0..r {
        for j in 0..c {
            let x = j as f64 - (c / 2) as f64;
            sum += psf[[i, j]] * Complex64::from_polar(1.0, -tau * kx as f64 * x / c as f64);
        }
    }
    sum
}

/// The transfer function of a box-pixel detector behind a perfect circular
/// lens, sampled at its pixels, along `fy = 0`: the aliased sum
/// `Σ_{m,n} MTF(Q·|(fx + m, n)|)·sinc(a·(fx + m))·sinc(a·n)` (fx in cycles
/// per pixel, cutoff `1/Q` cycles per pixel, active side `a = √ff` pixels).
fn box_pixel_transfer(fx: f64, q: f64, fill: f64) -> f64 {
    let a = fill.sqrt();
    let mut h = 0.0;
    for m in -4i32..=4 {
        for n in -4i32..=4 {
            let (u, v) = (fx + m as f64, n as f64);
            h += aperture::analytic::circular_mtf(q * (u * u + v * v).sqrt())
                * aperture::detector::sinc(a * u)
                * aperture::detector::sinc(a * v);
        }
    }
    h
}

/// The PSF bank of the clear circular lens at the focus distance only.
fn focus_bank(cam: &StudyCamera, side: usize) -> aperture::edof::study::PsfBank {
    aperture::edof::study::PsfBank::new(
        cam,
        &Pupil::circle(),
        N0,
        (side, side),
        &[FOCUS_M],
        FOCUS_M,
    )
    .unwrap()
}

#[test]
fn box_pixels_alias_and_integrate_like_the_analytic_detector() {
    use aperture::edof::study::DetectorPixel;
    let side = 64;
    let mut worst = 0.0f64;
    // q = 1: 2 fine samples per pixel; q = 0.7: 3 (260 pupil samples make
    // the grid 546, FFT-exact); q = 0.7073: no exact grid, matrix Fourier
    // transform; fill factors 1, 0.5 and 0.25 (the y aliases only vanish at 1)
    for (q, fill, fft) in [
        (1.0, 1.0, true),
        (1.0, 0.25, true),
        (0.7, 1.0, true),
        (0.7073, 1.0, false),
        (2.5, 0.5, true),
    ] {
        let mut cam = camera(256).with_pixel(DetectorPixel::Box { fill_factor: fill });
        cam.padding = q;
        let bank = focus_bank(&cam, side);
        assert_eq!(bank.fft_grid, fft, "q {q}: FFT grid");
        let psf = &bank.filter_psf;
        assert!((psf.sum() - 1.0).abs() < 1e-12);
        let dc = box_pixel_transfer(0.0, q, fill);
        for kx in [0usize, 4, 8, 16, 24, 32] {
            let fx = kx as f64 / side as f64;
            let got = otf_along_x(psf, kx);
            let want = box_pixel_transfer(fx, q, fill) / dc;
            // an even window has one more sample left of centre than right:
            // the tail it cuts leaves an imaginary part of order 1e-6
            assert!(got.im.abs() < 1e-5, "q {q}: imaginary part {}", got.im);
            worst = worst.max((got.re - want).abs());
            assert!(
                (got.re - want).abs() < 1e-3,
                "q {q} fill {fill} fx {fx}: {:.5} vs analytic {want:.5}",
                got.re
            );
        }
    }
    eprintln!("box pixels: worst |H − analytic| = {worst:.2e}");
    // the box changes the point-sampled answer: at q = 1 the pixel MTF at
    // Nyquist is sinc(0.5) = 0.64, times the aliased optics
    let point = focus_bank(&camera(256), side);
    let h_point = otf_along_x(&point.filter_psf, 16).re;
    let want_point = aperture::analytic::circular_mtf(2.0 * 0.25);
    assert!(
        (h_point - want_point).abs() < 4e-3,
        "{h_point} vs {want_point}"
    );
}
