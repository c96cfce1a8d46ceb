//! Wiener restoration on grids large enough that the output and the work
//! buffers are advised for transparent huge pages (≥ 4 MiB, see
//! `aperture::fft::pages`): the advice changes no value. Checked against
//! the closed form of a delta PSF, and for identical bits whether the work
//! buffers are fresh, taken from the pool or fresh again after the pool is
//! emptied.

use aperture::fft::real2::release_buffers;
use aperture::restore::{convolve_periodic, Deconvolver, Wiener};
use ndarray::Array2;

/// A deterministic, non-periodic test image with values in `[0, 1)`.
fn image(rows: usize, cols: usize) -> Array2<f64> {
    Array2::from_shape_fn((rows, cols), |(i, j)| {
        let k = (i * 7919 + j * 104_729) as u64;
        let h = k.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
        0.5 * (h as f64 / (1u64 << 53) as f64) + 0.5 * ((i + 2 * j) % 97) as f64 / 97.0
    })
}

/// For a shifted delta PSF `|H| = 1` at every frequency, so the flat
/// filter `W = H*/(|H|² + K)` undoes the shift and scales every non-zero
/// frequency by `1/(1 + K)`, the mean kept (`W(0) = 1/H(0)`):
/// `x̂ = x̄ + (x − x̄)/(1 + K)`.
#[test]
fn flat_wiener_of_a_shifted_delta_psf_is_the_closed_form_on_a_large_grid() {
    // 12 MiB per real image, 12 MiB per half spectrum
    let (rows, cols) = (1024, 1536);
    let x = image(rows, cols);
    let mut psf = Array2::zeros((3, 5));
    psf[[0, 4]] = 2.0;
    let y = convolve_periodic(&x, &psf).unwrap();
    let k = 1e-3;
    let (restored, report) = Wiener::flat(k).restore(&y, &psf).unwrap();
    let mean = x.mean().unwrap();
    let err = restored.iter().zip(&x).fold(0.0f64, |m, (r, v)| {
        m.max((r - (mean + (v - mean) / (1.0 + k))).abs())
    });
    assert!(err < 1e-12, "max |x̂ − closed form| = {err}");
    // |1 − H·W| = K/(1 + K) at every non-zero frequency
    let miss = k / (1.0 + k);
    assert!(
        report.residual <= miss * (1.0 + 1e-9),
        "{}",
        report.residual
    );
}

#[test]
fn fresh_pooled_and_released_buffers_give_the_same_bits() {
    let (rows, cols) = (1152, 1024);
    let x = image(rows, cols);
    let psf = Array2::from_shape_fn((9, 7), |(a, b)| {
        let r2 = (a as f64 - 4.0).powi(2) + (b as f64 - 3.0).powi(2);
        (-r2 / 3.0).exp()
    });
    let y = convolve_periodic(&x, &psf).unwrap();
    let flat = Wiener::flat(1e-3);
    release_buffers();
    let (fresh, r1) = flat.restore(&y, &psf).unwrap();
    let (pooled, r2) = flat.restore(&y, &psf).unwrap();
    release_buffers();
    let (again, r3) = flat.restore(&y, &psf).unwrap();
    for other in [&pooled, &again] {
        assert!(fresh
            .iter()
            .zip(other.iter())
            .all(|(a, b)| a.to_bits() == b.to_bits()));
    }
    assert_eq!(r1.residual.to_bits(), r2.residual.to_bits());
    assert_eq!(r1.residual.to_bits(), r3.residual.to_bits());
    assert!(fresh.iter().all(|v| v.is_finite()));
}
