//! The report's EDOF study honours the design's `[sampling] precision`:
//! with "f32" the PSF banks, blur and Wiener restoration run in f32, and
//! every restored PSNR stays within 0.01 dB (SSIM within 1e-3) of f64, the
//! accuracy the f32 path states (issue 16) — but not to the bit, so the
//! f32 path really ran.

use aperture_workflows::report_edof;
use std::path::Path;

const CUBIC: &str = include_str!("../../../examples/cubic_f2.toml");

fn design(precision: &str) -> aperture_io::design::Design {
    let text = CUBIC.replace(
        "padding = 2",
        &format!("padding = 2\nprecision = \"{precision}\""),
    );
    assert_ne!(text, CUBIC, "the example's [sampling] section moved");
    aperture_io::design::parse(&text, Path::new("."), "cubic_f2").expect("design")
}

#[test]
fn the_report_study_runs_in_f32_within_a_hundredth_of_a_db() {
    let f64_study = report_edof::run(&[design("f64")]).expect("f64 study");
    let f32_study = report_edof::run(&[design("f32")]).expect("f32 study");
    assert_eq!(f64_study.curves.len(), f32_study.curves.len());
    let mut differs = false;
    for (a, b) in f64_study.curves.iter().zip(&f32_study.curves) {
        let (ra, rb) = (
            a.rows.as_ref().expect("f64 rows"),
            b.rows.as_ref().expect("f32 rows"),
        );
        assert_eq!(ra.len(), rb.len());
        for (x, y) in ra.iter().zip(rb) {
            let dp = (x.psnr_db - y.psnr_db).abs();
            assert!(
                dp < 0.01,
                "{}: PSNR {} vs {} dB",
                a.name,
                x.psnr_db,
                y.psnr_db
            );
            assert!(
                (x.ssim - y.ssim).abs() < 1e-3,
                "{}: SSIM {} vs {}",
                a.name,
                x.ssim,
                y.ssim
            );
            differs |= x.psnr_db.to_bits() != y.psnr_db.to_bits();
        }
    }
    assert!(
        differs,
        "f32 gave the f64 bits: the precision key did not reach the study"
    );
}
