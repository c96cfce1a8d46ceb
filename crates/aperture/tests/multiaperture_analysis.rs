//! Multiaperture analysis against the numbers of Brady §10.4 (eqs.
//! 10.47–10.48, Figs. 10.29–10.31) from an independent numpy model: 1D model,
//! diffraction-limited circular MTF, square pixels of pitch 4 λN with fill
//! factor 1, flat spectra, `c = K·M² = 1`. Each stated number is checked to
//! within 10 %.

use aperture::analytic::circular_mtf;
use aperture::detector::sinc;
use aperture::multiaperture::{
    comparison_curve, excess_noise_factor, first_curve_crossing, first_level_crossing,
    fraction_at_or_below, local_maxima, mse_curve, noise_for_snr_db, single_aperture_stf,
    stf_curve, wiener_mse, wiener_mse_aliased, wiener_mse_on_lattice, MultiApertureSystem,
    SamplingLattice,
};
use aperture::{Error, ErrorKind};

const PITCH: f64 = 4.0;

fn within(measured: f64, stated: f64, rel: f64) -> bool {
    (measured / stated - 1.0).abs() <= rel
}

fn columns(rows: &[aperture::multiaperture::ComparisonRow]) -> [Vec<f64>; 4] {
    [
        rows.iter().map(|r| r.u_cutoff).collect(),
        rows.iter().map(|r| r.mse_array).collect(),
        rows.iter().map(|r| r.mse_reference).collect(),
        rows.iter().map(|r| r.excess_noise_factor).collect(),
    ]
}

/// (a) 4×4 sub-imagers at M = 1/4, 20 dB, no aliasing.
#[test]
fn a_sixteen_apertures_excess_noise_factor() {
    let array = MultiApertureSystem::new(4, 0.25, PITCH).unwrap();
    assert_eq!(array.aperture_count(), 16);
    assert!((array.light_collection() - 1.0).abs() < 1e-15);
    let single = array.reference();
    let s_n = noise_for_snr_db(1.0, 20.0).unwrap();
    let rows = comparison_curve(&array, &single, 0.25, 25_001, 1.0, s_n, false).unwrap();
    let [u, _, _, e] = columns(&rows);

    let at2 = first_level_crossing(&u, &e, 2.0).unwrap().unwrap();
    let at10 = first_level_crossing(&u, &e, 10.0).unwrap().unwrap();
    assert!(within(at2, 0.025, 0.10), "passes 2 at u = {at2}");
    assert!(
        within(array.to_aliasing_units(at2), 0.20, 0.10),
        "passes 2 at {} of 1/(2Δ)",
        array.to_aliasing_units(at2)
    );
    assert!(within(at10, 0.045, 0.10), "passes 10 at u = {at10}");

    // peaks at the sub-imager pixel nulls u = j·M/Δ (j = 1, 2) inside the band
    let peaks = local_maxima(&u, &e).unwrap();
    assert_eq!(peaks.len(), 2, "peaks {peaks:?}");
    for (j, (up, ep)) in peaks.iter().enumerate() {
        let null = array.pixel_null(j + 1);
        assert!(within(*up, null, 0.10), "peak {j} at {up}, null at {null}");
        assert!(*ep > 10.0);
    }
    // the array's error at a null is the whole signal: nothing is passed there
    let null = array.pixel_null(1);
    let m = wiener_mse_aliased(&array, null, 1.0, s_n, false).unwrap();
    assert!((m - 1.0).abs() < 1e-12);

    // nothing above u = M
    for r in stf_curve(&array, 1.0, 401).unwrap() {
        if r.u_cutoff >= array.optical_cutoff() {
            assert_eq!(r.stf, 0.0, "u = {}", r.u_cutoff);
        }
    }
    assert!(array.mtf(0.2499) > 0.0);
    let m = wiener_mse_aliased(&array, 0.3, 1.0, s_n, false).unwrap();
    assert!((m - 1.0).abs() < 1e-15);
}

/// (b) 2×2 sub-imagers at M = 1/2, 40 dB, no aliasing: MSE ≤ 0.1·S_f over
/// about 96 % of [0, 1/(2Δ)].
#[test]
fn b_four_apertures_error_below_a_tenth() {
    let array = MultiApertureSystem::new(2, 0.5, PITCH).unwrap();
    let s_n = noise_for_snr_db(1.0, 40.0).unwrap();
    let limit = array.single_aperture_aliasing_limit();
    let rows = mse_curve(&array, limit, 20_001, 1.0, s_n, false).unwrap();
    let u: Vec<f64> = rows.iter().map(|r| r.u_cutoff).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.mse).collect();
    assert!((rows[rows.len() - 1].u_aliasing - 1.0).abs() < 1e-12);
    let f = fraction_at_or_below(&u, &y, 0.1).unwrap();
    assert!(within(f, 0.96, 0.10), "fraction {f}");
    // the band edge 1/(2Δ) is the array's first pixel null, where MSE = S_f
    assert!((array.pixel_null(1) - limit).abs() < 1e-15);
    // the full aperture meets it everywhere on [0, 1/(2Δ)]
    let single = array.reference();
    let rows = mse_curve(&single, limit, 2001, 1.0, s_n, false).unwrap();
    assert!(rows.iter().all(|r| r.mse <= 0.1));
}

/// (c) the systems of (b) with aliasing noise of the sub-pixel-shifted
/// lattice (eq. 10.48, Fig. 10.31).
#[test]
fn c_aliasing_noise_favours_the_array_at_low_frequency() {
    let array = MultiApertureSystem::new(2, 0.5, PITCH).unwrap();
    let single = array.reference();
    let s_n = noise_for_snr_db(1.0, 40.0).unwrap();
    let rows = comparison_curve(&array, &single, 0.25, 25_001, 1.0, s_n, true).unwrap();
    let [u, a, s, e] = columns(&rows);

    // ratio 0.34–0.44 below 0.05 of the band (above u ≈ 0.005, where the
    // aliasing noise ∝ u² overtakes S_n; at u = 0 both errors are S_f·S_n/(S_f+S_n))
    let window: Vec<f64> = rows
        .iter()
        .filter(|r| (0.005..=0.05).contains(&r.u_cutoff))
        .map(|r| r.excess_noise_factor)
        .collect();
    let lo = window.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = window.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!(within(lo, 0.34, 0.10), "min ratio {lo}");
    assert!(within(hi, 0.44, 0.10), "max ratio {hi}");
    assert!((e[0] - 1.0).abs() < 1e-12);

    // Right at DC the array is worse by a hair: its STF falls twice as fast
    // (a loss linear in u, of order S_n·u) before the aliasing noise (∝ u²)
    // of the single aperture takes over. That crossing sits below 1e-4 with
    // errors differing by < 0.01·S_n; the crossing of Fig. 10.31 is the next.
    let tiny = first_curve_crossing(&u, &a, &s).unwrap().unwrap();
    assert!(tiny < 1e-4, "first crossing at {tiny}");
    assert!(rows
        .iter()
        .filter(|r| r.u_cutoff <= 1e-4)
        .all(|r| (r.mse_array - r.mse_reference).abs() < 0.01 * s_n));
    let k0 = u.iter().position(|&x| x >= 1e-3).unwrap();
    let cross = first_curve_crossing(&u[k0..], &a[k0..], &s[k0..])
        .unwrap()
        .unwrap();
    assert!(within(cross, 0.12, 0.10), "cross at {cross}");
    assert!(rows[k0..]
        .iter()
        .filter(|r| r.u_cutoff < cross - 1e-3)
        .all(|r| r.mse_array < r.mse_reference));
    assert!(
        cross < array.pixel_null(1),
        "just below the first array null"
    );
    assert!(array.pixel_null(1) - cross < 0.01);
}

/// The alternative lattice (aliasing at the sampling frequency of one
/// sub-imager, M/Δ) does not reproduce (c): the array is worse everywhere.
#[test]
fn c_alternative_sub_imager_lattice_never_wins() {
    let array = MultiApertureSystem::new(2, 0.5, PITCH).unwrap();
    let single = array.reference();
    let s_n = noise_for_snr_db(1.0, 40.0).unwrap();
    for k in 1..=100 {
        let u = 0.0025 * k as f64;
        let a =
            wiener_mse_on_lattice(&array, u, 1.0, s_n, Some(SamplingLattice::SubImager)).unwrap();
        let s = wiener_mse_aliased(&single, u, 1.0, s_n, true).unwrap();
        assert!(a >= s, "u = {u}: {a} < {s}");
    }
}

#[test]
fn stf_model_and_units() {
    let array = MultiApertureSystem::new(4, 0.25, PITCH)
        .unwrap()
        .with_fill_factor(0.64)
        .unwrap();
    let u = 0.03;
    let want = circular_mtf(u / 0.25) * sinc(PITCH * 0.8 * u / 0.25);
    assert!((array.stf(u) - want).abs() < 1e-15);
    assert_eq!(array.stf(-u), array.stf(u));
    assert!((array.pixel_null(1) - 0.25 / 3.2).abs() < 1e-15);
    assert!((array.sampling_frequency(SamplingLattice::SubImager) - 0.0625).abs() < 1e-15);
    assert!((array.sampling_frequency(SamplingLattice::ShiftedArray) - 0.25).abs() < 1e-15);
    assert!((array.aliasing_limit(SamplingLattice::ShiftedArray) - 0.125).abs() < 1e-15);
    let single = single_aperture_stf(PITCH, 0.64, u).unwrap();
    assert!((array.reference().stf(u) - single).abs() < 1e-15);
    // explicit c scales the STF
    let c2 = array.with_light_collection(Some(2.0)).unwrap();
    assert!((c2.stf(u) - 2.0 * array.stf(u)).abs() < 1e-15);
    assert_eq!(c2.with_light_collection(None).unwrap(), array);
}

#[test]
fn wiener_limits_and_identity() {
    assert!((wiener_mse(0.0, 2.0, 0.5).unwrap() - 2.0).abs() < 1e-15);
    assert!((wiener_mse(1.0, 1.0, 1.0).unwrap() - 0.5).abs() < 1e-15);
    let s_n = noise_for_snr_db(3.0, 30.0).unwrap();
    assert!((s_n - 3e-3).abs() < 1e-15);
    let array = MultiApertureSystem::new(3, 0.3, 2.0).unwrap();
    for u in [0.0, 0.01, 0.1, 0.5] {
        for alias in [false, true] {
            let e = excess_noise_factor(&array, &array, u, 1.0, s_n, alias).unwrap();
            assert!((e - 1.0).abs() < 1e-15);
        }
        let plain = wiener_mse_aliased(&array, u, 1.0, s_n, false).unwrap();
        let aliased = wiener_mse_aliased(&array, u, 1.0, s_n, true).unwrap();
        assert!(aliased >= plain);
    }
}

#[test]
fn crossing_finders() {
    let u = [0.0, 1.0, 2.0, 3.0, 4.0];
    let y = [1.0, 1.0, 3.0, 0.0, 5.0];
    assert_eq!(first_level_crossing(&u, &y, 2.0).unwrap(), Some(1.5));
    assert_eq!(first_level_crossing(&u, &y, 10.0).unwrap(), None);
    // a touch at the level is not a crossing; a run on the level returns its start
    let z = [0.0, 1.0, 1.0, -1.0, -2.0];
    assert_eq!(first_level_crossing(&u, &z, 0.0).unwrap(), Some(2.5));
    let t = [1.0, 0.0, 0.0, -1.0, -2.0];
    assert_eq!(first_level_crossing(&u, &t, 0.0).unwrap(), Some(1.0));
    let a = [0.0, 1.0, 2.0, 3.0, 4.0];
    let b = [0.0, 2.0, 2.5, 2.0, 1.0];
    // a − b = [0, −1, −0.5, 1, 3]: equal at 0 (ignored), crossing in [2, 3]
    let c = first_curve_crossing(&u, &a, &b).unwrap().unwrap();
    assert!((c - (2.0 + 1.0 / 3.0)).abs() < 1e-15);
    let f = fraction_at_or_below(&[0.0, 1.0, 2.0], &[0.0, 2.0, 2.0], 1.0).unwrap();
    assert!((f - 0.25).abs() < 1e-15);
    assert_eq!(local_maxima(&u, &y).unwrap(), vec![(2.0, 3.0)]);
}

fn is_bad_input(e: Error, field: &str) -> bool {
    e.kind() == ErrorKind::BadInput && e.to_string().contains(field)
}

#[test]
fn bad_parameters_are_errors_not_panics() {
    let bad = [
        MultiApertureSystem::new(0, 0.5, 4.0),
        MultiApertureSystem::new(2, 0.0, 4.0),
        MultiApertureSystem::new(2, 1.5, 4.0),
        MultiApertureSystem::new(2, f64::NAN, 4.0),
        MultiApertureSystem::new(2, 0.5, -1.0),
        MultiApertureSystem::new(2, 0.5, f64::INFINITY),
        MultiApertureSystem::new(2, 0.5, 1e9),
    ];
    for r in bad {
        assert_eq!(r.unwrap_err().kind(), ErrorKind::BadInput);
    }
    let s = MultiApertureSystem::new(2, 0.5, 4.0).unwrap();
    assert!(is_bad_input(
        s.with_fill_factor(0.0).unwrap_err(),
        "fill_factor"
    ));
    assert!(is_bad_input(
        s.with_fill_factor(f64::NAN).unwrap_err(),
        "fill_factor"
    ));
    assert!(is_bad_input(
        s.with_light_collection(Some(-1.0)).unwrap_err(),
        "etendue_c"
    ));
    assert!(is_bad_input(
        wiener_mse(1.0, 1.0, 0.0).unwrap_err(),
        "noise_power"
    ));
    assert!(is_bad_input(
        wiener_mse(f64::NAN, 1.0, 1.0).unwrap_err(),
        "stf"
    ));
    assert!(is_bad_input(
        wiener_mse_aliased(&s, f64::NAN, 1.0, 1e-4, true).unwrap_err(),
        "u"
    ));
    assert!(is_bad_input(
        noise_for_snr_db(1.0, 1e6).unwrap_err(),
        "snr_db"
    ));
    assert!(is_bad_input(
        single_aperture_stf(0.0, 1.0, 0.1).unwrap_err(),
        "pixel_pitch"
    ));
    assert!(is_bad_input(stf_curve(&s, 0.25, 1).unwrap_err(), "samples"));
    assert!(is_bad_input(stf_curve(&s, -0.25, 10).unwrap_err(), "u_max"));
    assert!(is_bad_input(
        mse_curve(&s, 0.25, 10, 1.0, 0.0, false).unwrap_err(),
        "noise_power"
    ));
    let u = [0.0, 1.0];
    assert!(first_level_crossing(&u, &[1.0], 0.5).is_err());
    assert!(first_level_crossing(&[1.0, 0.0], &[1.0, 2.0], 0.5).is_err());
    assert!(first_level_crossing(&u, &[1.0, f64::NAN], 0.5).is_err());
    assert!(first_curve_crossing(&u, &[1.0, 2.0], &[1.0]).is_err());
    assert!(fraction_at_or_below(&[0.0], &[0.0], 1.0).is_err());
}
