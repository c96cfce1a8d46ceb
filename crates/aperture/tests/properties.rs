//! Property tests over random valid designs. Besides the physical bounds
//! (PSF ≥ 0 and finite, unit sum, MTF(0) = 1, MTF ≤ 1), each case checks
//! claims a wrong transform, centring or normalisation would break:
//!
//! - the Strehl ratio equals `|Σ A·e^{i2πW}|²/(Σ A)²` summed in the test over
//!   the sampled pupil, and the PSF's centre value over the aberration-free
//!   centre value of the same aperture (Born & Wolf §9.1);
//! - the MTF vanishes beyond the support of the pupil autocorrelation, i.e.
//!   beyond the incoherent cutoff `1/(λN)` (Goodman, Fourier Optics §6.3);
//! - mirroring the pupil phase `x → −x` mirrors the PSF about its centre;
//! - for an odd phase on a centrosymmetric aperture, `PSF(+W20) = PSF(−W20)`
//!   (the defocus symmetry of wavefront coding, Dowski & Cathey 1995);
//! - the MFT at another sampling `m' = n·Q'` keeps the energy (Parseval) and
//!   scales the centre value as `1/m'²` against the FFT PSF.

use aperture::otf::mtf_of_psf;
use aperture::psf::{mono_psf_on_grid, system_psf, Psf};
use aperture::pupil::{normalised_coordinate, Aperture, PhaseTerm, Pupil, SampledMap};
use aperture::system::System;
use ndarray::Array2;
use num_complex::Complex64;
use proptest::prelude::*;

fn aperture_strategy() -> impl Strategy<Value = Aperture> {
    prop_oneof![
        Just(Aperture::Circle),
        (0.0f64..0.8).prop_map(|e| Aperture::Annulus { obscuration: e }),
        Just(Aperture::Square),
        (0.3f64..1.0).prop_map(|a| Aperture::Rectangle { aspect: a }),
    ]
}

fn phase_strategy() -> impl Strategy<Value = PhaseTerm> {
    prop_oneof![
        (-1.5f64..1.5).prop_map(|w| PhaseTerm::Defocus { w20_waves: w }),
        (-2.0f64..2.0, -1.0f64..1.0).prop_map(|(a, b)| PhaseTerm::Cubic {
            alpha_waves: a,
            beta_waves: b
        }),
        (1u32..37, -0.2f64..0.2).prop_map(|(j, c)| PhaseTerm::Zernike {
            noll: j,
            rms_waves: c
        }),
        (-1.0f64..1.0, 0.1f64..2.0).prop_map(|(a, b)| PhaseTerm::LogAsphere { a_waves: a, b }),
    ]
}

/// Terms odd under `(x, y) → (−x, −y)`: the cubic, tilt, and the Zernike
/// polynomials of odd radial order (Noll 2–3, 7–10, 16–21).
fn odd_phase_strategy() -> impl Strategy<Value = PhaseTerm> {
    prop_oneof![
        (-2.0f64..2.0, -1.0f64..1.0).prop_map(|(a, b)| PhaseTerm::Cubic {
            alpha_waves: a,
            beta_waves: b
        }),
        (-2.0f64..2.0, -2.0f64..2.0).prop_map(|(x, y)| PhaseTerm::Tilt {
            x_waves: x,
            y_waves: y
        }),
        (
            prop::sample::select(vec![2u32, 3, 7, 8, 9, 10, 16, 17, 18, 19, 20, 21]),
            -0.3f64..0.3
        )
            .prop_map(|(j, c)| PhaseTerm::Zernike {
                noll: j,
                rms_waves: c
            }),
    ]
}

/// The PSF, or `None` when the design is refused for the right reason (the
/// phase steps more than half a wave between samples) with a larger sampling.
fn psf_or_refusal(sys: &System, w20: f64) -> Result<Option<Psf>, TestCaseError> {
    match system_psf(sys, w20) {
        Ok(p) => Ok(Some(p)),
        Err(aperture::Error::Undersampled {
            needed_samples,
            max_step_waves,
            ..
        }) => {
            let n = sys.sampling.pupil_samples;
            prop_assert!(needed_samples > n && max_step_waves > 0.5);
            Ok(None)
        }
        Err(e) => Err(TestCaseError::fail(format!("unexpected error {e}"))),
    }
}

/// `|Σ A·e^{i2πW}|²/(Σ A)²` over the `n×n` pixel-centred samples, with the
/// amplitude and the summed phase evaluated here, point by point.
fn direct_strehl(ap: &Aperture, terms: &[PhaseTerm], n: usize) -> f64 {
    let (mut field, mut a_sum) = (Complex64::default(), 0.0);
    for i in 0..n {
        let y = normalised_coordinate(i, n);
        for j in 0..n {
            let x = normalised_coordinate(j, n);
            let a = ap.transmission(x, y);
            if a > 0.0 {
                let w: f64 = terms.iter().map(|t| t.waves(x, y)).sum();
                field += Complex64::from_polar(a, 2.0 * std::f64::consts::PI * w);
                a_sum += a;
            }
        }
    }
    field.norm_sqr() / (a_sum * a_sum)
}

/// True when normalised frequency `(νx, νy)` (units of `1/(λN)`) lies beyond
/// the autocorrelation support of the aperture: the samples of a disk lie
/// within radius 1, so their differences within 2 (ν = Δ/2 ≤ 1); those of a
/// rectangle within `|Δx| ≤ 2`, `|Δy| ≤ 2·aspect`.
fn beyond_support(ap: &Aperture, nu_x: f64, nu_y: f64) -> bool {
    let margin = 1e-9;
    match ap {
        Aperture::Circle | Aperture::Annulus { .. } => nu_x.hypot(nu_y) > 1.0 + margin,
        Aperture::Square => nu_x.abs().max(nu_y.abs()) > 1.0 + margin,
        Aperture::Rectangle { aspect } => nu_x.abs() > 1.0 + margin || nu_y.abs() > aspect + margin,
        Aperture::Mask(_) => false,
    }
}

fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    a.iter()
        .zip(b)
        .map(|(u, v)| (u - v).abs())
        .fold(0.0, f64::max)
}

fn system(
    ap: &Aperture,
    terms: Vec<PhaseTerm>,
    lambda_nm: f64,
    n_f: f64,
    n: usize,
    q: f64,
) -> System {
    let pupil = Pupil {
        aperture: ap.clone(),
        phase: terms,
    };
    System::new(lambda_nm * 1e-9, 0.05, n_f, pupil, n, q)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]
    #[test]
    fn psf_and_mtf_are_physical(
        ap in aperture_strategy(),
        terms in proptest::collection::vec(phase_strategy(), 0..3),
        lambda_nm in 400.0f64..1000.0,
        n_f in 1.0f64..16.0,
        n in 32usize..72,
        q in 1.0f64..3.0,
    ) {
        let sys = system(&ap, terms.clone(), lambda_nm, n_f, n, q);
        let Some(psf) = psf_or_refusal(&sys, 0.0)? else { return Ok(()) };
        prop_assert!(psf.data.iter().all(|v| v.is_finite() && *v >= 0.0));
        prop_assert!((psf.data.sum() - 1.0).abs() < 1e-9);
        prop_assert!(psf.energy_in_grid.is_finite() && psf.energy_in_grid <= 1.0);
        // the Strehl against the direct sum and against the centre-value ratio
        let strehl = direct_strehl(&ap, &terms, n);
        prop_assert!((psf.strehl - strehl).abs() < 1e-9, "{} vs {strehl}", psf.strehl);
        let clear = system_psf(&system(&ap, vec![], lambda_nm, n_f, n, q), 0.0).unwrap();
        let ratio = psf.centre_value() / clear.centre_value();
        prop_assert!((ratio - strehl).abs() < 1e-9, "centre ratio {ratio} vs {strehl}");
        let mtf = mtf_of_psf(&psf);
        let m = mtf.grid.cols;
        prop_assert!((mtf.data[[m / 2, m / 2]] - 1.0).abs() < 1e-12);
        prop_assert!(mtf.data.iter().all(|v| v.is_finite() && *v <= 1.0 + 1e-9));
        // with M ≥ 2n the periodic autocorrelation does not wrap: zero beyond
        // the cutoff (M > 2n + 1 leaves frequencies beyond it for every shape)
        if m > 2 * n + 1 {
            let cutoff = 1.0 / (lambda_nm * 1e-9 * n_f);
            let mut beyond = 0;
            for ((i, j), v) in mtf.data.indexed_iter() {
                let (nu_x, nu_y) = (mtf.grid.x(j) / cutoff, mtf.grid.y(i) / cutoff);
                if beyond_support(&ap, nu_x, nu_y) {
                    beyond += 1;
                    prop_assert!(*v < 1e-9, "MTF({nu_x:.4}, {nu_y:.4}) = {v:e} beyond the cutoff");
                }
            }
            prop_assert!(beyond > 0);
        }
    }

    #[test]
    fn mirrored_phase_mirrors_the_psf_and_the_mft_keeps_the_energy(
        ap in aperture_strategy(),
        terms in proptest::collection::vec(phase_strategy(), 1..3),
        n in 32usize..64,
        q in 1.0f64..3.0,
        extra in 1usize..40,
    ) {
        let sys = system(&ap, terms.clone(), 550.0, 2.0, n, q);
        let Some(psf) = psf_or_refusal(&sys, 0.0)? else { return Ok(()) };
        // every aperture shape is symmetric under x → −x: only the phase flips
        let flipped = SampledMap {
            data: Array2::from_shape_fn((n, n), |(i, j)| {
                let (x, y) = (normalised_coordinate(j, n), normalised_coordinate(i, n));
                terms.iter().map(|t| t.waves(-x, y)).sum()
            }),
        };
        let mirror_sys = system(&ap, vec![PhaseTerm::Map(flipped)], 550.0, 2.0, n, q);
        let mirror = system_psf(&mirror_sys, 0.0).unwrap();
        let m = psf.grid.cols;
        // a mirror about the centre m/2: column l ↔ (m − l) mod m
        let expected = Array2::from_shape_fn((m, m), |(i, l)| psf.data[[i, (m - l) % m]]);
        let peak = psf.data.fold(0.0f64, |a, v| a.max(*v));
        let d = max_abs_diff(&mirror.data, &expected);
        prop_assert!(d < 1e-10 * peak, "mirror differs by {d:e} (peak {peak:e})");
        // MFT onto m' = n + extra samples at λN·n/m': a full period, so Parseval holds
        let m2 = n + extra;
        let grid = aperture::grid::Grid::centred(m2, 550e-9 * 2.0 * n as f64 / m2 as f64, aperture::grid::Plane::Image);
        let pupil = sys.pupil.sample(n, sys.diameter_m());
        let mft = mono_psf_on_grid(&pupil, 1.0, 0.0, 550e-9, 2.0, &grid).unwrap();
        prop_assert!((mft.sum() - 1.0).abs() < 1e-9, "MFT energy {}", mft.sum());
        // the same on-axis field |Σ A·e^{i2πW}|², over m'² instead of M² samples
        let scaled = mft[[m2 / 2, m2 / 2]] * (m2 * m2) as f64;
        let fft = psf.centre_value() * (m * m) as f64;
        prop_assert!((scaled - fft).abs() < 1e-9 * fft.max(1e-3), "{scaled} vs {fft}");
    }

    #[test]
    fn an_odd_phase_blurs_alike_on_both_sides_of_focus(
        ap in aperture_strategy(),
        terms in proptest::collection::vec(odd_phase_strategy(), 1..3),
        w20 in 0.1f64..1.5,
        n in 32usize..64,
        q in 1.0f64..3.0,
    ) {
        // f±(x) = A·e^{i2π(W ± W20ρ²)} with A(−x) = A(x), W(−x) = −W(x):
        // conj(f−)(x) = f+(−x), and |F{conj g}(u)| = |F{g}(−u)|, so |F f−| = |F f+|
        let sys = system(&ap, terms, 550.0, 2.0, n, q);
        let Some(plus) = psf_or_refusal(&sys, w20)? else { return Ok(()) };
        let minus = system_psf(&sys, -w20).unwrap();
        let peak = plus.data.fold(0.0f64, |a, v| a.max(*v));
        let d = max_abs_diff(&plus.data, &minus.data);
        prop_assert!(d < 1e-10 * peak, "PSF(+{w20}) − PSF(−{w20}) = {d:e} (peak {peak:e})");
        prop_assert!((plus.strehl - minus.strehl).abs() < 1e-12);
    }
}
