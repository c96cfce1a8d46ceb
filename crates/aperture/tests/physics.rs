//! Physics against analytic references, and oracles (release mode).

use aperture::analytic::{
    airy_encircled_energy, airy_intensity, bessel_j, circular_mtf, defocus_strehl,
    gaussian_beam_radius, square_mtf, J1_FIRST_ZERO,
};
use aperture::field::Field;
use aperture::grid::{Grid, Plane};
use aperture::otf::mtf_of_psf;
use aperture::propagation::fresnel::fresnel_propagate;
use aperture::propagation::mft::Mft;
use aperture::propagation::FocusPlan;
use aperture::psf::{mono_psf_on_grid, polychromatic_grid, system_psf, PsfEngine};
use aperture::pupil::{Aperture, PhaseTerm, Pupil};
use aperture::system::{Spectrum, System};
use aperture::through_focus::{linspace, through_focus};
use aperture::Error;
use num_complex::Complex64;
use std::f64::consts::PI;

fn clear(lambda: f64, n_f: f64, n: usize, q: f64) -> System {
    System::new(lambda, 0.05, n_f, Pupil::circle(), n, q)
}

/// Position (in λN) of the first minimum of the radial profile along +x, by parabolic interpolation.
fn first_dark_ring_lambda_n(row: &[f64], centre: usize, dx_lambda_n: f64) -> f64 {
    let mut k = centre + 1;
    while k + 1 < row.len() && !(row[k] <= row[k - 1] && row[k] <= row[k + 1]) {
        k += 1;
    }
    let (a, b, c) = (row[k - 1], row[k], row[k + 1]);
    let offset = 0.5 * (a - c) / (a - 2.0 * b + c);
    ((k - centre) as f64 + offset) * dx_lambda_n
}

#[test]
fn airy_first_dark_ring_at_1_2197_lambda_n() {
    for (lambda, n_f) in [(450e-9, 2.0), (550e-9, 4.0), (1000e-9, 8.0)] {
        let sys = clear(lambda, n_f, 256, 1.0);
        let pupil = sys.pupil.sample(256, sys.diameter_m());
        // MFT window of 96 samples at λN/32 (±1.5 λN): fine sampling around the ring
        let q = 32.0;
        let grid = Grid::centred(96, lambda * n_f / q, Plane::Image);
        let psf = mono_psf_on_grid(&pupil, 1.0, 0.0, lambda, n_f, &grid).unwrap();
        let c = 48;
        let row: Vec<f64> = (0..96).map(|j| psf[[c, j]]).collect();
        let r = first_dark_ring_lambda_n(&row, c, 1.0 / q);
        let expected = J1_FIRST_ZERO / PI;
        assert!(
            (r / expected - 1.0).abs() < 0.005,
            "λ={lambda} N={n_f}: ring at {r} λN, expected {expected}"
        );
    }
}

#[test]
fn circular_mtf_matches_analytic_within_2e_3() {
    let psf = system_psf(&clear(550e-9, 2.0, 256, 4.0), 0.0).unwrap();
    let mtf = mtf_of_psf(&psf);
    let s = mtf.slices();
    let mut worst: f64 = 0.0;
    for (nu, (x, (y, r))) in s
        .freq_norm
        .iter()
        .zip(s.x.iter().zip(s.y.iter().zip(&s.radial)))
    {
        if *nu > 1.2 {
            break;
        }
        let a = circular_mtf(*nu);
        worst = worst.max((x - a).abs()).max((y - a).abs());
        if *nu > 0.02 && *nu < 0.98 {
            assert!((r - a).abs() < 5e-3, "radial average at ν={nu}: {r} vs {a}");
        }
    }
    assert!(worst <= 2e-3, "max |MTF − analytic| = {worst}");
    assert!((s.x[0] - 1.0).abs() < 1e-12);
}

#[test]
fn square_mtf_is_a_triangle() {
    let pupil = Pupil {
        aperture: Aperture::Square,
        phase: vec![],
    };
    let psf = system_psf(&System::new(633e-9, 0.1, 5.0, pupil, 128, 4.0), 0.0).unwrap();
    let s = mtf_of_psf(&psf).slices();
    for (nu, x) in s.freq_norm.iter().zip(&s.x) {
        if *nu <= 1.5 {
            assert!((x - square_mtf(*nu)).abs() < 1e-9, "ν={nu}: {x}");
        }
    }
}

#[test]
fn defocus_strehl_matches_sinc_squared() {
    let sys = clear(550e-9, 2.0, 256, 2.0);
    let pupil = sys.pupil.sample(256, sys.diameter_m());
    let engine = PsfEngine::new(&pupil, 2.0, 550e-9, 2.0).unwrap();
    for w20 in [0.1, 0.25, 0.5, 1.0] {
        let psf = engine.psf(w20).unwrap();
        let expected = defocus_strehl(w20);
        assert!(
            (psf.strehl - expected).abs() < 1e-3,
            "W20={w20}: {} vs {expected}",
            psf.strehl
        );
        // and the on-axis value of the PSF agrees with the Strehl definition
        let perfect = engine.psf(0.0).unwrap();
        let ratio = psf.centre_value() / perfect.centre_value();
        assert!((ratio - psf.strehl).abs() < 1e-9);
    }
}

#[test]
fn through_focus_strehl_and_dz_conversion() {
    let sys = clear(550e-9, 2.0, 128, 2.0);
    let w20 = linspace(-1.0, 1.0, 9);
    let tf = through_focus(&sys, &w20, &[1e5]).unwrap();
    for (w, s) in tf.w20_waves.iter().zip(&tf.strehl) {
        assert!((s - defocus_strehl(*w)).abs() < 2e-3, "W20={w}: {s}");
    }
    let m = tf.grid.cols;
    for p in 0..9 {
        let sum: f64 = tf.stack[p * m * m..(p + 1) * m * m].iter().sum();
        assert!((sum - 1.0).abs() < 1e-12);
    }
    // symmetric in W20 for a pure defocus
    assert!((tf.mtf_x[0][0] - tf.mtf_x[8][0]).abs() < 1e-9);
    // W20 = Δz/(8N²): 1 wave at 550 nm, f/2 is 17.6 µm
    let w = aperture::dof::w20_from_image_shift_m(17.6e-6, 2.0) / 550e-9;
    assert!((w - 1.0).abs() < 1e-12);
}

#[test]
fn parseval_energy_conservation() {
    let (n, m) = (64, 160);
    let pupil = Pupil::circle()
        .with(PhaseTerm::Zernike {
            noll: 8,
            rms_waves: 0.3,
        })
        .sample(n, 0.01);
    let mut field = vec![Complex64::default(); n * n];
    pupil.field_into(1.0, 0.2, &mut field);
    let plan = FocusPlan::new(n, m).unwrap();
    let mut w = plan.workspace();
    let mut out = vec![0.0; m * m];
    plan.intensity(&field, 1.0, &mut w, &mut out, true);
    let e_image: f64 = out.iter().sum();
    let e_pupil: f64 = field.iter().map(|c| c.norm_sqr()).sum::<f64>() * (m * m) as f64;
    assert!((e_image / e_pupil - 1.0).abs() < 1e-9);
}

#[test]
fn mft_equals_fft_where_grids_coincide() {
    let (n, q) = (64, 3.0);
    let m = 192;
    let pupil = Pupil::circle()
        .with(PhaseTerm::Cubic {
            alpha_waves: 2.0,
            beta_waves: 0.5,
        })
        .with(PhaseTerm::Defocus { w20_waves: 0.7 })
        .sample(n, 0.01);
    let mut field = vec![Complex64::default(); n * n];
    pupil.field_into(1.0, 0.0, &mut field);
    let plan = FocusPlan::new(n, m).unwrap();
    let mut w = plan.workspace();
    let mut fft = vec![0.0; m * m];
    plan.intensity(&field, 1.0, &mut w, &mut fft, false);
    let mft = Mft::new(n, m, q, 0.0, 0.0).forward(&field);
    let peak = fft.iter().cloned().fold(0.0, f64::max);
    let worst = fft
        .iter()
        .zip(&mft)
        .map(|(a, b)| (a - b.norm_sqr()).abs())
        .fold(0.0, f64::max);
    assert!(
        worst / peak <= 1e-10,
        "relative difference {}",
        worst / peak
    );
}

#[test]
fn fresnel_gaussian_beam_radius_within_1_percent() {
    let (lambda, w0, n) = (633e-9, 0.5e-3, 512);
    let dx = w0 / 8.0;
    let grid = Grid::centred(n, dx, Plane::Pupil);
    let data = ndarray::Array2::from_shape_fn((n, n), |(i, j)| {
        let (x, y) = (grid.x(j), grid.y(i));
        Complex64::new((-(x * x + y * y) / (w0 * w0)).exp(), 0.0)
    });
    let u0 = Field::new(data, grid);
    let zr = PI * w0 * w0 / lambda;
    for z in [0.5 * zr, zr, 2.0 * zr] {
        let u = fresnel_propagate(&u0, lambda, z).unwrap();
        // 1/e² radius from the second moment: w = 2σ_x
        let (mut s, mut sx2) = (0.0, 0.0);
        for ((_, j), v) in u.data.indexed_iter() {
            let i = v.norm_sqr();
            s += i;
            sx2 += i * grid.x(j).powi(2);
        }
        let w = 2.0 * (sx2 / s).sqrt();
        let expected = gaussian_beam_radius(w0, lambda, z);
        assert!(
            (w / expected - 1.0).abs() < 0.01,
            "z={z}: w={w}, expected {expected}"
        );
    }
    // beyond the sampling limit of the transfer function the method refuses
    assert!(matches!(
        fresnel_propagate(&u0, lambda, 100.0 * zr),
        Err(Error::InvalidInput { .. })
    ));
}

/// Unit-energy Airy intensity per unit area at radius `r_m`:
/// `π/(4λ²N²)·[2J₁(v)/v]²`, `v = πr/(λN)` (Born & Wolf §8.5.2).
fn airy_per_area(r_m: f64, lambda: f64, n_f: f64) -> f64 {
    PI / (4.0 * (lambda * n_f).powi(2)) * airy_intensity(PI * r_m / (lambda * n_f))
}

#[test]
fn polychromatic_clear_psf_is_the_weighted_airy_sum() {
    // a clear disk of 256 samples at 500, 550 and 600 nm with weights 1, 2, ½:
    // PSF(r) ∝ Σ_k w_k·Airy_k(r), each Airy scaled by its λ_k and of unit energy
    let (lambdas, weights) = ([500e-9, 550e-9, 600e-9], [1.0, 2.0, 0.5]);
    let mut sys = clear(550e-9, 2.0, 256, 2.0);
    sys.spectrum = Spectrum::weighted(lambdas.to_vec(), weights.to_vec());
    let poly = system_psf(&sys, 0.0).unwrap();
    let (g, c) = (&poly.grid, poly.grid.cols / 2);
    // energy per pixel of the weighted band; the unit-sum PSF divides it by
    // the energy the grid holds: all of it for the shortest wavelength (its
    // window is one full period), at least 1 − 2λN/(π²h) for the others (the
    // Airy tail beyond the half-width h, Born & Wolf §8.5.2)
    let wsum: f64 = weights.iter().sum();
    let band = |r: f64| {
        lambdas
            .iter()
            .zip(&weights)
            .map(|(l, w)| w * airy_per_area(r, *l, 2.0))
            .sum::<f64>()
            * g.dx
            * g.dx
            / wsum
    };
    let h = c as f64 * g.dx;
    let tail: f64 = lambdas
        .iter()
        .zip(&weights)
        .map(|(l, w)| w * 2.0 * l * 2.0 / (PI * PI * h))
        .sum::<f64>()
        / wsum;
    let centre = poly.data[[c, c]];
    let excess = centre / band(0.0) - 1.0;
    eprintln!(
        "centre {centre:.6e}, weighted Airy {:.6e}: excess {excess:.2e} (tail {tail:.2e})",
        band(0.0)
    );
    // 5e-4 for the 256-sample staircase disk, whose area (and so peak) is
    // within 1e-4 of the disk's (the annulus test measures the same count)
    assert!(excess > -5e-4 && excess < tail + 5e-4, "{excess}");
    // the profile along x through the first two dark rings of every member
    let mut worst: f64 = 0.0;
    for j in 1..=8 {
        let r = g.x(c + j);
        worst = worst.max((poly.data[[c, c + j]] / centre - band(r) / band(0.0)).abs());
    }
    eprintln!("worst profile difference over the peak: {worst:.2e}");
    // measured 5.6e-5: the staircase edge of the disk, O(1/n) of the edge ring's weight
    assert!(worst < 3e-4, "{worst}");
}

#[test]
fn polychromatic_strehl_lies_within_its_band() {
    let pupil = Pupil::circle().with(PhaseTerm::Defocus { w20_waves: 0.3 });
    let mut sys = System::new(550e-9, 0.05, 2.0, pupil, 64, 2.0);
    sys.spectrum = Spectrum::weighted(vec![500e-9, 550e-9, 600e-9], vec![1.0, 1.0, 1.0]);
    let poly = system_psf(&sys, 0.0).unwrap();
    assert_eq!(poly.grid, polychromatic_grid(&sys));
    let sampled = sys.pupil.sample(64, sys.diameter_m());
    // a one-line spectrum through the MFT path equals the FFT PSF
    let mut mono = sys.clone();
    mono.spectrum = Spectrum::mono(500e-9);
    let fft = system_psf(&mono, 0.0).unwrap();
    // the mono system's reference wavelength is its own: phase scale 1
    let one = mono_psf_on_grid(&sampled, 1.0, 0.0, 500e-9, 2.0, &fft.grid).unwrap();
    let one = &one / one.sum();
    let worst = fft
        .data
        .iter()
        .zip(one.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12);
    // the Strehl of a band lies between its members'
    assert!(
        poly.strehl > defocus_strehl(0.3 * 550.0 / 500.0)
            && poly.strehl < defocus_strehl(0.3 * 550.0 / 600.0)
    );
}

#[test]
fn positive_x_tilt_moves_the_psf_towards_plus_x() {
    let pupil = Pupil::circle().with(PhaseTerm::Tilt {
        x_waves: 2.0,
        y_waves: 0.0,
    });
    let psf = system_psf(&System::new(500e-9, 0.05, 2.0, pupil, 128, 4.0), 0.0).unwrap();
    // the peak sits 2·tilt·λN = 4 λN = 16 samples (λN/4 each) right of the centre
    let c = psf.grid.cols / 2;
    let (mut best, mut at) = (0.0, (0, 0));
    for ((i, j), v) in psf.data.indexed_iter() {
        if *v > best {
            best = *v;
            at = (i, j);
        }
    }
    assert_eq!(at, (c, c + 16));
    // and the energy centroid agrees within the wrap-around of the tails
    let (mut s, mut sx) = (0.0, 0.0);
    for ((_, j), v) in psf.data.indexed_iter() {
        s += v;
        sx += v * psf.grid.x(j);
    }
    assert!((sx / s / (500e-9 * 2.0) - 4.0).abs() < 0.05);
}

#[test]
fn encircled_energy_follows_the_airy_formula() {
    let psf = system_psf(&clear(550e-9, 2.0, 256, 4.0), 0.0).unwrap();
    let lam_n = 550e-9 * 2.0;
    for r in [1.0, 1.22, 2.0, 3.0] {
        let ee = psf.encircled_energy(r * lam_n);
        let expected = airy_encircled_energy(PI * r);
        assert!((ee - expected).abs() < 5e-3, "r={r} λN: {ee} vs {expected}");
    }
}

#[test]
fn undersampled_phase_is_refused_with_the_sampling_needed() {
    let pupil = Pupil {
        aperture: Aperture::Square,
        phase: vec![PhaseTerm::Cubic {
            alpha_waves: 40.0,
            beta_waves: 0.0,
        }],
    };
    let mut sys = System::new(550e-9, 0.05, 2.0, pupil, 128, 2.0);
    let needed = match system_psf(&sys, 0.0) {
        Err(Error::Undersampled {
            needed_samples,
            max_step_waves,
            ..
        }) => {
            assert!(max_step_waves > 0.5);
            needed_samples
        }
        other => panic!("expected Undersampled, got {other:?}"),
    };
    sys.sampling.pupil_samples = needed;
    assert!(
        system_psf(&sys, 0.0).is_ok(),
        "the suggested {needed} samples must work"
    );
}

#[test]
fn zernike_strehl_follows_marechal() {
    // Maréchal: S ≈ exp(−(2πσ)²) for small RMS σ (waves)
    let pupil = Pupil::circle().with(PhaseTerm::Zernike {
        noll: 11,
        rms_waves: 0.05,
    });
    let psf = system_psf(&System::new(550e-9, 0.05, 2.0, pupil, 256, 2.0), 0.0).unwrap();
    let expected = (-(2.0 * PI * 0.05f64).powi(2)).exp();
    assert!(
        (psf.strehl - expected).abs() < 5e-3,
        "{} vs {expected}",
        psf.strehl
    );
}

#[test]
fn annulus_peak_and_first_dark_ring() {
    let eps = 0.3;
    let ann = Pupil {
        aperture: Aperture::Annulus { obscuration: eps },
        phase: vec![],
    };
    let sys = System::new(550e-9, 0.05, 2.0, ann, 256, 2.0);
    let p = system_psf(&sys, 0.0).unwrap();
    assert!((p.data.sum() - 1.0).abs() < 1e-12);
    assert!((p.strehl - 1.0).abs() < 1e-12);
    // unit-sum PSFs of a clear pupil of area S: the on-axis field is ∝ S and
    // the total energy ∝ S, so the peak is ∝ S²/S = S; at equal outer
    // diameter the annulus peaks at (1 − ε²) of the disk
    let disk = system_psf(&clear(550e-9, 2.0, 256, 2.0), 0.0).unwrap();
    let ratio = p.centre_value() / disk.centre_value();
    eprintln!(
        "annulus/disk peak {ratio:.6} vs 1 − ε² = {}",
        1.0 - eps * eps
    );
    // the sampled areas count pixels inside a staircase boundary (measured
    // 0.910080, 9e-5 from 1 − ε²)
    assert!((ratio / (1.0 - eps * eps) - 1.0).abs() < 5e-4, "{ratio}");
    // intensity ∝ [2J₁(v)/v − ε²·2J₁(εv)/(εv)]² (Born & Wolf §8.6): the first
    // dark ring is the first root of J₁(v) = ε·J₁(εv), found by bisection
    let f = |v: f64| bessel_j(1, v) - eps * bessel_j(1, eps * v);
    let (mut lo, mut hi) = (2.0, J1_FIRST_ZERO);
    assert!(f(lo) > 0.0 && f(hi) < 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let expected = 0.5 * (lo + hi) / PI;
    // MFT at λN/32 around the ring, as for the Airy ring
    let pupil = sys.pupil.sample(256, sys.diameter_m());
    let grid = Grid::centred(96, 550e-9 * 2.0 / 32.0, Plane::Image);
    let psf = mono_psf_on_grid(&pupil, 1.0, 0.0, 550e-9, 2.0, &grid).unwrap();
    let row: Vec<f64> = (0..96).map(|j| psf[[48, j]]).collect();
    let r = first_dark_ring_lambda_n(&row, 48, 1.0 / 32.0);
    eprintln!("annulus ε = {eps}: ring at {r:.4} λN, closed form {expected:.4} λN");
    assert!((r / expected - 1.0).abs() < 0.005, "{r} vs {expected}");
}

#[test]
fn diffraction_tail_estimate_tracks_the_airy_tail() {
    // the estimate 2λN/(π²h) against the exact Airy energy outside radius h
    let pupil = Pupil::circle().sample(64, 0.01);
    for h in [8.0, 16.0, 32.0] {
        let est = aperture::pupil::sampling::diffraction_tail_fraction(&pupil, h);
        let exact = 1.0 - airy_encircled_energy(PI * h);
        assert!(
            (est / exact - 1.0).abs() < 0.1,
            "h={h} λN: estimate {est}, exact {exact}"
        );
    }
}

#[test]
fn polychromatic_window_holds_no_replica() {
    // regression: a window wider than n·λ_min·N showed the short wavelength's replica (energy_in_grid > 1)
    let mut sys = System::new(550e-9, 0.05, 2.0, Pupil::circle(), 128, 2.0);
    sys.spectrum = Spectrum::weighted(vec![486e-9, 550e-9, 656e-9], vec![1.0, 2.0, 1.0]);
    let psf = system_psf(&sys, 0.0).unwrap();
    assert!(
        psf.energy_in_grid <= 1.0 && psf.energy_in_grid > 0.99,
        "{}",
        psf.energy_in_grid
    );
    // the corners of the window are dark: no replica of the 486 nm PSF there
    assert!(psf.data[[0, 0]] < 1e-6 * psf.centre_value());
    assert!((psf.strehl - 1.0).abs() < 1e-12);
}

#[test]
fn real_input_mtf_equals_modulus_of_the_complex_otf_for_an_asymmetric_psf() {
    let pupil = Pupil {
        aperture: Aperture::Square,
        phase: vec![
            PhaseTerm::Cubic {
                alpha_waves: 3.0,
                beta_waves: 0.0,
            },
            PhaseTerm::Tilt {
                x_waves: 0.7,
                y_waves: -0.3,
            },
        ],
    };
    let psf = system_psf(&System::new(550e-9, 0.05, 2.0, pupil, 64, 2.0), 0.0).unwrap();
    let mtf = mtf_of_psf(&psf);
    let otf = aperture::otf::otf_of_psf(&psf);
    let worst = mtf
        .data
        .iter()
        .zip(otf.iter())
        .map(|(a, b)| (a - b.norm()).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "max |MTF − |OTF|| = {worst}");
    // symmetric in x and y for α(x³ + y³) without tilt
    let pupil = Pupil {
        aperture: Aperture::Square,
        phase: vec![PhaseTerm::Cubic {
            alpha_waves: 3.0,
            beta_waves: 0.0,
        }],
    };
    let s = mtf_of_psf(&system_psf(&System::new(550e-9, 0.05, 2.0, pupil, 64, 2.0), 0.0).unwrap())
        .slices();
    let worst =
        s.x.iter()
            .zip(&s.y)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
    assert!(worst < 1e-12, "x and y slices differ by {worst}");
}
