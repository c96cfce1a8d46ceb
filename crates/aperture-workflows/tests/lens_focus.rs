//! The polychromatic through focus of a traced lens: with one wavelength it
//! is the monochromatic through focus on axis (MFT against FFT; off axis the
//! MFT path stretches the image, tests/lens_off_axis.rs); the Cooke triplet's
//! polychromatic best focus lies between its per-wavelength best foci
//! (longitudinal colour).

use aperture_io::lens::LensDesign;
use aperture_workflows::lens_imaging::{imaging_design, lens_through_focus, LensPupilSpec};
use aperture_workflows::through_focus::{through_focus, Planes, Range, ThroughFocusSpec};

fn example(name: &str) -> LensDesign {
    let path = format!("{}/../../examples/{name}", env!("CARGO_MANIFEST_DIR"));
    aperture_io::lens::load(std::path::Path::new(&path)).expect("example lens")
}

fn spec(field_deg: f64, n: usize) -> LensPupilSpec {
    LensPupilSpec {
        field_deg: Some(field_deg),
        opd_samples: Some(n),
        padding: 2.0,
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn one_wavelength_polychromatic_through_focus_is_the_monochromatic_one() {
    let mut d = example("cooke_triplet.toml");
    d.lens = d.lens.monochromatic(0.0, 550.0);
    d.weights = vec![1.0];
    let s = spec(0.0, 96);
    let w20: Vec<f64> = (0..9).map(|k| -1.0 + 0.25 * k as f64).collect();
    let poly = lens_through_focus(&d, &s, &w20, 1.0).expect("polychromatic");
    let mono = through_focus(&ThroughFocusSpec {
        design: imaging_design(&d, &s).expect("design"),
        w20_waves: w20.clone(),
        max_memory_gb: 1.0,
    })
    .expect("monochromatic");
    assert_eq!(poly.tf.stack.len(), mono.tf.stack.len());
    assert_eq!(poly.tf.grid.cols, mono.tf.grid.cols);
    assert!((poly.tf.grid.dx - mono.tf.grid.dx).abs() <= 1e-12 * mono.tf.grid.dx);
    let peak = mono.tf.stack.iter().cloned().fold(0.0, f64::max);
    let d_stack = max_abs_diff(&poly.tf.stack, &mono.tf.stack);
    assert!(d_stack <= 1e-12 * peak, "{d_stack} vs peak {peak}");
    let d_strehl = max_abs_diff(&poly.tf.strehl, &mono.tf.strehl);
    assert!(d_strehl <= 1e-12, "{d_strehl}");
    for p in 0..w20.len() {
        assert!(max_abs_diff(&poly.tf.mtf_x[p], &mono.tf.mtf_x[p]) <= 1e-12);
        assert!(max_abs_diff(&poly.tf.mtf_y[p], &mono.tf.mtf_y[p]) <= 1e-12);
    }
    assert_eq!(
        poly.summary.best_focus_w20_waves,
        mono.summary.best_focus_w20_waves
    );
}

/// The image-plane shift (µm) of the best plane of a through focus over
/// `dz` (µm) of `d` on axis: polychromatic when `d` has several wavelengths.
fn best_dz_um(d: &LensDesign, dz: Range) -> (f64, f64) {
    let s = spec(0.0, 128);
    let design = imaging_design(d, &s).expect("design");
    let w20 = Planes::ImageShiftUm(dz).w20_waves(&design);
    let r = lens_through_focus(d, &s, &w20, 1.0).expect("through focus");
    (
        r.summary.best_focus_w20_waves * r.summary.dz_per_w20_um,
        r.summary.best_strehl,
    )
}

#[test]
fn cooke_polychromatic_best_focus_lies_between_the_per_wavelength_foci() {
    let d = example("cooke_triplet.toml");
    let dz = Range {
        start: -200.0,
        stop: 100.0,
        count: 61,
    };
    let (poly, poly_strehl) = best_dz_um(&d, dz);
    let mut each = Vec::new();
    for &l in &d.lens.wavelengths_nm {
        let mut m = d.clone();
        m.lens = d.lens.monochromatic(0.0, l);
        m.weights = vec![1.0];
        each.push(best_dz_um(&m, dz));
    }
    let foci: Vec<f64> = each.iter().map(|e| e.0).collect();
    let (lo, hi) = (
        foci.iter().cloned().fold(f64::INFINITY, f64::min),
        foci.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    // longitudinal colour: the foci are apart by more than two planes
    assert!(hi - lo > 10.0, "{foci:?}");
    assert!(lo < poly && poly < hi, "{poly} not within {foci:?}");
    // the sum of the three spectra is no sharper than the best of them
    let best_single = each.iter().map(|e| e.1).fold(0.0, f64::max);
    assert!(poly_strehl < best_single, "{poly_strehl} vs {best_single}");
}
