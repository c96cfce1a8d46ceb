//! Through focus, plane by plane: the fused field → PSF → MTF pipeline of
//! `plane_psf_mtf` (padded row stride, row blocks) against the unfused
//! reference built from the public pieces — the pupil field materialised as
//! `A·exp(i2πW)·e(x)·e(y)` with `e(x) = exp(i2πW20·x²)`, then
//! `FocusPlan::intensity`, the row-major field sum and `FocusPlan::mtf_real`
//! (the real-input `intensity_real` for the real, in-focus plane of a clear
//! pupil). PSF, MTF and Strehl must agree to the bit, with one workspace
//! reused over the planes as `through_focus` does, serially and in parallel.

use aperture::fft::Precision;
use aperture::psf::{strehl_of_field, PsfEngine};
use aperture::pupil::{Aperture, PhaseTerm, Pupil, SampledPupil};
use aperture::through_focus::{linspace, plane_psf_mtf};
use num_complex::Complex64;

/// The unfused PSF, MTF and Strehl of one plane.
fn reference(
    engine: &PsfEngine<'_>,
    sampled: &SampledPupil,
    w20: f64,
    parallel: bool,
) -> (Vec<f64>, Vec<f64>, f64) {
    let plan = engine.plan();
    let (n, m) = (plan.n(), plan.m());
    let scale = 1.0 / ((m * m) as f64 * sampled.energy());
    let mut work = plan.workspace();
    let (mut psf, mut mtf) = (vec![0.0; m * m], vec![0.0; m * m]);
    let strehl = if sampled.is_real(w20) {
        let amp = sampled.amplitude.as_slice().unwrap();
        plan.intensity_real(amp, scale, &mut work, &mut psf, parallel);
        1.0
    } else {
        let mut base = vec![Complex64::default(); n * n];
        sampled.field_into(1.0, 0.0, &mut base);
        let two_pi = 2.0 * std::f64::consts::PI;
        let e: Vec<Complex64> = sampled
            .coords
            .iter()
            .map(|c| Complex64::from_polar(1.0, two_pi * w20 * c * c))
            .collect();
        let mut field = vec![Complex64::default(); n * n];
        for i in 0..n {
            for j in 0..n {
                field[i * n + j] = base[i * n + j] * (e[j] * e[i]);
            }
        }
        plan.intensity(&field, scale, &mut work, &mut psf, parallel);
        strehl_of_field(&field, sampled.amplitude_sum())
    };
    plan.mtf_real(&psf, &mut work, &mut mtf, parallel);
    (psf, mtf, strehl)
}

/// A square pupil with the cubic phase `α·x³ + β·y³` (waves at the edge).
fn square_cubic(alpha_waves: f64, beta_waves: f64) -> Pupil {
    Pupil {
        aperture: Aperture::Square,
        phase: vec![PhaseTerm::Cubic {
            alpha_waves,
            beta_waves,
        }],
    }
}

#[test]
fn fused_planes_equal_the_unfused_reference_to_the_bit() {
    let cubic = square_cubic(2.0, -0.5);
    // even and odd pupils; grids a multiple of the block and not
    for (pupil, n, q) in [
        (Pupil::circle(), 64, 2.0),
        (Pupil::circle(), 45, 2.0),
        (cubic, 40, 2.5),
    ] {
        let sampled = pupil.sample(n, 0.01);
        for precision in [Precision::F64, Precision::F32] {
            let engine = PsfEngine::new_in(&sampled, q, 550e-9, 8.0, precision).unwrap();
            let m = engine.plan().m();
            for parallel in [false, true] {
                let mut work = engine.plan().workspace();
                let (mut psf, mut mtf) = (vec![0.0; m * m], vec![0.0; m * m]);
                // nine planes, the middle one exactly in focus (real for the clear pupil)
                for w20 in linspace(-2.0, 2.0, 9) {
                    let (strehl, _) =
                        plane_psf_mtf(&engine, w20, &mut work, &mut psf, &mut mtf, parallel)
                            .unwrap();
                    let (psf0, mtf0, strehl0) = reference(&engine, &sampled, w20, parallel);
                    let at = format!("n={n} m={m} {precision} par={parallel} w20={w20}");
                    assert!(psf == psf0, "PSF differs, {at}");
                    assert!(mtf == mtf0, "MTF differs, {at}");
                    assert_eq!(strehl.to_bits(), strehl0.to_bits(), "Strehl, {at}");
                    // the reference itself is physical: unit sum, MTF 1 at DC
                    let sum: f64 = psf0.iter().sum();
                    assert!((sum - 1.0).abs() < 1e-4, "PSF sum {sum}, {at}");
                    assert!((mtf0[(m / 2) * m + m / 2] - 1.0).abs() < 1e-12, "{at}");
                }
            }
        }
    }
}

/// A workspace serves plans of any shape of its precision (the PSF pool of
/// `PsfEngine::psf` and `with_psf` hands one plan's workspace to the next):
/// one workspace carried from a large plan to smaller and larger ones gives
/// every plane's PSF, MTF and Strehl of a fresh workspace, to the bit; so do
/// the pooled `psf` and `with_psf`.
#[test]
fn one_workspace_serves_plans_of_every_shape() {
    let cubic = square_cubic(1.5, 0.5);
    // large, then smaller (stale data beyond the used slices), then larger
    // again (the buffers grow), odd and even, with and without phase
    let shapes = [
        (Pupil::circle(), 64, 3.0),
        (cubic.clone(), 40, 2.0),
        (Pupil::circle(), 33, 2.0),
        (cubic, 56, 2.5),
    ];
    for precision in [Precision::F64, Precision::F32] {
        for parallel in [false, true] {
            let mut carried = None;
            for (pupil, n, q) in &shapes {
                let sampled = pupil.sample(*n, 0.01);
                let engine = PsfEngine::new_in(&sampled, *q, 550e-9, 8.0, precision).unwrap();
                let m = engine.plan().m();
                let work = carried.get_or_insert_with(|| engine.plan().workspace());
                let (mut psf, mut mtf) = (vec![0.0; m * m], vec![0.0; m * m]);
                for w20 in [0.0, 0.7, -1.9] {
                    let at = format!("n={n} m={m} {precision} par={parallel} w20={w20}");
                    let (strehl, _) =
                        plane_psf_mtf(&engine, w20, work, &mut psf, &mut mtf, parallel).unwrap();
                    let (psf0, mtf0, strehl0) = reference(&engine, &sampled, w20, parallel);
                    assert!(psf == psf0, "PSF differs, {at}");
                    assert!(mtf == mtf0, "MTF differs, {at}");
                    assert_eq!(strehl.to_bits(), strehl0.to_bits(), "Strehl, {at}");
                    let pooled = engine.psf(w20).unwrap();
                    assert!(pooled.data.as_slice().unwrap() == psf0, "pooled psf, {at}");
                    assert_eq!(pooled.strehl.to_bits(), strehl0.to_bits(), "{at}");
                    let (copy, s) = engine.with_psf(w20, |p| p.to_vec()).unwrap();
                    assert!(copy == psf0, "with_psf, {at}");
                    assert_eq!(s.to_bits(), strehl0.to_bits(), "{at}");
                }
            }
        }
    }
}
